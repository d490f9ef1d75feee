//! §3.3, Figure 8: cells whose triangulated hull is not convex.
//!
//! Peeling finds a ray's exit from its cell as the nearest back face of the
//! cell. That is right only when the ray crosses the cell's surface once on
//! the way out; a ray through a non-convex cell can leave it, cross a
//! neighbour and come back, and then "finds the entry point where it entered
//! the cell the first time" (§3.3) forever. The paper splits such cells into
//! tetrahedra (`tetra`); this module finds them.
//!
//! **Test.** A cell's hull is the 12 triangles of §3.1 (faces split along
//! their q0–q2 diagonals), not the curved trilinear faces: that is the surface
//! both the GL path and the CPU reference intersect. The hull is convex when
//! every one of the cell's 8 nodes lies on the inner side of every triangle's
//! plane. The *violation* of a cell is the largest signed distance of a node
//! beyond a triangle plane (≤ 0 for a convex cell: a node on a plane has
//! distance 0); it is reported relative to the cell size h, the longest of the
//! cell's 12 edges.
//!
//! **Tolerance.** A cell is non-convex when its violation exceeds
//! `max(relative · h, absolute)`. A fold of relative depth τ lets a ray leave
//! and re-enter the cell only if the ray runs within an angle of about τ of
//! the folded triangles' planes, so τ trades tetrahedra (cost in every frame)
//! against rare stuck rays (resolved by the exact CPU step, peel::repairs, see
//! reference/stability.md). `absolute` is the noise floor of the coordinates
//! themselves: a grid whose coordinates are all exact f32 values (every
//! PLOT3D file here) has each node rounded by up to half an f32 ulp, so a
//! face that was planar before rounding is off-plane by about that much and
//! any fold below it is an artefact of the file format, not of the grid.

use super::{PeelingMesh, TRIANGLES_PER_CELL};
use crate::grid::CurvilinearGrid;
use glam::DVec3;
use rayon::prelude::*;

/// When a cell counts as non-convex (see the module text).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ConvexityTolerance {
    /// Fraction of the cell's longest edge.
    pub relative: f64,
    /// Floor in the grid's length unit (coordinate noise).
    pub absolute: f64,
}

impl ConvexityTolerance {
    /// Default relative tolerance, 1e-2 of the cell size. A fold of relative
    /// depth τ traps only rays that cross it within an angle of about τ
    /// (here 0.6°) of its triangles, roughly a share τ of the rays through
    /// the cell; each costs one exact CPU step (the stuck-ray fallback),
    /// while splitting the cell costs every ray through it up to 5 more
    /// crossings and the GPU 6–18 more triangles every iteration. Smooth
    /// grids fold at ~amp·(π/n)²: a sine warp of 5 % over 8 cells reaches
    /// 7.3e-3 without being "non-convex" in the sense of Figure 8, which the
    /// default must not split; a dent of 10 % (violation 0.099) it splits.
    pub const DEFAULT_RELATIVE: f64 = 1e-2;

    /// A pure relative tolerance (grids built in f64 code).
    pub fn relative(relative: f64) -> Self {
        ConvexityTolerance {
            relative,
            absolute: 0.0,
        }
    }

    /// `relative`, with the coordinate-noise floor of `grid`: when every
    /// coordinate is an exact f32 value, 4 f32 ulps of the largest coordinate
    /// magnitude (each of a triangle's 3 nodes and the tested node may be off
    /// by ½ ulp; a lever arm of up to ~2 cell sizes doubles the plane's error:
    /// 4 ulps covers both); otherwise (f64 data) no floor.
    pub fn for_grid(grid: &CurvilinearGrid, relative: f64) -> Self {
        let is_f32 = grid
            .positions()
            .iter()
            .all(|p| p.to_array().iter().all(|&c| (c as f32) as f64 == c));
        let absolute = if is_f32 {
            let m = grid
                .positions()
                .iter()
                .map(|p| p.abs().max_element())
                .fold(0.0, f64::max) as f32;
            4.0 * f32_ulp(m) as f64
        } else {
            0.0
        };
        ConvexityTolerance { relative, absolute }
    }

    fn threshold(&self, cell_size: f64) -> f64 {
        (self.relative * cell_size).max(self.absolute)
    }
}

/// Spacing of f32 values at magnitude `x` (the ulp).
fn f32_ulp(x: f32) -> f32 {
    let x = x.abs().max(f32::MIN_POSITIVE);
    f32::from_bits(x.to_bits() + 1) - x
}

/// How far one cell is from convex.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CellViolation {
    /// Largest signed distance of a node beyond a triangle's plane (≤ 0 when
    /// convex), in the grid's length unit.
    pub distance: f64,
    /// The cell's longest edge.
    pub cell_size: f64,
}

impl CellViolation {
    /// `distance / cell_size` (0 for a cell collapsed to a point).
    pub fn relative(&self) -> f64 {
        if self.cell_size > 0.0 {
            self.distance / self.cell_size
        } else {
            0.0
        }
    }
}

/// Result of classifying every cell of a grid.
#[derive(Clone, Debug)]
pub struct ConvexityReport {
    /// Cells whose violation exceeds the tolerance, ascending.
    pub non_convex: Vec<u32>,
    /// Every cell's violation relative to its size (≤ 0 when convex).
    pub max_violation: Vec<f32>,
    pub tolerance: ConvexityTolerance,
}

impl ConvexityReport {
    /// Cells whose relative violation exceeds `relative` (for a table of
    /// counts against the tolerance; ignores the absolute floor).
    pub fn count_above(&self, relative: f64) -> usize {
        self.max_violation
            .iter()
            .filter(|&&v| v as f64 > relative)
            .count()
    }
    /// The largest relative violation over the grid.
    pub fn worst(&self) -> f64 {
        self.max_violation
            .iter()
            .fold(f64::NEG_INFINITY, |m, &v| m.max(v as f64))
    }
}

/// Classifies every cell (in parallel: each cell is independent).
pub fn classify(
    grid: &CurvilinearGrid,
    mesh: &PeelingMesh,
    tolerance: ConvexityTolerance,
) -> ConvexityReport {
    let violations: Vec<CellViolation> = (0..mesh.cell_count() as u32)
        .into_par_iter()
        .map(|c| cell_violation(grid, mesh, c))
        .collect();
    let non_convex = violations
        .iter()
        .enumerate()
        .filter(|(_, v)| v.distance > tolerance.threshold(v.cell_size))
        .map(|(c, _)| c as u32)
        .collect();
    ConvexityReport {
        non_convex,
        max_violation: violations.iter().map(|v| v.relative() as f32).collect(),
        tolerance,
    }
}

/// The violation of one cell: every node against every triangle plane.
/// Degenerate triangles (zero area) have no plane and are skipped.
pub fn cell_violation(grid: &CurvilinearGrid, mesh: &PeelingMesh, cell: u32) -> CellViolation {
    let p = grid.positions();
    let nodes = mesh.cell_nodes(cell).map(|n| p[n]);
    let mut distance = f64::NEG_INFINITY;
    for rel in 0..TRIANGLES_PER_CELL {
        let [a, b, c] = mesh
            .triangle_nodes(cell * TRIANGLES_PER_CELL + rel)
            .map(|n| p[n]);
        // Outward, since triangle_nodes winds CCW seen from outside.
        let n = (b - a).cross(c - a);
        let len = n.length();
        if len == 0.0 {
            continue;
        }
        let n = n / len;
        for q in &nodes {
            distance = distance.max((*q - a).dot(n));
        }
    }
    if distance == f64::NEG_INFINITY {
        distance = 0.0; // every triangle degenerate: a cell collapsed to a point
    }
    CellViolation {
        distance,
        cell_size: cell_longest_edge(&nodes),
    }
}

/// Longest of the 12 edges of a cell given by its nodes in binary (di,dj,dk)
/// order.
pub fn cell_longest_edge(nodes: &[DVec3; 8]) -> f64 {
    let mut longest = 0.0f64;
    for n in 0..8 {
        for bit in [1, 2, 4] {
            if n & bit == 0 {
                longest = longest.max((nodes[n | bit] - nodes[n]).length());
            }
        }
    }
    longest
}

/// Volume enclosed by the cell's 12 triangles (divergence theorem, relative
/// to the cell's first node). Positive for a valid cell of either
/// handedness, since the triangles are wound CCW seen from outside.
pub fn cell_volume(grid: &CurvilinearGrid, mesh: &PeelingMesh, cell: u32) -> f64 {
    let p = grid.positions();
    let o = p[mesh.cell_nodes(cell)[0]];
    (0..TRIANGLES_PER_CELL)
        .map(|rel| {
            let [a, b, c] = mesh
                .triangle_nodes(cell * TRIANGLES_PER_CELL + rel)
                .map(|n| p[n] - o);
            a.dot(b.cross(c)) / 6.0
        })
        .sum()
}

/// The Jacobian determinant of the trilinear map at each of the cell's 8
/// corners (the usual hexahedron quality measure): det of the three edges
/// leaving the corner along +i, +j, +k, each signed toward the opposite
/// corner. All positive for a valid right-handed cell, all negative for a
/// left-handed one; mixed signs mean a folded (partly inverted) cell, a zero
/// means a collapsed corner.
pub fn corner_jacobians(grid: &CurvilinearGrid, mesh: &PeelingMesh, cell: u32) -> [f64; 8] {
    let p = grid.positions();
    let nodes = mesh.cell_nodes(cell).map(|n| p[n]);
    std::array::from_fn(|n| {
        let edge = |bit: usize| {
            let other = nodes[n ^ bit];
            // Along the index axis: + when n is at the axis' low end.
            if n & bit == 0 {
                other - nodes[n]
            } else {
                nodes[n] - other
            }
        };
        edge(1).dot(edge(2).cross(edge(4)))
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::grid::synthetic;

    #[test]
    fn unit_cube_is_convex_with_volume_one() {
        let g = synthetic::rectilinear(1, 1, 1);
        let m = PeelingMesh::new(&g);
        let v = cell_violation(&g, &m, 0);
        // Every node lies exactly on (distance 0) or inside the unit faces.
        assert_eq!(v.distance, 0.0);
        assert_eq!(v.cell_size, 1.0);
        assert!((cell_volume(&g, &m, 0) - 1.0).abs() < 1e-15);
        assert_eq!(corner_jacobians(&g, &m, 0), [1.0; 8]);
    }

    #[test]
    fn mirrored_cells_keep_positive_volume() {
        let g = synthetic::mirrored_x(&synthetic::rectilinear(2, 1, 1));
        let m = PeelingMesh::new(&g);
        for c in 0..2 {
            assert!((cell_volume(&g, &m, c) - 1.0).abs() < 1e-15);
            assert!(corner_jacobians(&g, &m, c).iter().all(|&j| j == -1.0));
        }
    }

    #[test]
    fn f32_floor_only_for_f32_coordinates() {
        let g = synthetic::rectilinear(2, 2, 2); // integers: exact f32
        let t = ConvexityTolerance::for_grid(&g, 1e-3);
        // Largest coordinate 2.0: ulp(2) = 2^-22, floor 4 ulps = 2^-20.
        assert_eq!(t.absolute, 2f64.powi(-20));
        let shifted = g.translated(DVec3::splat(0.1)); // 2.1 is not an f32
        assert_eq!(ConvexityTolerance::for_grid(&shifted, 1e-3).absolute, 0.0);
    }
}
