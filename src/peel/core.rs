//! Figure 6 as one loop: [`figure6`] is the paper's pseudo-code, rows 01–19
//! in order (§3.2 entry, §3.3 peeling, §3.4 integration), and nothing else
//! but two things the figure leaves implicit and one hook:
//!
//! - the stop of a loop that can no longer change (an iteration that
//!   advanced no ray would repeat exactly, forever: the paper's waits
//!   deadlock on real grids), reported as `LoopEnd::NoProgress` with the
//!   rays that never finished, and the iteration bound (`LoopEnd::Bound`);
//! - what a ray does with what it sees is [`rule`](super::rule) (row 17);
//! - the repairs (`repairs::RepairList`), called at one place per
//!   iteration, after row 17, and asked one question: whether they bound
//!   every wait (the watchdog; then the iteration bound is an error and an
//!   iteration that moved no ray is no end). With `RepairSet::NONE`
//!   (`render --literal`) the list is empty, row 17 has no hooks
//!   (`RayRule::PAPER`), and this is the paper's method literally.

use super::band_contexts::BandContext;
use super::bands;
use super::cull::ExitFaceCuller;
use super::entry::{self, EntryLists, EntrySummary};
use super::geometry::ALL_TRIANGLES;
use super::observer::{IterationView, Observer};
use super::pass_backend::PassBackend;
use super::pass_state::PassState;
use super::rays::Rays;
use super::repairs::{watchdog, Iteration, RepairList};
use super::rle::ImageRle;
use super::rule;
use super::state::{in_pool, lap, timed, FrameWork, LoopBuffers, LoopEnd, PeelInputs, PeelSummary};
use crate::error::{Error, Result};
use crate::gl::Region;
use crate::preprocess::TRIANGLES_PER_CELL;
use rayon::prelude::*;
use std::time::Instant;

/// What the loop works on: the GL passes, the rays and their RLE, and the
/// buffers reused from frame to frame.
pub struct Peeler<'a, 'i> {
    pub passes: &'a mut dyn PassBackend,
    pub input: &'a PeelInputs<'i>,
    pub rays: &'a mut Rays,
    pub rle: &'a mut ImageRle,
    pub buffers: &'a mut LoopBuffers,
    pub culler: &'a mut ExitFaceCuller,
    pub repairs: &'a mut RepairList,
    /// The other GL contexts that draw bands (`band_contexts`; empty: the
    /// passes' own context draws each exit pass whole).
    pub band_contexts: &'a mut [BandContext],
}

/// One frame, Figure 6 rows 01–19.
pub fn figure6(
    p: Peeler<'_, '_>,
    lists: EntryLists<'_>,
    work: &mut FrameWork<'_>,
    mut observer: Option<Observer<'_>>,
) -> Result<(EntrySummary, PeelSummary)> {
    let Peeler {
        passes,
        input,
        rays,
        rle,
        buffers,
        culler,
        repairs,
        band_contexts,
    } = p;
    // Rows 01–07 (§3.2): back-face culling, the hull shaded with IDs and
    // with data values (GL_LESS), IDs, depth and values read: every ray's
    // entry cell. Rows 08–09: the same with the depth test flipped (the
    // farthest entry: a re-entry where its ID differs).
    let hull_list = lists.hull;
    let entry = entry::find_entries(passes, input.grid, input.mesh, lists, work, rays)?;
    // §3.2, end: run-length encode image space over the pixels with a ray.
    timed(&mut work.cpu_time, || {
        rle.rebuild(rays.rays.iter().map(|r| r.pixel))
    });
    let (width, height) = (work.view.camera.width, work.view.camera.height);
    if let Some(obs) = observer.as_mut().filter(|o| o.entry) {
        // Observation only (the trace): the entry as rows 01–09 left it.
        buffers.start_frame(input.mesh.cell_count());
        buffers.collect_active_cells(rays, rle);
        (obs.on_iteration)(&IterationView {
            iteration: 0,
            active_cells: &buffers.active_cells,
            active_rays: rle.active_rays(),
            image: &rays.image(width, height),
            render_list: hull_list,
            region: None,
            rays: &rays.rays,
            steps: &[],
            repaired: &[],
            end: LoopEnd::Finished,
        });
    }

    let mut summary = PeelSummary::default();
    buffers.start_frame(input.mesh.cell_count());
    culler.begin_frame(
        &work.view.view_projection,
        width,
        height,
        input.mesh.cell_count(),
    );
    // Row 07, end: the first render list is every cell a ray entered.
    let mut phase_start = Instant::now();
    timed(&mut work.cpu_time, || {
        buffers.collect_active_cells(rays, rle)
    });
    lap(&mut work.phases.active_cells_s, &mut phase_start);
    // Row 10: do {
    loop {
        let active_before = rle.active_rays();
        // The loop's parts are timed lap by lap (`FrameStats::loop_phases`).
        let mut phase_start = Instant::now();
        // Row 19: } while (render-list is not empty), the list of row 07 or
        // of the last iteration's row 18.
        if buffers.active_cells.is_empty() {
            break;
        }
        if summary.iterations >= input.iteration_bound {
            // With the watchdog the bound is a theorem (stability.md §5):
            // past it is a bug, an error, never a hang. Without it the bound
            // is only where the loop stops.
            if repairs.bounds_every_wait() {
                return Err(watchdog::past_bound(
                    input.iteration_bound,
                    rle.active_rays(),
                ));
            }
            let unfinished_rays = rays.give_up(rle);
            summary.end = LoopEnd::Bound {
                iteration: summary.iterations,
                unfinished_rays,
            };
            break;
        }
        summary.iterations += 1;
        summary.rendered_cells += buffers.active_cells.len();
        summary.ray_visits += active_before;
        // Row 11, `{`: the render list as the GL draws it, the active
        // cells' triangles less those the CPU cull knows no ray can see,
        // and the live rays' box (the scissor).
        let region = timed(&mut work.cpu_time, || {
            build_render_list(
                input,
                rle,
                buffers,
                culler,
                &mut summary,
                1 + band_contexts.len(),
                width,
                height,
                observer.is_some(),
            )
        });
        lap(&mut work.phases.render_list_s, &mut phase_start);
        summary.pass_pixels += if input.pipeline.scissor {
            region.pixel_count()
        } else {
            width * height
        };
        // Rows 12–17 in bands of rows (`bands`): each band drawn and read
        // while the rays of the one before it are stepped; the same bits.
        summary.exit_passes += buffers.bands.len().max(1);
        let advanced = if buffers.bands.len() > 1 {
            summary.band_passes += buffers.bands.len();
            let started = Instant::now();
            let gl_before = work.gl_time.wall;
            let gl = passes.for_bands().ok_or_else(|| {
                Error::Replay(
                    "a recorded or replayed frame is drawn one pass per iteration, not in bands"
                        .into(),
                )
            })?;
            let advanced = bands::draw_and_step(
                gl,
                band_contexts,
                bands::BandedPass {
                    input,
                    view: &work.view,
                    rle,
                    bands: &buffers.bands,
                    lists: &buffers.band_lists,
                },
                rays,
                &mut work.gl_time,
                &mut buffers.steps,
            )?;
            // The wall time not spent drawing: the last band's rays.
            work.cpu_time.wall += started
                .elapsed()
                .saturating_sub(work.gl_time.wall - gl_before);
            lap(&mut work.phases.bands_s, &mut phase_start);
            advanced
        } else {
            // Rows 12–16, front-face culling since row 08: render the list
            // shaded with cell IDs and with data values; retrieve IDs, depth
            // and values (one draw into two targets, or the paper's two passes).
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
            lap(&mut work.phases.draw_s, &mut phase_start);
            // Row 17: perform volume integration: every ray of the RLE that sees
            // its own cell's exit integrates up to it and moves on; the others
            // wait (`rule`).
            let advanced = timed(&mut work.cpu_time, || {
                let readback = passes.readback();
                in_pool(input.pool, || {
                    rule::step_all_rays(&readback, &work.view, input, rays, rle, &mut buffers.steps)
                })
            });
            lap(&mut work.phases.step_s, &mut phase_start);
            advanced
        };
        // Not in the paper: the repairs, for the rays the rule leaves
        // waiting for ever (none with `RepairSet::NONE`).
        let repaired = repairs.after_step(
            Iteration {
                passes: &mut *passes,
                input,
                work: &mut *work,
                rays: &mut *rays,
                rle: &mut *rle,
                buffers: &mut *buffers,
                summary: &mut summary,
            },
            advanced,
        )?;
        lap(&mut work.phases.repairs_s, &mut phase_start);
        // §3.2: "The RLE is updated for every pixel that is completed
        // during peeling." Here, after the repairs, which finish rays too;
        // the same pass marks the cells of the rays left for row 18.
        timed(&mut work.cpu_time, || {
            in_pool(input.pool, || {
                buffers.retain_active_marking_cells(rays, rle)
            })
        });
        lap(&mut work.phases.rle_s, &mut phase_start);
        // Not in the paper: no ray moved, finished or was given up, so the
        // next iteration would be this one again, for ever. Stop, and say
        // so. (With the watchdog waits are counted, so the state changes:
        // it moves every waiting ray within W + 1 iterations.)
        let unchanged = advanced + repaired == 0 && rle.active_rays() == active_before;
        if unchanged && !rle.is_empty() && !repairs.bounds_every_wait() {
            // The given-up rays' cells were marked: no render list follows.
            buffers.cells.forget_marks();
            let unfinished_rays = rays.give_up(rle);
            summary.end = LoopEnd::NoProgress {
                iteration: summary.iterations,
                unfinished_rays,
            };
        }
        if let Some(obs) = observer.as_mut() {
            (obs.on_iteration)(&IterationView {
                iteration: summary.iterations,
                active_cells: &buffers.active_cells,
                active_rays: rle.active_rays(),
                image: &rays.image(width, height),
                render_list: &buffers.list,
                region: input.pipeline.scissor.then_some(region),
                rays: &rays.rays,
                steps: &buffers.steps,
                repaired: repairs.log(),
                end: summary.end,
            });
        }
        // Row 18: render-list = the cells of the active rays (marked above).
        phase_start = Instant::now();
        timed(&mut work.cpu_time, || buffers.take_marked_cells());
        lap(&mut work.phases.active_cells_s, &mut phase_start);
    }
    summary.distinct_cells = buffers.drawn.iter().filter(|&&d| d).count();
    summary.cycled_rays = rays.rays.iter().filter(|r| r.cycled).count();
    summary.segments = rays.rays.iter().map(|r| r.visits as usize).sum();
    summary.pieces = rays.rays.iter().map(|r| r.integral.samples as usize).sum();
    summary.off_grid_rays = rays.rays.iter().filter(|r| r.ended_off_grid).count();
    Ok((entry, summary))
}

/// Row 11 (rows 07/18 → 12): the render list's triangles as indices into
/// the static vertex buffer, without those the CPU cull knows no ray can
/// see (`Pipeline::cpu_cull`); returns the bounding box of the live rays
/// (the scissor region). An iteration drawn in bands (one per GL context
/// of the `contexts`) gets only the bands' lists, and the whole list as
/// well where `whole_list` (an observer shows it).
#[allow(clippy::too_many_arguments)]
fn build_render_list(
    input: &PeelInputs<'_>,
    rle: &ImageRle,
    buffers: &mut LoopBuffers,
    culler: &mut ExitFaceCuller,
    summary: &mut PeelSummary,
    contexts: usize,
    width: usize,
    height: usize,
    whole_list: bool,
) -> Region {
    let region = rle
        .bounding_region(width)
        .expect("the render list is not empty, so some ray is active");
    for &cell in &buffers.active_cells {
        buffers.drawn[cell as usize] = true;
    }
    // The same list in bands of the pass's rows (each band's triangles:
    // those that may touch its rows), one per GL context, when the pipeline
    // draws in bands, its other contexts were started, and the list is
    // large enough to pay for a pass per band.
    buffers.bands.clear();
    if input.pipeline.banded() && buffers.active_cells.len() >= input.pipeline.band_cells {
        let rows = if input.pipeline.scissor {
            region
        } else {
            Region::whole(width, height)
        };
        bands::band_regions(rows, contexts, &mut buffers.bands);
    }
    let banded = buffers.bands.len() > 1;
    let LoopBuffers {
        active_cells,
        list,
        bands,
        band_lists,
        ..
    } = buffers;
    let cpu_cull = input.pipeline.cpu_cull;
    let triangles = in_pool(input.pool, || {
        if cpu_cull {
            culler.prepare(input.geometry, active_cells);
        }
        let culler = &*culler;
        let mask = |cell: u32| {
            if cpu_cull {
                culler.mask(cell)
            } else {
                ALL_TRIANGLES
            }
        };
        list.clear();
        if banded {
            bands::build_band_lists(input.geometry, culler, active_cells, bands, band_lists);
        }
        if !banded || whole_list {
            list.fill_cells_masked(input.geometry, active_cells, mask);
            list.triangle_count()
        } else {
            active_cells
                .par_iter()
                .map(|&cell| mask(cell).count_ones() as usize)
                .sum()
        }
    });
    summary.drawn_triangles += triangles;
    if cpu_cull {
        let area: f64 = active_cells.iter().map(|&c| culler.area(c) as f64).sum();
        summary.fragments += area as usize;
    }
    summary.culled_triangles += TRIANGLES_PER_CELL as usize * active_cells.len() - triangles;
    region
}
