//! What `render` says about how a grid's faces are joined: faces joined
//! (and joined per face only), nodes welded, coincident faces left apart
//! and why, near misses, cells of two blocks that overlap, and the iblank.
//! Printed in the summary, written under `joins` in `--stats`, and turned
//! into warnings on stderr where something may be drawn wrong (a near miss,
//! an overlap, a join refused).

use super::overlap::OverlapReport;
use super::seams::{NearMiss, SeamReport};
use super::PeelingMesh;
use crate::grid::iblank::{self, IblankCounts};
use crate::grid::{CoordinatePrecision, CurvilinearGrid};
use std::collections::BTreeMap;
use std::fmt::Write;

/// Near misses between one pair of blocks.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct BlockNearMisses {
    pub blocks: [u32; 2],
    pub face_pairs: usize,
    pub min_distance: f64,
    pub max_distance: f64,
    /// The largest distance over the faces' longest edge.
    pub max_share_of_edge: f64,
}

/// The joins of one grid as rendered (see the module doc).
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct JoinReport {
    pub blocks: usize,
    pub coordinate_precision: CoordinatePrecision,
    /// Face counts of the matcher (`preprocess::seams`), as this frame
    /// joins them (with `--seams off` a block's own seam is `open`).
    pub faces: SeamReport,
    /// Joined copies moved onto one position before rendering, and the
    /// farthest apart any were.
    pub welded_nodes: usize,
    pub max_weld_distance: f64,
    pub near_misses: Vec<BlockNearMisses>,
    pub overlap: OverlapReport,
    /// iblank node classes (OVERFLOW conventions, `grid::iblank`) and the
    /// cells left out for their hole nodes; `None` without an iblank.
    pub iblank: Option<IblankCounts>,
    pub blanked_cells: usize,
}

impl JoinReport {
    /// The report of `grid` rendered with `mesh`; `overlap` from
    /// `preprocess::overlap::detect`.
    pub fn new(grid: &CurvilinearGrid, mesh: &PeelingMesh, overlap: OverlapReport) -> JoinReport {
        let welded = grid.welded();
        let blanked_cells = match grid.iblank() {
            Some(_) => (0..mesh.cell_count() as u32)
                .filter(|&c| grid.is_blanked_cell(mesh.lattice.cell_coords(c)))
                .filter(|&c| {
                    let coords = mesh.lattice.cell_coords(c);
                    grid.blocks().is_empty() || grid.block_of_cell(coords).is_some()
                })
                .count(),
            None => 0,
        };
        JoinReport {
            blocks: grid.blocks().len().max(1),
            coordinate_precision: grid.coordinate_precision(),
            faces: mesh.seams.report(),
            welded_nodes: welded.nodes,
            max_weld_distance: welded.max_distance,
            near_misses: by_block_pair(mesh.seams.near_misses()),
            overlap,
            iblank: grid.iblank().map(iblank::count),
            blanked_cells,
        }
    }

    /// Nothing to say: one block, nothing joined or nearly so, no iblank.
    pub fn is_empty(&self) -> bool {
        let f = &self.faces;
        self.blocks == 1
            && f.joined_pairs() + f.open_face_pairs + f.same_side_pairs + f.ambiguous_faces == 0
            && f.sliver_pairs + f.merging_pairs + f.near_miss_pairs == 0
            && self.overlap.cells == 0
            && self.iblank.is_none()
    }

    /// The summary's lines (newline-ended), the first headed `joins`.
    pub fn describe(&self) -> String {
        let f = &self.faces;
        let mut out = String::new();
        let o = &mut out;
        let _ = write!(
            o,
            "joins            {} block(s), {} coordinates: {} face pairs joined ({} per face only: \
             diagonals disagree)",
            self.blocks,
            self.coordinate_precision.name(),
            f.joined_pairs(),
            f.mismatched_diagonal_pairs
        );
        if self.welded_nodes > 0 {
            let _ = write!(
                o,
                ", {} node copies welded (up to {:.2e} apart)",
                self.welded_nodes, self.max_weld_distance
            );
        }
        out.push('\n');
        let _ = writeln!(
            out,
            "                 coincident but left apart: {} overlapping (cells on one side), {} \
             ambiguous (three or more faces), {} slivers (cell thinner than the round-off), {} \
             that would merge two nodes of a cell, {} open (--seams off); {} faces of zero area",
            f.same_side_pairs,
            f.ambiguous_faces,
            f.sliver_pairs,
            f.merging_pairs,
            f.open_face_pairs,
            f.degenerate_faces
        );
        if let Some(line) = self.near_miss_line() {
            let _ = writeln!(out, "                 {line}");
        }
        if let Some(line) = self.overlap_line() {
            let _ = writeln!(out, "                 {line}");
        }
        if let Some(c) = &self.iblank {
            let _ = writeln!(
                out,
                "                 iblank: {} hole nodes ({} cells left out), {} fringe and {} \
                 orphan nodes (rendered), {} field nodes",
                c.holes, self.blanked_cells, c.fringes, c.orphans, c.field
            );
        }
        out
    }

    fn near_miss_line(&self) -> Option<String> {
        if self.near_misses.is_empty() {
            return None;
        }
        let pairs: usize = self.near_misses.iter().map(|n| n.face_pairs).sum();
        let lo = self
            .near_misses
            .iter()
            .map(|n| n.min_distance)
            .fold(f64::INFINITY, f64::min);
        let hi = self
            .near_misses
            .iter()
            .map(|n| n.max_distance)
            .fold(0.0, f64::max);
        let share = self
            .near_misses
            .iter()
            .map(|n| n.max_share_of_edge)
            .fold(0.0, f64::max);
        let between: Vec<String> = self
            .near_misses
            .iter()
            .map(|n| {
                format!(
                    "blocks {}–{}: {} (up to {:.2e})",
                    n.blocks[0], n.blocks[1], n.face_pairs, n.max_distance
                )
            })
            .collect();
        Some(format!(
            "near misses: {pairs} face pairs nearly coincide but are not joined, {lo:.2e} to \
             {hi:.2e} apart (up to {:.2} % of the faces' longest edge); {}",
            100.0 * share,
            between.join(", ")
        ))
    }

    fn overlap_line(&self) -> Option<String> {
        if self.overlap.cells == 0 {
            return None;
        }
        let between: Vec<String> = self
            .overlap
            .between
            .iter()
            .map(|b| format!("blocks {}–{}: {}", b.blocks[0], b.blocks[1], b.cells))
            .collect();
        Some(format!(
            "overlap: {} cells of one block overlap another block in volume (rendered once per \
             block); {}",
            self.overlap.cells,
            between.join(", ")
        ))
    }

    /// Warnings for stderr: what may be drawn wrong.
    pub fn warnings(&self) -> Vec<String> {
        let mut out = Vec::new();
        if let Some(line) = self.near_miss_line() {
            out.push(format!(
                "warning: {line}: rays cross a gap or an overlap there (the faces stay hull faces)"
            ));
        }
        if let Some(line) = self.overlap_line() {
            out.push(format!(
                "warning: {line}: a ray through it integrates that volume twice (an iblank with \
                 holes removes an overset overlap)"
            ));
        }
        let f = &self.faces;
        if f.sliver_pairs + f.merging_pairs + f.ambiguous_faces > 0 {
            out.push(format!(
                "warning: coincident faces left apart: {} slivers, {} that would merge two nodes \
                 of a cell, {} ambiguous; they stay hull faces",
                f.sliver_pairs, f.merging_pairs, f.ambiguous_faces
            ));
        }
        out
    }
}

/// Near misses grouped by their (ordered) pair of blocks.
fn by_block_pair(misses: &[NearMiss]) -> Vec<BlockNearMisses> {
    let mut groups: BTreeMap<[u32; 2], BlockNearMisses> = BTreeMap::new();
    for m in misses {
        let blocks = [m.blocks[0].min(m.blocks[1]), m.blocks[0].max(m.blocks[1])];
        let g = groups.entry(blocks).or_insert(BlockNearMisses {
            blocks,
            face_pairs: 0,
            min_distance: f64::INFINITY,
            max_distance: 0.0,
            max_share_of_edge: 0.0,
        });
        g.face_pairs += 1;
        g.min_distance = g.min_distance.min(m.distance);
        g.max_distance = g.max_distance.max(m.distance);
        g.max_share_of_edge = g.max_share_of_edge.max(m.share_of_edge);
    }
    groups.into_values().collect()
}
