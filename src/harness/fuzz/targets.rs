//! What is fuzzed: one entry per input kind, its valid seed files, and the
//! code a file of that kind goes through in `render` (the reader, then what
//! the renderer derives from it first). Every reader takes bytes, so the
//! driver mutates in memory.

use super::mutate::Flavor;
use super::vtk_seeds::{PVTS, PVTS_PIECES, VTK_LEGACY, VTK_WRITTEN_VTS};
use crate::error::{Error, Result};
use crate::grid::plot3d::write::{
    encode_function_file, encode_overflow_q, encode_q, encode_xyz, QBlockData, XyzBlockData,
};
use crate::grid::plot3d::{self, Endian, Plot3dLayout, Plot3dOverrides, Precision};
use crate::grid::raw::{self, slc, RawType};
use crate::grid::{
    datasets, pvts, q_functions, vtk_legacy, vts, vts_samples, Bounds, CurvilinearGrid,
};
use crate::preprocess::PeelingMesh;
use crate::scene::camera::{Camera, CameraSpec};
use crate::scene::transfer::TransferFunction;
use glam::DVec3;
use std::path::Path;
use std::str::FromStr;

/// The input kinds `curvipeel fuzz --input` names.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum InputKind {
    /// PLOT3D grid, every layout (byte order, precision, record markers,
    /// block-count word, iblank).
    Xyz,
    /// PLOT3D solution, every layout, with every Q function evaluated.
    Q,
    /// Raw volume; the first 13 bytes of a fuzz input are the flags
    /// (`--dims` as three u32 LE, `--type` as one byte: 0 u8, 1 u16, 2 f32).
    Raw,
    /// VolVis SLC (Neghip's format), RLE and uncompressed.
    Slc,
    /// VTK XML structured grid: ASCII, inline binary, appended raw.
    Vts,
    /// `.vts` files VTK itself wrote (tests/data/vts/): compressed (zlib,
    /// LZ4, LZMA) inline, appended raw and base64 blocks, both header
    /// types and byte orders.
    VtsVtk,
    /// VTK legacy structured grids (tests/data/vtk/): ASCII and binary,
    /// versions 4.2 and 5.1.
    Vtk,
    /// A `.pvts` naming three `.vts` pieces (tests/data/pvts/; the pieces
    /// are read unchanged from memory, the summary is mutated).
    Pvts,
    /// OVERFLOW Q files of a fixed two-block XYZ file (Fortran records).
    OverflowQ,
    /// PLOT3D function files of the same XYZ file.
    Function,
    /// VTK's `.p3d` JSON.
    P3d,
    /// Camera JSON (`--camera`).
    Camera,
    /// Transfer-function JSON (`--tf`, ParaView preset).
    Tf,
    /// The face matcher (`preprocess::seams`): two blocks sharing a face,
    /// from the input's bytes ([`super::seams`]).
    Seams,
}

impl InputKind {
    pub const ALL: [InputKind; 14] = [
        InputKind::Xyz,
        InputKind::Q,
        InputKind::Raw,
        InputKind::Slc,
        InputKind::Vts,
        InputKind::VtsVtk,
        InputKind::Vtk,
        InputKind::Pvts,
        InputKind::OverflowQ,
        InputKind::Function,
        InputKind::P3d,
        InputKind::Camera,
        InputKind::Tf,
        InputKind::Seams,
    ];
    pub fn as_str(self) -> &'static str {
        match self {
            InputKind::Xyz => "xyz",
            InputKind::Q => "q",
            InputKind::Raw => "raw",
            InputKind::Slc => "slc",
            InputKind::Vts => "vts",
            InputKind::VtsVtk => "vts_vtk",
            InputKind::Vtk => "vtk",
            InputKind::Pvts => "pvts",
            InputKind::OverflowQ => "overflow_q",
            InputKind::Function => "function",
            InputKind::P3d => "p3d",
            InputKind::Camera => "camera",
            InputKind::Tf => "tf",
            InputKind::Seams => "seams",
        }
    }
    pub fn index(self) -> u64 {
        InputKind::ALL.iter().position(|&k| k == self).unwrap_or(0) as u64
    }
    pub fn flavor(self) -> Flavor {
        match self {
            InputKind::Xyz
            | InputKind::Q
            | InputKind::Raw
            | InputKind::VtsVtk
            | InputKind::OverflowQ
            | InputKind::Function
            | InputKind::Seams => Flavor::Binary,
            _ => Flavor::Text,
        }
    }
    /// The file name errors carry (and that a finding is written as).
    pub fn file_name(self) -> &'static str {
        match self {
            InputKind::Xyz => "fuzz.xyz",
            InputKind::Q => "fuzz.q",
            InputKind::Raw => "fuzz.raw",
            InputKind::Slc => "fuzz.slc",
            InputKind::Vts => "fuzz.vts",
            InputKind::VtsVtk => "fuzz-vtk.vts",
            InputKind::Vtk => "fuzz.vtk",
            InputKind::Pvts => "fuzz.pvts",
            InputKind::OverflowQ => "fuzz-overflow.q",
            InputKind::Function => "fuzz.f",
            InputKind::P3d => "fuzz.p3d",
            InputKind::Camera => "fuzz.camera.json",
            InputKind::Tf => "fuzz.tf.json",
            InputKind::Seams => "fuzz.seams",
        }
    }

    /// Valid files of this kind, the mutation seeds. Each is accepted by
    /// [`InputKind::run`] (tested).
    pub fn seeds(self) -> Vec<Vec<u8>> {
        match self {
            InputKind::Xyz => plot3d_layouts(true).into_iter().map(xyz_seed).collect(),
            InputKind::Q => plot3d_layouts(false).into_iter().map(q_seed).collect(),
            InputKind::Raw => [RawType::U8, RawType::U16, RawType::F32]
                .into_iter()
                .map(raw_seed)
                .collect(),
            InputKind::Slc => vec![slc_seed(true), slc_seed(false)],
            InputKind::Vts => vts_seeds(),
            InputKind::VtsVtk => VTK_WRITTEN_VTS.iter().map(|(_, b)| b.to_vec()).collect(),
            InputKind::Vtk => VTK_LEGACY.iter().map(|b| b.to_vec()).collect(),
            InputKind::Pvts => vec![PVTS.to_vec()],
            InputKind::OverflowQ => vec![
                encode_overflow_q(EXTRA_LAYOUT, &extra_arrays(7), 1, 3),
                encode_overflow_q(EXTRA_LAYOUT, &extra_arrays(5), 0, 0),
            ],
            InputKind::Function => vec![
                encode_function_file(EXTRA_LAYOUT, &extra_arrays(2)),
                encode_function_file(EXTRA_LAYOUT, &extra_arrays(1)),
            ],
            InputKind::P3d => [
                r#"{"auto-detect-format": true, "filenames": [{"time": 0, "xyz": "g.xyz", "q": "g.q"}]}"#,
                r#"{"byte-order": "little", "precision": 64, "multi-grid": true, "language": "fortran",
                    "blanking": true, "filenames": [{"xyz": "g.xyz", "function": "g.f"}],
                    "function-names": ["a", "b"]}"#,
            ]
            .iter()
            .map(|s| s.as_bytes().to_vec())
            .collect(),
            InputKind::Camera => [
                include_str!("../../../reference/views/a_bluntfin.json"),
                include_str!("../../../reference/views/b_post.json"),
                include_str!("../../../reference/neghip_184.camera.json"),
                "{\"position\": [0, 0, 5], \"focal_point\": [0, 0, 0], \"view_up\": [0, 1, 0], \
                 \"parallel_projection\": true, \"parallel_scale\": 2.0}",
            ]
            .iter()
            .map(|s| s.as_bytes().to_vec())
            .collect(),
            InputKind::Tf => [
                include_str!("../../../reference/tf/bluntfin.json"),
                include_str!("../../../reference/tf/neghip.json"),
                "{\"RGBPoints\": [0, 0, 0, 1, 1, 1, 0, 0]}",
            ]
            .iter()
            .map(|s| s.as_bytes().to_vec())
            .collect(),
            InputKind::Seams => super::seams::seeds(),
        }
    }

    /// Reads `bytes` as a file of this kind and derives what `render` derives
    /// first. `Ok` means accepted with a usable result; a clean refusal is
    /// `Err`. A result that is accepted but not usable (non-finite, out of
    /// range) is an `Err` whose message starts with [`GARBAGE`], a finding.
    pub fn run(self, bytes: &[u8]) -> Result<()> {
        let path = Path::new(self.file_name());
        match self {
            InputKind::Xyz => {
                let grid = plot3d::grid_from_bytes(
                    "fuzz",
                    (path, bytes),
                    None,
                    None,
                    &Plot3dOverrides::default(),
                )?;
                check_grid(&grid)
            }
            InputKind::Q => {
                let blocks = plot3d::q_blocks_from_bytes(path, bytes, &Plot3dOverrides::default())?;
                for block in &blocks {
                    for &(f, _) in q_functions::FUNCTIONS {
                        // A refusal of one function (e.g. a negative pressure) is
                        // clean; keep going with the others.
                        if let Ok((values, _)) = q_functions::evaluate(f, block) {
                            if values.len() != block.node_count() {
                                return Err(garbage(format!(
                                    "function {f}: {} values",
                                    values.len()
                                )));
                            }
                        }
                    }
                }
                Ok(())
            }
            InputKind::Raw => {
                if bytes.len() < 13 {
                    return Err(Error::format(
                        path,
                        "13 bytes of flags",
                        format!("{} bytes", bytes.len()),
                    ));
                }
                let dim = |i: usize| {
                    u32::from_le_bytes(bytes[4 * i..4 * i + 4].try_into().unwrap_or([0; 4]))
                        as usize
                };
                let ty = match bytes[12] % 3 {
                    0 => RawType::U8,
                    1 => RawType::U16,
                    _ => RawType::F32,
                };
                let grid = raw::raw_from_bytes(
                    "fuzz",
                    path,
                    &bytes[13..],
                    [dim(0), dim(1), dim(2)],
                    ty,
                    [1.0; 3],
                )?;
                check_grid(&grid)
            }
            InputKind::Slc => {
                let vol = slc::decode_slc(path, bytes)?;
                check_grid(&datasets::slc_grid("fuzz", &vol, 1)?)
            }
            InputKind::Vts => check_grid(&vts::vts_from_bytes(path, bytes, None)?),
            InputKind::VtsVtk => check_grid(&vts::vts_from_bytes(path, bytes, None)?),
            InputKind::Vtk => check_grid(&vtk_legacy::vtk_from_bytes(path, bytes, None)?),
            InputKind::OverflowQ => {
                let xyz = xyz_seed(EXTRA_LAYOUT);
                let grid = plot3d::grid_from_bytes(
                    "fuzz",
                    (Path::new("fuzz.xyz"), &xyz),
                    Some((path, bytes)),
                    Some(q_functions::DENSITY),
                    &Plot3dOverrides::default(),
                )?;
                check_grid(&grid)
            }
            InputKind::Function => {
                let xyz = xyz_seed(EXTRA_LAYOUT);
                let xyz_path = Path::new("fuzz.xyz");
                let grids =
                    plot3d::xyz_blocks_from_bytes(xyz_path, &xyz, &Plot3dOverrides::default())?;
                check_grid(&plot3d::grid_with_function_file(
                    "fuzz",
                    xyz_path,
                    grids,
                    (path, bytes),
                    1,
                    &[],
                )?)
            }
            InputKind::P3d => plot3d::p3d::p3d_from_bytes(path, bytes).map(|_| ()),
            InputKind::Pvts => check_grid(&pvts::pvts_from_bytes(path, bytes, None, |source| {
                PVTS_PIECES
                    .iter()
                    .find(|(name, _)| *name == source)
                    .map(|(name, b)| (Path::new(name).to_path_buf(), b.to_vec()))
                    .ok_or_else(|| Error::io(source, std::io::ErrorKind::NotFound.into()))
            })?),
            InputKind::Camera => {
                let spec = CameraSpec::from_bytes(bytes, path)?;
                let bounds = Bounds {
                    min: DVec3::new(-1.0, -1.0, -1.0),
                    max: DVec3::new(1.0, 1.0, 1.0),
                };
                let camera = Camera::new(spec, 32, 32, &bounds, DVec3::ZERO);
                // What both renderers check before a frame.
                camera.check("--camera")?;
                let m = camera.view_projection();
                if !m.to_cols_array().iter().all(|v| v.is_finite()) {
                    return Err(garbage(format!(
                        "a non-finite view-projection matrix {m:?}"
                    )));
                }
                Ok(())
            }
            InputKind::Tf => {
                let tf = TransferFunction::from_bytes(bytes, path)?;
                for v in [-1e30, -1.0, 0.0, 0.5, 1.0, 2.5, 1e30] {
                    let (c, a) = (tf.color(v), tf.opacity(v));
                    if !c.iter().chain([&a]).all(|x| (0.0..=1.0).contains(x)) {
                        return Err(garbage(format!("colour {c:?} opacity {a} at {v}")));
                    }
                }
                Ok(())
            }
            InputKind::Seams => super::seams::run(bytes),
        }
    }
}

impl FromStr for InputKind {
    type Err = String;
    fn from_str(s: &str) -> std::result::Result<Self, String> {
        InputKind::ALL
            .into_iter()
            .find(|k| k.as_str() == s.to_ascii_lowercase())
            .ok_or_else(|| {
                let names: Vec<&str> = InputKind::ALL.iter().map(|k| k.as_str()).collect();
                format!("expected all or one of {}, found {s:?}", names.join(", "))
            })
    }
}

/// The prefix of an error that marks an accepted but unusable result.
pub const GARBAGE: &str = "accepted but unusable:";

pub(super) fn garbage(what: String) -> Error {
    Error::Other(format!("{GARBAGE} {what}"))
}

/// What the renderer derives from a grid before the GL sees it: bounds,
/// scalar range and the §3.1 mesh (triangles, IDs, LUT, outer cells). All
/// must be finite and the triangle IDs fit in 32 bits.
fn check_grid(grid: &CurvilinearGrid) -> Result<()> {
    let b = grid.bounds();
    let (lo, hi) = grid.scalar_range();
    if !(b.min.is_finite() && b.max.is_finite() && lo.is_finite() && hi.is_finite()) {
        return Err(garbage(format!("bounds {b:?}, scalar range {lo}..{hi}")));
    }
    let mesh = PeelingMesh::new(grid);
    if mesh.triangle_count() != 12 * grid.cell_count() {
        return Err(garbage(format!(
            "{} triangles for {} cells",
            mesh.triangle_count(),
            grid.cell_count()
        )));
    }
    Ok(())
}

// --- seeds ----------------------------------------------------------------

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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_seed_is_accepted() {
        for kind in InputKind::ALL {
            let seeds = kind.seeds();
            assert!(!seeds.is_empty(), "{kind:?}");
            for (i, s) in seeds.iter().enumerate() {
                if let Err(e) = kind.run(s) {
                    panic!("{kind:?} seed {i} refused: {e}");
                }
            }
        }
    }

    #[test]
    fn kinds_parse_by_name() {
        for kind in InputKind::ALL {
            assert_eq!(kind.as_str().parse::<InputKind>(), Ok(kind));
        }
        assert!("json".parse::<InputKind>().is_err());
    }
}
