//! Headers that claim 10¹² nodes are refused before anything is allocated:
//! sizes are computed with checked arithmetic and compared with the file's
//! length (and with `MAX_NODES`) before any array is made. One test in its
//! own binary, so that no other test allocates while the peaks are read.

use curvipeel::grid::plot3d::{self, Plot3dOverrides};
use curvipeel::grid::raw::{self, slc, RawType};
use curvipeel::grid::vts;
use curvipeel::harness::fuzz::memory;
use std::path::Path;

/// Each refusal must leave the peaks within this of where they were: a
/// 10¹²-node array would be terabytes, and even `MAX_NODES` (2²⁸) positions
/// 6 GiB, so 64 MiB (a few allocator arenas) catches any real allocation.
const SLACK: u64 = 64 << 20;

fn assert_refused_without_allocating(
    what: &str,
    run: impl FnOnce() -> Option<String>,
    words: &[&str],
) {
    memory::reset_peak();
    let (rss0, virt0) = (
        memory::rss_bytes().unwrap(),
        memory::peak_virtual_bytes().unwrap(),
    );
    let message = run().unwrap_or_else(|| panic!("{what}: accepted"));
    let (hwm, virt) = (
        memory::peak_rss_bytes().unwrap(),
        memory::peak_virtual_bytes().unwrap(),
    );
    for w in words {
        assert!(message.contains(w), "{what}: {message:?} lacks {w:?}");
    }
    assert!(hwm < rss0 + SLACK, "{what}: VmHWM {hwm} after {rss0}");
    assert!(virt < virt0 + SLACK, "{what}: VmPeak {virt} after {virt0}");
}

fn words(v: [i32; 3], big: bool) -> Vec<u8> {
    v.iter()
        .flat_map(|d| {
            if big {
                d.to_be_bytes()
            } else {
                d.to_le_bytes()
            }
        })
        .collect()
}

#[test]
fn headers_claiming_ten_to_the_twelve_nodes_are_refused_before_any_allocation() {
    let path = Path::new("huge.xyz");
    let ov = Plot3dOverrides::default();
    for big in [true, false] {
        // Single block, no markers: three dims of 10⁴.
        let mut xyz = words([10_000; 3], big);
        xyz.extend_from_slice(&[0; 64]);
        assert_refused_without_allocating(
            "PLOT3D XYZ 10⁴×10⁴×10⁴",
            || {
                plot3d::xyz_blocks_from_bytes(path, &xyz, &ov)
                    .err()
                    .map(|e| e.to_string())
            },
            &["huge.xyz", "10000×10000×10000"],
        );
        let q = words([10_000; 3], big);
        assert_refused_without_allocating(
            "PLOT3D Q 10⁴×10⁴×10⁴",
            || {
                plot3d::q_blocks_from_bytes(Path::new("huge.q"), &q, &ov)
                    .err()
                    .map(|e| e.to_string())
            },
            &["huge.q"],
        );
        // Multi-block with Fortran markers: a block count of 1, then the dims.
        let m = |v: i32| {
            if big {
                v.to_be_bytes()
            } else {
                v.to_le_bytes()
            }
        };
        let mut multi = [m(4), m(1), m(4), m(12)].concat();
        multi.extend(words([10_000; 3], big));
        multi.extend_from_slice(&m(12));
        assert_refused_without_allocating(
            "PLOT3D multi-block 10⁴×10⁴×10⁴",
            || {
                plot3d::xyz_blocks_from_bytes(path, &multi, &ov)
                    .err()
                    .map(|e| e.to_string())
            },
            &["huge.xyz"],
        );
    }
    assert_refused_without_allocating(
        "raw --dims 10000,10000,10000",
        || {
            raw::raw_from_bytes(
                "huge",
                Path::new("huge.raw"),
                &[0; 64],
                [10_000; 3],
                RawType::F32,
                [1.0; 3],
            )
            .err()
            .map(|e| e.to_string())
        },
        &["huge.raw", "nodes"],
    );
    let slc_text = b"11111\n10000 10000 10000 8\n1 1 1\n1 6 0 1\n1 1 X\x09\x09\x09";
    assert_refused_without_allocating(
        "SLC 10⁴×10⁴×10⁴",
        || {
            slc::decode_slc(Path::new("huge.slc"), slc_text)
                .err()
                .map(|e| e.to_string())
        },
        &["nodes"],
    );
    // A short SLC file within MAX_NODES (2²⁸ voxels) allocates only what its
    // bytes can decode to, and is refused as truncated.
    let slc_text = b"11111\n1024 1024 256 8\n1 1 1\n1 6 0 1\n1 1 X\x09\x09\x09";
    assert_refused_without_allocating(
        "SLC 1024×1024×256 in 70 bytes",
        || {
            slc::decode_slc(Path::new("short.slc"), slc_text)
                .err()
                .map(|e| e.to_string())
        },
        &["short.slc", "truncated"],
    );
    let vts_text = "<?xml version=\"1.0\"?>\n<VTKFile type=\"StructuredGrid\" version=\"1.0\" \
         byte_order=\"LittleEndian\" header_type=\"UInt32\">\n\
         <StructuredGrid WholeExtent=\"0 9999 0 9999 0 9999\">\n<Piece Extent=\"0 9999 0 9999 0 9999\">\n\
         <Points>\n<DataArray type=\"Float64\" NumberOfComponents=\"3\" format=\"ascii\">0 0 0</DataArray>\n</Points>\n\
         </Piece>\n</StructuredGrid>\n</VTKFile>\n";
    assert_refused_without_allocating(
        "VTS extent 10⁴×10⁴×10⁴",
        || {
            vts::vts_from_bytes(Path::new("huge.vts"), vts_text.as_bytes(), None)
                .err()
                .map(|e| e.to_string())
        },
        &["huge.vts"],
    );
}
