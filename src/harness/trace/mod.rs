//! The method, one iteration at a time, for teaching it: `curvipeel trace`.
//!
//! One frame of the library's own renderer (`PeelingRenderer::render_traced`,
//! the observation hook of `peel::core::figure6`: nothing here re-implements
//! the loop) is recorded after the entry (Figure 6 rows 01–09, iteration 0)
//! and after every iteration of rows 10–19: the cells rendered, every ray's
//! state before and after, row 17's verdict on the rays it did not advance
//! and which repair moved which ray. From that record:
//!
//! - per iteration the ID buffer false-coloured by cell, the depth buffer,
//!   the active cells' wireframe, each ray's state ([`RayEvent`], colours in
//!   [`RayEvent::color`]) and the accumulated image (`images`);
//! - per-iteration counters and per-ray records for chosen pixels (JSON);
//! - the worked example of docs/walkthrough.md (`walkthrough`).
//!
//! The ID, depth and wireframe pictures are drawn after the frame by the
//! renderer's own passes on that iteration's render list (exit faces,
//! front-face culling, GL_LESS: what rows 12–14 drew; the entry pass on the
//! hull for iteration 0), over the whole image rather than the live rays'
//! scissor box.

pub mod images;
pub mod walkthrough;

use crate::error::{Error, Result};
use crate::frame::{FrameConfig, LoopEnd};
use crate::gl::NO_TRIANGLE;
use crate::grid::CurvilinearGrid;
use crate::peel::{
    mesh_for_rendering, Cull, PassState, PeelingRenderer, RayState, RayStatus, RepairKind,
    RepairSet, Step,
};
use crate::preprocess::TRIANGLES_PER_CELL;
use crate::scene::TransferFunction;
use image::RgbImage;
use serde::Serialize;

/// What one ray did in one iteration (iteration 0: the entry).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum RayEvent {
    /// Rows 01–07: the entry pass found the ray's first cell.
    Entering,
    /// Row 17: saw its own cell's exit face, integrated up to it and moved
    /// into the neighbour (§3.3).
    Moving,
    /// Row 17: left through the hull and took its re-entry (§3.2, rows 08–09).
    Reentering,
    /// Row 17: left through the hull with no re-entry left: done.
    Done,
    /// Row 17: early ray termination (opacity reached the threshold).
    TerminatedEarly,
    /// Ended by the loop's bound, not by a rule: it crossed more cells
    /// without moving forward than any ray of a valid grid (`rule::finish_segment`:
    /// a face seen edge-on sends it back and forth between two cells).
    Cycled,
    /// Row 17: saw a cell it already passed, in front of it: waits for the
    /// rays behind (Figure 5's green rays).
    Waiting,
    /// Saw a neighbour's face *beyond* its position (an edge tie of the
    /// rasteriser): a wait that never ends by itself.
    WaitingTie,
    /// Saw nothing although its own cell was drawn: a wait that never ends by itself.
    WaitingBlind,
    /// Saw its own exit leading straight back, edge-on (edge-tie repair on).
    WaitingBackward,
    /// Saw its own exit in front of it in a non-convex cell (CPU-step repair on).
    WaitingBehind,
    /// Row 17 left it waiting; a repair moved it (`repair` of the record).
    Repaired,
    /// A repair tried it and found no exit either: given up (`stuck_rays`).
    GivenUp,
    /// The loop stopped with the ray still waiting: the iteration advanced
    /// no ray, so the next would repeat it for ever (`trace --literal`).
    Deadlocked,
    /// Finished in an earlier iteration.
    Finished,
}

impl RayEvent {
    /// Its colour in the ray-state pictures (black: no ray at the pixel).
    /// Figure 5's colours where it has them: yellow active cells at the
    /// entry, green waiting rays, grey finished ones.
    pub fn color(self) -> [u8; 3] {
        match self {
            RayEvent::Entering => [230, 200, 40],
            RayEvent::Moving => [240, 240, 240],
            RayEvent::Reentering => [220, 60, 220],
            RayEvent::Done => [140, 140, 140],
            RayEvent::TerminatedEarly => [60, 90, 255],
            RayEvent::Cycled => [150, 90, 40],
            RayEvent::Waiting => [40, 180, 60],
            RayEvent::WaitingTie
            | RayEvent::WaitingBlind
            | RayEvent::WaitingBackward
            | RayEvent::WaitingBehind => [255, 140, 0],
            RayEvent::Repaired => [0, 200, 230],
            RayEvent::GivenUp => [150, 20, 20],
            RayEvent::Deadlocked => [230, 30, 30],
            RayEvent::Finished => [55, 55, 55],
        }
    }

    pub const ALL: [RayEvent; 15] = [
        RayEvent::Entering,
        RayEvent::Moving,
        RayEvent::Reentering,
        RayEvent::Done,
        RayEvent::TerminatedEarly,
        RayEvent::Cycled,
        RayEvent::Waiting,
        RayEvent::WaitingTie,
        RayEvent::WaitingBlind,
        RayEvent::WaitingBackward,
        RayEvent::WaitingBehind,
        RayEvent::Repaired,
        RayEvent::GivenUp,
        RayEvent::Deadlocked,
        RayEvent::Finished,
    ];

    /// The name in the JSON and the walkthrough.
    pub fn name(self) -> &'static str {
        match self {
            RayEvent::Entering => "entering",
            RayEvent::Moving => "moving",
            RayEvent::Reentering => "re-entering",
            RayEvent::Done => "done",
            RayEvent::TerminatedEarly => "terminated-early",
            RayEvent::Cycled => "ended-cycling",
            RayEvent::Waiting => "waiting",
            RayEvent::WaitingTie => "waiting-tie",
            RayEvent::WaitingBlind => "waiting-blind",
            RayEvent::WaitingBackward => "waiting-backward",
            RayEvent::WaitingBehind => "waiting-behind",
            RayEvent::Repaired => "repaired",
            RayEvent::GivenUp => "given-up",
            RayEvent::Deadlocked => "deadlocked",
            RayEvent::Finished => "finished",
        }
    }
}

/// One chosen ray in one iteration.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct RayRecord {
    pub iteration: usize,
    pub event: RayEvent,
    /// The cell it held before the iteration and after it (None: none,
    /// finished).
    pub cell_before: Option<u32>,
    pub cell_after: Option<u32>,
    /// The cell whose face the iteration's pass showed at its pixel
    /// (None: nothing).
    pub sees_cell: Option<u32>,
    /// What it waits for (`waiting`: the cell of the face in front of it).
    pub waits_for: Option<u32>,
    /// The repair that moved it (`repaired`), as `--repairs` names it.
    pub repair: Option<&'static str>,
    /// Its position along the ray after the iteration (distance from the
    /// near-plane origin, world units) and its accumulated opacity.
    pub distance: f64,
    pub opacity: f64,
    /// Cells exited so far.
    pub segments: u32,
}

/// A chosen pixel's ray through the whole frame.
#[derive(Clone, Debug, Serialize)]
pub struct TracedRay {
    /// Pixel in image coordinates (x from the left, y from the top, as in
    /// the PNGs).
    pub x: usize,
    pub y: usize,
    pub records: Vec<RayRecord>,
}

/// Counts of one iteration (0: the entry).
#[derive(Clone, Debug, Default, PartialEq, Serialize)]
pub struct IterationCounters {
    pub iteration: usize,
    /// Cells of the render list (rows 07/18).
    pub active_cells: usize,
    /// Triangles the pass sent to the GL (after the CPU cull; the hull at the entry).
    pub drawn_triangles: usize,
    /// Rays active at the start of the iteration and after it.
    pub rays_before: usize,
    pub rays_after: usize,
    /// Per event, the rays with it (events with none left out).
    pub events: std::collections::BTreeMap<&'static str, usize>,
    /// Per repair, the rays it moved.
    pub repaired_by: std::collections::BTreeMap<&'static str, usize>,
}

/// Where the paper's waits deadlocked (`--literal`), if they did.
#[derive(Clone, Debug, Serialize)]
pub struct Deadlock {
    pub iteration: usize,
    pub unfinished_rays: usize,
    /// How the unfinished rays waited in that iteration: per event name.
    pub waits: std::collections::BTreeMap<&'static str, usize>,
    /// The cells still held, each with how many rays hold it.
    pub held_cells: Vec<(u32, usize)>,
}

/// The pictures of one iteration (top row first).
pub struct IterationImages {
    /// The pass's ID buffer, false colour per cell (black: no face).
    pub ids: RgbImage,
    /// The pass's depth buffer, brighter is closer (black: no face), one
    /// scale for the whole frame.
    pub depth: RgbImage,
    /// The render list's cells in line mode, false colour per cell.
    pub cells: RgbImage,
    /// Every pixel's ray by its event's colour.
    pub rays: RgbImage,
    /// The image accumulated so far.
    pub image: RgbImage,
}

/// One traced frame.
#[derive(Serialize)]
pub struct Trace {
    pub grid: String,
    pub width: usize,
    pub height: usize,
    pub repairs: String,
    /// Iterations of rows 10–19 (the entry not counted).
    pub iterations: usize,
    pub rendered_cells: usize,
    /// "finished", or how the loop stopped.
    pub end: String,
    pub deadlock: Option<Deadlock>,
    pub counters: Vec<IterationCounters>,
    pub rays: Vec<TracedRay>,
    /// Colour of each event in the ray-state pictures.
    pub legend: Vec<(&'static str, [u8; 3])>,
    #[serde(skip)]
    pub images: Vec<IterationImages>,
    /// Per iteration, the render list's cells (sorted; the entry's: the
    /// cells the rays entered).
    pub active_cells: Vec<Vec<u32>>,
}

/// What the observer keeps of one iteration.
/// Only the events are kept for every ray (one byte each); full states,
/// verdicts and repairs only for the chosen rays, so a long frame of many
/// rays stays small.
struct Observed {
    iteration: usize,
    active_cells: Vec<u32>,
    counters: IterationCounters,
    /// Per ray (in pixel order, as `Tracer::pixels`).
    events: Vec<RayEvent>,
    /// Per chosen ray: its state after the iteration, row 17's verdict
    /// (None: advanced, or the entry) and the repair that moved it.
    chosen: Vec<(RayState, Option<Step>, Option<RepairKind>)>,
    image: RgbImage,
}

/// Row 17's verdict and the repairs, turned into one event per ray:
/// `before` is the ray before the iteration, `after` after it.
fn classify(
    before: &RayState,
    after: &RayState,
    step: Option<Step>,
    repair: Option<RepairKind>,
    deadlocked: bool,
) -> RayEvent {
    if !before.is_active() {
        return RayEvent::Finished;
    }
    if repair.is_some() {
        // A repair changed it: moved it on, or found no exit and gave up.
        return if after.status == RayStatus::Stuck {
            RayEvent::GivenUp
        } else {
            RayEvent::Repaired
        };
    }
    if let Some(step) = step {
        if deadlocked && after.status == RayStatus::Stuck {
            return RayEvent::Deadlocked;
        }
        return match step {
            // A ray row 17 left waiting that moved anyway was moved by a
            // repair (logged above); this one only waited.
            Step::WaitsFor(_) => RayEvent::Waiting,
            Step::Tie => RayEvent::WaitingTie,
            Step::Blind => RayEvent::WaitingBlind,
            Step::Backward => RayEvent::WaitingBackward,
            Step::Behind => RayEvent::WaitingBehind,
            Step::Advanced => RayEvent::Moving,
        };
    }
    match after.status {
        RayStatus::Opaque => RayEvent::TerminatedEarly,
        RayStatus::Exited if after.cycled => RayEvent::Cycled,
        RayStatus::Exited | RayStatus::Stuck => RayEvent::Done,
        RayStatus::Active if before.reentry.is_some() && after.reentry.is_none() => {
            RayEvent::Reentering
        }
        RayStatus::Active => RayEvent::Moving,
    }
}

/// Pixel index (GL order, row 0 at the bottom) of image coordinates.
fn gl_pixel(x: usize, y: usize, width: usize, height: usize) -> usize {
    (height - 1 - y) * width + x
}

/// Traces one frame of `grid` as `config` and `tf` set it up, with
/// `repairs` on top of the paper's rules, recording the rays of the chosen
/// pixels `chosen` (image coordinates, x from the left, y from the top).
pub fn trace(
    grid: &CurvilinearGrid,
    config: &FrameConfig,
    tf: &TransferFunction,
    repairs: RepairSet,
    chosen: &[(usize, usize)],
) -> Result<Trace> {
    let (width, height) = (config.width, config.height);
    for &(x, y) in chosen {
        if x >= width || y >= height {
            return Err(Error::argument(
                "--ray",
                format!("a pixel X,Y inside the {width}×{height} image"),
                format!("{x},{y}"),
            ));
        }
    }
    let mut r = PeelingRenderer::new(grid, mesh_for_rendering(grid))?;
    r.set_repairs(repairs);
    let mut observed: Vec<Observed> = Vec::new();
    // Every ray's pixel (rays are in pixel order) and the chosen ones' indices.
    let mut pixels: Vec<u32> = Vec::new();
    let mut chosen_rays: Vec<Option<usize>> = Vec::new();
    let mut prev: Vec<RayState> = Vec::new();
    let mut step_of: Vec<Option<Step>> = Vec::new();
    let mut repair_of: Vec<Option<RepairKind>> = Vec::new();
    let mut deadlock_at: Option<Deadlock> = None;
    let (_, stats) = r.render_traced(config, tf, &mut |v| {
        let n = v.rays.len();
        if v.iteration == 0 {
            pixels = v.rays.iter().map(|r| r.pixel).collect();
            chosen_rays = chosen
                .iter()
                .map(|&(x, y)| {
                    pixels
                        .binary_search(&(gl_pixel(x, y, width, height) as u32))
                        .ok()
                })
                .collect();
        }
        let mut events = vec![RayEvent::Entering; n];
        step_of.clear();
        step_of.resize(n, None);
        repair_of.clear();
        repair_of.resize(n, None);
        let deadlocked =
            matches!(v.end, LoopEnd::NoProgress { iteration, .. } if iteration == v.iteration);
        if v.iteration > 0 {
            for &(ray, step) in v.steps {
                step_of[ray as usize] = Some(step);
            }
            for &(ray, kind) in v.repaired {
                // The last repair that moved it.
                repair_of[ray as usize] = Some(kind);
            }
            for k in 0..n {
                events[k] = classify(&prev[k], &v.rays[k], step_of[k], repair_of[k], deadlocked);
            }
        }
        let mut c = IterationCounters {
            iteration: v.iteration,
            active_cells: v.active_cells.len(),
            drawn_triangles: v.render_list.triangle_count(),
            rays_before: if v.iteration == 0 {
                n
            } else {
                prev.iter().filter(|r| r.is_active()).count()
            },
            rays_after: v.rays.iter().filter(|r| r.is_active()).count(),
            ..Default::default()
        };
        for e in events.iter().filter(|&&e| e != RayEvent::Finished) {
            *c.events.entry(e.name()).or_default() += 1;
        }
        for kind in repair_of.iter().flatten() {
            *c.repaired_by.entry(kind.name()).or_default() += 1;
        }
        if let LoopEnd::NoProgress {
            iteration,
            unfinished_rays,
        } = v.end
        {
            if deadlocked {
                let mut waits = std::collections::BTreeMap::new();
                let mut held = std::collections::BTreeMap::<u32, usize>::new();
                for (k, e) in events.iter().enumerate() {
                    if *e == RayEvent::Deadlocked {
                        *waits.entry(deadlock_wait(step_of[k])).or_default() += 1;
                        *held.entry(prev[k].cell).or_default() += 1;
                    }
                }
                deadlock_at = Some(Deadlock {
                    iteration,
                    unfinished_rays,
                    waits,
                    held_cells: held.into_iter().collect(),
                });
            }
        }
        observed.push(Observed {
            iteration: v.iteration,
            active_cells: v.active_cells.to_vec(),
            counters: c,
            events,
            chosen: chosen_rays
                .iter()
                .flatten()
                .map(|&k| (v.rays[k], step_of[k], repair_of[k]))
                .collect(),
            image: v.image.to_rgb8(),
        });
        prev.clear();
        prev.extend_from_slice(v.rays);
    })?;
    if let Some(k) = chosen_rays.iter().position(|r| r.is_none()) {
        let (x, y) = chosen[k];
        return Err(Error::argument(
            "--ray",
            "a pixel whose ray enters the grid (see the entry's ids picture)",
            format!("{x},{y}: no ray enters there"),
        ));
    }

    // The passes' pictures, drawn by the renderer's own passes.
    let mut buffers = Vec::with_capacity(observed.len());
    for o in &observed {
        let (triangles, state) = if o.iteration == 0 {
            (r.hull_triangles().to_vec(), PassState::ENTRY)
        } else {
            (
                PeelingRenderer::cell_triangles(&o.active_cells),
                PassState::EXIT,
            )
        };
        let (ids, depth) = r.draw_triangle_ids(config, &triangles, state)?;
        let all = PeelingRenderer::cell_triangles(&o.active_cells);
        let lines = r.draw_triangle_lines(config, &all, Cull::None)?;
        buffers.push((ids, depth, lines));
    }
    let (dmin, dmax) = buffers
        .iter()
        .flat_map(|(ids, depth, _)| {
            ids.iter()
                .zip(depth)
                .filter(|(&id, _)| id != NO_TRIANGLE)
                .map(|(_, &d)| d)
        })
        .fold((f32::INFINITY, f32::NEG_INFINITY), |(a, b), d| {
            (a.min(d), b.max(d))
        });

    let mut images_out = Vec::new();
    let mut traced: Vec<TracedRay> = chosen
        .iter()
        .map(|&(x, y)| TracedRay {
            x,
            y,
            records: Vec::new(),
        })
        .collect();
    for (k, (o, (ids, depth, lines))) in observed.iter().zip(&buffers).enumerate() {
        for (i, t) in traced.iter_mut().enumerate() {
            let (after, step, repair) = &o.chosen[i];
            let before = (k > 0).then(|| &observed[k - 1].chosen[i].0);
            let ray = chosen_rays[i].expect("checked above");
            let seen = ids[after.pixel as usize];
            t.records.push(RayRecord {
                iteration: o.iteration,
                event: o.events[ray],
                cell_before: before.filter(|b| b.is_active()).map(|b| b.cell),
                cell_after: after.is_active().then_some(after.cell),
                sees_cell: (seen != NO_TRIANGLE).then_some(seen / TRIANGLES_PER_CELL),
                waits_for: match step {
                    Some(Step::WaitsFor(cell)) => Some(*cell),
                    _ => None,
                },
                repair: repair.map(RepairKind::name),
                distance: after.distance,
                opacity: after.integral.opacity(),
                segments: after.visits,
            });
        }
        images_out.push(images::iteration_images(
            width,
            height,
            (ids, depth, lines),
            (dmin, dmax),
            (&pixels, &o.events, &o.image),
        ));
    }
    let counters = observed.iter().map(|o| o.counters.clone()).collect();
    let deadlock = deadlock_at;
    Ok(Trace {
        grid: grid.name().to_string(),
        width,
        height,
        repairs: repairs.describe(),
        iterations: stats.iterations,
        rendered_cells: stats.rendered_cells,
        end: describe_end(&stats.loop_end),
        deadlock,
        counters,
        rays: traced,
        legend: RayEvent::ALL
            .iter()
            .map(|e| (e.name(), e.color()))
            .collect(),
        images: images_out,
        active_cells: observed.into_iter().map(|o| o.active_cells).collect(),
    })
}

/// How a deadlocked ray waited, by the event it would have had.
fn deadlock_wait(step: Option<Step>) -> &'static str {
    match step {
        Some(Step::WaitsFor(_)) => RayEvent::Waiting.name(),
        Some(Step::Tie) => RayEvent::WaitingTie.name(),
        Some(Step::Blind) => RayEvent::WaitingBlind.name(),
        Some(Step::Backward) => RayEvent::WaitingBackward.name(),
        Some(Step::Behind) => RayEvent::WaitingBehind.name(),
        Some(Step::Advanced) | None => RayEvent::Moving.name(),
    }
}

/// "finished" or how the loop stopped.
pub fn describe_end(end: &LoopEnd) -> String {
    match *end {
        LoopEnd::Finished => "finished: every ray done".to_string(),
        LoopEnd::NoProgress {
            iteration,
            unfinished_rays,
        } => format!(
            "deadlocked: iteration {iteration} advanced no ray, {unfinished_rays} rays never finished"
        ),
        LoopEnd::Bound {
            iteration,
            unfinished_rays,
        } => format!(
            "stopped at the iteration bound ({iteration}), {unfinished_rays} rays never finished"
        ),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn ray(status: RayStatus) -> RayState {
        let mut r = RayState::entering(0, 5, 1.0, 0.5, 0.0);
        r.status = status;
        r
    }

    #[test]
    fn classify_follows_row_17_then_the_repairs() {
        let active = ray(RayStatus::Active);
        let mut moved = active;
        moved.cell = 6;
        assert_eq!(
            classify(&active, &moved, None, None, false),
            RayEvent::Moving
        );
        assert_eq!(
            classify(&active, &active, Some(Step::WaitsFor(4)), None, false),
            RayEvent::Waiting
        );
        assert_eq!(
            classify(&active, &active, Some(Step::Tie), None, false),
            RayEvent::WaitingTie
        );
        assert_eq!(
            classify(
                &active,
                &moved,
                Some(Step::Tie),
                Some(RepairKind::EdgeTie),
                false
            ),
            RayEvent::Repaired
        );
        let stuck = ray(RayStatus::Stuck);
        assert_eq!(
            classify(&active, &stuck, Some(Step::Blind), None, true),
            RayEvent::Deadlocked
        );
        assert_eq!(
            classify(&active, &ray(RayStatus::Opaque), None, None, false),
            RayEvent::TerminatedEarly
        );
        assert_eq!(
            classify(&active, &ray(RayStatus::Exited), None, None, false),
            RayEvent::Done
        );
        let mut with_reentry = active;
        with_reentry.reentry = Some(crate::peel::rays::Reentry {
            triangle: 0,
            distance: 2.0,
            depth: 0.6,
            value: 0.0,
        });
        assert_eq!(
            classify(&with_reentry, &moved, None, None, false),
            RayEvent::Reentering
        );
        assert_eq!(
            classify(&stuck, &stuck, None, None, false),
            RayEvent::Finished
        );
    }

    #[test]
    fn image_coordinates_map_to_gl_rows() {
        // Row 0 of the GL is the bottom row of the picture.
        assert_eq!(gl_pixel(0, 0, 4, 3), 8);
        assert_eq!(gl_pixel(3, 2, 4, 3), 3);
    }
}
