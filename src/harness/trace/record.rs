//! What `trace` records while the frame runs: the observer of
//! `PeelingRenderer::render_traced`, called after the entry (Figure 6 rows
//! 01–09, iteration 0) and after every iteration of rows 10–19. Per
//! iteration it turns row 17's verdicts and the repairs into one
//! [`RayEvent`] per ray, counts them, keeps the chosen rays' full states,
//! and notes where the paper's waits deadlocked (`--literal`).

use super::{Deadlock, IterationCounters, RayEvent};
use crate::frame::LoopEnd;
use crate::peel::{IterationView, RayState, RayStatus, RepairKind, Step};
use image::RgbImage;
use std::collections::BTreeMap;

/// What the recorder keeps of one iteration.
/// The events are kept for every ray (one byte each); the states, verdicts
/// and repairs only for the tracked rays (the chosen ones, or every ray for
/// the page of a small frame), so a long frame of many rays stays small.
pub(super) struct Observed {
    pub iteration: usize,
    pub active_cells: Vec<u32>,
    pub counters: IterationCounters,
    /// Per ray (in pixel order, as [`Recorder::pixels`]).
    pub events: Vec<RayEvent>,
    /// Per tracked ray (as [`Recorder::tracked`]).
    pub tracked: Vec<Snapshot>,
    pub image: RgbImage,
}

/// What the trace keeps of one tracked ray after one iteration.
#[derive(Clone, Copy, Debug)]
pub(super) struct Snapshot {
    /// The cell it holds, and whether it is still active (holds one).
    pub cell: u32,
    pub active: bool,
    /// Its position: distance along the ray and window depth (the exit
    /// face it crossed last, as the GL read it).
    pub distance: f64,
    pub depth: f32,
    pub opacity: f64,
    /// Cells exited so far.
    pub visits: u32,
    /// Row 17's verdict (None: advanced, or the entry) and the repair that
    /// moved it.
    pub step: Option<Step>,
    pub repair: Option<RepairKind>,
}

impl Snapshot {
    fn of(ray: &RayState, step: Option<Step>, repair: Option<RepairKind>) -> Snapshot {
        Snapshot {
            cell: ray.cell,
            active: ray.is_active(),
            distance: ray.distance,
            depth: ray.depth,
            opacity: ray.integral.opacity(),
            visits: ray.visits,
            step,
            repair,
        }
    }
}

/// The observer's state across the frame.
pub(super) struct Recorder<'c> {
    /// The chosen pixels (image coordinates) and the image size.
    chosen: &'c [(usize, usize)],
    width: usize,
    height: usize,
    /// Every ray's pixel (GL order; rays are in pixel order), set at the entry.
    pub pixels: Vec<u32>,
    /// Per chosen pixel, the index of its ray (None: no ray enters there).
    pub chosen_rays: Vec<Option<usize>>,
    /// Track every ray, not only the chosen ones.
    pub every_ray: bool,
    /// The rays whose snapshots are kept (indices into the rays), set at
    /// the entry: every ray, or the chosen rays in their order.
    pub tracked: Vec<usize>,
    /// Every ray before the iteration being observed.
    previous: Vec<RayState>,
    /// Per ray, row 17's verdict and the repair that moved it, this iteration.
    step_of: Vec<Option<Step>>,
    repair_of: Vec<Option<RepairKind>>,
    pub observed: Vec<Observed>,
    pub deadlock: Option<Deadlock>,
}

impl<'c> Recorder<'c> {
    pub fn new(chosen: &'c [(usize, usize)], width: usize, height: usize, every_ray: bool) -> Self {
        Recorder {
            chosen,
            width,
            height,
            pixels: Vec::new(),
            chosen_rays: Vec::new(),
            every_ray,
            tracked: Vec::new(),
            previous: Vec::new(),
            step_of: Vec::new(),
            repair_of: Vec::new(),
            observed: Vec::new(),
            deadlock: None,
        }
    }

    /// Records one iteration (0: the entry).
    pub fn observe(&mut self, v: &IterationView<'_>) {
        if v.iteration == 0 {
            self.find_chosen_rays(v.rays);
        }
        let deadlocked =
            matches!(v.end, LoopEnd::NoProgress { iteration, .. } if iteration == v.iteration);
        let events = self.classify_rays(v, deadlocked);
        let counters = self.count(v, &events);
        if deadlocked {
            self.note_deadlock(v.end, &events);
        }
        let tracked = self
            .tracked
            .iter()
            .map(|&k| Snapshot::of(&v.rays[k], self.step_of[k], self.repair_of[k]))
            .collect();
        self.observed.push(Observed {
            iteration: v.iteration,
            active_cells: v.active_cells.to_vec(),
            counters,
            events,
            tracked,
            image: v.image.to_rgb8(),
        });
        self.previous.clear();
        self.previous.extend_from_slice(v.rays);
    }

    /// At the entry: every ray's pixel, and which ray each chosen pixel has.
    fn find_chosen_rays(&mut self, rays: &[RayState]) {
        self.pixels = rays.iter().map(|r| r.pixel).collect();
        let (width, height) = (self.width, self.height);
        self.chosen_rays = self
            .chosen
            .iter()
            .map(|&(x, y)| {
                self.pixels
                    .binary_search(&(gl_pixel(x, y, width, height) as u32))
                    .ok()
            })
            .collect();
        self.tracked = if self.every_ray {
            (0..rays.len()).collect()
        } else {
            self.chosen_rays.iter().flatten().copied().collect()
        };
    }

    /// Where the `i`-th chosen pixel's ray sits in [`Observed::tracked`].
    pub fn chosen_slot(&self, i: usize) -> Option<usize> {
        let ray = self.chosen_rays[i]?;
        Some(if self.every_ray {
            ray
        } else {
            self.chosen_rays[..i].iter().flatten().count()
        })
    }

    /// Row 17's verdicts and the repairs of this iteration, one event per ray
    /// (every ray `Entering` at the entry).
    fn classify_rays(&mut self, v: &IterationView<'_>, deadlocked: bool) -> Vec<RayEvent> {
        let n = v.rays.len();
        self.step_of.clear();
        self.step_of.resize(n, None);
        self.repair_of.clear();
        self.repair_of.resize(n, None);
        if v.iteration == 0 {
            return vec![RayEvent::Entering; n];
        }
        for &(ray, step) in v.steps {
            self.step_of[ray as usize] = Some(step);
        }
        for &(ray, kind) in v.repaired {
            // The last repair that moved it.
            self.repair_of[ray as usize] = Some(kind);
        }
        (0..n)
            .map(|k| {
                classify(
                    &self.previous[k],
                    &v.rays[k],
                    self.step_of[k],
                    self.repair_of[k],
                    deadlocked,
                )
            })
            .collect()
    }

    /// The iteration's counters: cells, triangles, rays, events, repairs.
    fn count(&self, v: &IterationView<'_>, events: &[RayEvent]) -> IterationCounters {
        let mut c = IterationCounters {
            iteration: v.iteration,
            active_cells: v.active_cells.len(),
            drawn_triangles: v.render_list.triangle_count(),
            rays_before: if v.iteration == 0 {
                v.rays.len()
            } else {
                self.previous.iter().filter(|r| r.is_active()).count()
            },
            rays_after: v.rays.iter().filter(|r| r.is_active()).count(),
            ..Default::default()
        };
        for e in events.iter().filter(|&&e| e != RayEvent::Finished) {
            *c.events.entry(e.name()).or_default() += 1;
        }
        for kind in self.repair_of.iter().flatten() {
            *c.repaired_by.entry(kind.name()).or_default() += 1;
        }
        c
    }

    /// The iteration at which the paper's waits deadlocked: how the
    /// unfinished rays waited and which cells they hold.
    fn note_deadlock(&mut self, end: LoopEnd, events: &[RayEvent]) {
        let LoopEnd::NoProgress {
            iteration,
            unfinished_rays,
        } = end
        else {
            return;
        };
        let mut waits = BTreeMap::new();
        let mut held = BTreeMap::<u32, usize>::new();
        for (k, e) in events.iter().enumerate() {
            if *e == RayEvent::Deadlocked {
                *waits.entry(deadlock_wait(self.step_of[k])).or_default() += 1;
                *held.entry(self.previous[k].cell).or_default() += 1;
            }
        }
        self.deadlock = Some(Deadlock {
            iteration,
            unfinished_rays,
            waits,
            held_cells: held.into_iter().collect(),
            held_cell_pixels: Vec::new(),
            deadlocked_rays: Vec::new(),
        });
    }
}

/// Row 17's verdict and the repairs, turned into one event per ray:
/// `before` is the ray before the iteration, `after` after it.
pub(super) fn classify(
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
pub(super) fn gl_pixel(x: usize, y: usize, width: usize, height: usize) -> usize {
    (height - 1 - y) * width + x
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
