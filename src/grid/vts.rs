//! VTK XML structured grids (`.vts`: what ParaView, VTK and pyvista write)
//! in every encoding VTK's `vtkXMLStructuredGridWriter` writes ([`super::vtk_xml`]):
//! ASCII, inline binary, appended raw or base64, each uncompressed or with
//! zlib, LZ4 or LZMA; UInt32 or UInt64 headers; either byte order; any
//! numeric points and one point-data scalar array chosen by name. A
//! structured grid is the same model as a PLOT3D block: node dims from the
//! extent, points i fastest. A file of several pieces is read as the blocks
//! of one scene ([`super::multiblock`]), as `.pvts` pieces are.
//!
//! Without point data the scalar is geometric ([`super::geometric`]).
//! Every failure is an error naming the file, what was expected and what
//! was found; nothing panics on bad input.

use super::multiblock::{self, BlockData};
use super::vtk_xml::XmlFile;
use super::{checked_node_count, geometric, CurvilinearGrid, GridKind};
use crate::error::{Error, Result};
use glam::DVec3;
use std::path::Path;

/// The file kind every message names.
const WHAT: &str = "a VTK XML StructuredGrid file (.vts)";

/// One `<Piece>`: its extent, positions and the chosen point scalar (None:
/// the piece has no point data).
#[derive(Clone, Debug)]
pub struct PieceData {
    pub extent: [[i64; 2]; 3],
    pub dims: [usize; 3],
    pub positions: Vec<DVec3>,
    pub scalar: Option<(String, Vec<f32>)>,
}

/// Reads `path` and its point-data array `array` (when `None`: the file's
/// only one-component point-data array). The grid is named after the file.
pub fn read_vts(path: &Path, array: Option<&str>) -> Result<CurvilinearGrid> {
    let bytes = std::fs::read(path).map_err(|e| Error::io(path, e))?;
    vts_from_bytes(path, &bytes, array)
}

/// [`read_vts`] for a file already in memory (`path` names it in errors),
/// what `harness::fuzz` mutates.
pub fn vts_from_bytes(path: &Path, bytes: &[u8], array: Option<&str>) -> Result<CurvilinearGrid> {
    let pieces = pieces_from_bytes(path, bytes, array)?;
    grid_from_pieces(&path.display().to_string(), path, pieces)
}

/// The pieces of a `.vts` file, each with its chosen scalar.
pub fn pieces_from_bytes(path: &Path, bytes: &[u8], array: Option<&str>) -> Result<Vec<PieceData>> {
    let file = XmlFile::split(path, bytes, WHAT)?;
    let doc = file.document(WHAT)?;
    let root = doc.root_element();
    match root.attribute("type") {
        Some("StructuredGrid") => {}
        other => {
            return Err(file.error(
                format!("{WHAT}: a StructuredGrid data set"),
                format!("data set type {}", other.unwrap_or("(none)")),
            ))
        }
    }
    let grid = root
        .children()
        .find(|n| n.has_tag_name("StructuredGrid"))
        .ok_or_else(|| file.error(format!("{WHAT}: a <StructuredGrid> element"), "none"))?;
    let pieces: Vec<_> = grid
        .children()
        .filter(|n| n.has_tag_name("Piece"))
        .collect();
    if pieces.is_empty() {
        return Err(file.error(format!("{WHAT}: at least one <Piece>"), "none"));
    }
    let with_points = pieces
        .iter()
        .filter(|p| p.children().any(|n| n.has_tag_name("Points")))
        .count();
    if with_points < pieces.len() {
        return Err(file.error(
            format!("{WHAT}: a <Points> element in every <Piece>"),
            format!(
                "{} <Piece> and {with_points} <Points> elements",
                pieces.len()
            ),
        ));
    }
    pieces
        .into_iter()
        .map(|p| read_piece(&file, p, array))
        .collect()
}

/// "x0 x1 y0 y1 z0 z1".
pub fn parse_extent(file: &XmlFile, text: Option<&str>, what: &str) -> Result<[[i64; 2]; 3]> {
    let v: Vec<i64> = text
        .unwrap_or("")
        .split_ascii_whitespace()
        .map(str::parse)
        .collect::<std::result::Result<_, _>>()
        .unwrap_or_default();
    match v[..] {
        [a, b, c, d, e, f] if a <= b && c <= d && e <= f => Ok([[a, b], [c, d], [e, f]]),
        _ => Err(file.error(
            format!("{what}: six integers x0 x1 y0 y1 z0 z1 with x0 ≤ x1, y0 ≤ y1, z0 ≤ z1"),
            format!("{text:?}"),
        )),
    }
}

fn read_piece(file: &XmlFile, piece: roxmltree::Node, array: Option<&str>) -> Result<PieceData> {
    let extent = parse_extent(file, piece.attribute("Extent"), "the <Piece>'s Extent")?;
    let dims = extent.map(|[a, b]| {
        usize::try_from(b - a)
            .ok()
            .and_then(|d| d.checked_add(1))
            .unwrap_or(0)
    });
    let nodes =
        checked_node_count(&file.path.display().to_string(), dims).map_err(|e| match e {
            Error::Grid {
                expected, found, ..
            } => file.error(expected, format!("{found} (the piece's extent)")),
            other => other,
        })?;
    let points = piece
        .children()
        .find(|n| n.has_tag_name("Points"))
        .and_then(|p| p.children().find(|n| n.has_tag_name("DataArray")))
        .ok_or_else(|| file.error("a <DataArray> in <Points>", "none"))?;
    let info = file.info(points)?;
    if info.components != 3 {
        return Err(file.error("points with 3 components", format!("{}", info.components)));
    }
    let coords = file.values(points, 3 * nodes)?;
    if let Some(bad) = coords.iter().position(|c| !c.is_finite()) {
        return Err(file.error(
            "finite point coordinates",
            format!("{} at node {}", coords[bad], bad / 3),
        ));
    }
    let positions = coords
        .chunks_exact(3)
        .map(|c| DVec3::new(c[0], c[1], c[2]))
        .collect();
    let scalar = point_scalar(file, piece, array, nodes)?;
    Ok(PieceData {
        extent,
        dims,
        positions,
        scalar,
    })
}

/// The chosen one-component point-data array, as f32 per node; None when
/// no array is asked for and the piece has no point data.
fn point_scalar(
    file: &XmlFile,
    piece: roxmltree::Node,
    array: Option<&str>,
    nodes: usize,
) -> Result<Option<(String, Vec<f32>)>> {
    let arrays_of = |tag: &str| -> Vec<roxmltree::Node> {
        piece
            .children()
            .filter(|n| n.has_tag_name(tag))
            .flat_map(|d| d.children().filter(|n| n.has_tag_name("DataArray")))
            .collect()
    };
    let arrays = arrays_of("PointData");
    let infos = arrays
        .iter()
        .map(|a| file.info(*a))
        .collect::<Result<Vec<_>>>()?;
    let list = || {
        if infos.is_empty() {
            "no point-data array".to_string()
        } else {
            let names: Vec<String> = infos
                .iter()
                .map(|a| format!("{:?} ({} components)", a.name, a.components))
                .collect();
            format!("the point-data arrays {}", names.join(", "))
        }
    };
    let chosen =
        match array {
            Some(name) => infos.iter().position(|a| a.name == name).ok_or_else(|| {
                let in_cells = arrays_of("CellData")
                    .iter()
                    .any(|a| a.attribute("Name") == Some(name));
                file.error(
                    format!("a point-data array named {name:?} (--array)"),
                    if in_cells {
                        format!("{name:?} only as cell data; {}", list())
                    } else {
                        list()
                    },
                )
            })?,
            None if infos.is_empty() => return Ok(None),
            None => {
                let scalar: Vec<usize> = (0..infos.len())
                    .filter(|&i| infos[i].components == 1)
                    .collect();
                match scalar[..] {
                    [one] => one,
                    _ => return Err(file.error(
                        "an array named to pick the point-data scalar, or a file with exactly one \
                         one-component point-data array",
                        list(),
                    )),
                }
            }
        };
    let info = &infos[chosen];
    if info.components != 1 {
        return Err(file.error(
            format!("a one-component (scalar) point-data array {:?}", info.name),
            format!("{} components", info.components),
        ));
    }
    let values = file.values(arrays[chosen], nodes)?;
    Ok(Some((
        info.name.clone(),
        values.into_iter().map(|v| v as f32).collect(),
    )))
}

/// The pieces as one grid: one piece is a single-block grid, several the
/// blocks of one scene. Every piece has the scalar or none has (then the
/// scalar is geometric).
pub fn grid_from_pieces(
    name: &str,
    path: &Path,
    pieces: Vec<PieceData>,
) -> Result<CurvilinearGrid> {
    let with = pieces.iter().filter(|p| p.scalar.is_some()).count();
    if with != 0 && with != pieces.len() {
        return Err(Error::format(
            path,
            "the point scalar in every piece or in none",
            format!("it in {with} of {} pieces", pieces.len()),
        ));
    }
    let scalar_name = pieces
        .iter()
        .find_map(|p| p.scalar.as_ref().map(|(n, _)| format!("{n} (point data)")))
        .unwrap_or_else(|| "none".into());
    let n = pieces.len();
    let blocks: Vec<BlockData> = pieces
        .into_iter()
        .map(|p| {
            let count = p.positions.len();
            BlockData {
                node_dims: p.dims,
                positions: p.positions,
                scalars: p.scalar.map(|(_, s)| s).unwrap_or_else(|| vec![0.0; count]),
                iblank: None,
            }
        })
        .collect();
    let name = match n {
        1 => name.to_string(),
        n => format!("{name} ({n} pieces)"),
    };
    let grid =
        multiblock::assemble(&name, GridKind::Curvilinear, blocks, &scalar_name).map_err(|e| {
            match e {
                Error::Grid {
                    expected, found, ..
                } => Error::format(path, expected, found),
                other => other,
            }
        })?;
    if with == 0 {
        return geometric::with_distance_along_longest_axis(grid, "no point data");
    }
    Ok(grid)
}
