//! ParaView's parallel structured grid (`.pvts`): a small XML file naming
//! the `.vts` pieces of one grid (`<Piece Extent="…" Source="…">`), each
//! holding a sub-extent of the whole. The pieces are read ([`super::vts`])
//! and rendered as one scene, the blocks of [`super::multiblock`]: the faces
//! two pieces share are stitched by the seam table as PLOT3D blocks are, so
//! pieces that hold exact copies of their interface nodes (as VTK's writer
//! writes them) render like the whole grid.

use super::vtk_xml::XmlFile;
use super::vts::{self, grid_from_pieces, parse_extent};
use super::CurvilinearGrid;
use crate::error::{Error, Result};
use std::path::Path;

const WHAT: &str = "a VTK parallel structured grid file (.pvts)";

/// At most this many pieces: each is a file to open; a corrupt count should
/// not open thousands.
pub const MAX_PIECES: usize = 4096;

/// Reads the `.pvts` at `path` and every piece it names (relative to its
/// folder), with point-data array `array` as for [`vts::read_vts`].
pub fn read_pvts(path: &Path, array: Option<&str>) -> Result<CurvilinearGrid> {
    let bytes = std::fs::read(path).map_err(|e| Error::io(path, e))?;
    let dir = path.parent().unwrap_or(Path::new("."));
    pvts_from_bytes(path, &bytes, array, |source| {
        let p = dir.join(source);
        let b = std::fs::read(&p).map_err(|e| Error::io(&p, e))?;
        Ok((p, b))
    })
}

/// The pieces a `.pvts` names (relative to its folder), for a run's
/// record; none when it does not parse (the reader says why).
pub fn piece_paths(path: &Path) -> Vec<std::path::PathBuf> {
    let Ok(text) = std::fs::read_to_string(path) else {
        return Vec::new();
    };
    let Ok(doc) = roxmltree::Document::parse(&text) else {
        return Vec::new();
    };
    let dir = path.parent().unwrap_or(Path::new("."));
    doc.descendants()
        .filter(|n| n.has_tag_name("Piece"))
        .filter_map(|n| n.attribute("Source"))
        .map(|s| dir.join(s))
        .collect()
}

/// [`read_pvts`] with the pieces read by `open` (a Source attribute → the
/// piece's path and bytes): files on disk, or memory for `harness::fuzz`.
pub fn pvts_from_bytes(
    path: &Path,
    bytes: &[u8],
    array: Option<&str>,
    mut open: impl FnMut(&str) -> Result<(std::path::PathBuf, Vec<u8>)>,
) -> Result<CurvilinearGrid> {
    let file = XmlFile::split(path, bytes, WHAT)?;
    let doc = file.document(WHAT)?;
    let root = doc.root_element();
    if root.attribute("type") != Some("PStructuredGrid") {
        return Err(file.error(
            format!("{WHAT}: a PStructuredGrid data set"),
            format!(
                "data set type {}",
                root.attribute("type").unwrap_or("(none)")
            ),
        ));
    }
    let grid = root
        .children()
        .find(|n| n.has_tag_name("PStructuredGrid"))
        .ok_or_else(|| file.error(format!("{WHAT}: a <PStructuredGrid> element"), "none"))?;
    let whole = parse_extent(&file, grid.attribute("WholeExtent"), "WholeExtent")?;
    let listed: Vec<_> = grid
        .children()
        .filter(|n| n.has_tag_name("Piece"))
        .collect();
    if listed.is_empty() || listed.len() > MAX_PIECES {
        return Err(file.error(
            format!("1 to {MAX_PIECES} <Piece> elements"),
            format!("{}", listed.len()),
        ));
    }
    let mut pieces = Vec::with_capacity(listed.len());
    for (n, piece) in listed.iter().enumerate() {
        let extent = parse_extent(
            &file,
            piece.attribute("Extent"),
            &format!("piece {n}'s Extent"),
        )?;
        let inside = (0..3).all(|a| extent[a][0] >= whole[a][0] && extent[a][1] <= whole[a][1]);
        if !inside {
            return Err(file.error(
                format!("piece {n}'s Extent inside the WholeExtent {whole:?}"),
                format!("{extent:?}"),
            ));
        }
        let source = piece
            .attribute("Source")
            .filter(|s| !s.is_empty())
            .ok_or_else(|| file.error(format!("a Source attribute on piece {n}"), "none"))?;
        let (piece_path, piece_bytes) = open(source)?;
        let read = vts::pieces_from_bytes(&piece_path, &piece_bytes, array)?;
        for p in read {
            if p.extent != extent {
                return Err(Error::format(
                    &piece_path,
                    format!(
                        "the extent {extent:?} that {} gives piece {n}",
                        path.display()
                    ),
                    format!("{:?}", p.extent),
                ));
            }
            pieces.push(p);
        }
    }
    grid_from_pieces(&path.display().to_string(), path, pieces)
}
