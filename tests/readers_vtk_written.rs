//! `.vts` files written by VTK 9.7's own vtkXMLStructuredGridWriter
//! (scripts/write_vts_samples.py; tests/data/vts/manifest.txt lists them):
//! one grid in every encoding the writer has (ASCII, inline binary,
//! appended raw, appended base64; none, zlib, LZ4, LZMA; UInt32 and UInt64
//! headers; both byte orders; Float64 and Float32 arrays, every value a
//! float32). Every file reads to the same nodes and scalars bit for bit and
//! renders the same image, bit for bit, with the same counts; corrupted
//! compressed headers are refused naming the file. Needs EGL + Mesa.

mod common;

use curvipeel::frame::FrameConfig;
use curvipeel::grid::{vts, CurvilinearGrid};
use curvipeel::peel::PeelingRenderer;
use curvipeel::preprocess::PeelingMesh;
use curvipeel::scene::presets::{preset, PresetKind};
use std::path::PathBuf;

fn data() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/data/vts")
}

/// The files of the manifest (comment lines skipped).
fn files() -> Vec<String> {
    let text = std::fs::read_to_string(data().join("manifest.txt")).unwrap();
    text.lines()
        .filter(|l| !l.starts_with('#') && !l.trim().is_empty())
        .map(str::to_string)
        .collect()
}

fn read(name: &str) -> CurvilinearGrid {
    vts::read_vts(&data().join(name), Some("T")).unwrap_or_else(|e| panic!("{name}: {e}"))
}

/// The script's grid: 8×7×5 nodes, node (i, j, k) at i + 0.2 sin(0.7 j +
/// 0.3 k), … in f32; checked here against a few nodes of the closed form.
#[test]
fn every_encoding_reads_the_same_grid() {
    let names = files();
    // ASCII + 12 (mode × codec) + 10 big-endian + 5 UInt32 + 4 Float32.
    assert_eq!(names.len(), 32, "{names:?}");
    let first = read(&names[0]);
    assert_eq!(first.node_dims(), [8, 7, 5]);
    for (n, &(i, j, k)) in [(0usize, 0usize, 0usize), (7, 6, 4), (3, 2, 1)]
        .iter()
        .enumerate()
    {
        let (x, y, z) = (i as f64, j as f64, k as f64);
        let want = [
            (x + 0.2 * (0.7 * y + 0.3 * z).sin()) as f32,
            (0.8 * y + 0.15 * (0.9 * x).cos()) as f32,
            (0.6 * z + 0.1 * (0.5 * x + 0.4 * y).sin()) as f32,
        ];
        let p = first.position(i, j, k);
        let got = [p.x as f32, p.y as f32, p.z as f32];
        // The script rounds through math.sin/cos in f64 then to f32: equal.
        assert_eq!(got, want, "node {n} ({i}, {j}, {k})");
        let t = (-((x - 4.0).powi(2) + (y - 3.0).powi(2)) / 8.0).exp() + 0.1 * z;
        assert_eq!(first.scalars()[first.node_index(i, j, k)], t as f32);
    }
    for name in &names[1..] {
        let g = read(name);
        assert_eq!(g.node_dims(), first.node_dims(), "{name}");
        assert_eq!(g.positions(), first.positions(), "{name}: positions");
        assert_eq!(g.scalars(), first.scalars(), "{name}: scalars");
    }
}

#[test]
fn every_encoding_renders_bit_for_bit_the_same() {
    let names = files();
    let first = read(&names[0]);
    let p = preset(PresetKind::Generic, &first);
    // 48²: small enough for 32 frames in a few seconds; the grid covers
    // a good part of it.
    let mut config = FrameConfig::new(48, 48, p.camera);
    config.integration.sample_distance = p.sample_distance;
    let frame = |g: &CurvilinearGrid| {
        let mut r =
            PeelingRenderer::new(g, PeelingMesh::with_seams(g)).unwrap_or_else(|e| panic!("{e}"));
        r.render(&config, &p.transfer)
            .unwrap_or_else(|e| panic!("{e}"))
    };
    let (image, stats) = frame(&first);
    let lit = image.rgba.iter().filter(|c| c[3] > 0.0).count();
    assert!(
        lit > 48 * 48 / 10,
        "the grid covers the frame: {lit} pixels"
    );
    for name in &names[1..] {
        let (im, s) = frame(&read(name));
        let same = im
            .rgba
            .iter()
            .zip(&image.rgba)
            .all(|(a, b)| a.map(f32::to_bits) == b.map(f32::to_bits));
        assert!(same, "{name}: image differs");
        assert_eq!(
            (s.peel.iterations, s.peel.rendered_cells, s.rays),
            (stats.peel.iterations, stats.peel.rendered_cells, stats.rays),
            "{name}: counts"
        );
    }
}

/// Corrupt a compressed file's header words: each is refused with an
/// error naming the file, never a panic or a huge allocation.
#[test]
fn corrupted_compressed_headers_are_refused() {
    let dir = common::scratch_dir("vts_corrupt");
    for name in [
        "raw_zlib_u64_le.vts",
        "raw_lz4_u64_le.vts",
        "raw_lzma_u64_le.vts",
        "raw_zlib_u32_be_f32.vts",
    ] {
        let bytes = std::fs::read(data().join(name)).unwrap();
        let at = bytes
            .windows(2)
            .position(|w| w == b"\n_" || w == b" _")
            .unwrap()
            + 2;
        let wide = if name.contains("u32") { 4 } else { 8 };
        // Word 0 block count, 1 block size, 2 last size, 3 first compressed size.
        for word in 0..4 {
            for value in [0u64, 1, 0xffff_ffff, u64::MAX / 2] {
                let mut b = bytes.clone();
                let w = &mut b[at + word * wide..at + (word + 1) * wide];
                if wide == 4 {
                    let v = value as u32;
                    w.copy_from_slice(&if name.contains("be") {
                        v.to_be_bytes()
                    } else {
                        v.to_le_bytes()
                    });
                } else {
                    w.copy_from_slice(&value.to_le_bytes());
                }
                let path = dir.join(format!("w{word}_{value}_{name}"));
                std::fs::write(&path, &b).unwrap();
                match vts::read_vts(&path, Some("T")) {
                    Err(e) => {
                        let e = e.to_string();
                        assert!(
                            e.contains(path.file_name().unwrap().to_str().unwrap()),
                            "{e}"
                        );
                        assert!(e.contains("expected"), "{e}");
                    }
                    // A value that happens to equal the true one reads as before.
                    Ok(g) => assert_eq!(g.scalars(), read(name).scalars(), "{path:?}"),
                }
            }
        }
        // Compressed bytes flipped: a codec error (or checksum) naming the file.
        let mut b = bytes.clone();
        let mid = at + 100;
        for x in &mut b[mid..mid + 40] {
            *x ^= 0x5a;
        }
        let path = dir.join(format!("flipped_{name}"));
        std::fs::write(&path, &b).unwrap();
        if let Err(e) = vts::read_vts(&path, Some("T")) {
            assert!(e.to_string().contains("flipped_"), "{e}");
        }
    }
}

/// The legacy `.vtk` files of the same grid (tests/data/vtk/): binary ones
/// (big-endian doubles) read to the same nodes and scalars bit for bit and
/// render the same image; ASCII ones (VTK prints 11 significant digits)
/// give the same values to f32 precision, every f32 equal.
#[test]
fn legacy_vtk_files_read_the_same_grid() {
    let whole = read(&files()[0]);
    let dir = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/data/vtk");
    let names = [
        "ascii_42.vtk",
        "ascii_51.vtk",
        "binary_42.vtk",
        "binary_51.vtk",
        "ascii_42_scalars.vtk",
        "binary_51_scalars.vtk",
    ];
    for name in names {
        let g = curvipeel::grid::vtk_legacy::read_vtk(&dir.join(name), None)
            .unwrap_or_else(|e| panic!("{name}: {e}"));
        assert_eq!(g.node_dims(), whole.node_dims(), "{name}");
        assert_eq!(g.scalars(), whole.scalars(), "{name}: scalars");
        assert!(
            g.scalar_name().starts_with("T "),
            "{name}: {}",
            g.scalar_name()
        );
        if name.starts_with("binary") {
            assert_eq!(g.positions(), whole.positions(), "{name}: positions");
        } else {
            let f32s = |g: &CurvilinearGrid| -> Vec<[f32; 3]> {
                g.positions()
                    .iter()
                    .map(|p| p.as_vec3().to_array())
                    .collect()
            };
            assert_eq!(f32s(&g), f32s(&whole), "{name}: positions to f32");
        }
    }
    // And the binary ones render the .vts image bit for bit.
    let p = preset(PresetKind::Generic, &whole);
    let mut config = FrameConfig::new(48, 48, p.camera);
    config.integration.sample_distance = p.sample_distance;
    let frame = |g: &CurvilinearGrid| {
        let mut r =
            PeelingRenderer::new(g, PeelingMesh::with_seams(g)).unwrap_or_else(|e| panic!("{e}"));
        r.render(&config, &p.transfer)
            .unwrap_or_else(|e| panic!("{e}"))
    };
    let (a, _) = frame(&whole);
    let (b, _) = frame(
        &curvipeel::grid::vtk_legacy::read_vtk(&dir.join("binary_51.vtk"), Some("T")).unwrap(),
    );
    assert!(a
        .rgba
        .iter()
        .zip(&b.rgba)
        .all(|(x, y)| x.map(f32::to_bits) == y.map(f32::to_bits)));
}

/// The .pvts of three pieces VTK's vtkXMLPStructuredGridWriter split the
/// grid into (tests/data/pvts/: extents 0–2 × 0–6, 2–7 × 0–3, 2–7 × 3–6
/// in i × j, sharing their interface nodes): one scene of three blocks
/// whose shared faces are stitched, rendering the whole grid's image bit
/// for bit with the same iterations, cells and rays.
#[test]
fn pvts_pieces_render_as_the_whole_grid() {
    let whole = read(&files()[0]);
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/data/pvts/pieces.pvts");
    let parts =
        curvipeel::grid::pvts::read_pvts(&path, Some("T")).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(parts.blocks().len(), 3);
    assert_eq!(parts.block_cell_count(), whole.cell_count());
    assert_eq!(parts.bounds(), whole.bounds());
    let seams = PeelingMesh::with_seams(&parts).seams.report();
    // Interface faces: i = 2 plane (6 × 4 cells in j × k) and the j = 3
    // plane of the two others (5 × 4 cells in i × k).
    assert_eq!(
        seams.matched_face_pairs
            - PeelingMesh::with_seams(&whole)
                .seams
                .report()
                .matched_face_pairs,
        6 * 4 + 5 * 4,
        "{seams:?}"
    );
    let p = preset(PresetKind::Generic, &whole);
    let mut config = FrameConfig::new(48, 48, p.camera);
    config.integration.sample_distance = p.sample_distance;
    let frame = |g: &CurvilinearGrid| {
        let mut r =
            PeelingRenderer::new(g, PeelingMesh::with_seams(g)).unwrap_or_else(|e| panic!("{e}"));
        r.render(&config, &p.transfer)
            .unwrap_or_else(|e| panic!("{e}"))
    };
    let (a, sa) = frame(&whole);
    let (b, sb) = frame(&parts);
    assert_eq!(
        (sb.peel.iterations, sb.peel.rendered_cells, sb.rays),
        (sa.peel.iterations, sa.peel.rendered_cells, sa.rays)
    );
    assert!(
        a.rgba
            .iter()
            .zip(&b.rgba)
            .all(|(x, y)| x.map(f32::to_bits) == y.map(f32::to_bits)),
        "pvts image differs"
    );
}
