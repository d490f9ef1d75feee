//! Shared by the stability tests: the real PLOT3D grids of the data directory,
//! and exact ray–triangle intersection for properties "by exact geometry".
#![allow(dead_code)]

use curvipeel::grid::plot3d::{read_grid, Plot3dOverrides};
use curvipeel::grid::CurvilinearGrid;
use glam::DVec3;

/// Reads a PLOT3D XYZ file (its flat name, e.g. `postxyz.bin`) of the data
/// directory through the crate's own reader (geometry only; the scalar is
/// irrelevant to these tests), panicking with where the data goes when it
/// is missing.
pub fn read_plot3d_xyz(flat_name: &str) -> CurvilinearGrid {
    use curvipeel::data::DataLookup;
    use curvipeel::grid::datasets::Dataset;
    let (dataset, file) = Dataset::all()
        .into_iter()
        .find_map(|d| {
            d.files()
                .iter()
                .find(|f| f.flat == flat_name)
                .map(|f| (d, f))
        })
        .unwrap_or_else(|| panic!("{flat_name} is not a dataset file"));
    let path = DataLookup::from_flag(None)
        .path_of(dataset.name(), file)
        .unwrap_or_else(|e| panic!("{e}"));
    read_grid(&path, None, None, &Plot3dOverrides::default()).unwrap_or_else(|e| panic!("{e}"))
}

/// Where a ray meets a triangle.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Crossing {
    /// Through the interior, at this ray parameter.
    Hit(f64),
    Miss,
    /// Within the barycentric margin of an edge or vertex: undecided.
    NearEdge,
}

/// Ray–triangle intersection in f64 (Möller–Trumbore), classified with a
/// barycentric `margin` around the edges.
pub fn ray_crossing(origin: DVec3, dir: DVec3, t: [DVec3; 3], margin: f64) -> Crossing {
    let e1 = t[1] - t[0];
    let e2 = t[2] - t[0];
    let p = dir.cross(e2);
    let det = e1.dot(p);
    if det.abs() < 1e-300 {
        return Crossing::Miss;
    }
    let s = origin - t[0];
    let u = s.dot(p) / det;
    let q = s.cross(e1);
    let v = dir.dot(q) / det;
    let w = 1.0 - u - v;
    if u > margin && v > margin && w > margin {
        Crossing::Hit(e2.dot(q) / det)
    } else if u > -margin && v > -margin && w > -margin {
        Crossing::NearEdge
    } else {
        Crossing::Miss
    }
}

/// Like `ray_crossing`, for rays the test placed away from every edge: a
/// ray within the margin of an edge means the set-up is wrong, and it panics.
pub fn ray_triangle(origin: DVec3, dir: DVec3, t: [DVec3; 3], margin: f64) -> Option<f64> {
    match ray_crossing(origin, dir, t, margin) {
        Crossing::Hit(s) => Some(s),
        Crossing::Miss => None,
        Crossing::NearEdge => {
            panic!("ray passes within {margin} (barycentric) of a triangle edge: move the test ray")
        }
    }
}
