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
//! - one web page of the whole frame, every ray's story included for a
//!   small image (`page`);
//! - the worked example of docs/walkthrough.md (`walkthrough`).
//!
//! The ID, depth and wireframe pictures are drawn after the frame by the
//! renderer's own passes on that iteration's render list (exit faces,
//! front-face culling, GL_LESS: what rows 12–14 drew; the entry pass on the
//! hull for iteration 0), over the whole image rather than the live rays'
//! scissor box.

pub mod images;
pub mod page;
mod record;
pub mod walkthrough;

use crate::error::{Error, Result};
use crate::frame::{FrameConfig, LoopEnd};
use crate::gl::NO_TRIANGLE;
use crate::grid::CurvilinearGrid;
use crate::peel::{Cull, PassState, PeelingRenderer, RepairKind, RepairSet, Step};
use crate::preprocess::seams::SeamMode;
use crate::preprocess::{PeelingMesh, TRIANGLES_PER_CELL};
use crate::scene::TransferFunction;
use image::RgbImage;
use record::{Observed, Recorder};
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
    /// near-plane origin, world units), the window depth of that position
    /// (the exit face it crossed last, as the GL read it) and its
    /// accumulated opacity.
    pub distance: f64,
    pub depth: f32,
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
    /// The pixels (image coordinates) at which that iteration's exit pass
    /// shows a held cell's face: where the held cells are on the picture.
    #[serde(skip)]
    pub held_cell_pixels: Vec<(usize, usize)>,
    /// The deadlocked rays' pixels (image coordinates).
    #[serde(skip)]
    pub deadlocked_rays: Vec<(usize, usize)>,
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
    /// Every ray of the frame (pixel order, image coordinates; the records
    /// of the iterations after it finished left out), when the trace
    /// recorded every ray (`trace_every_ray`, images of at most
    /// [`EVERY_RAY_PIXELS`] pixels); None otherwise.
    #[serde(skip)]
    pub every_ray: Option<Vec<TracedRay>>,
    /// Colour of each event in the ray-state pictures.
    pub legend: Vec<(&'static str, [u8; 3])>,
    #[serde(skip)]
    pub images: Vec<IterationImages>,
    /// Per iteration, the render list's cells (sorted; the entry's: the
    /// cells the rays entered).
    pub active_cells: Vec<Vec<u32>>,
}

/// The largest image (in pixels, 128²) whose every ray `trace_every_ray`
/// records: a ray's snapshot is 48 bytes per iteration while the frame
/// runs, so 128² rays over a hundred iterations take some 80 MB.
pub const EVERY_RAY_PIXELS: usize = 128 * 128;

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
    trace_frame(grid, config, tf, repairs, chosen, SeamMode::On, false)
}

/// [`trace`] with the periodic seam joined or not (`--seams`).
pub fn trace_with_seams(
    grid: &CurvilinearGrid,
    config: &FrameConfig,
    tf: &TransferFunction,
    repairs: RepairSet,
    chosen: &[(usize, usize)],
    seams: SeamMode,
) -> Result<Trace> {
    trace_frame(grid, config, tf, repairs, chosen, seams, false)
}

/// As [`trace_with_seams`], and every ray's records too
/// ([`Trace::every_ray`]) when the image has at most [`EVERY_RAY_PIXELS`]
/// pixels: the web page's data.
pub fn trace_every_ray(
    grid: &CurvilinearGrid,
    config: &FrameConfig,
    tf: &TransferFunction,
    repairs: RepairSet,
    chosen: &[(usize, usize)],
    seams: SeamMode,
) -> Result<Trace> {
    let every = config.width * config.height <= EVERY_RAY_PIXELS;
    trace_frame(grid, config, tf, repairs, chosen, seams, every)
}

fn trace_frame(
    grid: &CurvilinearGrid,
    config: &FrameConfig,
    tf: &TransferFunction,
    repairs: RepairSet,
    chosen: &[(usize, usize)],
    seams: SeamMode,
    every_ray: bool,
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
    // The frame itself: the library's loop, watched after every iteration.
    let mut renderer = PeelingRenderer::new(grid, PeelingMesh::with_seam_mode(grid, seams))?;
    renderer.set_repairs(repairs);
    let mut recorder = Recorder::new(chosen, width, height, every_ray);
    let (_, stats) = renderer.render_traced(config, tf, &mut |v| recorder.observe(v))?;
    if let Some(k) = recorder.chosen_rays.iter().position(|r| r.is_none()) {
        let (x, y) = chosen[k];
        return Err(Error::argument(
            "--ray",
            "a pixel whose ray enters the grid (see the entry's ids picture)",
            format!("{x},{y}: no ray enters there"),
        ));
    }

    // After the frame: each iteration's pictures and the chosen rays' records.
    let buffers = pass_buffers(&mut renderer, config, &recorder.observed)?;
    let depth_range = drawn_depth_range(&buffers);
    let images = recorder
        .observed
        .iter()
        .zip(&buffers)
        .map(|(o, (ids, depth, lines))| {
            images::iteration_images(
                width,
                height,
                (ids, depth, lines),
                depth_range,
                (&recorder.pixels, &o.events, &o.image),
            )
        })
        .collect();
    let rays = chosen
        .iter()
        .enumerate()
        .map(|(i, &(x, y))| TracedRay {
            x,
            y,
            records: ray_records(
                &recorder,
                &buffers,
                recorder.chosen_slot(i).expect("checked"),
            ),
        })
        .collect();
    let every_ray = every_ray.then(|| {
        (0..recorder.tracked.len())
            .map(|slot| {
                let (x, y) = image_pixel(recorder.pixels[slot] as usize, width, height);
                let mut records = ray_records(&recorder, &buffers, slot);
                records.retain(|r| r.event != RayEvent::Finished);
                TracedRay { x, y, records }
            })
            .collect()
    });
    let mut deadlock = recorder.deadlock.take();
    if let Some(d) = &mut deadlock {
        d.held_cell_pixels = held_cell_pixels(d, &recorder.observed, &buffers, width, height);
        if let Some(o) = recorder
            .observed
            .iter()
            .find(|o| o.iteration == d.iteration)
        {
            d.deadlocked_rays = o
                .events
                .iter()
                .zip(&recorder.pixels)
                .filter(|&(&e, _)| e == RayEvent::Deadlocked)
                .map(|(_, &p)| image_pixel(p as usize, width, height))
                .collect();
        }
    }
    Ok(Trace {
        grid: grid.name().to_string(),
        width,
        height,
        repairs: repairs.describe(),
        iterations: stats.peel.iterations,
        rendered_cells: stats.peel.rendered_cells,
        end: describe_end(&stats.peel.end),
        deadlock,
        counters: recorder
            .observed
            .iter()
            .map(|o| o.counters.clone())
            .collect(),
        rays,
        every_ray,
        legend: RayEvent::ALL
            .iter()
            .map(|e| (e.name(), e.color()))
            .collect(),
        images,
        active_cells: recorder
            .observed
            .into_iter()
            .map(|o| o.active_cells)
            .collect(),
    })
}

/// One iteration's pass pictures: ID buffer, depth buffer, wireframe.
type PassBuffers = (Vec<u32>, Vec<f32>, Vec<u32>);

/// Each iteration's passes drawn again by the renderer's own passes on that
/// iteration's render list: the exit faces with front-face culling and
/// GL_LESS (rows 12–14), the entry pass on the hull for iteration 0, and
/// the render list's cells in line mode.
fn pass_buffers(
    renderer: &mut PeelingRenderer,
    config: &FrameConfig,
    observed: &[Observed],
) -> Result<Vec<PassBuffers>> {
    observed
        .iter()
        .map(|o| {
            let (triangles, state) = if o.iteration == 0 {
                (renderer.hull_triangles().to_vec(), PassState::ENTRY)
            } else {
                (
                    PeelingRenderer::cell_triangles(&o.active_cells),
                    PassState::EXIT,
                )
            };
            let (ids, depth) = renderer.draw_triangle_ids(config, &triangles, state)?;
            let all = PeelingRenderer::cell_triangles(&o.active_cells);
            let lines = renderer.draw_triangle_lines(config, &all, Cull::None)?;
            Ok((ids, depth, lines))
        })
        .collect()
}

/// The depth range of every drawn face of the frame, so that the depth
/// pictures of all iterations share one scale.
fn drawn_depth_range(buffers: &[PassBuffers]) -> (f32, f32) {
    buffers
        .iter()
        .flat_map(|(ids, depth, _)| {
            ids.iter()
                .zip(depth)
                .filter(|(&id, _)| id != NO_TRIANGLE)
                .map(|(_, &d)| d)
        })
        .fold((f32::INFINITY, f32::NEG_INFINITY), |(a, b), d| {
            (a.min(d), b.max(d))
        })
}

/// The tracked ray in `slot` through every iteration: its event, the cells
/// it held, what its pixel saw in the pass, what it waits for, which repair
/// moved it, and where it stands.
fn ray_records(recorder: &Recorder, buffers: &[PassBuffers], slot: usize) -> Vec<RayRecord> {
    let ray = recorder.tracked[slot];
    let pixel = recorder.pixels[ray] as usize;
    let observed = &recorder.observed;
    observed
        .iter()
        .zip(buffers)
        .enumerate()
        .map(|(k, (o, (ids, _, _)))| {
            let after = &o.tracked[slot];
            let before = (k > 0).then(|| &observed[k - 1].tracked[slot]);
            let seen = ids[pixel];
            RayRecord {
                iteration: o.iteration,
                event: o.events[ray],
                cell_before: before.filter(|b| b.active).map(|b| b.cell),
                cell_after: after.active.then_some(after.cell),
                sees_cell: (seen != NO_TRIANGLE).then_some(seen / TRIANGLES_PER_CELL),
                waits_for: match after.step {
                    Some(Step::WaitsFor(cell)) => Some(cell),
                    _ => None,
                },
                repair: after.repair.map(RepairKind::name),
                distance: after.distance,
                depth: after.depth,
                opacity: after.opacity,
                segments: after.visits,
            }
        })
        .collect()
}

/// Image coordinates of a GL pixel index (row 0 at the bottom).
fn image_pixel(pixel: usize, width: usize, height: usize) -> (usize, usize) {
    (pixel % width, height - 1 - pixel / width)
}

/// The pixels at which the deadlocked iteration's exit pass shows the face
/// of a cell the deadlocked rays hold.
fn held_cell_pixels(
    d: &Deadlock,
    observed: &[Observed],
    buffers: &[PassBuffers],
    width: usize,
    height: usize,
) -> Vec<(usize, usize)> {
    let Some(k) = observed.iter().position(|o| o.iteration == d.iteration) else {
        return Vec::new();
    };
    let held: std::collections::BTreeSet<u32> = d.held_cells.iter().map(|&(c, _)| c).collect();
    let mut pixels: Vec<(usize, usize)> = buffers[k]
        .0
        .iter()
        .enumerate()
        .filter(|&(_, &id)| id != NO_TRIANGLE && held.contains(&(id / TRIANGLES_PER_CELL)))
        .map(|(p, _)| image_pixel(p, width, height))
        .collect();
    pixels.sort_by_key(|&(x, y)| (y, x));
    pixels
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
