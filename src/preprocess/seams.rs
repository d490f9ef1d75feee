//! Coincident boundary faces: periodic seams and multi-block interfaces.
//!
//! §3.1 finds a cell's neighbour by index arithmetic alone, so a face on the
//! boundary of the *index* space is taken to be on the outer hull. Real grids
//! close on themselves: LOX Post's plane j = 75 is its plane j = 0 (an O-grid
//! around the post), and multi-block grids share whole faces between blocks.
//! Such faces are interior. Rendered as hull faces they would make every ray
//! end (or re-enter) at the seam; connected here, a ray crosses the seam like
//! any other shared face: `PeelingMesh::neighbor_triangle(t)` returns the
//! triangle on the other side.
//!
//! **Matching.** Two boundary faces coincide when each corner of one lies
//! within `tolerance.relative × L` of a corner of the other, L being the
//! longer of the two faces' longest edges (a tolerance relative to the *local*
//! cell size, so that grids graded over six orders of magnitude match their
//! tiny and their huge faces alike). Candidates come from a spatial hash of
//! face centroids whose bucket size follows each face's own tolerance (one
//! hash level per power of two), so detection is O(boundary faces).
//!
//! **Diagonals.** Every face is split along its q0–q2 diagonal *in its own
//! index coordinates* (see `preprocess`). Two sides of a seam may therefore be
//! split along different diagonals of the same quadrilateral (when the index
//! directions of the two sides are rotated or mirrored against each other).
//! Then no triangle of one side has the same three node positions as a
//! triangle of the other, and a triangle pairing would be a lie: such faces
//! are recorded as *mismatched* and connected per face only
//! (`SeamTable::partner_cell`); `partner` answers `None` for them. LOX Post's
//! seam keeps the same index directions on both sides, so its diagonals agree
//! everywhere (tests/seams.rs checks it).
//!
//! **Not paired** (and counted in `SeamReport`): faces of zero area (a face
//! collapsed to an edge or a point, e.g. an O-grid's axis: many such faces
//! "coincide" but no ray can cross them); faces that coincide with a face
//! whose cell lies on the *same* side (overlapping cells, not a seam); faces
//! that coincide with more than one other face (ambiguous).
//!
//! **Multi-block.** The renderer takes a multi-block grid as one lattice
//! whose blocks are separated by void cells (`grid::multiblock`); a block's
//! faces toward void cells are boundary faces here like those on the
//! lattice's boundary, so `detect` connects the faces two blocks share.
//! `SeamTable::detect_blocks` also takes separate grids, each with the
//! global number of its first cell; triangle IDs in the table are then
//! global (12·(first_cell + local cell) + rel).
//!
//! **Seams off** ([`SeamMode::Off`]). The paper says nothing about seams: its
//! §3.1 hull is the boundary of the index space, so a 2004 implementation
//! most likely rendered a periodic seam as two hull faces, where a ray
//! leaves the grid and, with §3.2's one re-entry, comes back in. With the
//! seams off the faces a block shares *with itself* stay hull faces (kept
//! aside in `PeelingMesh::open_seams`, so that the rays ending there can be
//! counted); faces shared by two different blocks stay joined (a multi-block
//! grid is one grid, not several). A model choice, not a repair.

use crate::grid::CurvilinearGrid;
use glam::DVec3;
use std::collections::HashMap;

use super::{PeelingMesh, TRIANGLES_PER_CELL};

/// Whether a block's coincident boundary faces (a periodic seam) are
/// joined (`On`, the default: right for the data) or left as hull faces
/// (`Off`, the paper's index-space hull). Interfaces between two blocks are
/// joined either way.
#[derive(
    Clone, Copy, Debug, Default, PartialEq, Eq, Hash, serde::Serialize, serde::Deserialize,
)]
#[serde(rename_all = "snake_case")]
pub enum SeamMode {
    #[default]
    On,
    Off,
}

impl SeamMode {
    pub const ALL: [SeamMode; 2] = [SeamMode::On, SeamMode::Off];

    /// Parses `on` / `off` for `flag`.
    pub fn parse(text: &str, flag: &str) -> crate::error::Result<SeamMode> {
        match text.trim() {
            "on" => Ok(SeamMode::On),
            "off" => Ok(SeamMode::Off),
            _ => Err(crate::error::Error::argument(
                flag,
                "on (a block's coincident boundary faces joined) or off (left as hull faces)",
                text,
            )),
        }
    }

    /// "on" / "off".
    pub fn label(self) -> &'static str {
        match self {
            SeamMode::On => "on",
            SeamMode::Off => "off",
        }
    }
}

impl std::fmt::Display for SeamMode {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.label())
    }
}

/// How close two corners must be to count as the same node.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SeamTolerance {
    /// Fraction of the faces' longest edge. The default 1e-6 is far below any
    /// real cell's size (nothing distinct is merged) and far above f64
    /// rounding of coordinates computed the same way on both sides of a seam
    /// (1e-16 relative); LOX Post's two seam planes are bit-identical.
    pub relative: f64,
}

impl Default for SeamTolerance {
    fn default() -> Self {
        SeamTolerance { relative: 1e-6 }
    }
}

/// What detection found, face by face (a face = two triangles).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct SeamReport {
    /// Faces on the boundary of the index space, over all blocks.
    pub boundary_faces: usize,
    /// Boundary faces of zero area (collapsed to an edge or a point): skipped.
    pub degenerate_faces: usize,
    /// Pairs of faces connected with matching diagonals: 2 triangle pairs each.
    pub matched_face_pairs: usize,
    /// Pairs of faces that coincide but are split along different diagonals:
    /// connected cell to cell only.
    pub mismatched_diagonal_pairs: usize,
    /// Pairs that coincide with both cells on the same side (overlap): skipped.
    pub same_side_pairs: usize,
    /// Faces that coincide with more than one other face: skipped.
    pub ambiguous_faces: usize,
    /// Coincident face pairs of one block left unjoined ([`SeamMode::Off`]):
    /// not counted in the two pair counts above.
    pub open_face_pairs: usize,
}

impl SeamReport {
    /// Triangle pairs in the table (each connects two triangles).
    pub fn triangle_pairs(&self) -> usize {
        2 * self.matched_face_pairs
    }
}

/// One block for multi-block detection.
#[derive(Clone, Copy)]
pub struct SeamBlock<'a> {
    pub grid: &'a CurvilinearGrid,
    pub mesh: &'a PeelingMesh,
    /// Global ID of this block's cell 0; its triangle IDs start at 12× this.
    pub first_cell: u32,
}

#[derive(Clone, Debug, Default)]
pub struct SeamTable {
    /// Triangle → the triangle with the same three node positions on the
    /// other side of a seam (both directions stored).
    partner: HashMap<u32, u32>,
    /// Triangle → cell on the other side, for faces whose two sides use
    /// different diagonals (no exact triangle partner exists).
    mismatched: HashMap<u32, u32>,
    report: SeamReport,
}

impl SeamTable {
    /// The triangle on the other side of a seam, with the same three node
    /// positions (wound the other way, as seen from its own cell).
    pub fn partner(&self, triangle: u32) -> Option<u32> {
        if self.partner.is_empty() {
            return None;
        }
        self.partner.get(&triangle).copied()
    }
    /// The cell on the other side of a seam, whether or not the diagonals of
    /// the two sides agree.
    pub fn partner_cell(&self, triangle: u32) -> Option<u32> {
        self.partner(triangle)
            .map(|t| t / TRIANGLES_PER_CELL)
            .or_else(|| self.mismatched.get(&triangle).copied())
    }
    /// Number of triangles with an exact partner (twice the pairs).
    pub fn len(&self) -> usize {
        self.partner.len()
    }
    pub fn is_empty(&self) -> bool {
        self.partner.is_empty() && self.mismatched.is_empty()
    }
    pub fn report(&self) -> SeamReport {
        self.report
    }
    pub fn insert_pair(&mut self, a: u32, b: u32) {
        self.partner.insert(a, b);
        self.partner.insert(b, a);
    }
    /// Every (a, b) triangle pair with a < b, sorted (for tests and reports).
    pub fn pairs(&self) -> Vec<(u32, u32)> {
        let mut v: Vec<_> = self
            .partner
            .iter()
            .filter(|(a, b)| a < b)
            .map(|(&a, &b)| (a, b))
            .collect();
        v.sort_unstable();
        v
    }

    /// Moves the pairs whose two cells `same_block` puts in one block out of
    /// this table into the returned one ([`SeamMode::Off`]): those faces are
    /// hull faces again; this table keeps the interfaces between blocks.
    pub fn split_off_open(&mut self, same_block: impl Fn(u32, u32) -> bool) -> SeamTable {
        let cell = |t: u32| t / TRIANGLES_PER_CELL;
        let mut open = SeamTable::default();
        let moved: Vec<(u32, u32)> = self
            .partner
            .iter()
            .filter(|(&a, &b)| same_block(cell(a), cell(b)))
            .map(|(&a, &b)| (a, b))
            .collect();
        for (a, b) in &moved {
            self.partner.remove(a);
            open.partner.insert(*a, *b);
        }
        let moved_mismatched: Vec<(u32, u32)> = self
            .mismatched
            .iter()
            .filter(|(&t, &c)| same_block(cell(t), c))
            .map(|(&t, &c)| (t, c))
            .collect();
        for (t, c) in &moved_mismatched {
            self.mismatched.remove(t);
            open.mismatched.insert(*t, *c);
        }
        // Per face pair: 4 directed triangle entries either way.
        let (matched, mismatched) = (moved.len() / 4, moved_mismatched.len() / 4);
        self.report.matched_face_pairs -= matched;
        self.report.mismatched_diagonal_pairs -= mismatched;
        self.report.open_face_pairs += matched + mismatched;
        open.report = SeamReport {
            matched_face_pairs: matched,
            mismatched_diagonal_pairs: mismatched,
            ..SeamReport::default()
        };
        open
    }

    /// Finds the boundary faces of one grid that coincide with another of its
    /// boundary faces (periodic seams), with the default tolerance.
    pub fn detect(grid: &CurvilinearGrid, mesh: &PeelingMesh) -> SeamTable {
        Self::detect_with(grid, mesh, SeamTolerance::default())
    }

    pub fn detect_with(
        grid: &CurvilinearGrid,
        mesh: &PeelingMesh,
        tolerance: SeamTolerance,
    ) -> SeamTable {
        Self::detect_blocks(
            &[SeamBlock {
                grid,
                mesh,
                first_cell: 0,
            }],
            tolerance,
        )
    }

    /// Seams within and between several blocks; triangle IDs are global.
    pub fn detect_blocks(blocks: &[SeamBlock<'_>], tolerance: SeamTolerance) -> SeamTable {
        let mut report = SeamReport::default();
        let mut faces = Vec::new();
        for block in blocks {
            collect_boundary_faces(block, &mut faces, &mut report);
        }
        let hash = FaceHash::build(&faces, tolerance.relative);
        let mut table = SeamTable::default();
        let mut done = vec![false; faces.len()];
        for a in 0..faces.len() {
            if done[a] {
                continue;
            }
            let matches: Vec<(usize, CornerMap)> = hash
                .candidates(&faces[a], tolerance.relative)
                .filter(|&b| b != a)
                .filter_map(|b| {
                    corner_map(&faces[a], &faces[b], tolerance.relative).map(|m| (b, m))
                })
                .collect();
            match matches.as_slice() {
                [] => {}
                // The one match is already paired: three faces coincide.
                [(b, _)] if done[*b] => {
                    report.ambiguous_faces += 1;
                    done[a] = true;
                }
                [(b, map)] => {
                    let b = *b;
                    done[a] = true;
                    done[b] = true;
                    table.connect(&faces[a], &faces[b], map, &mut report);
                }
                _ => {
                    report.ambiguous_faces += 1;
                    done[a] = true;
                }
            }
        }
        table.report = report;
        table
    }

    /// Records one coincident face pair (`map[c]` = corner of `b` at corner
    /// `c` of `a`).
    fn connect(
        &mut self,
        a: &BoundaryFace,
        b: &BoundaryFace,
        map: &CornerMap,
        report: &mut SeamReport,
    ) {
        // Both cells on the same side: the faces' outward normals agree.
        if a.area_vector.dot(b.area_vector) > 0.0 {
            report.same_side_pairs += 1;
            return;
        }
        // Corners 0 and 2 are each face's diagonal (q0–q2).
        let diagonal_agrees = map[0] == 0 || map[0] == 2;
        if !diagonal_agrees {
            report.mismatched_diagonal_pairs += 1;
            for t in a.triangles {
                self.mismatched.insert(t, b.cell);
            }
            for t in b.triangles {
                self.mismatched.insert(t, a.cell);
            }
            return;
        }
        // Triangle 0 of a face holds corner 1, triangle 1 holds corner 3: a's
        // triangle holding corner 1 pairs with b's triangle holding map[1].
        let b_tri_of = |corner: usize| b.triangles[usize::from(corner == 3)];
        self.insert_pair(a.triangles[0], b_tri_of(map[1]));
        self.insert_pair(a.triangles[1], b_tri_of(map[3]));
        report.matched_face_pairs += 1;
    }
}

/// A face on the boundary of a block's index space.
struct BoundaryFace {
    /// Global triangle IDs: [0] = triangle (q0, q1, q2), [1] = (q0, q2, q3).
    triangles: [u32; 2],
    /// Global ID of the face's cell.
    cell: u32,
    /// Corner positions q0..q3 (q0–q2 is the diagonal).
    corners: [DVec3; 4],
    centroid: DVec3,
    longest_edge: f64,
    /// Sum of both triangles' area vectors, outward.
    area_vector: DVec3,
}

/// For each corner of face a, the corner of face b at the same position.
type CornerMap = [usize; 4];

fn collect_boundary_faces(
    block: &SeamBlock<'_>,
    out: &mut Vec<BoundaryFace>,
    report: &mut SeamReport,
) {
    let mesh = block.mesh;
    let p = block.grid.positions();
    let base = block.first_cell * TRIANGLES_PER_CELL;
    for cell in 0..mesh.cell_count() as u32 {
        // A multi-block grid laid out as one lattice (`grid::multiblock`):
        // the faces of its blocks toward void cells are boundary faces too.
        let candidate = if mesh.has_void_cells() {
            !mesh.is_void_cell(cell)
        } else {
            mesh.lattice.is_outer_cell(cell)
        };
        if !candidate {
            continue;
        }
        for face in 0..6u32 {
            let (t0, t1) = (cell * 12 + 2 * face, cell * 12 + 2 * face + 1);
            if !mesh.is_block_boundary_face(cell, 2 * face) {
                continue;
            }
            report.boundary_faces += 1;
            let (n0, n1) = (mesh.triangle_nodes(t0), mesh.triangle_nodes(t1));
            let corners = quad_corners(n0, n1).map(|n| p[n]);
            let area_vector = tri_area(n0.map(|n| p[n])) + tri_area(n1.map(|n| p[n]));
            let longest_edge = (0..4)
                .map(|c| (corners[(c + 1) % 4] - corners[c]).length())
                .fold(0.0, f64::max);
            // Zero area, measured against the face's own size: a face
            // collapsed to an edge or a point has no interior to cross.
            if area_vector.length() <= 1e-12 * longest_edge * longest_edge {
                report.degenerate_faces += 1;
                continue;
            }
            out.push(BoundaryFace {
                triangles: [base + t0, base + t1],
                cell: block.first_cell + cell,
                corners,
                centroid: corners.iter().sum::<DVec3>() / 4.0,
                longest_edge,
                area_vector,
            });
        }
    }
}

/// Recovers q0..q3 from a face's two triangles (q0,q1,q2) and (q0,q2,q3), in
/// whatever winding `triangle_nodes` gave them: q0, q2 are the nodes both
/// share (the diagonal), q1 is the other node of the first triangle.
fn quad_corners(first: [usize; 3], second: [usize; 3]) -> [usize; 4] {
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

/// The tolerance two faces are matched with.
fn match_tolerance(a: &BoundaryFace, b: &BoundaryFace, relative: f64) -> f64 {
    relative * a.longest_edge.max(b.longest_edge)
}

/// Corner correspondence when every corner of `a` lies within the tolerance
/// of a corner of `b` under one of the eight maps that keep the quad's
/// cyclic order (a rotation, possibly reversed), as two coincident faces'
/// must. A face with one edge collapsed (two corners at one place, as Blunt
/// Fin has where its cells narrow to an edge, yet not of zero area) still
/// has such a map; where two maps fit, the one that keeps the diagonal is
/// taken, since both describe the same point set.
fn corner_map(a: &BoundaryFace, b: &BoundaryFace, relative: f64) -> Option<CornerMap> {
    let tol = match_tolerance(a, b, relative);
    if (a.centroid - b.centroid).length() > tol {
        return None;
    }
    let near = |c: usize, d: usize| (a.corners[c] - b.corners[d]).length() <= tol;
    let mut fitting = (0..4)
        .flat_map(|start| [1, 3].map(|step| (start, step)))
        .filter_map(|(start, step)| {
            let map: CornerMap = std::array::from_fn(|c| (start + step * c) % 4);
            (0..4).all(|c| near(c, map[c])).then_some(map)
        });
    let first = fitting.next()?;
    let keeps_diagonal = |m: &CornerMap| m[0] == 0 || m[0] == 2;
    if keeps_diagonal(&first) {
        return Some(first);
    }
    Some(fitting.find(keeps_diagonal).unwrap_or(first))
}

/// Spatial hash of face centroids, one level per power of two of the
/// tolerance, so that tiny and huge faces are hashed at their own scale.
struct FaceHash {
    buckets: HashMap<(i32, [i64; 3]), Vec<usize>>,
}

impl FaceHash {
    fn level(face: &BoundaryFace, relative: f64) -> i32 {
        let tol = (relative * face.longest_edge).max(f64::MIN_POSITIVE);
        tol.log2().ceil() as i32
    }
    fn key(p: DVec3, level: i32) -> [i64; 3] {
        let s = 2f64.powi(level);
        [
            (p.x / s).floor() as i64,
            (p.y / s).floor() as i64,
            (p.z / s).floor() as i64,
        ]
    }
    fn build(faces: &[BoundaryFace], relative: f64) -> Self {
        let mut buckets: HashMap<(i32, [i64; 3]), Vec<usize>> = HashMap::new();
        for (i, f) in faces.iter().enumerate() {
            let level = Self::level(f, relative);
            buckets
                .entry((level, Self::key(f.centroid, level)))
                .or_default()
                .push(i);
        }
        FaceHash { buckets }
    }
    /// Faces whose centroid may lie within the match tolerance of `face`'s:
    /// a partner's longest edge equals this face's within 2·tolerance, so
    /// its level differs by at most one; at each of the three levels the
    /// bucket size (≥ both tolerances at the larger level) means the 27
    /// surrounding buckets cover the match distance.
    fn candidates<'a>(
        &'a self,
        face: &BoundaryFace,
        relative: f64,
    ) -> impl Iterator<Item = usize> + 'a {
        let level = Self::level(face, relative);
        let centroid = face.centroid;
        (level - 1..=level + 1).flat_map(move |l| {
            let k = Self::key(centroid, l);
            (0..27).flat_map(move |n| {
                let d = [n % 3 - 1, (n / 3) % 3 - 1, n / 9 - 1];
                self.buckets
                    .get(&(l, [k[0] + d[0], k[1] + d[1], k[2] + d[2]]))
                    .into_iter()
                    .flatten()
                    .copied()
            })
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::grid::synthetic;

    #[test]
    fn quad_corners_recovers_diagonal_and_sides() {
        assert_eq!(quad_corners([0, 1, 2], [0, 2, 3]), [0, 1, 2, 3]);
        // Flipped winding (negative faces, left-handed cells).
        assert_eq!(quad_corners([0, 2, 1], [0, 3, 2]), [0, 1, 2, 3]);
    }

    #[test]
    fn open_box_has_no_seams() {
        let g = synthetic::warped(3, 4, 2, 0.1);
        let m = PeelingMesh::new(&g);
        let t = SeamTable::detect(&g, &m);
        assert!(t.is_empty());
        let r = t.report();
        assert_eq!(r.boundary_faces, 2 * (3 * 4 + 4 * 2 + 2 * 3));
        assert_eq!(r.degenerate_faces, 0);
    }

    /// A unit-sized boundary face with these corners (longest edge 1, the
    /// scale of the matching tolerance; normal +z).
    fn face(c: [DVec3; 4]) -> BoundaryFace {
        BoundaryFace {
            triangles: [0, 1],
            cell: 0,
            corners: c,
            centroid: c.iter().sum::<DVec3>() / 4.0,
            longest_edge: 1.0,
            area_vector: DVec3::Z,
        }
    }

    #[test]
    fn corner_map_rejects_a_non_cyclic_correspondence() {
        let sq = [DVec3::ZERO, DVec3::X, DVec3::new(1.0, 1.0, 0.0), DVec3::Y];
        let a = face(sq);
        // Same four points listed as a "bow tie": not the same quadrilateral.
        let b = face([sq[0], sq[2], sq[1], sq[3]]);
        assert_eq!(corner_map(&a, &b, 1e-6), None);
        let rotated = face([sq[2], sq[3], sq[0], sq[1]]);
        assert_eq!(corner_map(&a, &rotated, 1e-6), Some([2, 3, 0, 1]));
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
        let map = corner_map(&a, &b, 1e-6).expect("the same point set");
        for c in 0..4 {
            assert_eq!(a.corners[c], b.corners[map[c]], "corner {c} → {map:?}");
        }
        assert!(map[0] == 0 || map[0] == 2, "the diagonal is kept: {map:?}");
    }
}
