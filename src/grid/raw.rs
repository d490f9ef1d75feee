//! Rectilinear raw volumes (Neghip): a headerless array of u8, u16 or f32
//! voxels, x fastest, then y, then z; multi-byte types little-endian. The
//! positions are implicit: node (i, j, k) sits at (i·sx, j·sy, k·sz). Each
//! voxel value is a node scalar, so a volume of n³ voxels has (n−1)³ cells
//! (Neghip: 64³ voxels, 250,047 cells, as in the paper's Table 2).

pub mod slc;

use super::{checked_node_count, CurvilinearGrid, GridKind};
use crate::error::{Error, Result};
use glam::DVec3;
use std::fmt;
use std::path::Path;
use std::str::FromStr;

/// Voxel type of a raw volume.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum RawType {
    U8,
    U16,
    F32,
}

impl RawType {
    pub fn bytes(self) -> usize {
        match self {
            RawType::U8 => 1,
            RawType::U16 => 2,
            RawType::F32 => 4,
        }
    }
    pub fn as_str(self) -> &'static str {
        match self {
            RawType::U8 => "u8",
            RawType::U16 => "u16",
            RawType::F32 => "f32",
        }
    }
}

impl fmt::Display for RawType {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.as_str())
    }
}

impl FromStr for RawType {
    type Err = String;
    fn from_str(s: &str) -> std::result::Result<Self, String> {
        match s.to_ascii_lowercase().as_str() {
            "u8" | "uint8" => Ok(RawType::U8),
            "u16" | "uint16" => Ok(RawType::U16),
            "f32" | "float32" | "float" => Ok(RawType::F32),
            _ => Err(format!("expected u8, u16 or f32, found {s:?}")),
        }
    }
}

/// Reads a raw volume as a rectilinear grid named after the file.
pub fn read_raw(
    path: &Path,
    dims: [usize; 3],
    ty: RawType,
    spacing: [f64; 3],
) -> Result<CurvilinearGrid> {
    read_raw_named(&path.display().to_string(), path, dims, ty, spacing)
}

/// [`read_raw`] with a chosen grid name (e.g. "Neghip").
pub fn read_raw_named(
    name: &str,
    path: &Path,
    dims: [usize; 3],
    ty: RawType,
    spacing: [f64; 3],
) -> Result<CurvilinearGrid> {
    // Check what the caller asked for, and the file's size, before reading it.
    let expected = expected_bytes(name, path, dims, ty, spacing)?;
    let len = std::fs::metadata(path)
        .map_err(|e| Error::io(path, e))?
        .len();
    check_length(path, dims, ty, expected, len)?;
    let bytes = std::fs::read(path).map_err(|e| Error::io(path, e))?;
    raw_from_bytes(name, path, &bytes, dims, ty, spacing)
}

/// A raw volume already in memory (`path` names it in errors): what
/// [`read_raw_named`] does after reading, and what `harness::fuzz` mutates.
/// Dims, spacing and length are checked before any array is made.
pub fn raw_from_bytes(
    name: &str,
    path: &Path,
    bytes: &[u8],
    dims: [usize; 3],
    ty: RawType,
    spacing: [f64; 3],
) -> Result<CurvilinearGrid> {
    let expected = expected_bytes(name, path, dims, ty, spacing)?;
    check_length(path, dims, ty, expected, bytes.len() as u64)?;
    let scalars: Vec<f32> = match ty {
        RawType::U8 => bytes.iter().map(|&b| b as f32).collect(),
        RawType::U16 => bytes
            .chunks_exact(2)
            .map(|c| u16::from_le_bytes([c[0], c[1]]) as f32)
            .collect(),
        RawType::F32 => bytes
            .chunks_exact(4)
            .map(|c| f32::from_le_bytes([c[0], c[1], c[2], c[3]]))
            .collect(),
    };
    if let Some(n) = scalars.iter().position(|v| !v.is_finite()) {
        let [i, j, k] = super::plot3d::ijk(dims, n);
        return Err(Error::format(
            path,
            "finite voxel values",
            format!("{} at voxel (i, j, k) = ({i}, {j}, {k})", scalars[n]),
        ));
    }
    rectilinear_grid(name, dims, spacing, scalars, &format!("{ty} voxel value"))
}

/// The byte length `dims` voxels of `ty` need, after checking dims (node
/// count, checked arithmetic, at most `MAX_NODES`) and spacing.
fn expected_bytes(
    name: &str,
    path: &Path,
    dims: [usize; 3],
    ty: RawType,
    spacing: [f64; 3],
) -> Result<usize> {
    let nodes = checked_node_count(name, dims).map_err(|e| match e {
        Error::Grid {
            expected, found, ..
        } => Error::format(path, expected, found),
        other => other,
    })?;
    if let Some(bad) = spacing.iter().find(|s| !(s.is_finite() && **s > 0.0)) {
        return Err(Error::setting(
            "spacing",
            "three finite voxel spacings > 0",
            format!("{bad} in {spacing:?}"),
        ));
    }
    Ok(nodes * ty.bytes()) // ≤ MAX_NODES·4: no overflow
}

fn check_length(
    path: &Path,
    dims: [usize; 3],
    ty: RawType,
    expected: usize,
    len: u64,
) -> Result<()> {
    if len != expected as u64 {
        return Err(Error::format(
            path,
            format!(
                "{expected} bytes: {}×{}×{} {ty} voxels without a header",
                dims[0], dims[1], dims[2]
            ),
            format!("{len} bytes"),
        ));
    }
    Ok(())
}

/// A rectilinear grid with node (i, j, k) at (i·sx, j·sy, k·sz).
pub fn rectilinear_grid(
    name: &str,
    dims: [usize; 3],
    spacing: [f64; 3],
    scalars: Vec<f32>,
    scalar_name: &str,
) -> Result<CurvilinearGrid> {
    let nodes = checked_node_count(name, dims)?;
    let mut positions = Vec::with_capacity(nodes);
    for k in 0..dims[2] {
        for j in 0..dims[1] {
            for i in 0..dims[0] {
                positions.push(DVec3::new(
                    i as f64 * spacing[0],
                    j as f64 * spacing[1],
                    k as f64 * spacing[2],
                ));
            }
        }
    }
    CurvilinearGrid::new(
        name,
        GridKind::Rectilinear,
        dims,
        positions,
        scalars,
        scalar_name,
        None,
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn raw_type_parses_clap_values() {
        assert_eq!("u8".parse::<RawType>(), Ok(RawType::U8));
        assert_eq!("U16".parse::<RawType>(), Ok(RawType::U16));
        assert_eq!("f32".parse::<RawType>(), Ok(RawType::F32));
        assert!("i8".parse::<RawType>().is_err());
    }

    #[test]
    fn positions_follow_spacing_x_fastest() {
        let g = rectilinear_grid("t", [3, 2, 2], [0.5, 2.0, 3.0], vec![0.0; 12], "s").unwrap();
        assert_eq!(g.position(2, 1, 1), DVec3::new(1.0, 2.0, 3.0));
        assert_eq!(g.positions()[1], DVec3::new(0.5, 0.0, 0.0));
        assert_eq!(g.cell_count(), 2);
    }
}
