//! Cells of two blocks that overlap in volume (overset grids).
//!
//! Touching blocks share faces (`preprocess::seams` joins them); overset
//! blocks overlap, and a ray through the overlap would integrate the same
//! volume once per block. Where the file's iblank cuts holes
//! (`grid::iblank`) the overlap that is left is the fringe; either way it is
//! counted here, so that `render` reports it instead of drawing it twice in
//! silence.
//!
//! **Test.** A cell overlaps another block when one of nine points well
//! inside it (its centroid, and its eight nodes each moved half way to the
//! centroid) lies strictly inside a cell of another block: on the inner
//! side of all twelve triangle planes of that cell by a margin of 10⁻³ of
//! its size. Cells that only touch along a face never pass; cells that
//! overlap by less than half their size may be missed (the count is a lower
//! bound, exact for overlaps of whole cells). Candidates come from a hash of
//! cell bounding boxes, one level per power of two of their size.

use super::seams::matcher::{hash_key, hash_level};
use super::{PeelingMesh, TRIANGLES_PER_CELL};
use crate::grid::CurvilinearGrid;
use glam::DVec3;
use std::collections::{BTreeSet, HashMap};

/// How many cells of each pair of blocks overlap the other block.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Serialize)]
pub struct BlockOverlap {
    pub blocks: [u32; 2],
    /// Cells of `blocks[0]` inside `blocks[1]` and of `blocks[1]` inside
    /// `blocks[0]`, together.
    pub cells: usize,
}

/// What [`detect`] found.
#[derive(Clone, Debug, Default, PartialEq, Eq, serde::Serialize)]
pub struct OverlapReport {
    /// Cells (of any block) that overlap a cell of another block.
    pub cells: usize,
    /// Per pair of blocks, in order.
    pub between: Vec<BlockOverlap>,
}

struct CellBox {
    cell: u32,
    block: u32,
    min: DVec3,
    max: DVec3,
}

/// The cells of `grid`'s blocks that overlap another block (module doc).
/// Empty for a grid of one block.
pub fn detect(grid: &CurvilinearGrid, mesh: &PeelingMesh) -> OverlapReport {
    if grid.blocks().len() < 2 {
        return OverlapReport::default();
    }
    let p = grid.positions();
    let boxes: Vec<CellBox> = (0..mesh.cell_count() as u32)
        .filter(|&c| !mesh.is_void_cell(c))
        .filter_map(|cell| {
            let block = grid.block_of_cell(mesh.lattice.cell_coords(cell))? as u32;
            let nodes = mesh.cell_nodes(cell).map(|n| p[n]);
            let min = nodes
                .iter()
                .fold(DVec3::splat(f64::INFINITY), |m, q| m.min(*q));
            let max = nodes
                .iter()
                .fold(DVec3::splat(f64::NEG_INFINITY), |m, q| m.max(*q));
            Some(CellBox {
                cell,
                block,
                min,
                max,
            })
        })
        .collect();
    // Each block's box: a cell whose box meets no other block's cannot
    // overlap it (most cells of blocks that only touch).
    let mut block_boxes =
        vec![(DVec3::splat(f64::INFINITY), DVec3::splat(f64::NEG_INFINITY)); grid.blocks().len()];
    for b in &boxes {
        let bb = &mut block_boxes[b.block as usize];
        *bb = (bb.0.min(b.min), bb.1.max(b.max));
    }
    let near_another = |x: &CellBox| {
        block_boxes.iter().enumerate().any(|(k, (lo, hi))| {
            k != x.block as usize && x.min.cmple(*hi).all() && x.max.cmpge(*lo).all()
        })
    };
    let hash = BoxHash::build(&boxes);
    let mut pairs: HashMap<[u32; 2], usize> = HashMap::new();
    let mut cells = 0;
    for x in boxes.iter().filter(|x| near_another(x)) {
        let nodes = mesh.cell_nodes(x.cell).map(|n| p[n]);
        let centre = nodes.iter().sum::<DVec3>() / 8.0;
        let samples = std::iter::once(centre).chain(nodes.iter().map(|q| 0.5 * (*q + centre)));
        let mut found: BTreeSet<u32> = BTreeSet::new();
        for s in samples {
            for y in hash.containing(&boxes, s) {
                let other = &boxes[y];
                if other.block != x.block
                    && !found.contains(&other.block)
                    && strictly_inside(grid, mesh, other, s)
                {
                    found.insert(other.block);
                }
            }
        }
        if !found.is_empty() {
            cells += 1;
        }
        for b in found {
            let key = [x.block.min(b), x.block.max(b)];
            *pairs.entry(key).or_default() += 1;
        }
    }
    let mut between: Vec<BlockOverlap> = pairs
        .into_iter()
        .map(|(blocks, cells)| BlockOverlap { blocks, cells })
        .collect();
    between.sort_by_key(|b| b.blocks);
    OverlapReport { cells, between }
}

/// Whether `s` is on the inner side of every triangle plane of the cell by
/// 10⁻³ of its box diagonal (triangles of zero area say nothing).
fn strictly_inside(grid: &CurvilinearGrid, mesh: &PeelingMesh, cell: &CellBox, s: DVec3) -> bool {
    let margin = 1e-3 * (cell.max - cell.min).length();
    let p = grid.positions();
    (0..TRIANGLES_PER_CELL).all(|rel| {
        let [a, b, c] = mesh
            .triangle_nodes(cell.cell * TRIANGLES_PER_CELL + rel)
            .map(|n| p[n]);
        let n = (b - a).cross(c - a);
        let len = n.length();
        // Outward normals (CCW seen from outside): inside means negative.
        len == 0.0 || n.dot(s - a) / len < -margin
    })
}

/// Cell boxes hashed at the level of their largest extent; a box spans at
/// most two buckets per axis at its level.
struct BoxHash {
    buckets: HashMap<(i32, [i64; 3]), Vec<usize>>,
    levels: Vec<i32>,
}

impl BoxHash {
    fn level(b: &CellBox) -> i32 {
        hash_level((b.max - b.min).max_element())
    }
    fn key(p: DVec3, size: f64) -> [i64; 3] {
        hash_key(p, size)
    }
    fn build(boxes: &[CellBox]) -> Self {
        let mut buckets: HashMap<(i32, [i64; 3]), Vec<usize>> = HashMap::new();
        let mut levels = BTreeSet::new();
        for (i, b) in boxes.iter().enumerate() {
            let l = Self::level(b);
            levels.insert(l);
            let size = 2f64.powi(l);
            let (lo, hi) = (Self::key(b.min, size), Self::key(b.max, size));
            for z in lo[2]..=hi[2] {
                for y in lo[1]..=hi[1] {
                    for x in lo[0]..=hi[0] {
                        buckets.entry((l, [x, y, z])).or_default().push(i);
                    }
                }
            }
        }
        BoxHash {
            buckets,
            levels: levels.into_iter().collect(),
        }
    }
    /// Boxes that contain `p`.
    fn containing<'a>(
        &'a self,
        boxes: &'a [CellBox],
        p: DVec3,
    ) -> impl Iterator<Item = usize> + 'a {
        self.levels.iter().flat_map(move |&l| {
            self.buckets
                .get(&(l, Self::key(p, 2f64.powi(l))))
                .into_iter()
                .flatten()
                .copied()
                .filter(move |&i| p.cmpge(boxes[i].min).all() && p.cmple(boxes[i].max).all())
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::grid::multiblock::{self, BlockData};
    use crate::grid::{synthetic, GridKind};

    fn block(g: &CurvilinearGrid, offset: DVec3) -> BlockData {
        BlockData {
            node_dims: g.node_dims(),
            positions: g.positions().iter().map(|p| *p + offset).collect(),
            scalars: g.scalars().to_vec(),
            iblank: None,
        }
    }

    /// Two unit-spaced 2×2×2 blocks: touching at x = 2 nothing overlaps;
    /// moved half a cell into each other, the two layers of cells at the
    /// overlap do (4 cells of each block).
    #[test]
    fn touching_blocks_do_not_overlap_and_overset_ones_do() {
        let g = synthetic::rectilinear(2, 2, 2);
        for (shift, cells) in [(2.0, 0), (1.5, 8)] {
            let blocks = vec![
                block(&g, DVec3::ZERO),
                block(&g, DVec3::new(shift, 0.0, 0.0)),
            ];
            let grid = multiblock::assemble("pair", GridKind::Curvilinear, blocks, "s").unwrap();
            let mesh = PeelingMesh::new(&grid);
            let r = detect(&grid, &mesh);
            assert_eq!(r.cells, cells, "shift {shift}: {r:?}");
            if cells > 0 {
                assert_eq!(
                    r.between,
                    vec![BlockOverlap {
                        blocks: [0, 1],
                        cells
                    }]
                );
            }
        }
    }
}
