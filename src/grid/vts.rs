//! VTK XML structured grids (`.vts`: what ParaView, VTK and pyvista write),
//! read through the `vtkio` crate: ASCII, binary (base64) and appended
//! (raw or base64) data, float32 or float64 points, and one point-data
//! scalar array chosen by name. A structured grid is the same model as a
//! PLOT3D block: node dims from the extent, points i fastest.
//!
//! Every failure is an error naming the file, what was expected and what
//! was found; nothing panics on bad input.

use super::{checked_node_count, CurvilinearGrid, GridKind};
use crate::error::{Error, Result};
use glam::DVec3;
use std::path::Path;
use vtkio::model::{Attribute, DataSet, IOBuffer, Piece};

/// The file kind every message names.
const WHAT: &str = "a VTK XML StructuredGrid file (.vts)";

/// Reads `path` and its point-data array `array` (when `None`: the file's
/// only one-component point-data array). The grid is named after the file.
pub fn read_vts(path: &Path, array: Option<&str>) -> Result<CurvilinearGrid> {
    let bytes = std::fs::read(path).map_err(|e| Error::io(path, e))?;
    vts_from_bytes(path, &bytes, array)
}

/// [`read_vts`] for a file already in memory (`path` names it in errors),
/// what `harness::fuzz` mutates. vtkio parses; a panic inside vtkio on a
/// malformed file becomes an error naming the file, like any other refusal.
pub fn vts_from_bytes(path: &Path, bytes: &[u8], array: Option<&str>) -> Result<CurvilinearGrid> {
    check_points_elements(path, bytes)?;
    let parsed = contain_panic(|| -> std::result::Result<vtkio::Vtk, String> {
        let mut vtk =
            vtkio::Vtk::parse_xml(bytes).map_err(|e| format!("a file vtkio cannot read: {e}"))?;
        vtk.load_all_pieces()
            .map_err(|e| format!("loadable pieces: {e}"))?;
        Ok(vtk)
    });
    let vtk = match parsed {
        Ok(Ok(vtk)) => vtk,
        Ok(Err(found)) => return Err(Error::format(path, WHAT, found)),
        Err(panic) => {
            return Err(Error::format(
                path,
                WHAT,
                format!("a file vtkio fails on ({})", panic_message(&panic)),
            ))
        }
    };
    let pieces = match vtk.data {
        DataSet::StructuredGrid { pieces, .. } => pieces,
        other => {
            return Err(Error::format(
                path,
                format!("{WHAT}: a StructuredGrid data set"),
                format!("data set type {}", data_set_kind(&other)),
            ))
        }
    };
    let piece = match <[_; 1]>::try_from(pieces) {
        Ok([Piece::Inline(p)]) => *p,
        Ok(_) => {
            return Err(Error::format(
                path,
                format!("{WHAT} with its piece inline"),
                "a piece stored elsewhere that could not be loaded",
            ))
        }
        Err(v) => {
            return Err(Error::format(
                path,
                format!("{WHAT} with one piece"),
                format!("{} pieces", v.len()),
            ))
        }
    };
    let dims = piece.extent.into_dims().map(|d| d as usize);
    let name = path.display().to_string();
    let nodes = checked_node_count(&name, dims).map_err(|e| match e {
        Error::Grid {
            expected, found, ..
        } => Error::format(path, expected, format!("{found} (the piece's extent)")),
        other => other,
    })?;
    let coords: Vec<f64> = match piece.points {
        IOBuffer::F32(v) => v.into_iter().map(f64::from).collect(),
        IOBuffer::F64(v) => v,
        other => {
            return Err(Error::format(
                path,
                "points as Float32 or Float64",
                format!("points of type {:?}", other.scalar_type()),
            ))
        }
    };
    if coords.len() != 3 * nodes {
        return Err(Error::format(
            path,
            format!(
                "{} point coordinates (3 per node of the extent {}×{}×{})",
                3 * nodes,
                dims[0],
                dims[1],
                dims[2]
            ),
            format!("{}", coords.len()),
        ));
    }
    let positions: Vec<DVec3> = coords
        .chunks_exact(3)
        .map(|c| DVec3::new(c[0], c[1], c[2]))
        .collect();
    let (array_name, scalars) = point_scalars(path, piece.data, array, nodes)?;
    CurvilinearGrid::new(
        name,
        GridKind::Curvilinear,
        dims,
        positions,
        scalars,
        format!("{array_name} (point data)"),
        None,
    )
    .map_err(|e| match e {
        Error::Grid {
            expected, found, ..
        } => Error::format(path, expected, found),
        other => other,
    })
}

/// The chosen one-component point-data array, as f32 per node.
fn point_scalars(
    path: &Path,
    data: vtkio::model::Attributes,
    array: Option<&str>,
    nodes: usize,
) -> Result<(String, Vec<f32>)> {
    let arrays: Vec<vtkio::model::DataArray> = data
        .point
        .into_iter()
        .filter_map(|a| match a {
            Attribute::DataArray(d) => Some(d),
            Attribute::Field { .. } => None,
        })
        .collect();
    let list = |v: &[vtkio::model::DataArray]| {
        if v.is_empty() {
            "no point-data array".to_string()
        } else {
            let names: Vec<String> = v
                .iter()
                .map(|a| format!("{:?} ({} components)", a.name, a.elem.num_comp()))
                .collect();
            format!("the point-data arrays {}", names.join(", "))
        }
    };
    let chosen =
        match array {
            Some(name) => arrays.iter().position(|a| a.name == name).ok_or_else(|| {
                let in_cells = data
                    .cell
                    .iter()
                    .any(|a| matches!(a, Attribute::DataArray(d) if d.name == name));
                Error::format(
                    path,
                    format!("a point-data array named {name:?} (--array)"),
                    if in_cells {
                        format!("{name:?} only as cell data; {}", list(&arrays))
                    } else {
                        list(&arrays)
                    },
                )
            })?,
            None => {
                let scalar: Vec<usize> = (0..arrays.len())
                    .filter(|&i| arrays[i].elem.num_comp() == 1)
                    .collect();
                match scalar[..] {
                    [one] => one,
                    _ => return Err(Error::format(
                        path,
                        "--array NAME to pick the point-data scalar, or a file with exactly one \
                         one-component point-data array",
                        list(&arrays),
                    )),
                }
            }
        };
    let a = arrays
        .into_iter()
        .nth(chosen)
        .expect("index from the same list");
    if a.elem.num_comp() != 1 {
        return Err(Error::format(
            path,
            format!("a one-component (scalar) point-data array {:?}", a.name),
            format!("{} components", a.elem.num_comp()),
        ));
    }
    let values: Vec<f64> = a.data.cast_into().ok_or_else(|| {
        Error::format(
            path,
            format!("numeric values in {:?}", a.name),
            "another type",
        )
    })?;
    if values.len() != nodes {
        return Err(Error::format(
            path,
            format!("{nodes} values in {:?} (one per node)", a.name),
            format!("{}", values.len()),
        ));
    }
    Ok((a.name, values.into_iter().map(|v| v as f32).collect()))
}

/// vtkio 0.6 panics on a StructuredGrid `<Piece>` without `<Points>`
/// (`points.unwrap()` in its XML conversion): refuse such a file first. The
/// XML part of the file (before any appended data) must hold a `<Points`
/// for every `<Piece`.
fn check_points_elements(path: &Path, bytes: &[u8]) -> Result<()> {
    let xml = match find(bytes, b"<AppendedData") {
        Some(at) => &bytes[..at],
        None => bytes,
    };
    let count = |tag: &[u8]| {
        xml.windows(tag.len() + 1)
            .filter(|w| {
                w.starts_with(tag)
                    && matches!(w[tag.len()], b' ' | b'>' | b'\n' | b'\t' | b'\r' | b'/')
            })
            .count()
    };
    let (pieces, points) = (count(b"<Piece"), count(b"<Points"));
    // Other data sets (ImageData, …) have no <Points>: vtkio reads them and
    // read_vts refuses them by their type.
    if find(xml, b"<StructuredGrid").is_some() && points < pieces {
        return Err(Error::format(
            path,
            format!("{WHAT}: a <Points> element in every <Piece>"),
            format!("{pieces} <Piece> and {points} <Points> elements"),
        ));
    }
    Ok(())
}

thread_local! {
    /// Set while [`contain_panic`] runs vtkio on this thread.
    static CONTAINING: std::cell::Cell<bool> = const { std::cell::Cell::new(false) };
}

/// Runs `f` (vtkio) and turns a panic into `Err`. vtkio 0.6 indexes past the
/// end of appended data whose offsets or sizes are corrupt (xml.rs:2246,
/// found by `curvipeel fuzz`); such a file is refused like any other. A
/// panic hook installed once keeps the contained panic from being printed
/// and passes every other panic to the hook that was there before.
fn contain_panic<T>(f: impl FnOnce() -> T) -> std::thread::Result<T> {
    install_quiet_hook();
    CONTAINING.with(|c| c.set(true));
    let result = std::panic::catch_unwind(std::panic::AssertUnwindSafe(f));
    CONTAINING.with(|c| c.set(false));
    result
}

/// Installs (once per process) the hook of [`contain_panic`]. `harness::fuzz`
/// calls it before it sets a hook of its own on top, so that it still
/// counts the panics vtkio raises.
pub(crate) fn install_quiet_hook() {
    static HOOK: std::sync::Once = std::sync::Once::new();
    HOOK.call_once(|| {
        let previous = std::panic::take_hook();
        std::panic::set_hook(Box::new(move |info| {
            if !CONTAINING.with(|c| c.get()) {
                previous(info)
            }
        }));
    });
}

/// The message of a caught panic (a `&str` or `String` payload).
fn panic_message(panic: &Box<dyn std::any::Any + Send>) -> String {
    panic
        .downcast_ref::<&str>()
        .map(|s| s.to_string())
        .or_else(|| panic.downcast_ref::<String>().cloned())
        .unwrap_or_else(|| "a panic without a message".to_string())
}

fn find(hay: &[u8], needle: &[u8]) -> Option<usize> {
    hay.windows(needle.len()).position(|w| w == needle)
}

fn data_set_kind(d: &DataSet) -> &'static str {
    match d {
        DataSet::ImageData { .. } => "ImageData",
        DataSet::StructuredGrid { .. } => "StructuredGrid",
        DataSet::RectilinearGrid { .. } => "RectilinearGrid",
        DataSet::UnstructuredGrid { .. } => "UnstructuredGrid",
        DataSet::PolyData { .. } => "PolyData",
        DataSet::Field { .. } => "Field",
    }
}
