//! Which boundary faces coincide: the faces, the tolerance two copies of a
//! node may differ by, the correspondence of their corners, and the
//! spatial hash that finds the candidates.
//!
//! **Tolerance.** Two copies of one node written with separate blocks agree
//! to the round-off of the file's coordinates, so two corners *agree* when
//! they are within
//!
//! ```text
//! max(ulps · ε · m,  relative · L)   but at most   cell_share · s
//! ```
//!
//! ε being the machine epsilon of the coordinates' precision (float32 or
//! float64, `CurvilinearGrid::coordinate_precision`), m the largest
//! coordinate magnitude of the corners (so ε·m is one to two ulps of them),
//! L the longer of the two faces' longest edges, and s the shortest
//! distance between two nodes at distinct positions of any cell around a
//! corner of either face.
//! The cap is what makes a join safe: a node moves by less than an eighth
//! of the closest distinct node of its cell, so no join (and no weld) can
//! merge two distinct nodes of one cell.
//!
//! **Verdicts.** Over the eight correspondences that keep the quad's cyclic
//! order (a rotation, possibly mirrored), the one with the smallest largest
//! corner distance d decides: within the tolerance the faces coincide;
//! within round-off but above the cap they are left apart (a sliver: the
//! cell is thinner than the round-off); within [`NEAR_MISS`] of their
//! shortest edge they nearly coincide (reported); beyond, they are apart.

use super::SeamTolerance;
use crate::grid::CurvilinearGrid;
use glam::DVec3;
use std::collections::HashMap;

/// Faces whose corners are within this share of the shorter of their
/// shortest edges but not joined nearly coincide: a near miss, reported.
/// (Of the shortest edge: two neighbours on one boundary, sharing an edge,
/// are a whole face width apart, however elongated the faces.)
pub const NEAR_MISS: f64 = 0.1;

/// How far (a share of L) the hash looks: at least [`NEAR_MISS`] and at
/// least the largest tolerance the cap allows (cell_share · s ≤ L / 8).
const SEARCH: f64 = 0.125;

/// A face on the boundary of a block's index space.
pub(super) struct BoundaryFace {
    /// Global triangle IDs: [0] = triangle (q0, q1, q2), [1] = (q0, q2, q3).
    pub triangles: [u32; 2],
    /// Global ID of the face's cell.
    pub cell: u32,
    /// The block the cell belongs to (for reports).
    pub block: u32,
    /// Which grid of the detection the face is in.
    pub source: usize,
    /// Node indices of q0..q3 in that grid (q0–q2 is the diagonal).
    pub nodes: [usize; 4],
    /// The 8 nodes of the face's cell.
    pub cell_nodes: [usize; 8],
    pub corners: [DVec3; 4],
    pub centroid: DVec3,
    pub longest_edge: f64,
    /// Shortest edge of non-zero length.
    pub shortest_edge: f64,
    /// Shortest distance between two nodes at distinct positions of any
    /// cell that holds one of the face's corners ("around" them).
    pub cell_gap: f64,
    /// Largest coordinate magnitude of the corners.
    pub magnitude: f64,
    /// Machine epsilon of the grid's coordinates.
    pub epsilon: f64,
    /// Sum of both triangles' area vectors, outward.
    pub area_vector: DVec3,
}

impl BoundaryFace {
    /// The face of a cell through its triangles `(t0, t1)` (node triples),
    /// or `None` when it has zero area (collapsed to an edge or a point).
    /// `node_gap(n)`: the closest distinct nodes of the cells around node n.
    pub fn new(
        grid: &CurvilinearGrid,
        tris: ([usize; 3], [usize; 3]),
        cell_nodes: [usize; 8],
        mut node_gap: impl FnMut(usize) -> f64,
    ) -> Option<BoundaryFace> {
        let p = grid.positions();
        let nodes = quad_corners(tris.0, tris.1);
        let corners = nodes.map(|n| p[n]);
        let area_vector = tri_area(tris.0.map(|n| p[n])) + tri_area(tris.1.map(|n| p[n]));
        let edges: [f64; 4] = std::array::from_fn(|c| (corners[(c + 1) % 4] - corners[c]).length());
        let longest_edge = edges.iter().copied().fold(0.0, f64::max);
        let shortest_edge = edges
            .iter()
            .copied()
            .filter(|&e| e > 0.0)
            .fold(f64::INFINITY, f64::min);
        // Zero area, measured against the face's own size: a face
        // collapsed to an edge or a point has no interior to cross.
        if area_vector.length() <= 1e-12 * longest_edge * longest_edge {
            return None;
        }
        let cell_gap = nodes
            .iter()
            .map(|&n| node_gap(n))
            .fold(f64::INFINITY, f64::min);
        Some(BoundaryFace {
            triangles: [0, 0],
            cell: 0,
            block: 0,
            source: 0,
            nodes,
            cell_nodes,
            corners,
            centroid: corners.iter().sum::<DVec3>() / 4.0,
            longest_edge,
            shortest_edge,
            cell_gap,
            magnitude: corners
                .iter()
                .map(|c| c.abs().max_element())
                .fold(0.0, f64::max),
            epsilon: grid.coordinate_precision().epsilon(),
            area_vector,
        })
    }
}

/// For each corner of face a, the corner of face b at the same position.
pub(super) type CornerMap = [usize; 4];

/// How two faces relate.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(super) enum Verdict {
    /// Every corner agrees (largest corner distance d).
    Coincident {
        map: CornerMap,
        distance: f64,
    },
    /// Within round-off but closer than that to another node of a cell:
    /// left apart, since a join could merge two nodes of one cell.
    Sliver {
        distance: f64,
    },
    /// Within [`NEAR_MISS`] of the shortest edge: not joined, reported.
    NearMiss {
        distance: f64,
    },
    Apart,
}

/// The two bounds of the module doc's tolerance: (round-off, cap).
pub(super) fn tolerances(a: &BoundaryFace, b: &BoundaryFace, t: &SeamTolerance) -> (f64, f64) {
    let l = a.longest_edge.max(b.longest_edge);
    let roundoff =
        (t.ulps * a.epsilon.max(b.epsilon) * a.magnitude.max(b.magnitude)).max(t.relative * l);
    (roundoff, t.cell_share * a.cell_gap.min(b.cell_gap))
}

/// Faces of one grid that share a node: neighbours, never a near miss.
fn neighbours(a: &BoundaryFace, b: &BoundaryFace) -> bool {
    a.source == b.source && a.nodes.iter().any(|n| b.nodes.contains(n))
}

fn keeps_diagonal(m: &CornerMap) -> bool {
    m[0] == 0 || m[0] == 2
}

/// The eight correspondences that keep the cyclic order, each with its
/// largest corner distance.
fn corner_maps(a: &BoundaryFace, b: &BoundaryFace) -> [(CornerMap, f64); 8] {
    std::array::from_fn(|k| {
        let (start, step) = (k / 2, if k % 2 == 0 { 1 } else { 3 });
        let map: CornerMap = std::array::from_fn(|c| (start + step * c) % 4);
        let d = (0..4)
            .map(|c| (a.corners[c] - b.corners[map[c]]).length())
            .fold(0.0, f64::max);
        (map, d)
    })
}

/// The verdict on faces `a` and `b` (module doc; a near miss is measured
/// against the faces' shortest edge). Where two maps fit (a
/// face with one edge collapsed has two), the one that keeps the diagonal
/// is taken: both describe the same point set, and that one lets the
/// triangles pair.
pub(super) fn judge(a: &BoundaryFace, b: &BoundaryFace, t: &SeamTolerance) -> Verdict {
    let l = a.longest_edge.max(b.longest_edge);
    if (a.centroid - b.centroid).length() > SEARCH * l {
        return Verdict::Apart;
    }
    let maps = corner_maps(a, b);
    let (mut map, distance) = maps
        .iter()
        .copied()
        .fold((maps[0].0, f64::INFINITY), |best, m| {
            if m.1 < best.1 {
                m
            } else {
                best
            }
        });
    let (roundoff, cap) = tolerances(a, b, t);
    let join = roundoff.min(cap);
    if distance <= join {
        if !keeps_diagonal(&map) {
            if let Some(m) = maps.iter().find(|m| keeps_diagonal(&m.0) && m.1 <= join) {
                map = m.0;
            }
        }
        Verdict::Coincident { map, distance }
    } else if distance <= roundoff {
        Verdict::Sliver { distance }
    } else if distance <= NEAR_MISS * a.shortest_edge.min(b.shortest_edge) && !neighbours(a, b) {
        Verdict::NearMiss { distance }
    } else {
        Verdict::Apart
    }
}

/// Recovers q0..q3 from a face's two triangles (q0,q1,q2) and (q0,q2,q3), in
/// whatever winding `triangle_nodes` gave them: q0, q2 are the nodes both
/// share (the diagonal), q1 is the other node of the first triangle.
pub(super) fn quad_corners(first: [usize; 3], second: [usize; 3]) -> [usize; 4] {
    let shared: Vec<usize> = first
        .iter()
        .copied()
        .filter(|n| second.contains(n))
        .collect();
    let q1 = first.iter().copied().find(|n| !second.contains(n));
    let q3 = second.iter().copied().find(|n| !first.contains(n));
    match (shared.as_slice(), q1, q3) {
        (&[a, b], Some(q1), Some(q3)) => [a, q1, b, q3],
        // A face whose nodes repeat (collapsed in index space) cannot happen
        // in a structured grid: node indices of a face are always distinct.
        _ => unreachable!("a structured face has four distinct node indices"),
    }
}

fn tri_area(t: [DVec3; 3]) -> DVec3 {
    0.5 * (t[1] - t[0]).cross(t[2] - t[0])
}

/// Spatial hash of face centroids, one level per power of two of the
/// search radius (a share of the face's longest edge), so that tiny and
/// huge faces are hashed at their own scale.
pub(super) struct FaceHash {
    buckets: HashMap<(i32, [i64; 3]), Vec<usize>>,
}

impl FaceHash {
    fn level(face: &BoundaryFace) -> i32 {
        hash_level(SEARCH * face.longest_edge)
    }
    fn key(p: DVec3, size: f64) -> [i64; 3] {
        hash_key(p, size)
    }
    pub fn build(faces: &[BoundaryFace]) -> Self {
        let mut buckets: HashMap<(i32, [i64; 3]), Vec<usize>> = HashMap::new();
        for (i, f) in faces.iter().enumerate() {
            let level = Self::level(f);
            buckets
                .entry((level, Self::key(f.centroid, 2f64.powi(level))))
                .or_default()
                .push(i);
        }
        FaceHash { buckets }
    }
    /// Faces whose centroid may lie within the search radius of `face`'s
    /// (of either face's, the larger). A face within that radius has a
    /// longest edge within ±25 % of this one's, so its level differs by at
    /// most one; at each of those levels the buckets covering the larger
    /// radius around the centroid are visited (3 to 5 per axis).
    pub fn candidates<'a>(&'a self, face: &BoundaryFace) -> impl Iterator<Item = usize> + 'a {
        let level = Self::level(face);
        let centroid = face.centroid;
        let own = SEARCH * face.longest_edge;
        (level - 1..=level + 1).flat_map(move |l| {
            let size = 2f64.powi(l);
            let reach = own.max(size);
            let lo = Self::key(centroid - DVec3::splat(reach), size);
            let hi = Self::key(centroid + DVec3::splat(reach), size);
            (lo[2]..=hi[2]).flat_map(move |z| {
                (lo[1]..=hi[1]).flat_map(move |y| {
                    (lo[0]..=hi[0]).flat_map(move |x| {
                        self.buckets
                            .get(&(l, [x, y, z]))
                            .into_iter()
                            .flatten()
                            .copied()
                    })
                })
            })
        })
    }
}

/// Shortest distance between two of `points` at distinct positions (∞
/// when all coincide): the closest distinct nodes of a cell.
pub fn closest_distinct(points: &[DVec3]) -> f64 {
    let mut gap = f64::INFINITY;
    for (x, a) in points.iter().enumerate() {
        for b in &points[x + 1..] {
            let d = (*a - *b).length();
            if d > 0.0 {
                gap = gap.min(d);
            }
        }
    }
    gap
}

/// The hash level of an extent: the power of two at or above it.
pub(crate) fn hash_level(extent: f64) -> i32 {
    extent.max(f64::MIN_POSITIVE).log2().ceil() as i32
}

/// The bucket of point `p` in a grid of buckets of side `size`.
pub(crate) fn hash_key(p: DVec3, size: f64) -> [i64; 3] {
    [
        (p.x / size).floor() as i64,
        (p.y / size).floor() as i64,
        (p.z / size).floor() as i64,
    ]
}

/// The closest distinct nodes of each cell and around each node, computed
/// once per cell and node that a boundary face asks for.
pub(super) struct Gaps<'a> {
    grid: &'a CurvilinearGrid,
    mesh: &'a crate::preprocess::PeelingMesh,
    cells: HashMap<u32, f64>,
    nodes: HashMap<usize, f64>,
}

impl<'a> Gaps<'a> {
    pub fn new(grid: &'a CurvilinearGrid, mesh: &'a crate::preprocess::PeelingMesh) -> Self {
        Gaps {
            grid,
            mesh,
            cells: HashMap::new(),
            nodes: HashMap::new(),
        }
    }

    /// Shortest distance between two nodes of `cell` at distinct positions
    /// (∞ for a cell collapsed to a point).
    fn cell(&mut self, cell: u32) -> f64 {
        let (grid, mesh) = (self.grid, self.mesh);
        *self.cells.entry(cell).or_insert_with(|| {
            closest_distinct(&mesh.cell_nodes(cell).map(|n| grid.positions()[n]))
        })
    }

    /// The smallest [`Gaps::cell`] of the (non-void) cells holding `node`.
    pub fn node(&mut self, node: usize) -> f64 {
        if let Some(&g) = self.nodes.get(&node) {
            return g;
        }
        let nd = self.grid.node_dims();
        let cd = self.mesh.lattice.cells;
        let at = [node % nd[0], (node / nd[0]) % nd[1], node / (nd[0] * nd[1])];
        let mut gap = f64::INFINITY;
        for n in 0..8 {
            let d = [n & 1, (n >> 1) & 1, n >> 2];
            let c: Option<Vec<usize>> = (0..3)
                .map(|a| at[a].checked_sub(d[a]).filter(|&c| c < cd[a]))
                .collect();
            let Some(c) = c else { continue };
            let cell = self.mesh.lattice.cell_id(c[0], c[1], c[2]);
            if !self.mesh.is_void_cell(cell) {
                gap = gap.min(self.cell(cell));
            }
        }
        self.nodes.insert(node, gap);
        gap
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn quad_corners_recovers_diagonal_and_sides() {
        assert_eq!(quad_corners([0, 1, 2], [0, 2, 3]), [0, 1, 2, 3]);
        // Flipped winding (negative faces, left-handed cells).
        assert_eq!(quad_corners([0, 2, 1], [0, 3, 2]), [0, 1, 2, 3]);
    }

    /// A unit-sized boundary face with these corners (longest edge 1; its
    /// cell's closest distinct nodes 1 apart; float64; normal +z).
    pub(crate) fn face(c: [DVec3; 4]) -> BoundaryFace {
        // Each face its own grid: never neighbours by their node indices.
        static SOURCE: std::sync::atomic::AtomicUsize = std::sync::atomic::AtomicUsize::new(0);
        BoundaryFace {
            triangles: [0, 1],
            cell: 0,
            block: 0,
            source: SOURCE.fetch_add(1, std::sync::atomic::Ordering::Relaxed),
            nodes: [0, 1, 2, 3],
            cell_nodes: [0; 8],
            corners: c,
            centroid: c.iter().sum::<DVec3>() / 4.0,
            longest_edge: 1.0,
            shortest_edge: 1.0,
            cell_gap: 1.0,
            magnitude: c.iter().map(|p| p.abs().max_element()).fold(0.0, f64::max),
            epsilon: f64::EPSILON,
            area_vector: DVec3::Z,
        }
    }

    fn square() -> [DVec3; 4] {
        [DVec3::ZERO, DVec3::X, DVec3::new(1.0, 1.0, 0.0), DVec3::Y]
    }

    #[test]
    fn a_non_cyclic_correspondence_is_not_a_match() {
        let sq = square();
        let a = face(sq);
        // Same four points listed as a "bow tie": not the same quadrilateral.
        let b = face([sq[0], sq[2], sq[1], sq[3]]);
        let t = SeamTolerance::default();
        assert!(!matches!(judge(&a, &b, &t), Verdict::Coincident { .. }));
        let rotated = face([sq[2], sq[3], sq[0], sq[1]]);
        assert_eq!(
            judge(&a, &rotated, &t),
            Verdict::Coincident {
                map: [2, 3, 0, 1],
                distance: 0.0
            }
        );
    }

    #[test]
    fn a_face_with_a_collapsed_edge_still_matches() {
        // A triangle-shaped quad: corners 0 and 1 at one place, area 1/2.
        let tri = [
            DVec3::ZERO,
            DVec3::ZERO,
            DVec3::new(1.0, 1.0, 0.0),
            DVec3::Y,
        ];
        let a = face(tri);
        // The same face from the other side, listed in reverse order.
        let b = face([tri[0], tri[3], tri[2], tri[1]]);
        let Verdict::Coincident { map, .. } = judge(&a, &b, &SeamTolerance::default()) else {
            panic!("the same point set");
        };
        for c in 0..4 {
            assert_eq!(a.corners[c], b.corners[map[c]], "corner {c} → {map:?}");
        }
        assert!(keeps_diagonal(&map), "the diagonal is kept: {map:?}");
    }

    /// The three bounds: the share of the edge (1e-4 of a unit face), the
    /// round-off of float32 coordinates, and the cap by the cell's gap.
    #[test]
    fn tolerance_is_roundoff_or_edge_share_capped_by_the_cell() {
        let t = SeamTolerance::default();
        let a = face(square());
        let shifted = |d: f64| face(square().map(|p| p + DVec3::new(d, 0.0, 0.0)));
        assert!(matches!(
            judge(&a, &shifted(0.9e-4), &t),
            Verdict::Coincident { .. }
        ));
        assert!(matches!(
            judge(&a, &shifted(1.1e-4), &t),
            Verdict::NearMiss { .. }
        ));
        assert_eq!(judge(&a, &shifted(0.2), &t), Verdict::Apart);
        // At coordinates near 180 in float32 one ulp is 1.5e-5: seven ulps
        // (the passage mesh's worst, 1.1e-4) agree; 30 do not.
        let far = |ulps: f64, eps: f64| {
            let at = DVec3::splat(180.0);
            let mut f = face(square().map(|p| p + at + DVec3::new(ulps * 1.53e-5, 0.0, 0.0)));
            f.epsilon = eps;
            f
        };
        let mut base = face(square().map(|p| p + DVec3::splat(180.0)));
        base.epsilon = f32::EPSILON as f64;
        let f32e = f32::EPSILON as f64;
        assert!(matches!(
            judge(&base, &far(7.0, f32e), &t),
            Verdict::Coincident { .. }
        ));
        assert!(matches!(
            judge(&base, &far(30.0, f32e), &t),
            Verdict::NearMiss { .. }
        ));
        // A cell half a thousandth of the face thick: the cap (1/8 of that,
        // 6.3e-5) leaves 7 ulps' copies apart as a sliver, not joined.
        let mut thin = far(7.0, f32e);
        thin.cell_gap = 5e-4;
        assert!(matches!(judge(&base, &thin, &t), Verdict::Sliver { .. }));
    }
}
