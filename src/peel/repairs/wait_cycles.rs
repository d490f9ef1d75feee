//! Repair: wait cycles. Not in the paper.
//!
//! **Failure.** A waiting ray waits for a cell it has already passed; the
//! paper assumes that cell's rays are behind and will vacate it. Rays on a
//! *cycle of waits* never do: cell c's ray waits for d, d's for e, …, back
//! to c; nothing on the cycle is ever vacated, and every ray behind it waits
//! too. Observed on Neghip: one ray whose entry was a tie at a hull edge
//! held the wrong top cell from iteration 1, and ~2000 rays queued behind it
//! until no ray advanced at iteration 187; `stiff::cyclic_overlap` builds
//! one on purpose (reference/stability.md, phase 2 §5: "its wait cycle is
//! broken by the Tarjan re-pass").
//!
//! **Repair.** Every iteration builds the wait-for graph of cells (an edge
//! c → d for each ray in c waiting for d) and finds its strongly connected
//! components (Tarjan, O(cells + waiting rays)); the waiting rays inside a
//! component of two or more cells join the edge-tie re-pass
//! (`edge_ties`). A wait that is not on a cycle is left alone, so the
//! paper's schedule is unchanged wherever it can finish. Counted:
//! `FrameStats::deadlocked_rays`.

use super::repair::{Iteration, Repair, Shared};
use super::RepairKind;
use crate::peel::state::{timed, Step};

/// The repair (see the module comment), and its scratch.
#[derive(Default)]
pub struct WaitCycles {
    /// This iteration's waits that no earlier repair took.
    waits: Vec<Wait>,
    graph: WaitGraph,
}

impl Repair for WaitCycles {
    fn kind(&self) -> RepairKind {
        RepairKind::WaitCycle
    }

    fn takes(&self, step: Step) -> bool {
        matches!(step, Step::WaitsFor(_))
    }

    /// Records the waits (the edges of the wait-for graph), each with the
    /// cell its ray holds: read here, where the earlier repairs have just
    /// read the same ray, not later from a cold ray state.
    fn take(&mut self, r: u32, step: Step, it: &mut Iteration, _sh: &mut Shared) -> bool {
        let Step::WaitsFor(cell) = step else {
            return false;
        };
        self.waits.push(Wait {
            ray: r,
            holds: it.rays.rays[r as usize].cell,
            waits_for: cell,
        });
        true
    }

    /// The waits on a cycle join the re-pass.
    fn before_repass(&mut self, it: &mut Iteration, sh: &mut Shared) {
        let queued = sh.queue.len();
        timed(&mut it.work.cpu_time, || {
            find_wait_cycles(
                &it.buffers.active_cells,
                &self.waits,
                &mut self.graph,
                &mut sh.queue,
            )
        });
        let found = sh.queue.len() - queued;
        sh.queued_by
            .extend(std::iter::repeat_n(RepairKind::WaitCycle, found));
        it.summary.deadlocked_rays += found;
        self.waits.clear();
    }

    fn bytes(&self) -> usize {
        std::mem::size_of::<Wait>() * self.waits.capacity() + self.graph.bytes()
    }
}

/// One wait: ray `ray`, in cell `holds`, waits for cell `waits_for` (an
/// edge `holds` → `waits_for` of the wait-for graph).
#[derive(Clone, Copy, Debug)]
pub struct Wait {
    pub ray: u32,
    pub holds: u32,
    pub waits_for: u32,
}

/// Scratch of [`find_wait_cycles`], reused from iteration to iteration.
#[derive(Default)]
pub struct WaitGraph {
    /// Per grid cell: its node (index in the active list); valid for the
    /// active cells of the current iteration only.
    node_of: Vec<u32>,
    /// (from, to) node of every run of equal waits, in the order of the
    /// waits.
    edges: Vec<(u32, u32)>,
    /// CSR adjacency over active-cell indices.
    start: Vec<u32>,
    targets: Vec<u32>,
    /// Tarjan's state per node.
    index: Vec<u32>,
    low: Vec<u32>,
    on_stack: Vec<bool>,
    component: Vec<u32>,
    component_size: Vec<u32>,
    stack: Vec<u32>,
    calls: Vec<(u32, u32)>,
}

impl WaitGraph {
    pub fn bytes(&self) -> usize {
        4 * (self.start.capacity()
            + self.targets.capacity()
            + self.index.capacity()
            + self.low.capacity()
            + self.component.capacity()
            + self.component_size.capacity()
            + self.stack.capacity()
            + 2 * self.calls.capacity()
            + self.node_of.capacity()
            + 2 * self.edges.capacity())
            + self.on_stack.capacity()
    }
}

/// Finds the waiting rays that lie on a cycle of waits (see the module
/// comment) among `waits` (both cells of each active) and appends them to
/// `out`, in the order of `waits`.
pub fn find_wait_cycles(
    active_cells: &[u32],
    waits: &[Wait],
    g: &mut WaitGraph,
    out: &mut Vec<u32>,
) {
    const UNSEEN: u32 = u32::MAX;
    if waits.is_empty() {
        return;
    }
    let n = active_cells.len();
    // Nodes are the active cells (both ends of every wait were drawn, so
    // both are active): cell → node through a per-cell table.
    let cells_needed = active_cells.last().map_or(0, |&c| c as usize + 1);
    if g.node_of.len() < cells_needed {
        g.node_of.resize(cells_needed, UNSEEN);
    }
    for (i, &c) in active_cells.iter().enumerate() {
        g.node_of[c as usize] = i as u32;
    }
    // One edge per run of equal waits: neighbouring pixels mostly hold the
    // same cell and wait for the same cell, and a repeated edge changes no
    // component (the waits are still judged one by one, below).
    g.edges.clear();
    let mut previous = None;
    for wait in waits {
        let edge = (wait.holds, wait.waits_for);
        if previous != Some(edge) {
            g.edges
                .push((g.node_of[edge.0 as usize], g.node_of[edge.1 as usize]));
            previous = Some(edge);
        }
    }
    // Edges c → d, as CSR.
    g.start.clear();
    g.start.resize(n + 2, 0);
    for &(a, _) in &g.edges {
        g.start[a as usize + 2] += 1;
    }
    for i in 0..n {
        g.start[i + 2] += g.start[i + 1];
    }
    g.targets.clear();
    g.targets.resize(g.edges.len(), 0);
    // start[a + 1] is the fill cursor of node a; afterwards start[a] .. start[a + 1].
    for &(a, b) in &g.edges {
        let slot = &mut g.start[a as usize + 1];
        g.targets[*slot as usize] = b;
        *slot += 1;
    }
    g.start.truncate(n + 1);
    // Tarjan's strongly connected components, iteratively.
    g.index.clear();
    g.index.resize(n, UNSEEN);
    g.low.clear();
    g.low.resize(n, 0);
    g.on_stack.clear();
    g.on_stack.resize(n, false);
    g.component.clear();
    g.component.resize(n, UNSEEN);
    g.component_size.clear();
    g.stack.clear();
    let mut next_index = 0u32;
    for root in 0..n as u32 {
        if g.index[root as usize] != UNSEEN || g.start[root as usize] == g.start[root as usize + 1]
        {
            continue;
        }
        g.calls.clear();
        g.calls.push((root, g.start[root as usize]));
        g.index[root as usize] = next_index;
        g.low[root as usize] = next_index;
        next_index += 1;
        g.stack.push(root);
        g.on_stack[root as usize] = true;
        while let Some(&mut (v, ref mut edge)) = g.calls.last_mut() {
            let end = g.start[v as usize + 1];
            if *edge < end {
                let w = g.targets[*edge as usize];
                *edge += 1;
                if g.index[w as usize] == UNSEEN {
                    g.index[w as usize] = next_index;
                    g.low[w as usize] = next_index;
                    next_index += 1;
                    g.stack.push(w);
                    g.on_stack[w as usize] = true;
                    g.calls.push((w, g.start[w as usize]));
                } else if g.on_stack[w as usize] {
                    g.low[v as usize] = g.low[v as usize].min(g.index[w as usize]);
                }
                continue;
            }
            g.calls.pop();
            if let Some(&(parent, _)) = g.calls.last() {
                g.low[parent as usize] = g.low[parent as usize].min(g.low[v as usize]);
            }
            if g.low[v as usize] == g.index[v as usize] {
                let id = g.component_size.len() as u32;
                let mut size = 0;
                while let Some(w) = g.stack.pop() {
                    g.on_stack[w as usize] = false;
                    g.component[w as usize] = id;
                    size += 1;
                    if w == v {
                        break;
                    }
                }
                g.component_size.push(size);
            }
        }
    }
    // Waits inside a component of two or more cells are on a cycle (and
    // where there is no such component, none is).
    if g.component_size.iter().all(|&size| size < 2) {
        return;
    }
    for wait in waits {
        let a = g.node_of[wait.holds as usize];
        let c = g.component[a as usize];
        if c != UNSEEN
            && c == g.component[g.node_of[wait.waits_for as usize] as usize]
            && g.component_size[c as usize] >= 2
        {
            out.push(wait.ray);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Cells 1 → 2 → 3 → 1 wait on each other (a cycle); 4 → 1 and 5 → 4
    /// wait behind it (a chain, not a cycle); 6 ↔ 7 is a second cycle.
    /// Only the rays on the two cycles are picked, in the order of the waits.
    #[test]
    fn only_waits_on_a_cycle_are_picked() {
        let holds = [1u32, 2, 3, 4, 5, 6, 7];
        let waits_for = [2u32, 3, 1, 1, 4, 7, 6];
        let wait = |ray: usize, waits_for: u32| Wait {
            ray: ray as u32,
            holds: holds[ray],
            waits_for,
        };
        let active = [1, 2, 3, 4, 5, 6, 7];
        let waits: Vec<Wait> = waits_for
            .iter()
            .enumerate()
            .map(|(r, &c)| wait(r, c))
            .collect();
        let (mut graph, mut picked) = (WaitGraph::default(), Vec::new());
        find_wait_cycles(&active, &waits, &mut graph, &mut picked);
        assert_eq!(picked, vec![0, 1, 2, 5, 6]);
        // No cycle, nothing picked.
        picked.clear();
        let waits = [wait(0, 2), wait(1, 3), wait(3, 1)];
        find_wait_cycles(&active, &waits, &mut graph, &mut picked);
        assert!(picked.is_empty(), "{picked:?}");
        // Repeated waits (neighbouring pixels: same cell, same wait), next
        // to each other and apart, are each picked: ray 0's edge 1 → 2 three
        // times, ray 3's chain edge 4 → 1 twice, then the cycle closed.
        let waits = [
            wait(0, 2),
            wait(0, 2),
            wait(3, 1),
            wait(3, 1),
            wait(1, 3),
            wait(0, 2),
            wait(2, 1),
        ];
        find_wait_cycles(&active, &waits, &mut graph, &mut picked);
        assert_eq!(picked, vec![0, 0, 1, 0, 2]);
    }
}
