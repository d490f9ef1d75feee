//! The fuzz kinds of the formats of [`super::FORMATS`]: valid seed files
//! of each (written by our own writers, or as VTK and ParaView wrote them,
//! [`super::vtk_seeds`]) and the reader's bytes entry point each goes
//! through. Every seed is accepted (tested in `harness::fuzz::targets`).

use super::vtk_seeds::{PVTS_FILE, PVTS_PIECES, VTK_LEGACY, VTK_WRITTEN_VTS};
use super::{garbage, FuzzKind};
use crate::error::{Error, Result};
use crate::grid::plot3d::write::{
    encode_function_file, encode_overflow_q, encode_q, encode_xyz, QBlockData, XyzBlockData,
};
use crate::grid::plot3d::{self, Endian, Plot3dLayout, Plot3dOverrides, Precision};
use crate::grid::raw::{self, slc, RawType};
use crate::grid::{datasets, pvts, q_functions, vtk_legacy, vts, vts_samples, CurvilinearGrid};
use glam::DVec3;
use std::path::Path;

type Read = Result<Option<CurvilinearGrid>>;

/// PLOT3D grids, solutions (standard and OVERFLOW) and function files.
pub static PLOT3D: [FuzzKind; 4] = [
    FuzzKind {
        // Every layout (byte order, precision, record markers, block-count word, iblank).
        name: "xyz",
        stream: 0,
        file_name: "fuzz.xyz",
        binary: true,
        seeds: || plot3d_layouts(true).into_iter().map(xyz_seed).collect(),
        read: |path, bytes| {
            let ov = Plot3dOverrides::default();
            plot3d::grid_from_bytes("fuzz", (path, bytes), None, None, &ov).map(Some)
        },
    },
    FuzzKind {
        // Every layout, with every Q function evaluated.
        name: "q",
        stream: 1,
        file_name: "fuzz.q",
        binary: true,
        seeds: || plot3d_layouts(false).into_iter().map(q_seed).collect(),
        read: read_q,
    },
    FuzzKind {
        // OVERFLOW Q files of a fixed two-block XYZ file (Fortran records).
        name: "overflow_q",
        stream: 8,
        file_name: "fuzz-overflow.q",
        binary: true,
        seeds: || {
            vec![
                encode_overflow_q(EXTRA_LAYOUT, &extra_arrays(7), 1, 3),
                encode_overflow_q(EXTRA_LAYOUT, &extra_arrays(5), 0, 0),
            ]
        },
        read: |path, bytes| {
            let xyz = xyz_seed(EXTRA_LAYOUT);
            plot3d::grid_from_bytes(
                "fuzz",
                (Path::new("fuzz.xyz"), &xyz),
                Some((path, bytes)),
                Some(q_functions::DENSITY),
                &Plot3dOverrides::default(),
            )
            .map(Some)
        },
    },
    FuzzKind {
        // PLOT3D function files of the same XYZ file.
        name: "function",
        stream: 9,
        file_name: "fuzz.f",
        binary: true,
        seeds: || {
            vec![
                encode_function_file(EXTRA_LAYOUT, &extra_arrays(2)),
                encode_function_file(EXTRA_LAYOUT, &extra_arrays(1)),
            ]
        },
        read: |path, bytes| {
            let xyz = xyz_seed(EXTRA_LAYOUT);
            let xyz_path = Path::new("fuzz.xyz");
            let grids = plot3d::xyz_blocks_from_bytes(xyz_path, &xyz, &Plot3dOverrides::default())?;
            plot3d::grid_with_function_file("fuzz", xyz_path, grids, (path, bytes), 1, &[])
                .map(Some)
        },
    },
];

/// VTK's `.p3d` JSON.
pub static P3D: [FuzzKind; 1] = [FuzzKind {
    name: "p3d",
    stream: 10,
    file_name: "fuzz.p3d",
    binary: false,
    seeds: || {
        [
            r#"{"auto-detect-format": true, "filenames": [{"time": 0, "xyz": "g.xyz", "q": "g.q"}]}"#,
            r#"{"byte-order": "little", "precision": 64, "multi-grid": true, "language": "fortran",
                "blanking": true, "filenames": [{"xyz": "g.xyz", "function": "g.f"}],
                "function-names": ["a", "b"]}"#,
        ]
        .iter()
        .map(|s| s.as_bytes().to_vec())
        .collect()
    },
    read: |path, bytes| plot3d::p3d::p3d_from_bytes(path, bytes).map(|_| None),
}];

/// Raw volumes; the first 13 bytes of a fuzz input are the options
/// (`dims` as three u32 LE, `type` as one byte: 0 u8, 1 u16, 2 f32).
pub static RAW: [FuzzKind; 1] = [FuzzKind {
    name: "raw",
    stream: 2,
    file_name: "fuzz.raw",
    binary: true,
    seeds: || {
        [RawType::U8, RawType::U16, RawType::F32]
            .into_iter()
            .map(raw_seed)
            .collect()
    },
    read: read_raw,
}];

/// VolVis SLC (Neghip's format), RLE and uncompressed.
pub static SLC: [FuzzKind; 1] = [FuzzKind {
    name: "slc",
    stream: 3,
    file_name: "fuzz.slc",
    binary: false,
    seeds: || vec![slc_seed(true), slc_seed(false)],
    read: |path, bytes| {
        let vol = slc::decode_slc(path, bytes)?;
        datasets::slc_grid("fuzz", &vol, 1).map(Some)
    },
}];

/// VTK XML structured grids: ours (ASCII, inline binary, appended raw),
/// and those VTK itself wrote (tests/data/vts/: compressed with zlib, LZ4,
/// LZMA, inline, appended raw and base64 blocks, both header types and
/// byte orders).
pub static VTS: [FuzzKind; 2] = [
    FuzzKind {
        name: "vts",
        stream: 4,
        file_name: "fuzz.vts",
        binary: false,
        seeds: vts_seeds,
        read: |path, bytes| vts::vts_from_bytes(path, bytes, None).map(Some),
    },
    FuzzKind {
        name: "vts_vtk",
        stream: 5,
        file_name: "fuzz-vtk.vts",
        binary: true,
        seeds: || VTK_WRITTEN_VTS.iter().map(|(_, b)| b.to_vec()).collect(),
        read: |path, bytes| vts::vts_from_bytes(path, bytes, None).map(Some),
    },
];

/// VTK legacy structured grids (tests/data/vtk/): ASCII and binary,
/// versions 4.2 and 5.1.
pub static VTK: [FuzzKind; 1] = [FuzzKind {
    name: "vtk",
    stream: 6,
    file_name: "fuzz.vtk",
    binary: false,
    seeds: || VTK_LEGACY.iter().map(|b| b.to_vec()).collect(),
    read: |path, bytes| vtk_legacy::vtk_from_bytes(path, bytes, None).map(Some),
}];

/// A `.pvts` naming three `.vts` pieces (tests/data/pvts/; the pieces are
/// read unchanged from memory, the summary is mutated).
pub static PVTS: [FuzzKind; 1] = [FuzzKind {
    name: "pvts",
    stream: 7,
    file_name: "fuzz.pvts",
    binary: false,
    seeds: || vec![PVTS_FILE.to_vec()],
    read: |path, bytes| {
        pvts::pvts_from_bytes(path, bytes, None, |source| {
            PVTS_PIECES
                .iter()
                .find(|(name, _)| *name == source)
                .map(|(name, b)| (Path::new(name).to_path_buf(), b.to_vec()))
                .ok_or_else(|| Error::io(source, std::io::ErrorKind::NotFound.into()))
        })
        .map(Some)
    },
}];

/// A Q file with every function evaluated; a refusal of one function (a
/// negative pressure) is clean, a wrong count of values is not.
fn read_q(path: &Path, bytes: &[u8]) -> Read {
    let blocks = plot3d::q_blocks_from_bytes(path, bytes, &Plot3dOverrides::default())?;
    for block in &blocks {
        for &(f, _) in q_functions::FUNCTIONS {
            if let Ok((values, _)) = q_functions::evaluate(f, block) {
                if values.len() != block.node_count() {
                    return Err(garbage(format!("function {f}: {} values", values.len())));
                }
            }
        }
    }
    Ok(None)
}

fn read_raw(path: &Path, bytes: &[u8]) -> Read {
    if bytes.len() < 13 {
        return Err(Error::format(
            path,
            "13 bytes of options",
            format!("{} bytes", bytes.len()),
        ));
    }
    let dim = |i: usize| {
        u32::from_le_bytes(bytes[4 * i..4 * i + 4].try_into().unwrap_or([0; 4])) as usize
    };
    let ty = match bytes[12] % 3 {
        0 => RawType::U8,
        1 => RawType::U16,
        _ => RawType::F32,
    };
    raw::raw_from_bytes(
        "fuzz",
        path,
        &bytes[13..],
        [dim(0), dim(1), dim(2)],
        ty,
        [1.0; 3],
    )
    .map(Some)
}

fn plot3d_layouts(with_iblank: bool) -> Vec<Plot3dLayout> {
    let mut out = Vec::new();
    for endian in [Endian::Big, Endian::Little] {
        for precision in [Precision::F32, Precision::F64] {
            for record_markers in [false, true] {
                for multi_block in [false, true] {
                    for iblank in [false, true] {
                        if iblank && !with_iblank {
                            continue;
                        }
                        out.push(Plot3dLayout {
                            endian,
                            precision,
                            record_markers,
                            multi_block,
                            iblank,
                        });
                    }
                }
            }
        }
    }
    out
}

/// 4×3×3 nodes of a gently bent box (curvilinear, every cell convex).
const SEED_DIMS: [usize; 3] = [4, 3, 3];

fn seed_positions() -> Vec<DVec3> {
    let [ni, nj, nk] = SEED_DIMS;
    let mut p = Vec::new();
    for k in 0..nk {
        for j in 0..nj {
            for i in 0..ni {
                let (x, y, z) = (i as f64, j as f64, k as f64);
                p.push(DVec3::new(x + 0.1 * y * y, y + 0.05 * x * z, z * 1.5));
            }
        }
    }
    p
}

fn xyz_seed(layout: Plot3dLayout) -> Vec<u8> {
    let positions = seed_positions();
    let iblank = vec![1i32; positions.len()];
    let block = XyzBlockData {
        dims: SEED_DIMS,
        positions: &positions,
        iblank: layout.iblank.then_some(&iblank[..]),
    };
    // Multi-block layouts hold two blocks (the second shifted along z).
    if layout.multi_block {
        let shifted: Vec<DVec3> = positions
            .iter()
            .map(|p| *p + DVec3::new(0.0, 0.0, 10.0))
            .collect();
        let second = XyzBlockData {
            positions: &shifted,
            ..block
        };
        encode_xyz(layout, &[block, second])
    } else {
        encode_xyz(layout, &[block])
    }
}

fn q_seed(layout: Plot3dLayout) -> Vec<u8> {
    let n: usize = SEED_DIMS.iter().product();
    let rho: Vec<f64> = (0..n).map(|i| 1.0 + 0.01 * i as f64).collect();
    let mu: Vec<f64> = (0..n).map(|i| 0.3 + 0.001 * i as f64).collect();
    let zero = vec![0.0; n];
    let e = vec![2.5; n];
    let block = QBlockData {
        dims: SEED_DIMS,
        header: [0.8, 5.0, 1e6, 0.0],
        q: [&rho, &mu, &zero, &zero, &e],
    };
    encode_q(layout, &[block])
}

fn raw_seed(ty: RawType) -> Vec<u8> {
    let dims = [5u32, 4, 3];
    let mut out: Vec<u8> = dims.iter().flat_map(|d| d.to_le_bytes()).collect();
    out.push(match ty {
        RawType::U8 => 0,
        RawType::U16 => 1,
        RawType::F32 => 2,
    });
    for v in 0..60u32 {
        match ty {
            RawType::U8 => out.push(v as u8),
            RawType::U16 => out.extend_from_slice(&((v * 1000) as u16).to_le_bytes()),
            RawType::F32 => out.extend_from_slice(&(v as f32 * 0.25).to_le_bytes()),
        }
    }
    out
}

/// 5×5×5 voxels, one zero border (3³ inside), RLE or uncompressed.
fn slc_seed(rle: bool) -> Vec<u8> {
    let n = 5usize;
    let mut f = format!(
        "11111\n{n} {n} {n} 8\n1.0 1.0 1.0\n1 6 0 {}\n2 2 X",
        rle as u8
    )
    .into_bytes();
    f.extend_from_slice(&[9; 12]); // 2×2 RGB icon
    for z in 0..n {
        let plane: Vec<u8> = (0..n * n)
            .map(|i| {
                let (x, y) = (i % n, i / n);
                let inside =
                    (1..n - 1).contains(&x) && (1..n - 1).contains(&y) && (1..n - 1).contains(&z);
                if inside {
                    (10 * x + y + 40 * z) as u8
                } else {
                    0
                }
            })
            .collect();
        if rle {
            // One literal run per row.
            let mut body = Vec::new();
            for row in plane.chunks(n) {
                body.push(0x80 | n as u8);
                body.extend_from_slice(row);
            }
            body.push(0);
            f.extend_from_slice(format!("{} X", body.len()).as_bytes());
            f.extend_from_slice(&body);
        } else {
            f.extend_from_slice(&plane);
        }
    }
    f
}

/// The layout of the XYZ file (`xyz_seed`: two blocks) that the OVERFLOW Q
/// and function-file inputs belong to: OVERFLOW files are Fortran records.
const EXTRA_LAYOUT: Plot3dLayout = Plot3dLayout {
    endian: Endian::Big,
    precision: Precision::F32,
    record_markers: true,
    multi_block: true,
    iblank: false,
};

/// `count` arrays per block of the two-block seed grid.
fn extra_arrays(count: usize) -> Vec<([usize; 3], Vec<Vec<f64>>)> {
    let n: usize = SEED_DIMS.iter().product();
    (0..2)
        .map(|b| {
            let arrays = (0..count)
                .map(|a| {
                    (0..n)
                        .map(|i| 1.0 + a as f64 + 0.01 * i as f64 + b as f64)
                        .collect()
                })
                .collect();
            (SEED_DIMS, arrays)
        })
        .collect()
}

/// A 3×2×2 structured grid in the three encodings ParaView writes
/// (`grid::vts_samples`).
fn vts_seeds() -> Vec<Vec<u8>> {
    let mut p = Vec::new();
    let mut s = Vec::new();
    for k in 0..2 {
        for j in 0..2 {
            for i in 0..3 {
                p.push([i as f64, j as f64 * 0.5 + 0.1 * i as f64, k as f64 * 2.0]);
                s.push((i + 10 * j + 100 * k) as f32);
            }
        }
    }
    let dims = [3, 2, 2];
    vec![
        vts_samples::ascii(dims, &p, &s),
        vts_samples::binary(dims, &p, &s),
        vts_samples::appended_raw(dims, &p, &s),
    ]
}
