//! §3.1 Pre-processing: cells → twelve triangles with implicit IDs.
//!
//! Every cell's six faces are split into two triangles each; the triangles of
//! cell `c` get the consecutive IDs `12c .. 12c+11` in the paper's relative
//! order (footnote 1): faces toward −X, −Y, −Z, +X, +Y, +Z of the grid's
//! *index* space, two triangles per face. With that order the neighbour cell
//! and the neighbour triangle follow from arithmetic alone:
//!
//! ```text
//! Cell_ID            = Triangle_ID / 12
//! Triangle_ID_rel    = Triangle_ID − 12·Cell_ID
//! Cell_ID_neighbour  = Cell_ID + LUT[Triangle_ID_rel]
//! Triangle_ID_neigh  = 12·Cell_ID_neighbour + (Triangle_ID_rel + 6) % 12
//! ```
//!
//! A face shared by two cells must be split along the *same* diagonal from
//! both sides, or rays fall through the crack between two different
//! triangulations. Both sides here use the diagonal from the face's corner
//! (0,0) to (1,1) in the face's own (u,v) index coordinates, and triangle
//! `2f` / `2f+1` of one side is the same point set as triangle
//! `2f+6` / `2f+7` (mod 12) of the other, only wound the other way.
//!
//! Triangles are wound counter-clockwise seen from outside their cell, so the
//! GL's default front face (CCW) is exactly "outward normal toward the
//! viewer": back-face culling keeps entry faces, front-face culling keeps exit
//! faces (Figure 2). Cells whose index→space map is left-handed (negative
//! Jacobian, e.g. a grid with one axis mirrored) have every winding flipped;
//! this is detected per cell, never assumed.

pub mod convexity;
pub mod joins;
pub mod overlap;
pub mod seams;
pub mod tetra;

use crate::grid::CurvilinearGrid;
use glam::DVec3;

/// Triangles per hexahedral cell: six faces, two triangles each.
pub const TRIANGLES_PER_CELL: u32 = 12;

/// A face of a cell in index space: `axis` 0/1/2 = i/j/k, `positive` = the
/// face at the larger index.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Face {
    pub axis: usize,
    pub positive: bool,
}

impl Face {
    /// Face of a relative triangle ID (footnote 1 order: −X −Y −Z +X +Y +Z).
    pub fn of_relative(rel: u32) -> Face {
        let f = (rel / 2) as usize;
        Face {
            axis: f % 3,
            positive: f >= 3,
        }
    }
}

/// Index arithmetic of the cell lattice: cell IDs, outer cells and the LUT.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct CellLattice {
    pub cells: [usize; 3],
}

impl CellLattice {
    pub fn new(cells: [usize; 3]) -> Self {
        CellLattice { cells }
    }
    pub fn cell_count(&self) -> usize {
        self.cells[0] * self.cells[1] * self.cells[2]
    }
    pub fn cell_id(&self, i: usize, j: usize, k: usize) -> u32 {
        (i + self.cells[0] * (j + self.cells[1] * k)) as u32
    }
    pub fn cell_coords(&self, cell: u32) -> [usize; 3] {
        let c = cell as usize;
        let i = c % self.cells[0];
        let j = (c / self.cells[0]) % self.cells[1];
        let k = c / (self.cells[0] * self.cells[1]);
        [i, j, k]
    }

    /// The paper's LUT: cell-ID offset of the neighbour through each relative
    /// triangle (§3.1 table: −1, −Cells_x, −Cells_x·Cells_y, +1, +Cells_x, +Cells_x·Cells_y).
    pub fn lut(&self) -> [i64; 12] {
        let cx = self.cells[0] as i64;
        let cxy = cx * self.cells[1] as i64;
        let steps = [-1, -cx, -cxy, 1, cx, cxy];
        let mut lut = [0i64; 12];
        for (rel, slot) in lut.iter_mut().enumerate() {
            *slot = steps[rel / 2];
        }
        lut
    }

    /// Whether the face through relative triangle `rel` lies on the index
    /// boundary (no neighbour cell): the paper's "compare x, y, z with 0 and
    /// the maximum number of cells along each axis".
    pub fn is_boundary_face(&self, cell: u32, rel: u32) -> bool {
        let c = self.cell_coords(cell);
        let face = Face::of_relative(rel);
        if face.positive {
            c[face.axis] + 1 == self.cells[face.axis]
        } else {
            c[face.axis] == 0
        }
    }

    /// Outer cells have at least one boundary face.
    pub fn is_outer_cell(&self, cell: u32) -> bool {
        let c = self.cell_coords(cell);
        (0..3).any(|a| c[a] == 0 || c[a] + 1 == self.cells[a])
    }

    /// How many cells are outer cells: the render list of the entry passes
    /// (Figure 6 row 2, drawn in row 3 and again in row 9 for the re-entry).
    pub fn outer_cell_count(&self) -> usize {
        (0..self.cell_count() as u32)
            .filter(|&c| self.is_outer_cell(c))
            .count()
    }

    /// Neighbour cell through relative triangle `rel` by the LUT, or `None`
    /// on the index boundary.
    /// Row 17 asks this for every segment, so only the face's own axis
    /// is decoded (one division and one remainder, not the three
    /// coordinates and the whole table); the same answer as
    /// `is_boundary_face` and `lut` (`lut_neighbor_agrees_with_the_lut`).
    #[inline]
    pub fn lut_neighbor(&self, cell: u32, rel: u32) -> Option<u32> {
        let face = Face::of_relative(rel);
        let stride = match face.axis {
            0 => 1,
            1 => self.cells[0],
            _ => self.cells[0] * self.cells[1],
        };
        let c = cell as usize;
        let along = (c / stride) % self.cells[face.axis];
        if face.positive {
            (along + 1 != self.cells[face.axis]).then(|| (c + stride) as u32)
        } else {
            (along != 0).then(|| (c - stride) as u32)
        }
    }
}

/// Splits a triangle ID into (Cell_ID, Triangle_ID_relative).
#[inline]
pub fn split_triangle_id(triangle: u32) -> (u32, u32) {
    (triangle / TRIANGLES_PER_CELL, triangle % TRIANGLES_PER_CELL)
}

/// The triangle on the other side of a shared face: 12·neighbour + (rel+6)%12.
#[inline]
pub fn mirrored_triangle(neighbor_cell: u32, rel: u32) -> u32 {
    TRIANGLES_PER_CELL * neighbor_cell + (rel + 6) % TRIANGLES_PER_CELL
}

/// The four corners of a face as (di, dj, dk) offsets from the cell's first
/// node, in the face's (u, v) order q0=(0,0) q1=(1,0) q2=(1,1) q3=(0,1),
/// where (u, v) are the two other axes in cyclic order (j,k), (k,i), (i,j):
/// cyclic order makes e_u × e_v = +e_axis in index space.
fn face_corners(face: Face) -> [[usize; 3]; 4] {
    let a = face.axis;
    let (u, v) = ((a + 1) % 3, (a + 2) % 3);
    let w = usize::from(face.positive);
    let corner = |du: usize, dv: usize| {
        let mut d = [0usize; 3];
        d[a] = w;
        d[u] = du;
        d[v] = dv;
        d
    };
    [corner(0, 0), corner(1, 0), corner(1, 1), corner(0, 1)]
}

/// Corner offsets of relative triangle `rel`, wound CCW seen from outside a
/// right-handed cell. Both triangles of a face share the diagonal q0–q2.
pub fn triangle_corner_offsets(rel: u32) -> [[usize; 3]; 3] {
    let face = Face::of_relative(rel);
    let q = face_corners(face);
    let second = rel % 2 == 1;
    // (q0,q1,q2) and (q0,q2,q3) have normal +e_axis: right for the + face.
    let tri = if second {
        [q[0], q[2], q[3]]
    } else {
        [q[0], q[1], q[2]]
    };
    if face.positive {
        tri
    } else {
        [tri[0], tri[2], tri[1]]
    }
}

/// The preprocessed grid: everything §3.1 computes once per grid.
pub struct PeelingMesh {
    pub lattice: CellLattice,
    /// +1 for cells with a right-handed index→space map, −1 for left-handed.
    pub cell_orientation: Vec<i8>,
    /// Boundary faces that coincide with another boundary face (periodic
    /// seams, multi-block interfaces): triangle → triangle on the other side.
    pub seams: seams::SeamTable,
    /// With the seams off ([`seams::SeamMode::Off`]): the coincident faces
    /// of one block, left on the hull; kept to count the rays that end there.
    pub open_seams: seams::SeamTable,
    seam_mode: seams::SeamMode,
    node_dims: [usize; 3],
    /// Per cell, whether it belongs to no block of a multi-block grid
    /// (`grid::multiblock`) or is blanked by the iblank (`grid::iblank`);
    /// `None` for a single-block grid without holes.
    void: Option<Vec<bool>>,
}

impl PeelingMesh {
    /// §3.1: decompose every cell into 12 triangles (implicit IDs and
    /// corners, `triangle_nodes`; the renderer needs no normals: culling
    /// reads the winding, see `triangle_normal` for tests).
    pub fn new(grid: &CurvilinearGrid) -> Self {
        let lattice = CellLattice::new(grid.cell_dims());
        let node_dims = grid.node_dims();
        let mut mesh = PeelingMesh {
            lattice,
            cell_orientation: Vec::new(),
            seams: seams::SeamTable::default(),
            open_seams: seams::SeamTable::default(),
            seam_mode: seams::SeamMode::On,
            node_dims,
            void: None,
        };
        let cells = lattice.cell_count() as u32;
        // Void: cells of no block (multi-block) and blanked cells (iblank holes).
        if grid.has_void_cells() {
            mesh.void = Some(
                (0..cells)
                    .map(|c| grid.is_void_cell(lattice.cell_coords(c)))
                    .collect(),
            );
        }
        // A degenerate cell takes the orientation most cells of its block
        // have (the whole lattice's for a single block): a flat cell next to
        // a left-handed block's must not take the other block's winding.
        let whole = grid_orientation(grid, [0; 3], grid.cell_dims());
        let per_block: Vec<i8> = grid
            .blocks()
            .iter()
            .map(|b| {
                let hi = std::array::from_fn(|a| b.node_offset[a] + b.node_dims[a] - 1);
                grid_orientation(grid, b.node_offset, hi)
            })
            .collect();
        mesh.cell_orientation = (0..cells)
            .map(|c| {
                let coords = lattice.cell_coords(c);
                let s = cell_jacobian_sign(grid, coords);
                if s != 0 {
                    return s;
                }
                match grid.blocks().iter().position(|b| b.holds_cell(coords)) {
                    Some(b) => per_block[b],
                    None => whole,
                }
            })
            .collect();
        mesh
    }

    /// The outward unit normal of `triangle` (its CCW winding seen from
    /// outside its cell), zero for a degenerate triangle. Not used by the
    /// renderer (the GL culls by winding); tests check windings with it.
    pub fn triangle_normal(&self, grid: &CurvilinearGrid, triangle: u32) -> DVec3 {
        let [a, b, c] = self.triangle_nodes(triangle);
        let p = grid.positions();
        (p[b] - p[a]).cross(p[c] - p[a]).normalize_or_zero()
    }

    /// Same as `new`, and connects coincident boundary faces (seams) so that
    /// rays cross them instead of ending there.
    pub fn with_seams(grid: &CurvilinearGrid) -> Self {
        let mut mesh = PeelingMesh::new(grid);
        mesh.seams = seams::SeamTable::detect(grid, &mesh);
        mesh
    }

    /// `with_seams` for [`seams::SeamMode::On`]; for `Off`, the faces a block
    /// shares with itself (a periodic seam) stay on the hull, and only the
    /// interfaces between different blocks are joined.
    pub fn with_seam_mode(grid: &CurvilinearGrid, mode: seams::SeamMode) -> Self {
        let mut mesh = PeelingMesh::with_seams(grid);
        if mode == seams::SeamMode::Off {
            let lattice = mesh.lattice;
            let block_of = |cell: u32| {
                let c = lattice.cell_coords(cell);
                grid.blocks().iter().position(|b| b.holds_cell(c))
            };
            mesh.open_seams = mesh.seams.split_off_open(|a, b| block_of(a) == block_of(b));
            mesh.seam_mode = mode;
        }
        mesh
    }

    /// Whether the seams of this mesh's blocks are joined.
    pub fn seam_mode(&self) -> seams::SeamMode {
        self.seam_mode
    }

    /// Whether `triangle` is a face of an unjoined seam (seams off): a hull
    /// triangle that the seams-on mesh would cross.
    pub fn is_open_seam_triangle(&self, triangle: u32) -> bool {
        self.open_seams.partner_cell(triangle).is_some()
    }

    pub fn cell_count(&self) -> usize {
        self.lattice.cell_count()
    }
    pub fn triangle_count(&self) -> usize {
        self.cell_count() * TRIANGLES_PER_CELL as usize
    }

    /// Node indices of a triangle, wound CCW seen from outside its cell.
    pub fn triangle_nodes(&self, triangle: u32) -> [usize; 3] {
        let (cell, rel) = split_triangle_id(triangle);
        let [ci, cj, ck] = self.lattice.cell_coords(cell);
        let mut offs = triangle_corner_offsets(rel);
        if self
            .cell_orientation
            .get(cell as usize)
            .copied()
            .unwrap_or(1)
            < 0
        {
            offs.swap(1, 2);
        }
        let nd = self.node_dims;
        offs.map(|d| (ci + d[0]) + nd[0] * ((cj + d[1]) + nd[1] * (ck + d[2])))
    }

    /// The 8 node indices of a cell, (di,dj,dk) in binary order.
    pub fn cell_nodes(&self, cell: u32) -> [usize; 8] {
        let [ci, cj, ck] = self.lattice.cell_coords(cell);
        let nd = self.node_dims;
        std::array::from_fn(|n| {
            let (di, dj, dk) = (n & 1, (n >> 1) & 1, (n >> 2) & 1);
            (ci + di) + nd[0] * ((cj + dj) + nd[1] * (ck + dk))
        })
    }

    /// Whether `cell` belongs to no block of a multi-block grid (never for
    /// a single-block grid).
    pub fn is_void_cell(&self, cell: u32) -> bool {
        self.void.as_ref().is_some_and(|v| v[cell as usize])
    }

    /// Whether the grid has void cells (is multi-block).
    pub fn has_void_cells(&self) -> bool {
        self.void.is_some()
    }

    /// The LUT neighbour through `rel` (§3.1), except across a block's
    /// boundary: none on the lattice's boundary, and none from a block's
    /// cell into a void cell.
    #[inline]
    fn block_neighbor(&self, cell: u32, rel: u32) -> Option<u32> {
        let n = self.lattice.lut_neighbor(cell, rel)?;
        if self.is_void_cell(n) && !self.is_void_cell(cell) {
            None
        } else {
            Some(n)
        }
    }

    /// Whether the face through relative triangle `rel` lies on the boundary
    /// of its block (the lattice's boundary for a single-block grid).
    pub fn is_block_boundary_face(&self, cell: u32, rel: u32) -> bool {
        self.block_neighbor(cell, rel).is_none()
    }

    /// Whether a cell can have a face on its block's boundary.
    fn may_have_boundary_face(&self, cell: u32) -> bool {
        match &self.void {
            None => self.lattice.is_outer_cell(cell),
            Some(v) => !v[cell as usize],
        }
    }

    /// Neighbour cell through a triangle: the LUT inside a block, the seam
    /// table on connected boundary faces, `None` on the outer hull.
    #[inline]
    pub fn neighbor_cell(&self, triangle: u32) -> Option<u32> {
        let (cell, rel) = split_triangle_id(triangle);
        match self.block_neighbor(cell, rel) {
            Some(n) => Some(n),
            None => self.seams.partner_cell(triangle),
        }
    }

    /// Neighbour triangle (the same face seen from the other cell).
    #[inline]
    pub fn neighbor_triangle(&self, triangle: u32) -> Option<u32> {
        let (cell, rel) = split_triangle_id(triangle);
        match self.block_neighbor(cell, rel) {
            Some(n) => Some(mirrored_triangle(n, rel)),
            None => self.seams.partner(triangle),
        }
    }

    /// A triangle is on the outer hull when no cell lies behind it.
    pub fn is_hull_triangle(&self, triangle: u32) -> bool {
        // neighbor_cell, not neighbor_triangle: a seam face whose two sides
        // use different diagonals has a cell but no triangle behind it.
        self.neighbor_cell(triangle).is_none()
    }

    /// Every hull triangle: what the entry passes render (§3.2, rows 1–2).
    /// Void cells have none: only the faces of blocks are drawn.
    pub fn hull_triangles(&self) -> Vec<u32> {
        let mut out = Vec::new();
        for cell in 0..self.cell_count() as u32 {
            if !self.may_have_boundary_face(cell) {
                continue;
            }
            for rel in 0..TRIANGLES_PER_CELL {
                let t = cell * TRIANGLES_PER_CELL + rel;
                if self.is_hull_triangle(t) {
                    out.push(t);
                }
            }
        }
        out
    }

    /// Number of cells with a left-handed (negative Jacobian) map.
    pub fn left_handed_cells(&self) -> usize {
        self.cell_orientation.iter().filter(|&&o| o < 0).count()
    }
}

/// Sign of the Jacobian at a cell's centre: det[∂x/∂i, ∂x/∂j, ∂x/∂k] with each
/// derivative the mean of the cell's four edges along that axis. 0 when the
/// cell is degenerate (collapsed face, zero volume).
fn cell_jacobian_sign(grid: &CurvilinearGrid, c: [usize; 3]) -> i8 {
    let p = |di: usize, dj: usize, dk: usize| grid.position(c[0] + di, c[1] + dj, c[2] + dk);
    let mut d = [DVec3::ZERO; 3];
    for a in 0..2 {
        for b in 0..2 {
            d[0] += p(1, a, b) - p(0, a, b);
            d[1] += p(a, 1, b) - p(a, 0, b);
            d[2] += p(a, b, 1) - p(a, b, 0);
        }
    }
    let det = d[0].dot(d[1].cross(d[2]));
    let scale = d[0].length() * d[1].length() * d[2].length();
    if scale == 0.0 || det.abs() <= 1e-12 * scale {
        0
    } else if det > 0.0 {
        1
    } else {
        -1
    }
}

/// The orientation most cells of the box `lo..hi` of cells have; used for
/// degenerate cells.
fn grid_orientation(grid: &CurvilinearGrid, lo: [usize; 3], hi: [usize; 3]) -> i8 {
    let mut sum = 0i64;
    // A sparse sample is enough to decide the majority.
    let step = |a: usize| ((hi[a] - lo[a]) / 8).max(1);
    for k in (lo[2]..hi[2]).step_by(step(2)) {
        for j in (lo[1]..hi[1]).step_by(step(1)) {
            for i in (lo[0]..hi[0]).step_by(step(0)) {
                sum += cell_jacobian_sign(grid, [i, j, k]) as i64;
            }
        }
    }
    if sum < 0 {
        -1
    } else {
        1
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::grid::synthetic;

    #[test]
    fn lut_matches_paper_table() {
        let l = CellLattice::new([5, 4, 3]);
        assert_eq!(l.lut(), [-1, -1, -5, -5, -20, -20, 1, 1, 5, 5, 20, 20]);
    }

    #[test]
    fn lut_neighbor_agrees_with_the_lut() {
        let lattice = CellLattice::new([4, 3, 5]);
        for cell in 0..lattice.cell_count() as u32 {
            for rel in 0..TRIANGLES_PER_CELL {
                let by_table = (!lattice.is_boundary_face(cell, rel))
                    .then(|| (cell as i64 + lattice.lut()[rel as usize]) as u32);
                assert_eq!(lattice.lut_neighbor(cell, rel), by_table, "{cell} {rel}");
            }
        }
    }

    #[test]
    fn neighbor_triangle_is_the_same_face_from_the_other_side() {
        let g = synthetic::warped(4, 3, 5, 0.2);
        let m = PeelingMesh::new(&g);
        let mut shared = 0;
        for t in 0..m.triangle_count() as u32 {
            if let Some(n) = m.neighbor_triangle(t) {
                let mut a = m.triangle_nodes(t);
                let mut b = m.triangle_nodes(n);
                a.sort();
                b.sort();
                assert_eq!(a, b, "triangle {t} and its neighbour {n} differ");
                assert_eq!(m.neighbor_triangle(n), Some(t));
                shared += 1;
            }
        }
        assert!(shared > 0);
    }

    #[test]
    fn normals_point_out_of_the_cell() {
        for mirror in [false, true] {
            let mut g = synthetic::warped(3, 3, 3, 0.15);
            if mirror {
                g = synthetic::mirrored_x(&g);
            }
            let m = PeelingMesh::new(&g);
            for cell in 0..m.cell_count() as u32 {
                let nodes = m.cell_nodes(cell);
                let centre = nodes.iter().map(|&n| g.positions()[n]).sum::<DVec3>() / 8.0;
                for rel in 0..12 {
                    let t = cell * 12 + rel;
                    let [a, ..] = m.triangle_nodes(t);
                    let out = g.positions()[a] - centre;
                    assert!(
                        m.triangle_normal(&g, t).dot(out) > 0.0,
                        "mirror={mirror} cell {cell} rel {rel} normal points inward"
                    );
                }
            }
            assert_eq!(m.left_handed_cells() > 0, mirror);
        }
    }

    #[test]
    fn hull_is_the_index_boundary() {
        let g = synthetic::rectilinear(3, 4, 5);
        let m = PeelingMesh::new(&g);
        // 2 triangles per boundary face: 2·(3·4 + 4·5 + 3·5)·2 faces.
        assert_eq!(m.hull_triangles().len(), 2 * 2 * (3 * 4 + 4 * 5 + 3 * 5));
    }
}
