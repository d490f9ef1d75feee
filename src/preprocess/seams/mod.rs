//! Coincident boundary faces: periodic seams, C-grid cuts and multi-block
//! interfaces.
//!
//! §3.1 finds a cell's neighbour by index arithmetic alone, so a face on the
//! boundary of the *index* space is taken to be on the outer hull. Real grids
//! close on themselves: LOX Post's plane j = 75 is its plane j = 0 (an O-grid
//! around the post), a C-grid's wake cut folds its face j = 0 onto itself
//! (index i mirrored), and multi-block grids share faces between blocks
//! (of any extent: a block on part of another's face, blocks meeting along
//! an edge, index directions rotated or mirrored, left- and right-handed
//! blocks mixed). Such faces are interior. Rendered as hull faces they would
//! make every ray end (or re-enter) at the seam; connected here, a ray
//! crosses the seam like any other shared face, once:
//! `PeelingMesh::neighbor_cell(t)` gives the cell on the other side, to the
//! GL loop and to the exact reference alike.
//!
//! **Matching** ([`matcher`]). Two boundary faces coincide when, under one
//! correspondence of their corners that keeps the quad's cyclic order, every
//! corner of one agrees with its corner of the other within the round-off
//! of separately written blocks: a few ulps of the coordinates' own
//! precision, or a small share of the local edge, whichever is larger, but
//! never more than an eighth of the closest distinct nodes of either cell
//! (so no join can merge two nodes of one cell). Candidates come from a
//! spatial hash of face centroids at each face's own scale, so detection is
//! O(boundary faces). A join whose welds would chain two distinct nodes of
//! one cell together (through several faces) is left apart.
//!
//! **Welding** ([`weld`]). Joined corners that are not bit-equal are moved
//! onto one position before anything is drawn, so the two sides of a join
//! are the same triangles for the GL and the reference: no crack between a
//! join and the hull faces beside it, and the ray that leaves one cell
//! through a joined face is in the other cell there.
//!
//! **Diagonals.** Every face is split along its q0–q2 diagonal *in its own
//! index coordinates* (see `preprocess`). Two sides of a seam may therefore be
//! split along different diagonals of the same quadrilateral (when the index
//! directions of the two sides are rotated or mirrored against each other,
//! as at a C-grid's cut). Then no triangle of one side has the same three
//! node positions as a triangle of the other, and a triangle pairing would be
//! a lie: such faces are joined *per face only* (`SeamTable::partner_cell`);
//! `partner` answers `None` for them, and both renderers step by the cell.
//! LOX Post's seam keeps the same index directions on both sides, so its
//! diagonals agree everywhere (tests/seams.rs checks it).
//!
//! **Left apart** (and counted in `SeamReport`): faces of zero area (a face
//! collapsed to an edge or a point, e.g. an O-grid's axis: many such faces
//! "coincide" but no ray can cross them); faces that coincide with a face
//! whose cell lies on the *same* side (overlapping cells, not a seam); faces
//! that coincide with more than one other face (ambiguous); slivers (within
//! round-off, but the cell is thinner than that); joins that would merge two
//! nodes of one cell. Faces that *nearly* coincide (within a tenth of the
//! local edge) are near misses, kept with their distance and blocks.
//!
//! **Multi-block.** The renderer takes a multi-block grid as one lattice
//! whose blocks are separated by void cells (`grid::multiblock`); a block's
//! faces toward void cells (blanked cells of an iblank too) are boundary
//! faces here like those on the lattice's boundary, so `detect` connects
//! the faces two blocks share. `SeamTable::detect_blocks` also takes
//! separate grids, each with the global number of its first cell; triangle
//! IDs in the table are then global (12·(first_cell + local cell) + rel).
//!
//! **Seams off** ([`SeamMode::Off`]). The paper says nothing about seams: its
//! §3.1 hull is the boundary of the index space, so a 2004 implementation
//! most likely rendered a periodic seam as two hull faces, where a ray
//! leaves the grid and, with §3.2's one re-entry, comes back in. With the
//! seams off the faces a block shares *with itself* stay hull faces (kept
//! aside in `PeelingMesh::open_seams`, so that the rays ending there can be
//! counted); faces shared by two different blocks stay joined (a multi-block
//! grid is one grid, not several). A model choice, not a repair.

pub mod matcher;
pub mod weld;

pub use weld::weld;

use crate::grid::CurvilinearGrid;
use matcher::{BoundaryFace, CornerMap, FaceHash, Verdict};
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
            _ => Err(crate::error::Error::setting(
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

/// How close two copies of a node must be to count as one ([`matcher`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SeamTolerance {
    /// Round-off of the coordinates: this many times their precision's
    /// machine epsilon times their magnitude (8 · ε · m: 8 to 16 ulps).
    /// Blocks written separately in float32 differ by a few ulps (7 at
    /// coordinates near 180 in the passage mesh that asked for this).
    pub ulps: f64,
    /// A share of the local edge (the faces' longest), for coordinates
    /// computed on two sides in different ways: 1e-4, far below any real
    /// cell's size and far above f64 rounding (LOX Post's seam planes are
    /// bit-identical; an O-grid closed by cos/sin of 2π is 1e-16 off).
    pub relative: f64,
    /// Cap: this share of the shortest distance between two distinct nodes
    /// of either cell (1/8), so that no join can merge two of them.
    pub cell_share: f64,
}

impl Default for SeamTolerance {
    fn default() -> Self {
        SeamTolerance {
            ulps: 8.0,
            relative: 1e-4,
            cell_share: 0.125,
        }
    }
}

/// What detection found, face by face (a face = two triangles).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Serialize)]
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
    /// Joined pairs (of the two above) whose corners are not bit-equal: the
    /// corners are welded ([`weld`]).
    pub inexact_pairs: usize,
    /// Pairs that coincide with both cells on the same side (overlap): skipped.
    pub same_side_pairs: usize,
    /// Faces that coincide with more than one other face: skipped.
    pub ambiguous_faces: usize,
    /// Pairs within round-off of each other whose cells are thinner than
    /// the round-off (slivers): left apart.
    pub sliver_pairs: usize,
    /// Pairs left apart because, through the other joins, they would weld
    /// two distinct nodes of one cell together.
    pub merging_pairs: usize,
    /// Pairs that nearly coincide (within a tenth of the local edge) but are
    /// not joined: [`SeamTable::near_misses`].
    pub near_miss_pairs: usize,
    /// Coincident face pairs of one block left unjoined ([`SeamMode::Off`]):
    /// not counted in the two pair counts above.
    pub open_face_pairs: usize,
}

impl SeamReport {
    /// Triangle pairs in the table (each connects two triangles).
    pub fn triangle_pairs(&self) -> usize {
        2 * self.matched_face_pairs
    }
    /// Face pairs joined, with or without a triangle pairing.
    pub fn joined_pairs(&self) -> usize {
        self.matched_face_pairs + self.mismatched_diagonal_pairs
    }
}

/// Two faces that nearly coincide but are not joined.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct NearMiss {
    /// Global cell IDs of the two faces.
    pub cells: [u32; 2],
    /// Their blocks (0 for a single-block grid).
    pub blocks: [u32; 2],
    /// Largest corner distance under the best correspondence.
    pub distance: f64,
    /// That distance over the longer longest edge of the two faces.
    pub share_of_edge: f64,
}

/// One block for multi-block detection.
#[derive(Clone, Copy)]
pub struct SeamBlock<'a> {
    pub grid: &'a CurvilinearGrid,
    pub mesh: &'a PeelingMesh,
    /// Global ID of this block's cell 0; its triangle IDs start at 12× this.
    pub first_cell: u32,
}

/// A node of one grid of a detection: (grid, node index).
pub type NodeRef = (usize, usize);

#[derive(Clone, Debug, Default)]
pub struct SeamTable {
    /// Triangle → the triangle with the same three node positions on the
    /// other side of a seam (both directions stored).
    partner: HashMap<u32, u32>,
    /// Triangle → cell on the other side, for faces whose two sides use
    /// different diagonals (no exact triangle partner exists).
    mismatched: HashMap<u32, u32>,
    /// The corners of every joined face pair, pairwise (what [`weld`] welds).
    node_joins: Vec<[NodeRef; 2]>,
    /// Largest corner distance of a joined pair.
    max_join_distance: f64,
    near_misses: Vec<NearMiss>,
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
    /// The joined corners, pairwise.
    pub fn node_joins(&self) -> &[[NodeRef; 2]] {
        &self.node_joins
    }
    /// Largest distance between two joined corners before welding.
    pub fn max_join_distance(&self) -> f64 {
        self.max_join_distance
    }
    /// Face pairs that nearly coincide but are not joined.
    pub fn near_misses(&self) -> &[NearMiss] {
        &self.near_misses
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
    /// boundary faces (periodic seams, cuts, the interfaces of the blocks
    /// of a multi-block lattice), with the default tolerance.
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
        let mut block_base = 0;
        for (source, block) in blocks.iter().enumerate() {
            collect_boundary_faces(block, source, block_base, &mut faces, &mut report);
            block_base += block.grid.blocks().len().max(1) as u32;
        }
        let hash = FaceHash::build(&faces);
        // Every face's coincident faces, and its nearest near miss.
        let mut coincident: Vec<Vec<(usize, CornerMap, f64)>> = vec![Vec::new(); faces.len()];
        let mut nearest_miss: Vec<Option<(usize, f64)>> = vec![None; faces.len()];
        let mut slivers = Vec::new();
        for a in 0..faces.len() {
            // Never a face with a face of its own cell (a cell flat to the
            // round-off is not its own neighbour).
            let own = |b: usize| faces[b].cell == faces[a].cell;
            for b in hash.candidates(&faces[a]).filter(|&b| b != a && !own(b)) {
                match matcher::judge(&faces[a], &faces[b], &tolerance) {
                    Verdict::Coincident { map, distance } => coincident[a].push((b, map, distance)),
                    Verdict::Sliver { .. } if a < b => slivers.push((a, b)),
                    Verdict::NearMiss { distance }
                        if nearest_miss[a].is_none_or(|(_, d)| distance < d) =>
                    {
                        nearest_miss[a] = Some((b, distance));
                    }
                    _ => {}
                }
            }
        }
        report.sliver_pairs = slivers.len();
        // Pairs: faces that coincide with exactly one face, which coincides
        // with them alone. A face with two or more is ambiguous (three faces
        // at one place), and so is the one face of an ambiguous face.
        let mut joins = Vec::new();
        for a in 0..faces.len() {
            match coincident[a].as_slice() {
                [] => {}
                [(b, map, d)] if coincident[*b].len() == 1 => {
                    if a < *b {
                        // Both cells on the same side: outward normals agree.
                        if faces[a].area_vector.dot(faces[*b].area_vector) > 0.0 {
                            report.same_side_pairs += 1;
                        } else {
                            joins.push((a, *b, *map, *d));
                        }
                    }
                }
                _ => report.ambiguous_faces += 1,
            }
        }
        let (joins, merging) = weld::drop_merging_joins(blocks, &faces, joins);
        report.merging_pairs = merging;
        let mut table = SeamTable::default();
        for &(a, b, map, d) in &joins {
            table.connect(&faces[a], &faces[b], &map, &mut report);
            if d > 0.0 {
                report.inexact_pairs += 1;
                table.max_join_distance = table.max_join_distance.max(d);
            }
        }
        table.near_misses = near_misses(&faces, &coincident, &nearest_miss);
        report.near_miss_pairs = table.near_misses.len();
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
        for (c, &m) in map.iter().enumerate() {
            self.node_joins
                .push([(a.source, a.nodes[c]), (b.source, b.nodes[m])]);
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

/// The near misses of faces that coincide with none: each face's nearest,
/// each pair once, in face order.
fn near_misses(
    faces: &[BoundaryFace],
    coincident: &[Vec<(usize, CornerMap, f64)>],
    nearest: &[Option<(usize, f64)>],
) -> Vec<NearMiss> {
    let mut seen = std::collections::HashSet::new();
    let mut out = Vec::new();
    for (a, near) in nearest.iter().enumerate() {
        let Some((b, distance)) = *near else { continue };
        if !coincident[a].is_empty() || !seen.insert((a.min(b), a.max(b))) {
            continue;
        }
        let (fa, fb) = (&faces[a], &faces[b]);
        out.push(NearMiss {
            cells: [fa.cell, fb.cell],
            blocks: [fa.block, fb.block],
            distance,
            share_of_edge: distance / fa.longest_edge.max(fb.longest_edge),
        });
    }
    out
}

fn collect_boundary_faces(
    block: &SeamBlock<'_>,
    source: usize,
    block_base: u32,
    out: &mut Vec<BoundaryFace>,
    report: &mut SeamReport,
) {
    let mesh = block.mesh;
    let grid = block.grid;
    let base = block.first_cell * TRIANGLES_PER_CELL;
    let mut gaps = matcher::Gaps::new(grid, mesh);
    for cell in 0..mesh.cell_count() as u32 {
        // A multi-block grid laid out as one lattice (`grid::multiblock`),
        // or one with blanked cells: the faces toward void cells are
        // boundary faces too.
        let candidate = if mesh.has_void_cells() {
            !mesh.is_void_cell(cell)
        } else {
            mesh.lattice.is_outer_cell(cell)
        };
        if !candidate {
            continue;
        }
        let coords = mesh.lattice.cell_coords(cell);
        for face in 0..6u32 {
            let (t0, t1) = (cell * 12 + 2 * face, cell * 12 + 2 * face + 1);
            if !mesh.is_block_boundary_face(cell, 2 * face) {
                continue;
            }
            report.boundary_faces += 1;
            let tris = (mesh.triangle_nodes(t0), mesh.triangle_nodes(t1));
            let Some(mut f) =
                BoundaryFace::new(grid, tris, mesh.cell_nodes(cell), |n| gaps.node(n))
            else {
                report.degenerate_faces += 1;
                continue;
            };
            f.triangles = [base + t0, base + t1];
            f.cell = block.first_cell + cell;
            f.source = source;
            f.block = block_base + grid.block_of_cell(coords).unwrap_or(0) as u32;
            out.push(f);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::grid::synthetic;

    #[test]
    fn open_box_has_no_seams() {
        let g = synthetic::warped(3, 4, 2, 0.1);
        let m = PeelingMesh::new(&g);
        let t = SeamTable::detect(&g, &m);
        assert!(t.is_empty());
        let r = t.report();
        assert_eq!(r.boundary_faces, 2 * (3 * 4 + 4 * 2 + 2 * 3));
        assert_eq!(r.degenerate_faces, 0);
        assert_eq!(r.near_miss_pairs, 0);
    }
}
