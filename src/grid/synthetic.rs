//! Grids built in code: the curved shell (`render --dataset shell`, no data
//! file needed) and generators for tests with analytic fields.
//!
//! Every generator takes *cell* counts, not node counts.

use super::{CurvilinearGrid, GridKind};
use glam::DVec3;

/// Builds a grid from a node → position map and a position → scalar field.
pub fn from_fn(
    name: &str,
    kind: GridKind,
    cells: [usize; 3],
    position: impl Fn(usize, usize, usize) -> DVec3,
    field: impl Fn(DVec3) -> f64,
    scalar_name: &str,
) -> CurvilinearGrid {
    let dims = [cells[0] + 1, cells[1] + 1, cells[2] + 1];
    let mut positions = Vec::with_capacity(dims[0] * dims[1] * dims[2]);
    for k in 0..dims[2] {
        for j in 0..dims[1] {
            for i in 0..dims[0] {
                positions.push(position(i, j, k));
            }
        }
    }
    let scalars = positions.iter().map(|&p| field(p) as f32).collect();
    CurvilinearGrid::new(name, kind, dims, positions, scalars, scalar_name, None)
        .expect("synthetic generators build valid grids")
}

/// Axis-aligned grid of unit cells, `cx × cy × cz` cells, scalar = 1.
pub fn rectilinear(cx: usize, cy: usize, cz: usize) -> CurvilinearGrid {
    from_fn(
        &format!("rectilinear {cx}x{cy}x{cz}"),
        GridKind::Rectilinear,
        [cx, cy, cz],
        |i, j, k| DVec3::new(i as f64, j as f64, k as f64),
        |_| 1.0,
        "constant",
    )
}

/// Unit cells perturbed by a smooth sine warp of relative amplitude `amp`
/// (keep below ~0.25 for convex cells); scalar = x + 2y + 3z (linear).
pub fn warped(cx: usize, cy: usize, cz: usize, amp: f64) -> CurvilinearGrid {
    use std::f64::consts::PI;
    from_fn(
        &format!("warped {cx}x{cy}x{cz}"),
        GridKind::Curvilinear,
        [cx, cy, cz],
        |i, j, k| {
            let (x, y, z) = (i as f64, j as f64, k as f64);
            DVec3::new(
                x + amp * (PI * y / cy.max(1) as f64).sin() * (PI * z / cz.max(1) as f64).sin(),
                y + amp * (PI * z / cz.max(1) as f64).sin() * (PI * x / cx.max(1) as f64).sin(),
                z + amp * (PI * x / cx.max(1) as f64).sin() * (PI * y / cy.max(1) as f64).sin(),
            )
        },
        |p| p.x + 2.0 * p.y + 3.0 * p.z,
        "linear",
    )
}

/// The same grid mirrored in x: every cell becomes left-handed.
pub fn mirrored_x(grid: &CurvilinearGrid) -> CurvilinearGrid {
    let positions = grid
        .positions()
        .iter()
        .map(|p| DVec3::new(-p.x, p.y, p.z))
        .collect();
    CurvilinearGrid::new(
        format!("{} mirrored", grid.name()),
        grid.kind(),
        grid.node_dims(),
        positions,
        grid.scalars().to_vec(),
        grid.scalar_name(),
        None,
    )
    .expect("mirroring keeps a valid grid")
}

/// The name `render --dataset` knows [`default_scene`] by.
pub const SHELL_KEY: &str = "shell";

/// The synthetic curved shell (`render --dataset shell`; the default scene
/// before the datasets shipped with the crate): a quarter of a thick
/// cylindrical shell (curvilinear, 24×16×12 cells) with a smooth field that
/// has two blobs and a ridge, built in code, no data file.
pub fn default_scene() -> CurvilinearGrid {
    use std::f64::consts::PI;
    let cells = [24, 16, 12];
    from_fn(
        "synthetic curved shell",
        GridKind::Curvilinear,
        cells,
        |i, j, k| {
            let s = i as f64 / cells[0] as f64; // around
            let r = 1.0 + j as f64 / cells[1] as f64; // radius 1..2
            let h = 1.5 * k as f64 / cells[2] as f64; // height
            let theta = 0.75 * PI * s;
            DVec3::new(r * theta.cos(), h, r * theta.sin())
        },
        |p| {
            let blob = |c: DVec3, w: f64| (-(p - c).length_squared() / (w * w)).exp();
            let ridge = (-((p.length() - 1.5).powi(2)) / 0.02).exp() * 0.4;
            blob(DVec3::new(1.3, 0.6, 0.6), 0.35)
                + 0.8 * blob(DVec3::new(-0.4, 1.0, 1.4), 0.3)
                + ridge
        },
        "blobs",
    )
}
