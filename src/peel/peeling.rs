//! §3.3 Parallel peeling, Figure 6 rows 10–19.
//!
//! Every iteration renders the *active* cells, the cells some ray holds on
//! to, all twelve triangles of each, with front-face culling and GL_LESS:
//! each pixel then shows the nearest exit face of any active cell. Per ray
//! (only the rays in the RLE):
//!
//! * it sees a triangle of its own cell (Triangle_ID / 12 = Cell_ID): the
//!   ray integrates from its current (distance, value) to that face's
//!   (distance, value) and moves on to the neighbour through the LUT;
//!   through a hull face it takes its re-entry if it has one left, else it
//!   is finished;
//! * it sees another cell's triangle, or nothing: it waits (Figure 5's green
//!   rays, blocked by rays that are behind).
//!
//! Rays also finish by early ray termination. Finished rays leave the RLE,
//! and the loop ends when no cell is active.
//!
//! Two things the paper does not mention, both in [`super::stuck`]: rays
//! that see another cell's face *beyond* their own position (a
//! rasterisation tie at a shared edge, which would deadlock) get their exit
//! from a small re-pass of their own cells in the same iteration; and an
//! iteration that advances no ray goes to the stuck-ray policy.

use super::cpu_step::cpu_step;
use super::geometry::{ExitFaceCuller, StaticGeometry, TriangleList, ALL_TRIANGLES};
use super::pass_state::PassState;
use super::passes::{GridPasses, Readback};
use super::rays::{RayMut, RayState, RayStatus, Rays};
use super::rle::ImageRle;
use super::stuck::{self, StuckRayPolicy, StuckReason};
use super::Pipeline;
use super::{timed, FrameView, FrameWork, IterationView};
use crate::error::{Error, Result};
use crate::gl::{Region, NO_TRIANGLE};
use crate::grid::CurvilinearGrid;
use crate::preprocess::{PeelingMesh, TRIANGLES_PER_CELL};
use crate::scene::TransferFunction;
use rayon::prelude::*;

/// Buffers the loop reuses from frame to frame (no allocation in the hot
/// loop once they have grown).
#[derive(Default)]
pub struct LoopBuffers {
    /// The render list of the coming iteration (rows 7 and 18), sorted.
    pub active_cells: Vec<u32>,
    /// Per cell: the `epoch` of the iteration that last listed it.
    stamp: Vec<u32>,
    epoch: u32,
    /// Per cell: drawn at least once this frame (distinct_cells).
    drawn: Vec<bool>,
    pub list: TriangleList,
    /// Rays (indices) for the re-pass: edge ties, blind rays, wait cycles.
    pub ties: Vec<u32>,
    /// (ray, cell it waits for) of the waiting rays this iteration.
    pub waits: Vec<(u32, u32)>,
    /// Scratch of the wait-cycle search.
    pub graph: stuck::WaitGraph,
    /// The tie re-pass: its cells, its triangle list, its per-pixel filter.
    pub tie_cells: Vec<u32>,
    pub tie_list: TriangleList,
    pub held: Vec<u32>,
    pub floors: Vec<f32>,
    /// Every ray's pixel (for rebuilding the RLE after re-entries).
    pub pixels: Vec<u32>,
    /// (ray, what it did) of this iteration's rays that did not simply
    /// advance, in ray order.
    pub steps: Vec<(u32, Step)>,
    /// The bounding box of the active rays' pixels this iteration.
    pub live_region: Option<Region>,
    /// Waiting rays past rule D's watchdog this iteration.
    pub watchdog_due: Vec<u32>,
}

impl LoopBuffers {
    pub fn bytes(&self) -> usize {
        4 * (self.active_cells.capacity()
            + self.stamp.capacity()
            + self.ties.capacity()
            + self.tie_cells.capacity()
            + self.held.capacity()
            + self.floors.capacity())
            + self.drawn.capacity()
            + self.list.bytes()
            + self.tie_list.bytes()
            + std::mem::size_of::<(u32, Step)>() * self.steps.capacity()
            + 8 * self.waits.capacity()
            + self.graph.bytes()
    }

    fn start_frame(&mut self, cells: usize) {
        if self.stamp.len() != cells {
            self.stamp = vec![0; cells];
            self.epoch = 0;
        }
        self.drawn.clear();
        self.drawn.resize(cells, false);
    }

    /// A fresh stamp for deduplicating cells.
    fn next_epoch(&mut self) -> u32 {
        if self.epoch == u32::MAX {
            self.stamp.iter_mut().for_each(|s| *s = 0);
            self.epoch = 0;
        }
        self.epoch += 1;
        self.epoch
    }

    /// Rows 7/18: the cells held by active rays, each once, in increasing ID
    /// order (a fixed draw order keeps equal-depth ties deterministic).
    /// In the same pass: the bounding box of the active rays' pixels (the
    /// scissor region), in `live_region`.
    fn collect_active_cells(&mut self, rays: &Rays, rle: &ImageRle, width: usize) {
        let epoch = self.next_epoch();
        self.active_cells.clear();
        let (mut x0, mut y0, mut x1, mut y1) = (usize::MAX, usize::MAX, 0, 0);
        for run in rle.runs() {
            // A run is consecutive pixel indices; it may wrap to later rows.
            let (first, last) = (run.pixel as usize, (run.pixel + run.len - 1) as usize);
            let (x, y) = (first % width, first / width);
            let (xl, yl) = (last % width, last / width);
            let (from, to) = if yl == y { (x, xl) } else { (0, width - 1) };
            x0 = x0.min(from);
            x1 = x1.max(to);
            y0 = y0.min(y);
            y1 = y1.max(yl);
            for r in run.ray..run.ray + run.len {
                let cell = rays.rays[r as usize].cell as usize;
                if self.stamp[cell] != epoch {
                    self.stamp[cell] = epoch;
                    self.active_cells.push(cell as u32);
                }
            }
        }
        self.active_cells.sort_unstable();
        self.live_region = (x0 != usize::MAX).then(|| Region {
            x: x0,
            y: y0,
            width: x1 + 1 - x0,
            height: y1 + 1 - y0,
        });
    }

    /// The cells held by the tied rays, each once, sorted.
    pub(super) fn collect_tie_cells(&mut self, rays: &Rays) {
        let epoch = self.next_epoch();
        self.tie_cells.clear();
        for &r in &self.ties {
            let cell = rays.rays[r as usize].cell as usize;
            if self.stamp[cell] != epoch {
                self.stamp[cell] = epoch;
                self.tie_cells.push(cell as u32);
            }
        }
        self.tie_cells.sort_unstable();
    }
}

/// Counts of one frame's peeling.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct PeelSummary {
    pub iterations: usize,
    pub rendered_cells: usize,
    pub distinct_cells: usize,
    pub stuck_rays: usize,
    /// Iterations in which no ray advanced and the stuck-ray policy stepped in.
    pub stuck_resolutions: usize,
    /// Rays whose exit came from a tie re-pass, and the re-passes drawn.
    pub edge_tie_rays: usize,
    pub edge_tie_passes: usize,
    /// Waiting rays on a cycle of waits, resolved by the same re-pass.
    pub deadlocked_rays: usize,
    /// Segments computed by the exact CPU step (rules B and C), and those
    /// of them the watchdog (rule D) ordered.
    pub cpu_steps: usize,
    pub watchdog_steps: usize,
    /// Re-entries found by the hull entry peel, and the peels drawn.
    pub reentries: usize,
    pub entry_peels: usize,
    /// Rays ended on a neighbour cycle (see `max_segments`).
    pub cycled_rays: usize,
    /// Rays the CPU step found off the grid (see `cpu_step`).
    pub off_grid_rays: usize,
    /// Triangles the exit passes sent to the GL, and those the CPU cull
    /// left out (`Pipeline::cpu_cull`).
    pub drawn_triangles: usize,
    pub culled_triangles: usize,
    /// Pixels the exit passes cleared, drew and read (`Pipeline::scissor`).
    pub pass_pixels: usize,
}

pub struct PeelInputs<'a> {
    pub grid: &'a CurvilinearGrid,
    pub mesh: &'a PeelingMesh,
    pub geometry: &'a StaticGeometry,
    pub pipeline: Pipeline,
    /// The threads the per-ray steps and the cull run on (`None`: rayon's
    /// global pool).
    pub pool: Option<&'a rayon::ThreadPool>,
    pub tf: &'a TransferFunction,
    pub stuck_policy: StuckRayPolicy,
    /// Resolve edge ties with a re-pass (off: the paper's literal waits).
    pub edge_tie_repass: bool,
    /// Rays the GL cannot move on take the exact CPU step (`cpu_step`)
    /// instead of being given up (on with the default stuck policy).
    pub exact_fallback: bool,
    /// Cells classified non-convex at the default tolerance (sorted): rule C
    /// applies in them.
    pub non_convex: &'a [u32],
    /// Rule D: a ray that waited more iterations than this takes the CPU step.
    pub watchdog_waits: u32,
    /// Find every re-entry by peeling the hull's front faces in depth order
    /// (issue 6.3) instead of the §3.2 GREATER pass's single one.
    pub all_reentries: bool,
    /// The hull (front faces: the entry peel draws it).
    pub hull: &'a TriangleList,
    /// n_max of `iteration_bound`: no ray of a valid grid has more segments.
    pub max_segments: usize,
    /// Past this many iterations the frame fails (`iteration_bound`).
    pub iteration_bound: usize,
}

/// The stated bound on iterations (stability.md §5): every iteration
/// advances at least one ray by one segment (rule A, or B/C by the CPU
/// step), and with the watchdog every active ray advances at least once in
/// W + 1 iterations, so iterations ≤ (W + 1) · max_r n_r. A line crosses a
/// cell bounded by 12 planar triangles at most 6 times (two triangles per
/// pass), so n_r ≤ 6 · N · (1 + number of its entries ≤ hull triangles);
/// we state it with n_r ≤ 6·N + hull: the cells crossed plus one entry step
/// per hull face.
pub fn iteration_bound(cells: usize, hull_triangles: usize, watchdog_waits: u32) -> usize {
    (watchdog_waits as usize + 1).saturating_mul(max_segments(cells, hull_triangles))
}

/// n_max: the most segments a ray can have in a valid grid (each cell
/// crossed at most 6 times, plus one entry per hull face); a ray past it is
/// ended (a neighbour cycle), which is what makes `iteration_bound` hold.
pub fn max_segments(cells: usize, hull_triangles: usize) -> usize {
    6 * cells + hull_triangles
}

/// Rule D's W: the cells along the three index axes (the paper's §4.1
/// bound on iterations for rectilinear grids, the largest Manhattan
/// distance), so no wait of a well-conditioned scene reaches it.
pub fn watchdog_waits(cell_dims: [usize; 3]) -> u32 {
    (cell_dims[0] + cell_dims[1] + cell_dims[2]) as u32
}

/// Rows 10–19.
pub fn peel(
    passes: &mut GridPasses,
    input: &PeelInputs<'_>,
    work: &mut FrameWork<'_>,
    rays: &mut Rays,
    rle: &mut ImageRle,
    buffers: &mut LoopBuffers,
    culler: &mut ExitFaceCuller,
    mut observer: Option<&mut dyn FnMut(&IterationView<'_>)>,
) -> Result<PeelSummary> {
    let mut summary = PeelSummary::default();
    buffers.start_frame(input.mesh.cell_count());
    let (width, height) = (work.view.camera.width, work.view.camera.height);
    culler.begin_frame(
        &work.view.view_projection,
        width,
        height,
        input.mesh.cell_count(),
    );
    loop {
        // Row 18 of the previous iteration (row 07 before the first): the
        // render list is every cell some ray still holds on to.
        timed(&mut work.cpu_time, || {
            buffers.collect_active_cells(rays, rle, width)
        });
        // Row 19: until the render list is empty.
        if buffers.active_cells.is_empty() {
            break;
        }
        // Rule §5 of stability.md: past the stated bound the frame fails
        // (a bug, never a hang).
        if summary.iterations >= input.iteration_bound {
            return Err(Error::Other(format!(
                "peeling did not finish within its bound of {} iterations ({} rays still \
                 active): a broken grid or a bug in the stuck-ray rules",
                input.iteration_bound,
                rle.active_rays()
            )));
        }
        summary.iterations += 1;
        summary.rendered_cells += buffers.active_cells.len();
        let region = timed(&mut work.cpu_time, || {
            build_render_list(input, buffers, culler, &mut summary)
        });
        summary.pass_pixels += if input.pipeline.scissor {
            region.pixel_count()
        } else {
            width * height
        };
        // Row 08 holds from here on: front-face culling, so exit faces show.
        // Rows 12–16: render the list shaded with triangle IDs and data
        // values; read IDs, depth and values (one draw, or the paper's two).
        timed(&mut work.gl_time, || -> Result<()> {
            passes.set_region(input.pipeline.scissor.then_some(region));
            passes.upload(&buffers.list)?;
            let drawn = passes.pass(
                &work.view.view_projection,
                PassState::EXIT,
                work.view.need_values,
            );
            passes.set_region(None);
            drawn
        })?;
        // Row 17: volume integration, and each ray's move to its next cell:
        // every ray of the RLE at once (each reads its own pixel and changes
        // only itself, so the bits do not depend on the thread count).
        let (mut cpu_steps, mut watchdog, mut given_up) = (0usize, 0usize, 0usize);
        let mut advanced = timed(&mut work.cpu_time, || {
            let readback = passes.readback();
            let mut advanced = in_pool(input.pool, || {
                step_all_rays(&readback, &work.view, input, rays, rle, buffers)
            });
            buffers.ties.clear();
            buffers.waits.clear();
            // Rule D: the watchdog, for the rays that waited too long.
            for i in 0..buffers.watchdog_due.len() {
                watchdog += 1;
                let r = buffers.watchdog_due[i];
                if cpu_step(&work.view, input, rays.get_mut(r)) == Step::Advanced {
                    advanced += 1;
                } else {
                    given_up += 1;
                }
            }
            // The other rays that did not simply advance, in ray order.
            for &(r, step) in &buffers.steps {
                match step {
                    Step::Advanced => advanced += 1,
                    // Rule C: the exact CPU step at once.
                    Step::Behind => {
                        cpu_steps += 1;
                        if cpu_step(&work.view, input, rays.get_mut(r)) == Step::Advanced {
                            advanced += 1;
                        } else {
                            given_up += 1;
                        }
                    }
                    Step::WaitsFor(cell) => buffers.waits.push((r, cell)),
                    Step::Tie | Step::Blind | Step::Backward => buffers.ties.push(r),
                }
            }
            advanced
        });
        summary.cpu_steps += cpu_steps;
        summary.watchdog_steps += watchdog;
        summary.stuck_rays += given_up;
        if input.edge_tie_repass {
            // Waits that form a cycle never end: resolve them with the ties.
            let tie_count = buffers.ties.len();
            timed(&mut work.cpu_time, || {
                stuck::find_wait_cycles(rays, buffers)
            });
            summary.deadlocked_rays += buffers.ties.len() - tie_count;
            if !buffers.ties.is_empty() {
                let repass = stuck::resolve_edge_ties(passes, input, work, rays, rle, buffers)?;
                advanced += repass.advanced;
                summary.edge_tie_rays += tie_count;
                summary.edge_tie_passes += 1;
                summary.rendered_cells += repass.rendered_cells;
                summary.stuck_rays += repass.given_up;
                summary.cpu_steps += repass.cpu_steps;
            }
        }
        // The RLE is updated for every ray that completed.
        timed(&mut work.cpu_time, || {
            rle.retain(|r| rays.rays[r as usize].is_active())
        });
        if advanced == 0 && !rle.is_empty() {
            let outcome = stuck::resolve_stuck_rays(
                input.stuck_policy,
                StuckReason::NoProgress,
                passes,
                input,
                work,
                rays,
                rle,
                buffers,
            )?;
            summary.stuck_resolutions += 1;
            summary.stuck_rays += outcome.given_up;
            summary.rendered_cells += outcome.rendered_cells;
            summary.cpu_steps += outcome.cpu_steps;
        }
        // Issue 6.3: rays that left through the hull look for their next
        // entry, one front-face peel of the hull beyond their exit.
        if input.all_reentries {
            let found = super::reentry_peel::peel_next_entries(passes, input, work, rays, buffers)?;
            if found.reentered > 0 {
                summary.reentries += found.reentered;
                summary.entry_peels += 1;
                timed(&mut work.cpu_time, || {
                    buffers.pixels.clear();
                    buffers.pixels.extend(rays.rays.iter().map(|r| r.pixel));
                    rle.rebuild_where(&buffers.pixels, |r| rays.rays[r as usize].is_active());
                });
            } else if found.peeled > 0 {
                summary.entry_peels += 1;
            }
        }
        if let Some(obs) = observer.as_deref_mut() {
            let image = rays.image(work.view.camera.width, work.view.camera.height);
            obs(&IterationView {
                iteration: summary.iterations,
                active_cells: &buffers.active_cells,
                active_rays: rle.active_rays(),
                image: &image,
                render_list: &buffers.list,
                region: input.pipeline.scissor.then_some(region),
            });
        }
    }
    summary.distinct_cells = buffers.drawn.iter().filter(|&&d| d).count();
    summary.culled_triangles = culler.removed;
    summary.cycled_rays = rays.rays.iter().filter(|r| r.cycled).count();
    summary.off_grid_rays = rays.rays.iter().filter(|r| r.ended_off_grid).count();
    Ok(summary)
}

/// Rows 07/18 → 02: the render list of this iteration, the active cells'
/// triangles as indices into the static vertex buffer, without those the
/// CPU cull knows to be front faces (`Pipeline::cpu_cull`); returns the
/// bounding box of the live rays (the scissor region).
fn build_render_list(
    input: &PeelInputs<'_>,
    buffers: &mut LoopBuffers,
    culler: &mut ExitFaceCuller,
    summary: &mut PeelSummary,
) -> Region {
    if input.pipeline.cpu_cull {
        in_pool(input.pool, || {
            culler.prepare(input.geometry, &buffers.active_cells)
        });
    }
    buffers.list.clear();
    for &cell in &buffers.active_cells {
        buffers.drawn[cell as usize] = true;
        let mask = if input.pipeline.cpu_cull {
            culler.mask(cell)
        } else {
            ALL_TRIANGLES
        };
        buffers.list.push_cell_masked(input.geometry, cell, mask);
    }
    summary.drawn_triangles += buffers.list.triangle_count();
    buffers
        .live_region
        .expect("the render list is not empty, so some ray is active")
}

/// Runs `f` on `pool`'s threads, or on rayon's global pool.
fn in_pool<T: Send>(pool: Option<&rayon::ThreadPool>, f: impl FnOnce() -> T + Send) -> T {
    match pool {
        Some(p) => p.install(f),
        None => f(),
    }
}

/// Row 17 for every ray of the RLE, in parallel over runs of rays; returns
/// how many advanced, and leaves in `buffers.steps` the others' steps and
/// in `buffers.watchdog_due` the waiting rays past the watchdog, each in
/// ray order.
fn step_all_rays(
    passes: &Readback<'_>,
    view: &FrameView<'_>,
    input: &PeelInputs<'_>,
    rays: &mut Rays,
    rle: &ImageRle,
    buffers: &mut LoopBuffers,
) -> usize {
    let pieces = rays.split_runs(rle.runs());
    // Contiguous runs folded per thread, then joined left to right: the
    // order of the rays is kept whatever the split.
    type Outcome = (usize, Vec<(u32, Step)>, Vec<u32>);
    let join = |(a, mut left, mut left_due): Outcome, (b, right, right_due): Outcome| {
        left.extend(right);
        left_due.extend(right_due);
        (a + b, left, left_due)
    };
    let (advanced, others, due) = pieces
        .into_par_iter()
        .fold(
            || (0usize, Vec::new(), Vec::new()),
            |(mut advanced, mut others, mut due), (first, states, paths)| {
                let mut paths = paths.map(|p| p.iter_mut());
                for (k, state) in states.iter_mut().enumerate() {
                    let path = paths.as_mut().map(|p| p.next().expect("one path per ray"));
                    let r = first + k as u32;
                    match step_ray(passes, view, input, RayMut { state, path }) {
                        Step::Advanced => advanced += 1,
                        Step::WaitsFor(cell) => {
                            // Figure 5's wait, counted for rule D's watchdog.
                            state.waited += 1;
                            if input.exact_fallback && state.waited > input.watchdog_waits {
                                due.push(r);
                            } else {
                                others.push((r, Step::WaitsFor(cell)));
                            }
                        }
                        step => others.push((r, step)),
                    }
                }
                (advanced, others, due)
            },
        )
        .reduce(|| (0, Vec::new(), Vec::new()), join);
    buffers.steps = others;
    buffers.watchdog_due = due;
    advanced
}

/// What one ray did with the last readback.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Step {
    /// Integrated through its cell and moved on (or finished).
    Advanced,
    /// Saw this other cell's face at or in front of its position: waits for
    /// the rays behind (Figure 5's green rays).
    WaitsFor(u32),
    /// Saw another cell's face *beyond* its own position: an edge tie (see
    /// `stuck`); waits unless the tie is resolved.
    Tie,
    /// Saw nothing, not even its own cell (which was drawn): its cell does
    /// not cover its pixel (see `stuck`).
    Blind,
    /// Saw its own cell's exit face in front of its position (rule C: a
    /// non-convex cell re-entered): goes to the exact CPU step.
    Behind,
    /// Saw its own cell's exit face leading straight back into the cell it
    /// came from, without depth progress: a face seen edge-on, degenerate
    /// after vertex snapping and drawn from both of its cells (see `stuck`).
    Backward,
}

/// Row 17 for ray `r` from the last readbacks (`passes.ids/depth/values`):
/// if it sees its own cell's exit face it integrates up to it (§3.4) and
/// moves on through the LUT, or takes its re-entry, or finishes.
pub fn step_ray(
    passes: &Readback<'_>,
    view: &FrameView<'_>,
    input: &PeelInputs<'_>,
    target: RayMut<'_>,
) -> Step {
    let ray: &RayState = target.state;
    let pixel = ray.pixel as usize;
    let seen = passes.ids[pixel];
    if seen == NO_TRIANGLE {
        return Step::Blind;
    }
    if seen / TRIANGLES_PER_CELL != ray.cell {
        // A cell this ray already passed lies at or in front of its
        // position: wait for the rays behind (Figure 5). Beyond it, nothing
        // of another cell can be seen in a grid of non-overlapping cells.
        return if passes.depth[pixel] > ray.depth + view.depth_tolerance {
            Step::Tie
        } else {
            Step::WaitsFor(seen / TRIANGLES_PER_CELL)
        };
    }
    let depth = passes.depth[pixel];
    let returns = ray.entered_through != NO_TRIANGLE && {
        let back = input.mesh.neighbor_cell(ray.entered_through);
        back.is_some() && input.mesh.neighbor_cell(seen) == back
    };
    if returns && depth <= ray.depth + view.depth_tolerance {
        return Step::Backward;
    }
    // Rule C (stability.md §5): the own cell's exit shows *in front of* the
    // ray's position (a non-convex cell re-entered, §3.3): the GL cannot
    // move it on; the exact CPU step does.
    if input.exact_fallback
        && depth + view.depth_tolerance < ray.depth
        && input.non_convex.binary_search(&ray.cell).is_ok()
    {
        return Step::Behind;
    }
    let (x, y) = view.grid_xy(pixel);
    let depth_distance = view.camera.depth_to_distance(x, y, depth as f64);
    // Depth quantisation can put an exit a hair before the entry of a thin
    // cell: the ray never moves backward.
    let exit_distance = depth_distance.max(ray.distance);
    let exit_value = view.value_at(passes, pixel);
    let exit_depth = depth.max(ray.depth);
    finish_segment(
        view,
        input,
        target,
        seen,
        exit_distance,
        exit_depth,
        exit_value,
    )
}

/// Row 17 once a ray's exit is known (from the GL readback or the CPU
/// step): integrate up to it (§3.4) and move on through the LUT or seam
/// table, take the re-entry, or finish.
#[allow(clippy::too_many_arguments)]
pub fn finish_segment(
    view: &FrameView<'_>,
    input: &PeelInputs<'_>,
    target: RayMut<'_>,
    seen: u32,
    exit_distance: f64,
    exit_depth: f32,
    exit_value: f32,
) -> Step {
    let settings = view.settings;
    let RayMut { state: ray, path } = target;
    ray.stalled = if exit_distance > ray.distance {
        0
    } else {
        ray.stalled + 1
    };
    if view.integrate {
        // §4.2: a segment is never shorter than the minimum length, so thin
        // cells still contribute.
        let end = match view.min_segment_length {
            Some(l) => exit_distance.max(ray.distance + l),
            None => exit_distance,
        };
        ray.integral.integrate_segment(
            ray.distance,
            ray.value as f64,
            end,
            exit_value as f64,
            input.tf,
            &settings,
        );
    }
    ray.visits += 1;
    ray.last_exit = seen;
    if let Some(path) = path {
        path.push(ray.cell);
    }
    // A ray with more segments than a line can have in a valid grid is on
    // a neighbour cycle (inverted, overlapping cells: `stiff::folded`); it
    // ends, as the reference's walk ends at its step limit.
    // Likewise a ray that crosses more cells than the grid's Manhattan size
    // W without moving forward (grazing a wall, it goes round the cells of
    // one edge at one distance): measured on LOX Post seen down its axis,
    // where one such ray otherwise ran to the 6N+H cut, 638,000 iterations.
    if ray.visits as usize > input.max_segments || ray.stalled > input.watchdog_waits {
        ray.status = RayStatus::Exited;
        ray.cycled = true;
        return Step::Advanced;
    }
    // Early ray termination (§3.2/§3.3): the RLE drops the ray.
    if ray.integral.is_opaque(&settings) {
        ray.status = RayStatus::Opaque;
        return Step::Advanced;
    }
    ray.waited = 0;
    match input.mesh.neighbor_cell(seen) {
        // Into the neighbour cell through the LUT (§3.1), or across a seam.
        Some(next) => {
            ray.cell = next;
            ray.entered_through = input.mesh.neighbor_triangle(seen).unwrap_or(NO_TRIANGLE);
            ray.distance = exit_distance;
            ray.depth = exit_depth;
            ray.value = exit_value;
        }
        // Every re-entry (issue 6.3): the ray leaves the RLE unless the
        // next hull-entry peel finds a front face beyond this exit.
        None if input.all_reentries => {
            ray.distance = exit_distance;
            ray.depth = exit_depth;
            ray.status = RayStatus::Exited;
            ray.seeking_entry = true;
        }
        // Out through the hull: the re-entry, if one is left and lies beyond
        // this exit, else the ray is done.
        None => match ray.reentry.take() {
            Some(re) if re.distance > exit_distance => {
                ray.cell = re.triangle / TRIANGLES_PER_CELL;
                ray.entered_through = re.triangle;
                ray.distance = re.distance;
                ray.depth = re.depth;
                ray.value = re.value;
            }
            _ => ray.status = RayStatus::Exited,
        },
    }
    Step::Advanced
}
