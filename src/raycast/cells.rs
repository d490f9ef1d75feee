//! Where a ray is, exactly: the watertight test against the 12 triangles of
//! a cell, with node positions re-centred in f64 on the GL's origin (the
//! same arithmetic for every triangle a node belongs to).

use super::watertight::{intersect, Facing, RaySpace};
use crate::preprocess::{PeelingMesh, TRIANGLES_PER_CELL};
use glam::DVec3;

/// A hit: (triangle, distance along the ray, barycentric coordinates).
pub type Hit = (u32, f64, [f64; 3]);

/// The grid as the ray caster sees it: its cells and triangles, node
/// positions, and the origin they are re-centred on.
#[derive(Clone, Copy)]
pub struct CellSpace<'a> {
    pub mesh: &'a PeelingMesh,
    pub positions: &'a [DVec3],
    pub shift: DVec3,
}

impl CellSpace<'_> {
    fn hit(&self, rs: &RaySpace, tri: u32) -> Option<super::watertight::TriangleHit> {
        let nodes = self.mesh.triangle_nodes(tri);
        let v = nodes.map(|n| rs.vertex(self.positions[n] - self.shift));
        intersect(v[0], v[1], v[2])
    }

    /// The exit of `cell` for the ray at distance `from`: the nearest
    /// back-facing hit at or beyond it; with `own` (the ray's own cell), if
    /// rounding put every exit a hair before, the last one (the reference's
    /// rule); otherwise the cell must contain the ray there (a front hit at
    /// or before `from`).
    pub fn exit_of(
        &self,
        rs: &RaySpace,
        cell: u32,
        from: f64,
        slack: f64,
        own: bool,
    ) -> Option<Hit> {
        let mut best: Option<Hit> = None;
        let mut last: Option<Hit> = None;
        let mut entered = false;
        for rel in 0..TRIANGLES_PER_CELL {
            let tri = cell * TRIANGLES_PER_CELL + rel;
            let Some(hit) = self.hit(rs, tri) else {
                continue;
            };
            if hit.facing == Facing::Front {
                entered |= hit.t <= from + slack;
                continue;
            }
            if hit.t + slack < from {
                if last.is_none_or(|(_, t, _)| hit.t > t) {
                    last = Some((tri, hit.t, hit.bary));
                }
            } else if best.is_none_or(|(_, t, _)| hit.t < t) {
                best = Some((tri, hit.t, hit.bary));
            }
        }
        if own {
            best.or(last)
        } else if entered {
            best
        } else {
            None
        }
    }

    /// Among `cells`, the one that holds the ray at distance `from` (entered
    /// at or before it) with the nearest exit beyond it. A cell whose exit
    /// lies within the slack *before* `from` is one the ray has just left
    /// (at a shared face the cell before and the cell after both hold it
    /// within the slack): it is taken only if no cell has its exit ahead,
    /// else the ray would be put back where it came from with no progress,
    /// and a ray that a tie then sends sideways again goes round that pair
    /// of cells until its stall count ends it.
    pub fn nearest_exit_among(
        &self,
        cells: impl Iterator<Item = u32>,
        rs: &RaySpace,
        from: f64,
        slack: f64,
    ) -> Option<Hit> {
        let left_behind = |hit: &Hit| hit.1 <= from;
        cells
            .filter_map(|cell| self.exit_of(rs, cell, from, slack, false))
            .fold(None, |best: Option<Hit>, hit| match best {
                Some(b) if (left_behind(&b), b.1) <= (left_behind(&hit), hit.1) => Some(b),
                _ => Some(hit),
            })
    }

    /// The cells of the lattice around `cell` (up to 26, itself excluded),
    /// in (i, j, k) order.
    pub fn cells_around(&self, cell: u32) -> impl Iterator<Item = u32> + '_ {
        let lattice = &self.mesh.lattice;
        let [ci, cj, ck] = lattice.cell_coords(cell);
        let dims = lattice.cells;
        (0..27)
            .filter_map(move |n| {
                let (i, j, k) = (ci + n % 3, cj + (n / 3) % 3, ck + n / 9);
                // (i, j, k) − 1 is the neighbour; skip those off the lattice.
                let inside = (1..=dims[0]).contains(&i)
                    && (1..=dims[1]).contains(&j)
                    && (1..=dims[2]).contains(&k);
                inside.then(|| lattice.cell_id(i - 1, j - 1, k - 1))
            })
            .filter(move |&c| c != cell)
    }

    /// The nearest front-facing hull triangle the ray crosses at or beyond
    /// `from`.
    pub fn next_hull_entry(&self, rs: &RaySpace, from: f64) -> Option<Hit> {
        let mut best: Option<Hit> = None;
        for tri in self.mesh.hull_triangles() {
            let Some(hit) = self.hit(rs, tri) else {
                continue;
            };
            if hit.facing == Facing::Front
                && hit.t >= from
                && best.is_none_or(|(_, t, _)| hit.t < t)
            {
                best = Some((tri, hit.t, hit.bary));
            }
        }
        best
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::grid::synthetic;

    /// Two unit cells along x, a ray along +x through their shared face at
    /// x = 1, standing on it: both cells hold it within the slack (the first
    /// exits there, the second is entered there). The neighbour search
    /// picks the one with its exit ahead, the second cell (exit at x = 2),
    /// not the first (exit at x = 1, the ray's own position, no progress);
    /// the first only when it is the only candidate.
    #[test]
    fn the_neighbour_search_prefers_an_exit_ahead() {
        let grid = synthetic::rectilinear(2, 1, 1);
        let mesh = PeelingMesh::new(&grid);
        let space = CellSpace {
            mesh: &mesh,
            positions: grid.positions(),
            shift: DVec3::ZERO,
        };
        let origin = DVec3::new(-1.0, 0.31, 0.47);
        let rs = RaySpace::new(origin, DVec3::X);
        // At x = 1 (t = 2), a hair past it as a quantised depth would put it.
        let (from, slack) = (2.0 + 1e-7, 1e-6);
        let (tri, t, _) = space
            .nearest_exit_among([0, 1].into_iter(), &rs, from, slack)
            .expect("both cells hold the ray");
        assert_eq!((tri / TRIANGLES_PER_CELL, t), (1, 3.0));
        // Either order of the candidates.
        let (tri, _, _) = space
            .nearest_exit_among([1, 0].into_iter(), &rs, from, slack)
            .unwrap();
        assert_eq!(tri / TRIANGLES_PER_CELL, 1);
        // Alone, the cell left behind is still found (its exit, at x = 1).
        let (tri, t, _) = space
            .nearest_exit_among([0].into_iter(), &rs, from, slack)
            .unwrap();
        assert_eq!((tri / TRIANGLES_PER_CELL, t), (0, 2.0));
        // Before the shared face, the first cell's exit is ahead and nearest.
        let (tri, _, _) = space
            .nearest_exit_among([0, 1].into_iter(), &rs, 1.5, slack)
            .unwrap();
        assert_eq!(tri / TRIANGLES_PER_CELL, 0);
    }
}
