//! §3.3: splitting a non-convex cell into tetrahedra.
//!
//! "We split non-convex cells into tetrahedra so that we again end up with
//! convex cells … within non-convex cells we again have an implicit ordering
//! of the tetrahedra." The split must keep the cell's outer surface exactly:
//! the outer faces of the tetrahedra are the cell's 12 triangles of §3.1 (the
//! same diagonals), or rays would fall through a crack between the split cell
//! and its unsplit neighbours.
//!
//! Two layouts, both exact on the outer surface:
//!
//! * **Kuhn6** (6 tetrahedra around the main diagonal node 000 → node 111,
//!   one per permutation of the axes, Freudenthal/Kuhn). It fits §3.1's
//!   diagonal convention exactly: every face is split along its q0–q2
//!   diagonal, which on the three faces at the low end of an axis (−X −Y −Z)
//!   all start at node 000 and on the three at the high end (+X +Y +Z) all end
//!   at node 111 — precisely the six face diagonals of the Kuhn split. No new
//!   vertex, hence no invented data value; 6 internal triangles.
//! * **Apex12** (12 tetrahedra, one from an interior apex to each of the
//!   cell's 12 triangles). Exact for any diagonal pattern and valid whenever
//!   the hull is star-shaped from the apex: the centroid when that works,
//!   otherwise the centre of the largest ball inside the hull's kernel (the
//!   intersection of the 12 inner half-spaces). Costs a Steiner vertex whose
//!   data value is the mean of the 8 node values (the trilinear value at the
//!   parametric centre), 18 internal triangles (one per hull edge).
//!
//! `split_cell` takes Kuhn6 when all six of its tetrahedra are positive and
//! falls back to Apex12; a cell neither can split (not star-shaped: a badly
//! folded cell) is an error, left to the stuck-ray fallback.
//!
//! **Ordering and neighbours.** The tetrahedra of a cell are numbered 0..N in
//! a fixed order (Kuhn6: the permutations in lexicographic order; Apex12: the
//! tetrahedron on relative triangle r is number r). Face f of a tetrahedron is
//! the one opposite its vertex f; `Tet::faces[f]` says what lies behind it:
//! one of the cell's hull triangles (its global triangle ID: from there the
//! cell's own neighbour tables of §3.1 apply), or face g of tetrahedron u of
//! the same cell. Every tetrahedron is positively oriented:
//! det[v1 − v0, v2 − v0, v3 − v0] > 0, except that an Apex12 tetrahedron on
//! a hull triangle of zero area (a collapsed face, as Blunt Fin's cells
//! (i, 0, 0) have) is flat: no ray can cross it, and any split that keeps
//! the faces has it.

use super::{triangle_corner_offsets, PeelingMesh, TRIANGLES_PER_CELL};
use crate::grid::CurvilinearGrid;
use glam::{DMat4, DVec3, DVec4};

/// A vertex of a tetrahedron: a grid node, or the cell's apex (Apex12).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum TetVertex {
    Node(usize),
    Apex,
}

/// What lies behind a face of a tetrahedron.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum TetFace {
    /// One of the cell's 12 hull triangles (global triangle ID).
    Hull(u32),
    /// Face `face` of tetrahedron `tet` of the same cell.
    Inner { tet: u8, face: u8 },
}

#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Tet {
    pub vertices: [TetVertex; 4],
    /// `faces[f]` is the face opposite `vertices[f]`.
    pub faces: [TetFace; 4],
}

#[derive(Clone, Copy, Debug, PartialEq)]
pub enum SplitLayout {
    Kuhn6,
    Apex12 { apex: DVec3, apex_scalar: f32 },
}

/// A cell split into tetrahedra.
#[derive(Clone, Debug, PartialEq)]
pub struct CellTets {
    pub cell: u32,
    pub layout: SplitLayout,
    pub tets: Vec<Tet>,
}

impl CellTets {
    /// Position of a tetrahedron vertex.
    pub fn position(&self, grid: &CurvilinearGrid, v: TetVertex) -> DVec3 {
        match (v, self.layout) {
            (TetVertex::Node(n), _) => grid.positions()[n],
            (TetVertex::Apex, SplitLayout::Apex12 { apex, .. }) => apex,
            (TetVertex::Apex, SplitLayout::Kuhn6) => {
                unreachable!("Kuhn6 tetrahedra have no apex")
            }
        }
    }
    pub fn tet_positions(&self, grid: &CurvilinearGrid, tet: usize) -> [DVec3; 4] {
        self.tets[tet].vertices.map(|v| self.position(grid, v))
    }
    /// det[v1 − v0, v2 − v0, v3 − v0] / 6.
    pub fn signed_volume(&self, grid: &CurvilinearGrid, tet: usize) -> f64 {
        let [a, b, c, d] = self.tet_positions(grid, tet);
        (b - a).dot((c - a).cross(d - a)) / 6.0
    }
    /// The tetrahedron (and its face) behind hull triangle `triangle` of this
    /// cell: where a ray that enters the cell through it goes.
    pub fn tet_behind(&self, triangle: u32) -> Option<(usize, usize)> {
        self.tets.iter().enumerate().find_map(|(t, tet)| {
            tet.faces
                .iter()
                .position(|&f| f == TetFace::Hull(triangle))
                .map(|f| (t, f))
        })
    }
}

#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum SplitError {
    /// No point sees all 12 triangles from inside: no split keeps the hull.
    #[error("cell {cell}: its 12 triangles are not star-shaped from any point (largest inscribed radius {radius:e}); no tetrahedral split keeps its faces")]
    NotStarShaped { cell: u32, radius: f64 },
}

/// Splits `cell`: Kuhn6 when all its tetrahedra are positive, else Apex12.
pub fn split_cell(
    grid: &CurvilinearGrid,
    mesh: &PeelingMesh,
    cell: u32,
) -> Result<CellTets, SplitError> {
    split_kuhn6(grid, mesh, cell).map_or_else(|| split_apex12(grid, mesh, cell), Ok)
}

/// The 6-tetrahedron Kuhn split, or `None` when one of them is not positive.
pub fn split_kuhn6(grid: &CurvilinearGrid, mesh: &PeelingMesh, cell: u32) -> Option<CellTets> {
    let codes = kuhn_codes(mesh.cell_orientation[cell as usize] < 0);
    let tets = assemble(mesh, cell, &codes);
    let split = CellTets {
        cell,
        layout: SplitLayout::Kuhn6,
        tets,
    };
    let scale = cell_scale(grid, mesh, cell);
    (0..6)
        .all(|t| split.signed_volume(grid, t) > VOLUME_EPS * scale)
        .then_some(split)
}

/// The 12-tetrahedron apex split, from the centroid or the kernel's centre.
pub fn split_apex12(
    grid: &CurvilinearGrid,
    mesh: &PeelingMesh,
    cell: u32,
) -> Result<CellTets, SplitError> {
    let p = grid.positions();
    let nodes = mesh.cell_nodes(cell);
    let centroid = nodes.iter().map(|&n| p[n]).sum::<DVec3>() / 8.0;
    let apex_scalar = nodes.iter().map(|&n| grid.scalars()[n]).sum::<f32>() / 8.0;
    let planes = hull_planes(grid, mesh, cell);
    let scale = cell_scale(grid, mesh, cell).cbrt();
    let sees_all = |x: DVec3| planes.iter().all(|&(n, d)| d - n.dot(x) > 1e-9 * scale);
    let apex = if sees_all(centroid) {
        centroid
    } else {
        let (x, radius) = chebyshev_centre(&planes);
        if radius <= 1e-9 * scale || !sees_all(x) {
            return Err(SplitError::NotStarShaped { cell, radius });
        }
        x
    };
    let codes: Vec<[u8; 4]> = (0..12)
        .map(|rel| {
            let [a, b, c] = oriented_triangle_codes(mesh, cell, rel);
            [APEX, a, b, c]
        })
        .collect();
    Ok(CellTets {
        cell,
        layout: SplitLayout::Apex12 { apex, apex_scalar },
        tets: assemble(mesh, cell, &codes),
    })
}

/// Tetrahedron volumes below this fraction of the cell's (bounding) volume
/// count as zero: far below any real cell's tetrahedra (a Kuhn tetrahedron of
/// a cube is 1/6 of it), far above f64 rounding (1e-16).
const VOLUME_EPS: f64 = 1e-12;

/// Vertex code of the apex; codes 0..8 are corners in binary (di,dj,dk) order.
const APEX: u8 = 8;

fn cell_scale(grid: &CurvilinearGrid, mesh: &PeelingMesh, cell: u32) -> f64 {
    let p = grid.positions();
    let nodes = mesh.cell_nodes(cell).map(|n| p[n]);
    let h = super::convexity::cell_longest_edge(&nodes);
    h * h * h
}

/// Corner code (0..8) of an index offset.
fn code(d: [usize; 3]) -> u8 {
    (d[0] | d[1] << 1 | d[2] << 2) as u8
}

/// Corner codes of relative triangle `rel` wound as `triangle_nodes` winds
/// them for this cell (CCW seen from outside).
fn oriented_triangle_codes(mesh: &PeelingMesh, cell: u32, rel: u32) -> [u8; 3] {
    let mut t = triangle_corner_offsets(rel).map(code);
    if mesh.cell_orientation[cell as usize] < 0 {
        t.swap(1, 2);
    }
    t
}

/// The six Kuhn tetrahedra 000 → e_a → e_a + e_b → 111, one per permutation
/// (a, b, c) of the axes in lexicographic order, with two vertices swapped
/// where needed so that each is positive in index space (odd permutations are
/// negative; a left-handed cell flips them all).
fn kuhn_codes(left_handed: bool) -> Vec<[u8; 4]> {
    const PERMUTATIONS: [[u8; 3]; 6] = [
        [0, 1, 2],
        [0, 2, 1],
        [1, 0, 2],
        [1, 2, 0],
        [2, 0, 1],
        [2, 1, 0],
    ];
    PERMUTATIONS
        .iter()
        .map(|&[a, b, c]| {
            let (ea, eb) = (1u8 << a, 1u8 << b);
            let mut t = [0, ea, ea | eb, 7];
            // Parity of the permutation: even ones are positive in index space.
            let odd = matches!((a, b, c), (0, 2, 1) | (1, 0, 2) | (2, 1, 0));
            if odd != left_handed {
                t.swap(1, 2);
            }
            t
        })
        .collect()
}

/// Node of a vertex code.
fn vertex_of(mesh: &PeelingMesh, cell: u32, code: u8) -> TetVertex {
    if code == APEX {
        TetVertex::Apex
    } else {
        TetVertex::Node(mesh.cell_nodes(cell)[code as usize])
    }
}

/// Builds the neighbour relation by matching face vertex sets: a face of a
/// tetrahedron is a hull triangle when its three codes are that triangle's
/// corners, else the face of another tetrahedron with the same three codes.
fn assemble(mesh: &PeelingMesh, cell: u32, codes: &[[u8; 4]]) -> Vec<Tet> {
    let face_set = |t: &[u8; 4], f: usize| {
        let mut s: Vec<u8> = (0..4).filter(|&v| v != f).map(|v| t[v]).collect();
        s.sort_unstable();
        s
    };
    let hull: Vec<Vec<u8>> = (0..12)
        .map(|rel| {
            let mut s = triangle_corner_offsets(rel).map(code).to_vec();
            s.sort_unstable();
            s
        })
        .collect();
    codes
        .iter()
        .enumerate()
        .map(|(ti, t)| {
            let faces = std::array::from_fn(|f| {
                let s = face_set(t, f);
                if let Some(rel) = hull.iter().position(|h| *h == s) {
                    return TetFace::Hull(cell * TRIANGLES_PER_CELL + rel as u32);
                }
                codes
                    .iter()
                    .enumerate()
                    .filter(|&(u, _)| u != ti)
                    .find_map(|(u, other)| {
                        (0..4)
                            .find(|&g| face_set(other, g) == s)
                            .map(|g| TetFace::Inner {
                                tet: u as u8,
                                face: g as u8,
                            })
                    })
                    .expect("every face of a split is a hull triangle or shared by two tetrahedra")
            });
            Tet {
                vertices: t.map(|c| vertex_of(mesh, cell, c)),
                faces,
            }
        })
        .collect()
}

/// Inner half-spaces n·x ≤ d (n unit, outward) of the cell's non-degenerate
/// triangles.
fn hull_planes(grid: &CurvilinearGrid, mesh: &PeelingMesh, cell: u32) -> Vec<(DVec3, f64)> {
    let p = grid.positions();
    (0..TRIANGLES_PER_CELL)
        .filter_map(|rel| {
            let [a, b, c] = mesh
                .triangle_nodes(cell * TRIANGLES_PER_CELL + rel)
                .map(|n| p[n]);
            let n = (b - a).cross(c - a);
            let len = n.length();
            (len > 0.0).then(|| (n / len, (n / len).dot(a)))
        })
        .collect()
}

/// Centre and radius of the largest ball inside ∩ {n·x ≤ d}: the linear
/// programme max r s.t. n·x + r ≤ d, solved by enumerating its vertices (4
/// active constraints out of at most 12: 495 4×4 systems, exact and cheap
/// enough for the few cells that need it). Radius −∞ when nothing is feasible.
fn chebyshev_centre(planes: &[(DVec3, f64)]) -> (DVec3, f64) {
    let m = planes.len();
    let mut best = (DVec3::ZERO, f64::NEG_INFINITY);
    let slack = |x: DVec3, r: f64| {
        planes
            .iter()
            .map(|&(n, d)| d - n.dot(x) - r)
            .fold(f64::INFINITY, f64::min)
    };
    for a in 0..m {
        for b in a + 1..m {
            for c in b + 1..m {
                for e in c + 1..m {
                    let rows = [planes[a], planes[b], planes[c], planes[e]];
                    // Columns of the transposed system [n 1]·[x r] = d.
                    let mat = DMat4::from_cols(
                        DVec4::new(rows[0].0.x, rows[1].0.x, rows[2].0.x, rows[3].0.x),
                        DVec4::new(rows[0].0.y, rows[1].0.y, rows[2].0.y, rows[3].0.y),
                        DVec4::new(rows[0].0.z, rows[1].0.z, rows[2].0.z, rows[3].0.z),
                        DVec4::ONE,
                    );
                    let det = mat.determinant();
                    if det.abs() < 1e-12 {
                        continue;
                    }
                    let sol =
                        mat.inverse() * DVec4::new(rows[0].1, rows[1].1, rows[2].1, rows[3].1);
                    let (x, r) = (sol.truncate(), sol.w);
                    // Feasible (within rounding) and better.
                    if r > best.1 && slack(x, r) > -1e-9 * r.abs().max(1e-300) {
                        best = (x, r);
                    }
                }
            }
        }
    }
    best
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::grid::synthetic;

    #[test]
    fn kuhn_tets_of_a_cube_are_one_sixth_each() {
        let g = synthetic::rectilinear(1, 1, 1);
        let m = PeelingMesh::new(&g);
        let s = split_kuhn6(&g, &m, 0).expect("a cube splits");
        for t in 0..6 {
            assert!((s.signed_volume(&g, t) - 1.0 / 6.0).abs() < 1e-15);
        }
    }

    #[test]
    fn chebyshev_centre_of_the_unit_cube() {
        let planes: Vec<(DVec3, f64)> = [
            (DVec3::X, 1.0),
            (DVec3::NEG_X, 0.0),
            (DVec3::Y, 1.0),
            (DVec3::NEG_Y, 0.0),
            (DVec3::Z, 1.0),
            (DVec3::NEG_Z, 0.0),
        ]
        .to_vec();
        let (x, r) = chebyshev_centre(&planes);
        assert!((x - DVec3::splat(0.5)).length() < 1e-12 && (r - 0.5).abs() < 1e-12);
    }
}
