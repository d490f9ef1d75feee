//! Several structured blocks rendered as one scene.
//!
//! The renderer works on one lattice of cells (§3.1: cell IDs, the LUT and
//! the GL's vertex layout all follow from one set of dims). A multi-block
//! grid is therefore laid out as one lattice: the blocks are stacked along
//! k, each in a box of the lattice's index space starting at node
//! (0, 0, k₀), with one layer of cells between consecutive blocks. Cells in
//! no block are *void*: `PeelingMesh` gives real cells no neighbour through
//! a face toward a void cell, so that face is on the block's boundary, and
//! seam detection (`preprocess::seams`) connects it to the coincident face
//! of another block, if any. A ray thus crosses from block to block through
//! the seam table, as through LOX Post's periodic seam, and ends or
//! re-enters where a block's face touches no other block.
//!
//! Lattice nodes that belong to no block (the padding of a block narrower
//! than the widest, in i or j) copy the nearest node of their block, so
//! they add nothing to the bounds or the scalar range and the cells between
//! them have no volume. The layer between two blocks joins the top plane of
//! one to the bottom plane of the next: those cells are void but not flat
//! when the blocks do not touch there. They are never drawn from the hull
//! and no ray enters them through a face; only the all-cells entry pass for
//! an eye inside the grid's bounds draws every lattice cell, so `render`
//! refuses that view for a multi-block grid.

use super::{checked_node_count, CurvilinearGrid, GridBlock, GridKind, MAX_NODES};
use crate::error::{Error, Result};
use glam::DVec3;

/// One block to assemble: node dims, positions and scalars (i fastest) and
/// optional iblank.
#[derive(Clone, Debug)]
pub struct BlockData {
    pub node_dims: [usize; 3],
    pub positions: Vec<DVec3>,
    pub scalars: Vec<f32>,
    pub iblank: Option<Vec<i32>>,
}

/// Assembles `blocks` into one grid. One block gives exactly the grid
/// `CurvilinearGrid::new` gives (no void cells); several are stacked along k
/// as the module doc says. iblank is kept only when every block has it.
pub fn assemble(
    name: &str,
    kind: GridKind,
    blocks: Vec<BlockData>,
    scalar_name: &str,
) -> Result<CurvilinearGrid> {
    for (b, block) in blocks.iter().enumerate() {
        let n = checked_node_count(&format!("{name}, block {b}"), block.node_dims)?;
        if block.positions.len() != n || block.scalars.len() != n {
            return Err(Error::grid(
                name,
                format!("{n} positions and scalars in block {b}"),
                format!("{} and {}", block.positions.len(), block.scalars.len()),
            ));
        }
    }
    let mut blocks = blocks;
    match blocks.len() {
        0 => Err(Error::grid(name, "at least one block", "none")),
        1 => {
            let b = blocks.pop().expect("one block");
            CurvilinearGrid::new(
                name,
                kind,
                b.node_dims,
                b.positions,
                b.scalars,
                scalar_name,
                b.iblank,
            )
        }
        _ => stack(name, kind, &blocks, scalar_name),
    }
}

/// The lattice that holds every block stacked along k: (max ni, max nj,
/// Σ nk), block b starting at k₀ = Σ of the nk before it.
fn stack(
    name: &str,
    kind: GridKind,
    blocks: &[BlockData],
    scalar_name: &str,
) -> Result<CurvilinearGrid> {
    let ni = blocks.iter().map(|b| b.node_dims[0]).max().expect("blocks");
    let nj = blocks.iter().map(|b| b.node_dims[1]).max().expect("blocks");
    let nk: usize = blocks.iter().map(|b| b.node_dims[2]).sum();
    let nodes = ni
        .checked_mul(nj)
        .and_then(|n| n.checked_mul(nk))
        .filter(|&n| n <= MAX_NODES)
        .ok_or_else(|| {
            Error::grid(
                name,
                format!("at most {MAX_NODES} lattice nodes for the stacked blocks"),
                format!("{ni}×{nj}×{nk}"),
            )
        })?;
    let mut positions = Vec::with_capacity(nodes);
    let mut scalars = Vec::with_capacity(nodes);
    let keep_iblank = blocks.iter().all(|b| b.iblank.is_some());
    let mut iblank = Vec::with_capacity(if keep_iblank { nodes } else { 0 });
    let mut placed = Vec::with_capacity(blocks.len());
    let mut k0 = 0;
    for b in blocks {
        let [bi, bj, bk] = b.node_dims;
        for k in 0..bk {
            for j in 0..nj {
                for i in 0..ni {
                    // Padding copies the block's nearest node (module doc).
                    let n = i.min(bi - 1) + bi * (j.min(bj - 1) + bj * k);
                    positions.push(b.positions[n]);
                    scalars.push(b.scalars[n]);
                    if keep_iblank {
                        iblank.push(b.iblank.as_ref().expect("kept")[n]);
                    }
                }
            }
        }
        placed.push(GridBlock {
            node_dims: b.node_dims,
            node_offset: [0, 0, k0],
        });
        k0 += bk;
    }
    CurvilinearGrid::new(
        name,
        kind,
        [ni, nj, nk],
        positions,
        scalars,
        scalar_name,
        keep_iblank.then_some(iblank),
    )?
    .with_blocks(placed)
}

/// The block of `grid` whose lattice box starts at `block.node_offset`, as
/// positions and scalars of its own (the inverse of [`assemble`]).
pub fn block_data(grid: &CurvilinearGrid, block: &GridBlock) -> BlockData {
    let [bi, bj, bk] = block.node_dims;
    let o = block.node_offset;
    let mut positions = Vec::with_capacity(bi * bj * bk);
    let mut scalars = Vec::with_capacity(bi * bj * bk);
    for k in 0..bk {
        for j in 0..bj {
            for i in 0..bi {
                let n = grid.node_index(o[0] + i, o[1] + j, o[2] + k);
                positions.push(grid.positions()[n]);
                scalars.push(grid.scalars()[n]);
            }
        }
    }
    BlockData {
        node_dims: block.node_dims,
        positions,
        scalars,
        iblank: None,
    }
}

/// Splits a single-block `grid` at index planes along `axis`: block b holds
/// the nodes `cuts[b] ..= cuts[b + 1]` (with 0 and the last index added),
/// so each interior plane is stored in both blocks it separates, as
/// multi-block files store shared faces. For tests and for writing
/// multi-block files.
pub fn split_at_planes(
    grid: &CurvilinearGrid,
    axis: usize,
    cuts: &[usize],
) -> Result<Vec<BlockData>> {
    let dims = grid.node_dims();
    let mut bounds = vec![0];
    bounds.extend_from_slice(cuts);
    bounds.push(dims[axis] - 1);
    if bounds.windows(2).any(|w| w[1] <= w[0]) || axis > 2 {
        return Err(Error::grid(
            grid.name(),
            format!(
                "increasing cut planes strictly inside 0..{} along axis {axis}",
                dims[axis] - 1
            ),
            format!("{cuts:?}"),
        ));
    }
    Ok(bounds
        .windows(2)
        .map(|w| {
            let mut node_dims = dims;
            node_dims[axis] = w[1] - w[0] + 1;
            let mut node_offset = [0; 3];
            node_offset[axis] = w[0];
            let mut b = block_data(
                grid,
                &GridBlock {
                    node_dims,
                    node_offset,
                },
            );
            b.iblank = grid.iblank().map(|ib| {
                let [bi, bj, bk] = node_dims;
                let mut v = Vec::with_capacity(bi * bj * bk);
                for k in 0..bk {
                    for j in 0..bj {
                        for i in 0..bi {
                            let o = node_offset;
                            v.push(ib[grid.node_index(o[0] + i, o[1] + j, o[2] + k)]);
                        }
                    }
                }
                v
            });
            b
        })
        .collect())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::grid::synthetic;

    #[test]
    fn one_block_is_the_plain_grid() {
        let g = synthetic::warped(3, 4, 2, 0.1);
        let blocks = split_at_planes(&g, 0, &[]).unwrap();
        let a = assemble(g.name(), g.kind(), blocks, g.scalar_name()).unwrap();
        assert!(a.blocks().is_empty());
        assert_eq!(a.positions(), g.positions());
        assert_eq!(a.scalars(), g.scalars());
    }

    #[test]
    fn stacked_blocks_keep_their_nodes_and_cells() {
        let g = synthetic::warped(5, 4, 3, 0.1); // 6×5×4 nodes
        let blocks = split_at_planes(&g, 0, &[2]).unwrap();
        assert_eq!(blocks[0].node_dims, [3, 5, 4]);
        assert_eq!(blocks[1].node_dims, [4, 5, 4]);
        let a = assemble("two", g.kind(), blocks.clone(), "s").unwrap();
        assert_eq!(a.node_dims(), [4, 5, 8]);
        assert_eq!(a.block_cell_count(), g.cell_count());
        for (b, placed) in blocks.iter().zip(a.blocks()) {
            let back = block_data(&a, placed);
            assert_eq!(back.positions, b.positions);
            assert_eq!(back.scalars, b.scalars);
        }
        // The layer between the blocks and block 0's padding column are void.
        assert!(a.is_void_cell([0, 0, 3]));
        assert!(a.is_void_cell([2, 0, 0]));
        assert!(!a.is_void_cell([1, 0, 0]) && !a.is_void_cell([2, 0, 4]));
        assert_eq!(a.bounds(), g.bounds());
    }

    #[test]
    fn bad_cuts_are_refused() {
        let g = synthetic::warped(5, 4, 3, 0.1);
        for cuts in [&[0][..], &[5], &[3, 2], &[2, 2]] {
            assert!(split_at_planes(&g, 0, cuts).is_err(), "{cuts:?}");
        }
    }
}
