//! When the rasteriser's answer does not let rays progress: edge ties and
//! stuck rays. Neither is in the paper; both keep the GL as the source of
//! every intersection.
//!
//! **Edge ties.** A ray legitimately waits for a cell it has already passed
//! (Figure 5's green rays): that cell's exit face lies at or in front of the
//! ray's own position. A face of *another* cell seen *beyond* the ray's
//! position cannot exist in a grid of non-overlapping convex cells: the
//! pixel centre lies within the vertex snapping (1/256 px) of an edge that
//! the ray's true exit face shares with a neighbouring active cell's back
//! face, and the fill rule gave the pixel to the neighbour. Waiting on it
//! deadlocks (the neighbour's rays wait for this ray's cell, whose exit
//! face coincides with their entry). Measured at 256² with the presets:
//! Blunt Fin 28 such rays, LOX Post 74, Neghip 165; without a remedy 78 %,
//! 95 % and 99 % of their rays end up waiting forever. Remedy, in the same
//! iteration: draw only the tied rays' own cells once more, ID and value
//! passes, with a per-pixel cell filter that keeps at a tied pixel only the
//! fragments of its ray's cell (`GridPasses::set_cell_filter`); the tied
//! rays then see what an exact rasteriser would have shown them, their own
//! exit face, and advance as the paper says.
//!
//! The same re-pass serves two more kinds of rays that could never move on
//! their own: *blind* rays, which see nothing at all although their own
//! cell was drawn (their cell does not cover their pixel: the ray was put
//! into it by a tie); if the re-pass shows them nothing either, they are
//! given up at once (counted in `stuck_rays`). And rays on a *cycle of
//! waits*: cell c's ray waits for d, d's for e, …, back to c. Nothing on the
//! cycle can ever be vacated, and every ray behind it waits too (observed
//! on Neghip: one ray whose entry was a tie at a hull edge held the wrong
//! top cell from iteration 1, and ~2000 rays queued behind it until no ray
//! advanced at iteration 187). Every iteration builds the wait-for graph of
//! cells (an edge c → d for each ray in c waiting for d) and finds its
//! strongly connected components (Tarjan, O(cells + waiting rays)); the
//! waiting rays inside a component of two or more cells go to the re-pass.
//! A wait that is not on a cycle is left alone, so the paper's schedule is
//! unchanged wherever it can finish.
//!
//! **Stuck rays.** An iteration that advances no ray would repeat forever.
//! [`resolve_stuck_rays`] is the hook the loop calls then (and at the
//! iteration cap); [`StuckRayPolicy`] says what it does.

use super::cpu_step::cpu_step;
use super::pass_state::PassState;
use super::passes::CellFilter;
use super::peeling::{step_ray, LoopBuffers, PeelInputs, Step};
use super::rays::{RayStatus, Rays};
use super::rle::ImageRle;
use super::{timed, FrameView, FrameWork, GridPasses};
use crate::error::Result;
use crate::gl::NO_TRIANGLE;
use crate::grid::CurvilinearGrid;
use crate::preprocess::PeelingMesh;

/// What a re-pass did.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Repass {
    pub advanced: usize,
    pub rendered_cells: usize,
    /// Rays that saw nothing even in their own cell, and whose exact CPU
    /// step found no exit either: given up.
    pub given_up: usize,
    /// Rays the exact CPU step moved on (rule B).
    pub cpu_steps: usize,
}

/// The re-pass (see the module comment) for the rays in `buffers.ties`.
pub fn resolve_edge_ties(
    passes: &mut GridPasses,
    input: &PeelInputs<'_>,
    work: &mut FrameWork<'_>,
    rays: &mut Rays,
    _rle: &mut ImageRle,
    buffers: &mut LoopBuffers,
) -> Result<Repass> {
    timed(&mut work.cpu_time, || {
        buffers.collect_tie_cells(rays);
        buffers.tie_list.clear();
        for &cell in &buffers.tie_cells {
            buffers.tie_list.push_cell(input.geometry, cell);
        }
        buffers.held.clear();
        buffers.held.resize(passes.ids.len(), NO_TRIANGLE);
        buffers.floors.clear();
        buffers.floors.resize(passes.ids.len(), -1.0);
        for &r in &buffers.ties {
            let ray = &rays.rays[r as usize];
            buffers.held[ray.pixel as usize] = ray.cell;
            buffers.floors[ray.pixel as usize] = ray.depth + work.view.depth_tolerance;
        }
    });
    let filter = CellFilter {
        cells: &buffers.held,
        floors: &buffers.floors,
    };
    draw_filtered(passes, work, &buffers.tie_list, filter)?;
    // Only the tied rays read this pass: every other pixel was unfiltered
    // and saw just the few tie cells.
    let mut outcome = Repass {
        rendered_cells: buffers.tie_cells.len(),
        ..Repass::default()
    };
    timed(&mut work.cpu_time, || {
        for &r in &buffers.ties {
            match step_ray(&passes.readback(), &work.view, input, rays.get_mut(r)) {
                Step::Advanced => outcome.advanced += 1,
                // Filtered, the pixel shows its own cell or nothing: rule B,
                // the exact CPU step (or give up when the fallback is off).
                _ if input.exact_fallback => {
                    outcome.cpu_steps += 1;
                    if cpu_step(&work.view, input, rays.get_mut(r)) == Step::Advanced {
                        outcome.advanced += 1;
                    } else {
                        outcome.given_up += 1;
                    }
                }
                _ => {
                    rays.rays[r as usize].status = RayStatus::Stuck;
                    outcome.given_up += 1;
                }
            }
        }
    });
    Ok(outcome)
}

/// Scratch of [`find_wait_cycles`], reused from iteration to iteration.
#[derive(Default)]
pub struct WaitGraph {
    /// Per grid cell: its node (index in the active list); valid for the
    /// active cells of the current iteration only.
    node_of: Vec<u32>,
    /// (from, to) node of every wait, in the order of `LoopBuffers::waits`.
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
/// comment) and appends them to `buffers.ties`.
pub fn find_wait_cycles(rays: &Rays, buffers: &mut LoopBuffers) {
    const UNSEEN: u32 = u32::MAX;
    if buffers.waits.is_empty() {
        return;
    }
    let n = buffers.active_cells.len();
    let g = &mut buffers.graph;
    // Nodes are the active cells (both ends of every wait were drawn, so
    // both are active): cell → node through a per-cell table.
    let cells_needed = buffers.active_cells.last().map_or(0, |&c| c as usize + 1);
    if g.node_of.len() < cells_needed {
        g.node_of.resize(cells_needed, UNSEEN);
    }
    for (i, &c) in buffers.active_cells.iter().enumerate() {
        g.node_of[c as usize] = i as u32;
    }
    g.edges.clear();
    for &(r, to) in &buffers.waits {
        g.edges.push((
            g.node_of[rays.rays[r as usize].cell as usize],
            g.node_of[to as usize],
        ));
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
    // Waits inside a component of two or more cells are on a cycle.
    for (&(r, _), &(a, b)) in buffers.waits.iter().zip(&g.edges) {
        let c = g.component[a as usize];
        if c != UNSEEN && c == g.component[b as usize] && g.component_size[c as usize] >= 2 {
            buffers.ties.push(r);
        }
    }
}

/// Uploads `list` and draws the ID pass (and the value pass when values
/// are needed) without culling, with the per-pixel cell filter.
fn draw_filtered(
    passes: &mut GridPasses,
    work: &mut FrameWork<'_>,
    list: &super::geometry::TriangleList,
    filter: CellFilter<'_>,
) -> Result<()> {
    timed(&mut work.gl_time, || -> Result<()> {
        passes.upload(list)?;
        passes.set_cell_filter(Some(filter))?;
        passes.pass(
            &work.view.view_projection,
            PassState::OWN_CELL,
            work.view.need_values,
        )?;
        passes.set_cell_filter(None)
    })
}

/// What to do when an iteration advances no ray although rays remain (the
/// next iteration would render the same cells and see the same triangles
/// forever), or when the iteration cap is reached. Causes: visibility
/// cycles, non-convex cells, cracks, ties the tie re-pass left unresolved.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
#[non_exhaustive]
pub enum StuckRayPolicy {
    /// Draw the render list once more, ID and value passes, keeping at
    /// every pixel only the fragments of the cell its own ray holds, and
    /// advance every ray that then sees its own exit face. The GL still
    /// finds each intersection. If none advances even then, every remaining
    /// ray takes one exact CPU step (`cpu_step`, rule B of
    /// reference/stability.md); only a ray the CPU step cannot place either
    /// is given up.
    #[default]
    OwnCellPass,
    /// Give up at once: finish every remaining ray with what it has.
    Stop,
}

/// Why the loop called the policy.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum StuckReason {
    /// An iteration advanced no ray.
    NoProgress,
    /// The iteration cap was reached (always given up).
    IterationCap,
}

/// Everything a policy may look at: the last readbacks (per pixel: the ID,
/// depth and value seen), the frame (camera, transfer function, integration
/// settings) and the grid.
pub struct StuckContext<'a, 'f> {
    pub reason: StuckReason,
    pub grid: &'a CurvilinearGrid,
    pub mesh: &'a PeelingMesh,
    pub view: &'a FrameView<'f>,
    pub ids: &'a [u32],
    pub depth: &'a [f32],
    pub values: &'a [f32],
}

/// What the stuck-ray policy did.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct StuckOutcome {
    /// Rays it advanced (the loop goes on when > 0).
    pub advanced: usize,
    /// Rays it gave up on.
    pub given_up: usize,
    /// Cells it drew.
    pub rendered_cells: usize,
    /// Rays the exact CPU step moved on (rule B).
    pub cpu_steps: usize,
}

/// Gives up on every active ray (status Stuck, out of the RLE); returns how
/// many. The last resort of every policy.
pub fn give_up_stuck_rays(
    _context: &StuckContext<'_, '_>,
    rays: &mut Rays,
    rle: &mut ImageRle,
) -> usize {
    let stuck = rle.active_rays();
    for r in rle.rays().collect::<Vec<_>>() {
        rays.rays[r as usize].status = RayStatus::Stuck;
    }
    rle.retain(|_| false);
    stuck
}

/// The hook the loop calls for stuck rays (see [`StuckRayPolicy`]).
/// `buffers.active_cells` still holds the iteration's render list.
#[allow(clippy::too_many_arguments)]
pub fn resolve_stuck_rays(
    policy: StuckRayPolicy,
    reason: StuckReason,
    passes: &mut GridPasses,
    input: &PeelInputs<'_>,
    work: &mut FrameWork<'_>,
    rays: &mut Rays,
    rle: &mut ImageRle,
    buffers: &mut LoopBuffers,
) -> Result<StuckOutcome> {
    let mut outcome = StuckOutcome::default();
    if policy == StuckRayPolicy::OwnCellPass && reason == StuckReason::NoProgress {
        timed(&mut work.cpu_time, || {
            buffers.held.clear();
            buffers.held.resize(passes.ids.len(), NO_TRIANGLE);
            buffers.floors.clear();
            buffers.floors.resize(passes.ids.len(), -1.0);
            for r in rle.rays() {
                let ray = &rays.rays[r as usize];
                buffers.held[ray.pixel as usize] = ray.cell;
                buffers.floors[ray.pixel as usize] = ray.depth + work.view.depth_tolerance;
            }
            // All twelve triangles of every active cell: this pass does not
            // cull, so the CPU cull's list would lack the front faces.
            buffers.tie_list.clear();
            for &cell in &buffers.active_cells {
                buffers.tie_list.push_cell(input.geometry, cell);
            }
        });
        let filter = CellFilter {
            cells: &buffers.held,
            floors: &buffers.floors,
        };
        draw_filtered(passes, work, &buffers.tie_list, filter)?;
        outcome.rendered_cells = buffers.active_cells.len();
        outcome.advanced = timed(&mut work.cpu_time, || {
            let mut advanced = 0;
            for run in rle.runs() {
                for r in run.ray..run.ray + run.len {
                    if step_ray(&passes.readback(), &work.view, input, rays.get_mut(r))
                        == Step::Advanced
                    {
                        advanced += 1;
                    }
                }
            }
            rle.retain(|r| rays.rays[r as usize].is_active());
            advanced
        });
    }
    // Rule B: nothing advanced even in the own-cell pass: every remaining
    // ray takes one exact CPU step, so the iteration advances them all.
    if outcome.advanced == 0 && !rle.is_empty() && input.exact_fallback {
        timed(&mut work.cpu_time, || {
            for r in rle.rays().collect::<Vec<_>>() {
                outcome.cpu_steps += 1;
                if cpu_step(&work.view, input, rays.get_mut(r)) == Step::Advanced {
                    outcome.advanced += 1;
                } else {
                    outcome.given_up += 1;
                }
            }
            rle.retain(|r| rays.rays[r as usize].is_active());
        });
    }
    if outcome.advanced == 0 && !rle.is_empty() {
        let context = StuckContext {
            reason,
            grid: input.grid,
            mesh: input.mesh,
            view: &work.view,
            ids: &passes.ids,
            depth: &passes.depth,
            values: &passes.values,
        };
        outcome.given_up += give_up_stuck_rays(&context, rays, rle);
    }
    Ok(outcome)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::peel::rays::RayState;

    /// Cells 1 → 2 → 3 → 1 wait on each other (a cycle); 4 → 1 and 5 → 4
    /// wait behind it (a chain, not a cycle); 6 ↔ 7 is a second cycle.
    /// Only the rays on the two cycles are picked.
    #[test]
    fn only_waits_on_a_cycle_are_picked() {
        let holds = [1u32, 2, 3, 4, 5, 6, 7];
        let waits_for = [2u32, 3, 1, 1, 4, 7, 6];
        let mut rays = Rays::default();
        rays.clear(false);
        for (pixel, &cell) in holds.iter().enumerate() {
            rays.push(RayState::entering(pixel as u32, cell, 0.0, 0.0, 0.0));
        }
        let mut buffers = LoopBuffers::default();
        buffers.active_cells = vec![1, 2, 3, 4, 5, 6, 7];
        buffers.waits = waits_for
            .iter()
            .enumerate()
            .map(|(r, &c)| (r as u32, c))
            .collect();
        find_wait_cycles(&rays, &mut buffers);
        let mut picked = buffers.ties.clone();
        picked.sort();
        assert_eq!(picked, vec![0, 1, 2, 5, 6]);
        // No cycle, nothing picked.
        buffers.ties.clear();
        buffers.waits = vec![(0, 2), (1, 3), (3, 1)];
        find_wait_cycles(&rays, &mut buffers);
        assert!(buffers.ties.is_empty(), "{:?}", buffers.ties);
    }
}
