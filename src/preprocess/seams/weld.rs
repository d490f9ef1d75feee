//! Welding joined corners onto one position, and the check that keeps
//! welds from merging two nodes of one cell.
//!
//! Blocks written separately store a shared node twice, a few ulps apart.
//! Joined as they are, the two sides of a face would be two triangle sets a
//! hair apart: a ray leaving one cell through its face could pass beside
//! the other cell, and the hull faces next to the join would leave a crack
//! of that width. [`weld`] moves every joined copy onto one position (the
//! copy with the smallest node index: a position the file holds, so a
//! float32 grid stays float32), once, before the GL and the reference see
//! the grid; both then draw and trace the same triangles. Grids whose joins
//! are bit-equal (LOX Post's seam, the tests' split datasets) are left as
//! they are, bit for bit.

use super::matcher::{BoundaryFace, CornerMap};
use super::{NodeRef, SeamBlock};
use crate::grid::{CurvilinearGrid, NodeWeld};
use crate::preprocess::PeelingMesh;

/// Union–find over node keys (path halving; the smaller key is the root,
/// so every group's root is its smallest key).
struct Groups {
    parent: Vec<u32>,
}

impl Groups {
    fn new(n: usize) -> Self {
        Groups {
            parent: (0..n as u32).collect(),
        }
    }
    fn find(&mut self, mut x: usize) -> usize {
        while self.parent[x] as usize != x {
            let up = self.parent[self.parent[x] as usize];
            self.parent[x] = up;
            x = up as usize;
        }
        x
    }
    fn union(&mut self, a: usize, b: usize) {
        let (ra, rb) = (self.find(a), self.find(b));
        let (lo, hi) = (ra.min(rb), ra.max(rb));
        self.parent[hi] = lo as u32;
    }
}

/// Keys of the nodes of several grids: node n of grid s is offsets[s] + n.
fn key_offsets(blocks: &[SeamBlock<'_>]) -> Vec<usize> {
    let mut offsets = Vec::with_capacity(blocks.len());
    let mut at = 0;
    for b in blocks {
        offsets.push(at);
        at += b.grid.node_count();
    }
    offsets.push(at);
    offsets
}

/// A join (faces a, b, the corner map, the largest corner distance).
pub(super) type Join = (usize, usize, CornerMap, f64);

/// Drops the joins whose welds, together with all the others, would put two
/// nodes at distinct positions of one cell into one group (a chain of
/// joins round a cell thinner than the tolerance); repeated until none is
/// left. Returns the joins kept and how many were dropped.
pub(super) fn drop_merging_joins(
    blocks: &[SeamBlock<'_>],
    faces: &[BoundaryFace],
    mut joins: Vec<Join>,
) -> (Vec<Join>, usize) {
    if joins.is_empty() {
        return (joins, 0);
    }
    let offsets = key_offsets(blocks);
    let key = |(s, n): NodeRef| offsets[s] + n;
    let mut dropped = 0;
    loop {
        let mut groups = Groups::new(offsets[blocks.len()]);
        for &(a, b, map, _) in &joins {
            let (fa, fb) = (&faces[a], &faces[b]);
            for (c, &m) in map.iter().enumerate() {
                groups.union(key((fa.source, fa.nodes[c])), key((fb.source, fb.nodes[m])));
            }
        }
        let mut merges = |f: &BoundaryFace| {
            let p = blocks[f.source].grid.positions();
            (0..8).any(|x| {
                (x + 1..8).any(|y| {
                    let (nx, ny) = (f.cell_nodes[x], f.cell_nodes[y]);
                    p[nx] != p[ny]
                        && groups.find(key((f.source, nx))) == groups.find(key((f.source, ny)))
                })
            })
        };
        let before = joins.len();
        joins.retain(|&(a, b, _, _)| !merges(&faces[a]) && !merges(&faces[b]));
        if joins.len() == before {
            return (joins, dropped);
        }
        dropped += before - joins.len();
    }
}

/// Welds the corners of `grid`'s joined faces (detected with the seams on,
/// `PeelingMesh::with_seams`) onto one position per group of joined
/// copies: see the module doc. Returns what moved (also kept in
/// `CurvilinearGrid::welded`); nothing moves when every join is bit-equal.
pub fn weld(grid: &mut CurvilinearGrid) -> NodeWeld {
    // Welding moves copies onto positions the grid holds, so each round
    // only merges positions; a round can make a join possible that was not
    // (a near sliver now clear of the cap), so repeat until nothing moves.
    let mut total = NodeWeld::default();
    loop {
        let mesh = PeelingMesh::with_seams(grid);
        let done = weld_with(grid, &mesh);
        if done.nodes == 0 {
            return total;
        }
        total.nodes += done.nodes;
        total.max_distance = total.max_distance.max(done.max_distance);
    }
}

/// [`weld`] with the joins of `mesh` (built on `grid`, seams on).
pub fn weld_with(grid: &mut CurvilinearGrid, mesh: &PeelingMesh) -> NodeWeld {
    if mesh.seams.report().inexact_pairs == 0 {
        return NodeWeld::default();
    }
    let mut groups = Groups::new(grid.node_count());
    for [(_, a), (_, b)] in mesh.seams.node_joins() {
        groups.union(*a, *b);
    }
    let moves: Vec<(usize, usize)> = (0..grid.node_count())
        .filter_map(|n| {
            let root = groups.find(n);
            (root != n).then_some((n, root))
        })
        .collect();
    grid.weld_nodes(&moves)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::grid::{synthetic, GridKind};
    use glam::DVec3;

    #[test]
    fn groups_root_at_their_smallest_key() {
        let mut g = Groups::new(6);
        g.union(5, 3);
        g.union(3, 4);
        g.union(2, 4);
        assert_eq!((g.find(5), g.find(4), g.find(3)), (2, 2, 2));
        assert_eq!(g.find(1), 1);
    }

    /// A periodic ring (angle closed by cos/sin of 2π, a hair off) whose
    /// seam plane is then moved by 3 float32 ulps: joined, and welded onto
    /// plane j = 0 exactly.
    #[test]
    fn a_seam_a_few_ulps_apart_is_joined_and_welded() {
        let cells = [2, 12, 2];
        let g = crate::grid::stiff::o_grid(cells, 1.0, 2.0, 1.0);
        let mut positions: Vec<DVec3> = g
            .positions()
            .iter()
            .map(|p| DVec3::new(p.x as f32 as f64, p.y as f32 as f64, p.z as f32 as f64))
            .collect();
        let seam = |i: usize, k: usize| i + 3 * (12 + 13 * k);
        let ulps =
            |v: f64, n: i32| f32::from_bits((v as f32).to_bits().wrapping_add_signed(n)) as f64;
        for k in 0..3 {
            for i in 0..3 {
                let p = &mut positions[seam(i, k)];
                *p = DVec3::new(ulps(p.x, 3), ulps(p.y, -3), p.z);
            }
        }
        let mut grid = CurvilinearGrid::new(
            "ring",
            GridKind::Curvilinear,
            g.node_dims(),
            positions,
            g.scalars().to_vec(),
            "s",
            None,
        )
        .unwrap();
        assert_eq!(
            grid.coordinate_precision(),
            crate::grid::CoordinatePrecision::Float32
        );
        let r = PeelingMesh::with_seams(&grid).seams.report();
        assert_eq!((r.matched_face_pairs, r.inexact_pairs), (4, 4), "{r:?}");
        let w = weld(&mut grid);
        assert_eq!(w.nodes, 9);
        assert!(w.max_distance > 0.0 && w.max_distance < 1e-5, "{w:?}");
        for k in 0..3 {
            for i in 0..3 {
                let at = |j: usize| grid.positions()[i + 3 * (j + 13 * k)];
                assert_eq!(at(12), at(0));
            }
        }
        // Welded, the joins are exact; welding again moves nothing.
        let r = PeelingMesh::with_seams(&grid).seams.report();
        assert_eq!((r.matched_face_pairs, r.inexact_pairs), (4, 0));
        assert_eq!(weld(&mut grid).nodes, 0);
    }

    #[test]
    fn exact_grids_are_left_bit_for_bit() {
        let mut g = synthetic::warped(3, 4, 2, 0.1);
        let before = g.positions().to_vec();
        assert_eq!(weld(&mut g), NodeWeld::default());
        assert_eq!(g.positions(), &before[..]);
    }
}
