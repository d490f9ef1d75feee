//! The grid's triangles as the GL draws them (§3.1 pre-processing, once per
//! grid), the per-pass triangle lists (Figure 6 rows 2, 7 and 18: the render
//! list), and the CPU cull of faces that cannot be any ray's exit.
//!
//! **Static vertex buffer.** Cell `c` owns the 12 vertices `12c … 12c+11`;
//! vertex `12c + r` is a copy of one corner of the cell's triangle `r` and is
//! that triangle's *provoking* (last) vertex, so its index is the triangle's
//! ID (`glsl/triangle.vert` passes `gl_VertexID` on, flat). The other two
//! corners of a triangle use any copy standing at the right corner (same
//! position and value). The buffer is built and uploaded once per grid
//! (16 bytes per vertex: position re-centred in f64 then rounded to f32,
//! and the node's scalar); a pass uploads only its index list, 3 indices per
//! triangle. An indexed draw lets the GL shade each copy once: the notes
//! measured a pass's cost in vertex processing, and 36 separate vertices per
//! cell cost about twice as much.
//!
//! **Exit-face cull** (`super::cull::ExitFaceCuller`). Before a pass's
//! list is built the CPU removes the triangles the GL would draw nothing
//! of (see that module).

use crate::grid::CurvilinearGrid;
use crate::preprocess::{triangle_corner_offsets, PeelingMesh, TRIANGLES_PER_CELL};
use rayon::prelude::*;

/// One vertex of the static buffer: node position (re-centred, f32) and the
/// node's scalar. The triangle ID is the vertex index (see module docs).
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Vertex {
    pub position: [f32; 3],
    pub value: f32,
}

/// Where triangle corners come from: the grid's nodes and, per relative
/// triangle, its three corners as corner numbers di + 2·dj + 4·dk of the
/// cell, for right-handed (`[0]`) and left-handed (`[1]`) cells: the same
/// winding as `PeelingMesh::triangle_nodes`, without its per-triangle
/// arithmetic.
#[derive(Clone, Debug)]
pub struct StaticGeometry {
    pub(super) corners: [[[u8; 3]; 12]; 2],
    /// Which corner the copy `r` stands at.
    copy_corner: [[u8; 12]; 2],
    /// The three vertices (copies 0..12) of triangle `r`, in winding order,
    /// rotated so that copy `r` comes last.
    local: [[[u8; 3]; 12]; 2],
    /// Node-index offset of each corner number from the cell's first node.
    corner_offset: [u32; 8],
    node_dims: [usize; 3],
    cell_dims: [usize; 3],
    /// Per cell: 1 when left-handed (windings flipped), else 0.
    pub(super) handedness: Vec<u8>,
    /// Node position (x, y, z, as the GL gets it) and scalar.
    pub(super) nodes: Vec<[f32; 4]>,
}

/// Picks for each of the 12 triangles the corner its own copy stands at, so
/// that every corner of the cell has a copy, and the local vertex triples.
fn copy_layout(corners: &[[u8; 3]; 12]) -> ([u8; 12], [[u8; 3]; 12]) {
    // Depth-first search over the 3¹² choices; the first cover is found
    // within a few hundred steps.
    fn search(t: usize, corners: &[[u8; 3]; 12], choice: &mut [u8; 12], covered: u8) -> bool {
        if t == 12 {
            return covered == 0xFF;
        }
        // Corners still uncovered must be reachable by the triangles left.
        let reachable = corners[t..]
            .iter()
            .flatten()
            .fold(covered, |m, &c| m | (1 << c));
        if reachable != 0xFF {
            return false;
        }
        for k in 0..3 {
            choice[t] = corners[t][k];
            if search(t + 1, corners, choice, covered | (1 << choice[t])) {
                return true;
            }
        }
        false
    }
    let mut choice = [0u8; 12];
    assert!(
        search(0, corners, &mut choice, 0),
        "every cell corner lies on some triangle"
    );
    let copy_of = |corner: u8| choice.iter().position(|&c| c == corner).expect("covered") as u8;
    let local = std::array::from_fn(|t| {
        let c = corners[t];
        // Rotate (a, b, c) → keeps the winding; bring the own copy last.
        let k = c.iter().position(|&x| x == choice[t]).expect("own corner");
        let rotated = [c[(k + 1) % 3], c[(k + 2) % 3], c[k]];
        [copy_of(rotated[0]), copy_of(rotated[1]), t as u8]
    });
    (choice, local)
}

impl StaticGeometry {
    pub fn new(grid: &CurvilinearGrid, mesh: &PeelingMesh) -> StaticGeometry {
        let node_dims = grid.node_dims();
        let mut corners = [[[0u8; 3]; 12]; 2];
        for rel in 0..TRIANGLES_PER_CELL {
            let c = triangle_corner_offsets(rel).map(|d| (d[0] + 2 * d[1] + 4 * d[2]) as u8);
            corners[0][rel as usize] = c;
            corners[1][rel as usize] = [c[0], c[2], c[1]];
        }
        let (right_copies, right_local) = copy_layout(&corners[0]);
        let (left_copies, left_local) = copy_layout(&corners[1]);
        let corner_offset = std::array::from_fn(|n| {
            let d = [n & 1, (n >> 1) & 1, (n >> 2) & 1];
            (d[0] + node_dims[0] * (d[1] + node_dims[1] * d[2])) as u32
        });
        let (_, positions) = grid.gl_positions();
        let nodes = positions
            .iter()
            .zip(grid.scalars())
            .map(|(p, &s)| [p[0], p[1], p[2], s])
            .collect();
        StaticGeometry {
            corners,
            copy_corner: [right_copies, left_copies],
            local: [right_local, left_local],
            corner_offset,
            node_dims,
            cell_dims: mesh.lattice.cells,
            handedness: mesh
                .cell_orientation
                .iter()
                .map(|&o| u8::from(o < 0))
                .collect(),
            nodes,
        }
    }

    pub fn cell_count(&self) -> usize {
        self.handedness.len()
    }

    #[inline]
    fn first_node(&self, cell: u32) -> u32 {
        let c = cell as usize;
        let i = c % self.cell_dims[0];
        let j = (c / self.cell_dims[0]) % self.cell_dims[1];
        let k = c / (self.cell_dims[0] * self.cell_dims[1]);
        (i + self.node_dims[0] * (j + self.node_dims[1] * k)) as u32
    }

    /// The node at corner number `corner` (di + 2·dj + 4·dk) of `cell`.
    #[inline]
    pub(super) fn corner_node(&self, cell: u32, corner: u8) -> usize {
        (self.first_node(cell) + self.corner_offset[corner as usize]) as usize
    }

    /// The static vertex buffer: 12 vertices per cell, vertex 12c + r the
    /// provoking vertex of triangle 12c + r (see module docs).
    pub fn vertices(&self) -> Vec<Vertex> {
        self.vertices_of(0..self.cell_count() as u32)
    }

    /// The vertices of `cells` only (12 per cell, in order): what one chunk
    /// of the static upload writes at offset 12·16·`cells.start` bytes.
    pub fn vertices_of(&self, cells: std::ops::Range<u32>) -> Vec<Vertex> {
        cells
            .into_par_iter()
            .flat_map_iter(|cell| {
                let hand = self.handedness[cell as usize] as usize;
                self.copy_corner[hand].map(|corner| {
                    let n = self.nodes[self.corner_node(cell, corner)];
                    Vertex {
                        position: [n[0], n[1], n[2]],
                        value: n[3],
                    }
                })
            })
            .collect()
    }

    /// The three vertices of `triangle` as the GL gets them, in winding
    /// order, provoking vertex last (checks the index lists against it).
    #[cfg(test)]
    pub fn triangle_vertices(&self, triangle: u32) -> [Vertex; 3] {
        let cell = triangle / TRIANGLES_PER_CELL;
        let rel = (triangle % TRIANGLES_PER_CELL) as usize;
        let hand = self.handedness[cell as usize] as usize;
        self.local[hand][rel].map(|copy| {
            let n = self.nodes[self.corner_node(cell, self.copy_corner[hand][copy as usize])];
            Vertex {
                position: [n[0], n[1], n[2]],
                value: n[3],
            }
        })
    }

    /// Bytes of the CPU node copy, for `FrameStats::memory_mb`.
    pub fn bytes(&self) -> usize {
        16 * self.nodes.capacity() + self.handedness.capacity()
    }
}

/// A triangle list of one pass: three indices into the static vertex buffer
/// per triangle, reused across iterations without reallocating.
#[derive(Default, Debug, Clone)]
pub struct TriangleList {
    pub indices: Vec<u32>,
}

impl TriangleList {
    pub fn clear(&mut self) {
        self.indices.clear();
    }

    pub fn triangle_count(&self) -> usize {
        self.indices.len() / 3
    }

    /// The triangle ID of entry k (its provoking vertex's index).
    pub fn triangle_id(&self, k: usize) -> u32 {
        self.indices[3 * k + 2]
    }

    /// Adds one triangle by ID.
    #[inline]
    pub fn push_triangle(&mut self, geometry: &StaticGeometry, triangle: u32) {
        let cell = triangle / TRIANGLES_PER_CELL;
        let rel = (triangle % TRIANGLES_PER_CELL) as usize;
        let hand = geometry.handedness[cell as usize] as usize;
        let first = cell * TRIANGLES_PER_CELL;
        let tri = geometry.local[hand][rel];
        self.indices.extend_from_slice(&[
            first + tri[0] as u32,
            first + tri[1] as u32,
            first + tri[2] as u32,
        ]);
    }

    /// Adds all twelve triangles of a cell (what §3.3 renders per active cell).
    #[inline]
    pub fn push_cell(&mut self, geometry: &StaticGeometry, cell: u32) {
        self.push_cell_masked(geometry, cell, ALL_TRIANGLES);
    }

    /// Adds the triangles `r` of `cell` whose bit `1 << r` is set in `mask`.
    #[inline]
    pub fn push_cell_masked(&mut self, geometry: &StaticGeometry, cell: u32, mask: u16) {
        for triangle in masked_triangles(geometry, cell, mask) {
            self.indices.extend_from_slice(&triangle);
        }
    }

    /// The list of `cells`' triangles, in the cells' order, each cell with
    /// the triangles of its `mask` (what `push_cell_masked` gives one cell
    /// after the other), built on the pool's threads: the cells' triangle
    /// counts place each chunk of cells at its own stretch of the list, so
    /// the list is the same on any number of threads.
    pub fn fill_cells_masked(
        &mut self,
        geometry: &StaticGeometry,
        cells: &[u32],
        mask: impl Fn(u32) -> u16 + Sync,
    ) {
        self.indices.clear();
        if cells.len() <= FILL_CHUNK_CELLS {
            for &cell in cells {
                self.push_cell_masked(geometry, cell, mask(cell));
            }
            return;
        }
        let counts: Vec<usize> = cells
            .par_chunks(FILL_CHUNK_CELLS)
            .map(|chunk| chunk.iter().map(|&c| mask(c).count_ones() as usize).sum())
            .collect();
        self.indices.resize(3 * counts.iter().sum::<usize>(), 0);
        let mut stretches = Vec::with_capacity(counts.len());
        let mut rest = &mut self.indices[..];
        for &triangles in &counts {
            let (stretch, after) = std::mem::take(&mut rest).split_at_mut(3 * triangles);
            stretches.push(stretch);
            rest = after;
        }
        cells
            .par_chunks(FILL_CHUNK_CELLS)
            .zip(stretches)
            .for_each(|(chunk, out)| {
                let mut at = 0;
                for &cell in chunk {
                    for triangle in masked_triangles(geometry, cell, mask(cell)) {
                        out[at..at + 3].copy_from_slice(&triangle);
                        at += 3;
                    }
                }
            });
    }

    /// Bytes held (capacity), for `FrameStats::memory_mb`.
    pub fn bytes(&self) -> usize {
        4 * self.indices.capacity()
    }
}

/// The three vertex indices of each triangle r of `cell` whose bit
/// `1 << r` is set in `mask`, in the cell's triangle order.
#[inline]
fn masked_triangles(
    geometry: &StaticGeometry,
    cell: u32,
    mask: u16,
) -> impl Iterator<Item = [u32; 3]> + '_ {
    let hand = geometry.handedness[cell as usize] as usize;
    let first = cell * TRIANGLES_PER_CELL;
    geometry.local[hand]
        .iter()
        .enumerate()
        .filter(move |&(rel, _)| mask & (1 << rel) != 0)
        .map(move |(_, tri)| tri.map(|copy| first + copy as u32))
}

/// Cells per task of `TriangleList::fill_cells_masked` (a list of fewer is
/// built on the calling thread: a task costs a few microseconds).
const FILL_CHUNK_CELLS: usize = 2048;

/// A mask with all twelve triangles of a cell.
pub const ALL_TRIANGLES: u16 = (1 << TRIANGLES_PER_CELL) - 1;

#[cfg(test)]
mod tests {
    use super::*;
    use crate::grid::synthetic;

    /// The static buffer must wind every triangle exactly as
    /// `PeelingMesh::triangle_nodes` (the §3.1 reference, up to a rotation of
    /// the three corners, which keeps the winding), for right- and
    /// left-handed cells, and the provoking (last) vertex of each triangle
    /// must be the vertex whose index is the triangle's ID.
    #[test]
    fn static_buffer_matches_mesh_triangles() {
        for mirror in [false, true] {
            let mut g = synthetic::warped(3, 4, 2, 0.1);
            if mirror {
                g = synthetic::mirrored_x(&g);
            }
            let m = PeelingMesh::new(&g);
            let geometry = StaticGeometry::new(&g, &m);
            let vertices = geometry.vertices();
            assert_eq!(vertices.len(), 12 * m.cell_count());
            let (_, pos) = g.gl_positions();
            let mut list = TriangleList::default();
            for cell in 0..m.cell_count() as u32 {
                list.push_cell(&geometry, cell);
            }
            assert_eq!(list.triangle_count(), m.triangle_count());
            for t in 0..m.triangle_count() as u32 {
                let k = t as usize;
                assert_eq!(
                    list.triangle_id(k),
                    t,
                    "triangle {t}: provoking vertex index"
                );
                let got: Vec<[f32; 4]> = list.indices[3 * k..3 * k + 3]
                    .iter()
                    .map(|&i| {
                        let v = vertices[i as usize];
                        [v.position[0], v.position[1], v.position[2], v.value]
                    })
                    .collect();
                let expect: Vec<[f32; 4]> = m
                    .triangle_nodes(t)
                    .iter()
                    .map(|&n| [pos[n][0], pos[n][1], pos[n][2], g.scalars()[n]])
                    .collect();
                let rotation = (0..3).find(|&r| (0..3).all(|i| got[i] == expect[(i + r) % 3]));
                assert!(rotation.is_some(), "triangle {t}: {got:?} vs {expect:?}");
                let direct = geometry.triangle_vertices(t);
                assert!((0..3).all(|i| {
                    let v = direct[i];
                    [v.position[0], v.position[1], v.position[2], v.value] == got[i]
                }));
            }
            let mut one = TriangleList::default();
            one.push_triangle(&geometry, 17);
            assert_eq!(one.indices, list.indices[51..54]);
        }
    }

    /// The parallel list is the serial one: the same triangles in the same
    /// order (the draw order decides equal-depth ties, so any difference
    /// would change the image), over more than three chunks of cells, with
    /// masks that vary from cell to cell (empty ones included), for left-
    /// and right-handed cells.
    #[test]
    fn list_built_in_parallel_equals_the_serial_one() {
        for mirror in [false, true] {
            let mut g = synthetic::warped(32, 16, 15, 0.1);
            if mirror {
                g = synthetic::mirrored_x(&g);
            }
            let m = PeelingMesh::new(&g);
            let geometry = StaticGeometry::new(&g, &m);
            assert!(m.cell_count() > 3 * FILL_CHUNK_CELLS);
            // Every other cell, backwards, as a render list need not be sorted.
            let cells: Vec<u32> = (0..m.cell_count() as u32).rev().step_by(2).collect();
            let mask = |cell: u32| (cell.wrapping_mul(2_654_435_761) >> 7) as u16 & ALL_TRIANGLES;
            let mut serial = TriangleList::default();
            for &cell in &cells {
                serial.push_cell_masked(&geometry, cell, mask(cell));
            }
            let pool = rayon::ThreadPoolBuilder::new()
                .num_threads(3)
                .build()
                .unwrap();
            let mut parallel = TriangleList::default();
            pool.install(|| parallel.fill_cells_masked(&geometry, &cells, mask));
            assert!(serial.triangle_count() > 0);
            assert_eq!(parallel.indices, serial.indices, "mirror {mirror}");
            // A short list takes the serial path; the same again.
            parallel.fill_cells_masked(&geometry, &cells[..10], mask);
            serial.clear();
            for &cell in &cells[..10] {
                serial.push_cell_masked(&geometry, cell, mask(cell));
            }
            assert_eq!(parallel.indices, serial.indices);
        }
    }
}
