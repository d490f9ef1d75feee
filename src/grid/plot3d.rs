//! PLOT3D binary grids (XYZ) and solutions (Q): the format of Blunt Fin and
//! LOX Post, the curvilinear datasets of the paper's Table 2.
//!
//! A PLOT3D XYZ file holds, per block, the node dims (ni, nj, nk), then the
//! whole X array, the whole Y array, the whole Z array (Fortran order, i
//! fastest) and optionally an int32 iblank array. A Q file holds the same dims,
//! four header reals (free-stream Mach number, angle of attack, Reynolds
//! number, time) and five whole arrays: ρ, ρu, ρv, ρw, e (stagnation energy
//! per unit volume). Files differ in five ways that the file does not state:
//! byte order, real precision, Fortran record markers, a leading block-count
//! word (multi-block files) and the iblank array. [`layout`] detects all five
//! from the file's first words and its size the way VTK's
//! `vtkMultiBlockPLOT3DReader` auto-detects them; [`Plot3dOverrides`] pins any
//! of them.
//!
//! Reading is one `std::fs::read` and one pass of `chunks_exact` decoding per
//! array; nothing is read twice.

pub mod format;
pub mod layout;
pub mod p3d;
pub mod solution;
pub mod solution_files;
pub mod write;

pub use format::{Endian, Plot3dLayout, Precision};
pub(crate) use solution::ijk;
pub use solution::Plot3dSolution;

use super::multiblock::{self, BlockData};
use super::{q_functions, CurvilinearGrid, GridKind};
use crate::error::{Error, Result};
use glam::DVec3;
use layout::{Detection, FileKind};
use std::path::{Path, PathBuf};

/// Pins some layout properties; `None` (the default) means "detect".
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Plot3dOverrides {
    pub endian: Option<Endian>,
    pub precision: Option<Precision>,
    pub record_markers: Option<bool>,
    pub multi_block: Option<bool>,
    /// Applies to XYZ files only; Q files never carry iblank.
    pub iblank: Option<bool>,
}

/// One block of a PLOT3D XYZ file.
#[derive(Clone, Debug)]
pub struct Plot3dGrid {
    pub path: PathBuf,
    pub layout: Plot3dLayout,
    /// Which block of the file this is, and how many the file holds.
    pub block: usize,
    pub block_count: usize,
    /// Node dims (ni, nj, nk).
    pub dims: [usize; 3],
    /// Node positions, i fastest.
    pub positions: Vec<DVec3>,
    pub iblank: Option<Vec<i32>>,
    /// Zero bytes after the last block (tolerated up to [`layout::MAX_TRAILING_PADDING`]).
    pub trailing_padding: usize,
}

fn read_file(path: &Path) -> Result<Vec<u8>> {
    std::fs::read(path).map_err(|e| Error::io(path, e))
}

/// Reads block 0 of an XYZ file (multi-block files: see [`read_xyz_blocks`]).
pub fn read_xyz(path: &Path, ov: &Plot3dOverrides) -> Result<Plot3dGrid> {
    let bytes = read_file(path)?;
    let det = layout::detect(path, &bytes, FileKind::Xyz, ov)?;
    decode_xyz_block(path, &bytes, &det, 0)
}

/// Reads every block of an XYZ file.
pub fn read_xyz_blocks(path: &Path, ov: &Plot3dOverrides) -> Result<Vec<Plot3dGrid>> {
    xyz_blocks_from_bytes(path, &read_file(path)?, ov)
}

/// Every block of an XYZ file already in memory (`path` names it in errors):
/// what [`read_xyz_blocks`] does after reading, and what `harness::fuzz`
/// mutates. Sizes are checked against `bytes.len()` before any array is made.
pub fn xyz_blocks_from_bytes(
    path: &Path,
    bytes: &[u8],
    ov: &Plot3dOverrides,
) -> Result<Vec<Plot3dGrid>> {
    let det = layout::detect(path, bytes, FileKind::Xyz, ov)?;
    (0..det.block_dims.len())
        .map(|b| decode_xyz_block(path, bytes, &det, b))
        .collect()
}

/// Reads block 0 of a Q file (multi-block files: see [`read_q_blocks`]).
pub fn read_q(path: &Path, ov: &Plot3dOverrides) -> Result<Plot3dSolution> {
    let bytes = read_file(path)?;
    let det = layout::detect(path, &bytes, FileKind::Q, ov)?;
    decode_q_block(path, &bytes, &det, 0)
}

/// Reads every block of a Q file.
pub fn read_q_blocks(path: &Path, ov: &Plot3dOverrides) -> Result<Vec<Plot3dSolution>> {
    q_blocks_from_bytes(path, &read_file(path)?, ov)
}

/// Every block of a Q file already in memory ([`xyz_blocks_from_bytes`] for Q).
pub fn q_blocks_from_bytes(
    path: &Path,
    bytes: &[u8],
    ov: &Plot3dOverrides,
) -> Result<Vec<Plot3dSolution>> {
    let det = layout::detect(path, bytes, FileKind::Q, ov)?;
    (0..det.block_dims.len())
        .map(|b| decode_q_block(path, bytes, &det, b))
        .collect()
}

/// Only the layout and block dims, without decoding the arrays.
pub fn detect_layout(
    path: &Path,
    kind: FileKind,
    ov: &Plot3dOverrides,
) -> Result<(Plot3dLayout, Vec<[usize; 3]>)> {
    let bytes = read_file(path)?;
    let det = layout::detect(path, &bytes, kind, ov)?;
    Ok((det.layout, det.block_dims))
}

/// Reads a grid and, when given, its solution, and picks one scalar per node:
/// the VTK function `function` of [`q_functions`] (default 100, density).
/// Without a Q file the scalar is geometric ([`super::geometric`]: each
/// node's distance along the grid's longest axis), named so, and only
/// function 0 (or none) is accepted. The grid is named after the XYZ file.
pub fn read_grid(
    xyz: &Path,
    q: Option<&Path>,
    function: Option<u32>,
    ov: &Plot3dOverrides,
) -> Result<CurvilinearGrid> {
    read_grid_named(&xyz.display().to_string(), xyz, q, function, ov)
}

/// Function number meaning "no scalar": allowed without a Q file.
pub const NO_FUNCTION: u32 = 0;

/// [`read_grid`] with a chosen grid name (e.g. "Blunt Fin"). Every block of
/// a multi-block file is read and the blocks become one scene
/// ([`super::multiblock`]: faces two blocks share are connected by the seam
/// table); the Q file must hold as many blocks, with the same dims.
pub fn read_grid_named(
    name: &str,
    xyz: &Path,
    q: Option<&Path>,
    function: Option<u32>,
    ov: &Plot3dOverrides,
) -> Result<CurvilinearGrid> {
    let grids = read_xyz_blocks(xyz, ov)?;
    let solutions = match q {
        Some(q_path) => Some((
            q_path,
            q_for_grid_from_bytes(q_path, &read_file(q_path)?, &grids, ov)?,
        )),
        None => None,
    };
    grid_from_blocks(name, xyz, grids, solutions, function)
}

/// The Q blocks of a solution file for `grids`: an OVERFLOW Q file (its
/// dims record holds nq and nqc too, [`solution_files`]) in the layout of
/// the XYZ file, else a standard Q file, detected on its own.
pub fn q_for_grid_from_bytes(
    path: &Path,
    bytes: &[u8],
    grids: &[Plot3dGrid],
    ov: &Plot3dOverrides,
) -> Result<Vec<Plot3dSolution>> {
    if let Some(first) = grids.first() {
        if solution_files::is_overflow_q(bytes, first.layout, grids.len()) {
            let dims: Vec<[usize; 3]> = grids.iter().map(|g| g.dims).collect();
            return solution_files::read_overflow_q(path, bytes, first.layout, &dims);
        }
    }
    q_blocks_from_bytes(path, bytes, ov)
}

/// A grid whose scalar is variable `variable` (1 = the first) of a PLOT3D
/// function file, read in the XYZ file's layout; `names` are the
/// variables' names where known (a `.p3d`'s `function-names`).
pub fn read_grid_function_file(
    name: &str,
    xyz: &Path,
    function_file: &Path,
    variable: usize,
    names: &[String],
    ov: &Plot3dOverrides,
) -> Result<CurvilinearGrid> {
    let grids = read_xyz_blocks(xyz, ov)?;
    let bytes = read_file(function_file)?;
    grid_with_function_file(name, xyz, grids, (function_file, &bytes), variable, names)
}

/// [`read_grid_function_file`] after the XYZ blocks are decoded.
pub fn grid_with_function_file(
    name: &str,
    xyz: &Path,
    grids: Vec<Plot3dGrid>,
    function_file: (&Path, &[u8]),
    variable: usize,
    names: &[String],
) -> Result<CurvilinearGrid> {
    let (fpath, fbytes) = function_file;
    let layout = grids
        .first()
        .map(|g| g.layout)
        .ok_or_else(|| Error::format(xyz, "at least one block", "none"))?;
    let dims: Vec<[usize; 3]> = grids.iter().map(|g| g.dims).collect();
    let functions = solution_files::read_function_file(fpath, fbytes, layout, &dims)?;
    let label = names
        .get(variable.wrapping_sub(1))
        .filter(|n| !n.is_empty())
        .map(|n| format!("{n} (variable {variable} of the function file)"))
        .unwrap_or_else(|| {
            format!(
                "variable {variable} of the function file {}",
                fpath.display()
            )
        });
    let mut blocks = Vec::with_capacity(grids.len());
    for ((b, grid), mut f) in grids.into_iter().enumerate().zip(functions) {
        if variable == 0 || variable > f.len() {
            return Err(Error::setting(
                "variable",
                format!(
                    "a variable from 1 to {} (the functions of block {b} of {})",
                    f.len(),
                    fpath.display()
                ),
                format!("{variable}"),
            ));
        }
        let values = f.swap_remove(variable - 1);
        check_finite(
            fpath,
            &format!("function {variable}"),
            b,
            grid.dims,
            &values,
        )?;
        blocks.push(BlockData {
            node_dims: grid.dims,
            positions: grid.positions,
            scalars: values.into_iter().map(|v| v as f32).collect(),
            iblank: grid.iblank,
        });
    }
    let name = match blocks.len() {
        1 => name.to_string(),
        n => format!("{name} ({n} blocks)"),
    };
    Ok(
        multiblock::assemble(&name, GridKind::Curvilinear, blocks, &label)?
            .with_coordinate_precision(coordinate_precision(layout.precision)),
    )
}

/// The file's real precision: the round-off of its coordinates
/// (`preprocess::seams` joins faces of separately written blocks within a
/// few of its ulps).
fn coordinate_precision(p: Precision) -> super::CoordinatePrecision {
    match p {
        Precision::F32 => super::CoordinatePrecision::Float32,
        Precision::F64 => super::CoordinatePrecision::Float64,
    }
}

/// [`read_grid_named`] for files already in memory: the XYZ bytes and, when
/// given, the Q file's path and bytes.
pub fn grid_from_bytes(
    name: &str,
    xyz: (&Path, &[u8]),
    q: Option<(&Path, &[u8])>,
    function: Option<u32>,
    ov: &Plot3dOverrides,
) -> Result<CurvilinearGrid> {
    let grids = xyz_blocks_from_bytes(xyz.0, xyz.1, ov)?;
    let solutions = match q {
        Some((q_path, q_bytes)) => {
            Some((q_path, q_for_grid_from_bytes(q_path, q_bytes, &grids, ov)?))
        }
        None => None,
    };
    grid_from_blocks(name, xyz.0, grids, solutions, function)
}

/// The decoded blocks of an XYZ file (and its Q file) as one scene.
fn grid_from_blocks(
    name: &str,
    xyz: &Path,
    grids: Vec<Plot3dGrid>,
    solutions: Option<(&Path, Vec<Plot3dSolution>)>,
    function: Option<u32>,
) -> Result<CurvilinearGrid> {
    let q = solutions.as_ref().map(|(p, _)| *p);
    let solutions = solutions.map(|(_, s)| s);
    if let (Some(q_path), Some(sol)) = (q, &solutions) {
        if sol.len() != grids.len() {
            return Err(Error::format(
                q_path,
                format!(
                    "{} blocks, as the XYZ file {} holds",
                    grids.len(),
                    xyz.display()
                ),
                format!("{} blocks", sol.len()),
            ));
        }
    }
    let mut scalar_name = String::new();
    let mut blocks = Vec::with_capacity(grids.len());
    let precision = grids
        .first()
        .map(|g| coordinate_precision(g.layout.precision));
    for (b, grid) in grids.into_iter().enumerate() {
        let (scalars, sname) =
            block_scalars(xyz, q, &grid, solutions.as_ref().map(|s| &s[b]), function)?;
        scalar_name = sname;
        blocks.push(BlockData {
            node_dims: grid.dims,
            positions: grid.positions,
            scalars,
            iblank: grid.iblank,
        });
    }
    let name = match blocks.len() {
        1 => name.to_string(),
        n => format!("{name} ({n} blocks)"),
    };
    let mut grid = multiblock::assemble(&name, GridKind::Curvilinear, blocks, &scalar_name)?;
    if let Some(p) = precision {
        grid = grid.with_coordinate_precision(p);
    }
    if q.is_none() {
        // No solution: a scalar the user can see, over the whole scene.
        return super::geometric::with_distance_along_longest_axis(grid, "no Q file");
    }
    Ok(grid)
}

/// One block's scalar: `function` of its solution, or 0 without a Q file
/// (replaced by the geometric scalar once the blocks are assembled).
fn block_scalars(
    xyz: &Path,
    q: Option<&Path>,
    grid: &Plot3dGrid,
    solution: Option<&Plot3dSolution>,
    function: Option<u32>,
) -> Result<(Vec<f32>, String)> {
    match (q, solution) {
        (Some(q_path), Some(solution)) => {
            if solution.dims != grid.dims {
                return Err(Error::format(
                    q_path,
                    format!(
                        "Q dims equal to the XYZ dims {} of block {} of {}",
                        dims_str(grid.dims),
                        grid.block,
                        xyz.display()
                    ),
                    format!("Q dims {}", dims_str(solution.dims)),
                ));
            }
            let f = function.unwrap_or(q_functions::DENSITY);
            let (values, fname) = q_functions::evaluate(f, solution)?;
            Ok((values, format!("{fname} (PLOT3D function {f})")))
        }
        _ => match function {
            None | Some(NO_FUNCTION) => Ok((vec![0.0; grid.positions.len()], "none".to_string())),
            Some(f) => Err(Error::setting(
                "function",
                format!(
                    "a Q file to compute function {f} from (or function {NO_FUNCTION}: no scalar)"
                ),
                format!("no Q file for {}", xyz.display()),
            )),
        },
    }
}

pub(crate) fn dims_str(d: [usize; 3]) -> String {
    format!("{}×{}×{}", d[0], d[1], d[2])
}

// --- decoding -------------------------------------------------------------

/// Decodes `bytes` (a whole number of reals) into f64, appending to `out`.
pub(crate) fn decode_reals(bytes: &[u8], precision: Precision, endian: Endian, out: &mut Vec<f64>) {
    out.reserve(bytes.len() / precision.bytes());
    match (precision, endian) {
        (Precision::F32, Endian::Big) => out.extend(
            bytes
                .chunks_exact(4)
                .map(|c| f32::from_be_bytes([c[0], c[1], c[2], c[3]]) as f64),
        ),
        (Precision::F32, Endian::Little) => out.extend(
            bytes
                .chunks_exact(4)
                .map(|c| f32::from_le_bytes([c[0], c[1], c[2], c[3]]) as f64),
        ),
        (Precision::F64, Endian::Big) => out.extend(
            bytes
                .chunks_exact(8)
                .map(|c| f64::from_be_bytes(c.try_into().expect("8-byte chunk"))),
        ),
        (Precision::F64, Endian::Little) => out.extend(
            bytes
                .chunks_exact(8)
                .map(|c| f64::from_le_bytes(c.try_into().expect("8-byte chunk"))),
        ),
    }
}

fn reals(bytes: &[u8], precision: Precision, endian: Endian) -> Vec<f64> {
    let mut v = Vec::new();
    decode_reals(bytes, precision, endian, &mut v);
    v
}

fn ints(bytes: &[u8], endian: Endian) -> Vec<i32> {
    let conv = match endian {
        Endian::Big => i32::from_be_bytes,
        Endian::Little => i32::from_le_bytes,
    };
    bytes
        .chunks_exact(4)
        .map(|c| conv([c[0], c[1], c[2], c[3]]))
        .collect()
}

/// The first non-finite value of an array, as an error naming file, block,
/// node and array.
fn check_finite(
    path: &Path,
    what: &str,
    block: usize,
    dims: [usize; 3],
    values: &[f64],
) -> Result<()> {
    match values.iter().position(|v| !v.is_finite()) {
        None => Ok(()),
        Some(n) => {
            let [i, j, k] = ijk(dims, n);
            Err(Error::format(
                path,
                format!("finite {what} values"),
                format!(
                    "{} at node (i, j, k) = ({i}, {j}, {k}) of block {block}",
                    values[n]
                ),
            ))
        }
    }
}

fn decode_xyz_block(
    path: &Path,
    bytes: &[u8],
    det: &Detection,
    block: usize,
) -> Result<Plot3dGrid> {
    let lay = det.layout;
    let dims = det.block_dims[block];
    let n = dims[0] * dims[1] * dims[2];
    let p = lay.precision.bytes();
    let data = det.data_record(bytes, block, 0);
    let (xs, rest) = data.split_at(n * p);
    let (ys, rest) = rest.split_at(n * p);
    let (zs, rest) = rest.split_at(n * p);
    let x = reals(xs, lay.precision, lay.endian);
    let y = reals(ys, lay.precision, lay.endian);
    let z = reals(zs, lay.precision, lay.endian);
    for (name, v) in [
        ("x coordinate", &x),
        ("y coordinate", &y),
        ("z coordinate", &z),
    ] {
        check_finite(path, name, block, dims, v)?;
    }
    let positions = x
        .iter()
        .zip(&y)
        .zip(&z)
        .map(|((&x, &y), &z)| DVec3::new(x, y, z))
        .collect();
    let iblank = lay.iblank.then(|| ints(&rest[..n * 4], lay.endian));
    Ok(Plot3dGrid {
        path: path.to_path_buf(),
        layout: lay,
        block,
        block_count: det.block_dims.len(),
        dims,
        positions,
        iblank,
        trailing_padding: det.padding,
    })
}

fn decode_q_block(
    path: &Path,
    bytes: &[u8],
    det: &Detection,
    block: usize,
) -> Result<Plot3dSolution> {
    let lay = det.layout;
    let dims = det.block_dims[block];
    let n = dims[0] * dims[1] * dims[2];
    let p = lay.precision.bytes();
    let header = reals(det.data_record(bytes, block, 0), lay.precision, lay.endian);
    check_finite(
        path,
        "Q header (fsmach, alpha, re, time)",
        block,
        [4, 1, 1],
        &header,
    )?;
    let data = det.data_record(bytes, block, 1);
    let mut arrays = data
        .chunks_exact(n * p)
        .map(|a| reals(a, lay.precision, lay.endian));
    let mut next = || arrays.next().expect("five Q arrays, checked by the layout");
    let (rho, rho_u, rho_v, rho_w, e) = (next(), next(), next(), next(), next());
    for (name, v) in [
        ("Q1 (density)", &rho),
        ("Q2 (x momentum)", &rho_u),
        ("Q3 (y momentum)", &rho_v),
        ("Q4 (z momentum)", &rho_w),
        ("Q5 (stagnation energy)", &e),
    ] {
        check_finite(path, name, block, dims, v)?;
    }
    Ok(Plot3dSolution {
        path: path.to_path_buf(),
        layout: lay,
        block,
        block_count: det.block_dims.len(),
        dims,
        fsmach: header[0],
        alpha: header[1],
        re: header[2],
        time: header[3],
        gamma: super::q_functions::GAMMA,
        rho,
        rho_u,
        rho_v,
        rho_w,
        e,
        trailing_padding: det.padding,
    })
}
