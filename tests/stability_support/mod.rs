//! Shared by the stability tests: a minimal reader for the PLOT3D XYZ files
//! in ../shared/data (big-endian, no record markers, single block, f32,
//! optional iblank), until `curvipeel::grid::datasets` is merged; and exact
//! ray–triangle intersection for properties "by exact geometry".
#![allow(dead_code)]

use curvipeel::grid::{CurvilinearGrid, GridKind};
use glam::DVec3;
use std::path::PathBuf;

/// `../shared/data/<rel>`, or a panic that says where the data must be.
pub fn data_file(rel: &str) -> PathBuf {
    let p = PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../shared/data")
        .join(rel);
    assert!(
        p.exists(),
        "missing dataset {}: this test needs the public datasets in ../shared/data \
         (see ../shared/data/PROVENANCE.md for where each file comes from)",
        p.display()
    );
    p
}

fn be_i32(b: &[u8], at: usize) -> i32 {
    i32::from_be_bytes(b[at..at + 4].try_into().unwrap())
}
fn be_f32(b: &[u8], at: usize) -> f32 {
    f32::from_be_bytes(b[at..at + 4].try_into().unwrap())
}

/// Reads a PLOT3D XYZ file as the datasets here store it; the scalar is x
/// (these tests look at geometry only).
pub fn read_plot3d_xyz(rel: &str) -> CurvilinearGrid {
    let path = data_file(rel);
    let b = std::fs::read(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let dims = [be_i32(&b, 0), be_i32(&b, 4), be_i32(&b, 8)].map(|d| d as usize);
    let n = dims[0] * dims[1] * dims[2];
    assert!(
        b.len() >= 12 + 12 * n,
        "{}: expected at least {} bytes for dims {dims:?}, found {}",
        path.display(),
        12 + 12 * n,
        b.len()
    );
    let coord = |a: usize, i: usize| be_f32(&b, 12 + 4 * (a * n + i)) as f64;
    let positions: Vec<DVec3> = (0..n)
        .map(|i| DVec3::new(coord(0, i), coord(1, i), coord(2, i)))
        .collect();
    let iblank = (b.len() >= 12 + 16 * n)
        .then(|| (0..n).map(|i| be_i32(&b, 12 + 4 * (3 * n + i))).collect());
    let scalars = positions.iter().map(|p| p.x as f32).collect();
    CurvilinearGrid::new(
        rel,
        GridKind::Curvilinear,
        dims,
        positions,
        scalars,
        "x",
        iblank,
    )
    .expect("dataset is a valid grid")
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
