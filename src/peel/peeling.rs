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

use super::passes::{GridPasses, PassState, TriangleSource, TriangleStream};
use super::rays::{RayStatus, Rays};
use super::rle::ImageRle;
use super::{timed, FrameView, FrameWork, IterationView};
use crate::error::Result;
use crate::gl::NO_TRIANGLE;
use crate::grid::CurvilinearGrid;
use crate::preprocess::{PeelingMesh, TRIANGLES_PER_CELL};
use crate::scene::TransferFunction;

/// What to do when an iteration advances no ray although rays remain (the
/// next iteration would render the same cells and see the same triangles
/// forever), or when the iteration cap is reached.
///
/// Observed cause on convex cells: a ray whose exit point lies within the
/// rasteriser's snapping distance (1/256 px) of an edge that its exit face
/// shares with a back face of a neighbouring *active* cell reads that
/// neighbour's ID, so it waits for the neighbour, while the neighbour's rays
/// legitimately wait for it (they see its exit face at their own entry):
/// a two-cycle, and every ray behind either waits too. Other causes: real
/// visibility cycles, non-convex cells, cracks. The stability work resolves
/// such rays (e.g. an exact CPU step for the blocked ones) through
/// [`resolve_stuck_rays`]; until then the loop stops and reports the count.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
#[non_exhaustive]
pub enum StuckRayPolicy {
    /// Finish every remaining ray with what it accumulated so far.
    #[default]
    Stop,
}

/// Why the loop called the policy.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum StuckReason {
    /// An iteration advanced no ray.
    NoProgress,
    /// The iteration cap was reached.
    IterationCap,
}

/// Everything a policy may look at: the last iteration's readbacks (per
/// pixel: the ID, depth and value seen), the frame (camera, transfer
/// function, integration settings) and the grid.
pub struct StuckContext<'a, 'f> {
    pub reason: StuckReason,
    pub grid: &'a CurvilinearGrid,
    pub mesh: &'a PeelingMesh,
    pub view: &'a FrameView<'f>,
    pub ids: &'a [u32],
    pub depth: &'a [f32],
    pub values: &'a [f32],
}

/// The hook the loop calls for stuck rays. It may advance or finish rays
/// (keeping the RLE in step: finished rays must be dropped from it) and
/// returns how many rays it gave up on. When it leaves rays active the loop
/// goes on; a policy that changes nothing would loop until the cap.
pub fn resolve_stuck_rays(
    policy: StuckRayPolicy,
    _context: &StuckContext<'_, '_>,
    rays: &mut Rays,
    rle: &mut ImageRle,
) -> usize {
    match policy {
        StuckRayPolicy::Stop => {
            let stuck = rle.active_rays();
            for r in rle.rays().collect::<Vec<_>>() {
                rays.rays[r as usize].status = RayStatus::Stuck;
            }
            rle.retain(|_| false);
            stuck
        }
    }
}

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
    pub stream: TriangleStream,
}

impl LoopBuffers {
    pub fn bytes(&self) -> usize {
        4 * (self.active_cells.capacity() + self.stamp.capacity())
            + self.drawn.capacity()
            + self.stream.bytes()
    }

    fn start_frame(&mut self, cells: usize) {
        if self.stamp.len() != cells {
            self.stamp = vec![0; cells];
            self.epoch = 0;
        }
        self.drawn.clear();
        self.drawn.resize(cells, false);
    }

    /// Rows 7/18: the cells held by active rays, each once, in increasing ID
    /// order (a fixed draw order keeps equal-depth ties deterministic).
    fn collect_active_cells(&mut self, rays: &Rays, rle: &ImageRle) {
        if self.epoch == u32::MAX {
            self.stamp.iter_mut().for_each(|s| *s = 0);
            self.epoch = 0;
        }
        self.epoch += 1;
        self.active_cells.clear();
        for r in rle.rays() {
            let cell = rays.rays[r as usize].cell as usize;
            if self.stamp[cell] != self.epoch {
                self.stamp[cell] = self.epoch;
                self.active_cells.push(cell as u32);
            }
        }
        self.active_cells.sort_unstable();
    }
}

/// Counts of one frame's peeling.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct PeelSummary {
    pub iterations: usize,
    pub rendered_cells: usize,
    pub distinct_cells: usize,
    pub stuck_rays: usize,
}

pub struct PeelInputs<'a> {
    pub grid: &'a CurvilinearGrid,
    pub mesh: &'a PeelingMesh,
    pub source: &'a TriangleSource,
    pub tf: &'a TransferFunction,
    pub stuck_policy: StuckRayPolicy,
    pub max_iterations: usize,
}

/// Rows 10–19.
pub fn peel(
    passes: &mut GridPasses,
    input: &PeelInputs<'_>,
    work: &mut FrameWork<'_>,
    rays: &mut Rays,
    rle: &mut ImageRle,
    buffers: &mut LoopBuffers,
    mut observer: Option<&mut dyn FnMut(&IterationView<'_>)>,
) -> Result<PeelSummary> {
    let mut summary = PeelSummary::default();
    buffers.start_frame(input.mesh.cell_count());
    let settings = work.view.settings;
    loop {
        // Row 18 of the previous iteration (row 07 before the first): the
        // render list is every cell some ray still holds on to.
        timed(&mut work.cpu_time, || {
            buffers.collect_active_cells(rays, rle)
        });
        // Row 19: until the render list is empty.
        if buffers.active_cells.is_empty() {
            break;
        }
        if summary.iterations >= input.max_iterations {
            let context = StuckContext {
                reason: StuckReason::IterationCap,
                grid: input.grid,
                mesh: input.mesh,
                view: &work.view,
                ids: &passes.ids,
                depth: &passes.depth,
                values: &passes.values,
            };
            summary.stuck_rays += resolve_stuck_rays(input.stuck_policy, &context, rays, rle);
            break;
        }
        summary.iterations += 1;
        summary.rendered_cells += buffers.active_cells.len();
        timed(&mut work.cpu_time, || {
            buffers.stream.clear();
            for &cell in &buffers.active_cells {
                buffers.drawn[cell as usize] = true;
                buffers.stream.push_cell(input.source, cell);
            }
        });
        // Row 08 holds from here on: front-face culling, so exit faces show.
        // Rows 12–14: render the list shaded with cell IDs, read IDs and depth.
        timed(&mut work.gl_time, || -> Result<()> {
            passes.upload(&buffers.stream)?;
            passes.id_pass(&work.view.view_projection, PassState::EXIT)
        })?;
        // Rows 15–16: the same list shaded with data values, read them.
        if work.view.need_values {
            timed(&mut work.gl_time, || {
                passes.value_pass(&work.view.view_projection, PassState::EXIT)
            })?;
        }
        // Row 17: volume integration, and each ray's move to its next cell.
        let advanced = timed(&mut work.cpu_time, || {
            let view = &work.view;
            let mut advanced = 0usize;
            for run in rle.runs() {
                for k in 0..run.len {
                    let r = (run.ray + k) as usize;
                    let ray = &mut rays.rays[r];
                    let pixel = ray.pixel as usize;
                    let seen = passes.ids[pixel];
                    // Another cell's exit face is in front (or nothing is
                    // seen): the ray waits for the rays behind it.
                    if seen == NO_TRIANGLE || seen / TRIANGLES_PER_CELL != ray.cell {
                        continue;
                    }
                    let (x, y) = view.grid_xy(pixel);
                    let depth_distance =
                        view.camera
                            .depth_to_distance(x, y, passes.depth[pixel] as f64);
                    // Depth quantisation can put an exit a hair before the
                    // entry of a thin cell: the ray never moves backward.
                    let exit_distance = depth_distance.max(ray.distance);
                    let exit_value = view.value_at(passes, pixel);
                    if view.integrate {
                        // §4.2: a segment is never shorter than the minimum
                        // length, so thin cells still contribute.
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
                    if let Some(paths) = &mut rays.paths {
                        paths[r].push(ray.cell);
                    }
                    advanced += 1;
                    // Early ray termination (§3.2/§3.3): the RLE drops it below.
                    if ray.integral.is_opaque(&settings) {
                        ray.status = RayStatus::Opaque;
                        continue;
                    }
                    match input.mesh.neighbor_triangle(seen) {
                        // Into the neighbour cell through the LUT (§3.1).
                        Some(next) => {
                            ray.cell = next / TRIANGLES_PER_CELL;
                            ray.entered_through = next;
                            ray.distance = exit_distance;
                            ray.value = exit_value;
                        }
                        // Out through the hull: the re-entry, if one is left
                        // and lies beyond this exit, else the ray is done.
                        None => match ray.reentry.take() {
                            Some(re) if re.distance > exit_distance => {
                                ray.cell = re.triangle / TRIANGLES_PER_CELL;
                                ray.entered_through = re.triangle;
                                ray.distance = re.distance;
                                ray.value = re.value;
                            }
                            _ => ray.status = RayStatus::Exited,
                        },
                    }
                }
            }
            // The RLE is updated for every ray that completed.
            rle.retain(|r| rays.rays[r as usize].is_active());
            advanced
        });
        if let Some(obs) = observer.as_deref_mut() {
            let image = rays.image(work.view.camera.width, work.view.camera.height);
            obs(&IterationView {
                iteration: summary.iterations,
                active_cells: &buffers.active_cells,
                active_rays: rle.active_rays(),
                image: &image,
            });
        }
        if advanced == 0 && !rle.is_empty() {
            let context = StuckContext {
                reason: StuckReason::NoProgress,
                grid: input.grid,
                mesh: input.mesh,
                view: &work.view,
                ids: &passes.ids,
                depth: &passes.depth,
                values: &passes.values,
            };
            summary.stuck_rays += resolve_stuck_rays(input.stuck_policy, &context, rays, rle);
            if rle.is_empty() {
                break;
            }
        }
    }
    summary.distinct_cells = buffers.drawn.iter().filter(|&&d| d).count();
    Ok(summary)
}
