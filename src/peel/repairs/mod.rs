//! The repairs: what the peeling loop does on top of Figure 6's rules so
//! that it finishes on real grids. None is in the paper; each module's doc
//! names the failure it repairs and the measurement that shows it
//! (reference/stability.md, README "Where this departs from the paper").
//!
//! | repair (`--repairs`) | failure                                        | module           |
//! |----------------------|------------------------------------------------|------------------|
//! | `edge-ties`          | a ray sees a neighbour's face beyond it, nothing, or its exit edge-on | [`edge_ties`] |
//! | `wait-cycles`        | rays wait on each other in a cycle             | [`wait_cycles`]  |
//! | `cpu-step`           | the GL cannot move a ray at all (rules B, C)   | [`cpu_step`]     |
//! | `watchdog`           | a ray waits unboundedly long (rule D)          | [`watchdog`]     |
//! | `no-progress`        | an iteration advances no ray                   | [`no_progress`]  |
//! | `every-reentry`      | §3.2 finds only one re-entry                   | [`every_reentry`] |
//!
//! The core (`peel::core`) calls [`Repairs::after_step`] at one place per
//! iteration, after row 17 has stepped every ray by the paper's rule; with
//! `RepairSet::NONE` it does nothing, and the loop is Figure 6 literally.

pub mod cpu_step;
pub mod edge_ties;
pub mod every_reentry;
pub mod filtered;
pub mod no_progress;
pub mod wait_cycles;
pub mod watchdog;

pub use super::options::RepairSet;

use super::passes::GridPasses;
use super::rays::Rays;
use super::rle::ImageRle;
use super::rule::Step;
use super::state::{timed, FrameWork, LoopBuffers, PeelInputs, PeelSummary};
use crate::error::Result;
use cpu_step::cpu_step;
use edge_ties::RepassBuffers;
use wait_cycles::WaitGraph;

/// One iteration of the loop, as the repairs see it after row 17.
pub struct Iteration<'a, 'i, 'f> {
    pub passes: &'a mut GridPasses,
    pub input: &'a PeelInputs<'i>,
    pub work: &'a mut FrameWork<'f>,
    pub rays: &'a mut Rays,
    pub rle: &'a mut ImageRle,
    /// `active_cells` (this iteration's render list) and `steps` (what
    /// every ray that did not simply advance did, in ray order).
    pub buffers: &'a mut LoopBuffers,
}

/// Which repair moved a ray on (the trace's record: `Repairs::log`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum RepairKind {
    /// The own-cell re-pass of a ray in an edge tie (or blind, or backward).
    EdgeTie,
    /// The same re-pass, for a ray on a cycle of waits.
    WaitCycle,
    /// The exact CPU step for rule C (own exit in front, non-convex cell).
    CpuStep,
    /// The exact CPU step the watchdog ordered for a ray that waited too long (rule D).
    Watchdog,
    /// The no-progress repair of an iteration that advanced no ray.
    NoProgress,
    /// The hull entry peel that found a ray's next entry.
    EveryReentry,
}

impl RepairKind {
    /// The name `render --repairs` knows it by.
    pub fn name(self) -> &'static str {
        match self {
            RepairKind::EdgeTie => "edge-ties",
            RepairKind::WaitCycle => "wait-cycles",
            RepairKind::CpuStep => "cpu-step",
            RepairKind::Watchdog => "watchdog",
            RepairKind::NoProgress => "no-progress",
            RepairKind::EveryReentry => "every-reentry",
        }
    }
}

/// What identifies a ray's progress: segments, status, cell, position. A
/// repair that changed it moved the ray.
fn progress_key(rays: &Rays, r: u32) -> (u32, super::rays::RayStatus, u32, u64) {
    let ray = &rays.rays[r as usize];
    (ray.visits, ray.status, ray.cell, ray.distance.to_bits())
}

/// The repairs' scratch, reused from iteration to iteration.
#[derive(Default)]
pub struct Repairs {
    /// When recording (`set_logging`): this iteration's (ray, repair that
    /// moved it), in the order the repairs ran. Observation only.
    pub log: Option<Vec<(u32, RepairKind)>>,
    /// Progress keys of the rays a repair is about to try (logging only).
    before: Vec<(u32, (u32, super::rays::RayStatus, u32, u64))>,
    /// Rays for the re-pass: edge ties, blind and backward rays, wait cycles.
    ties: Vec<u32>,
    /// (ray, cell it waits for) of the waiting rays this iteration.
    waits: Vec<(u32, u32)>,
    graph: WaitGraph,
    repass: RepassBuffers,
    /// Every ray's pixel (for rebuilding the RLE after re-entries).
    pixels: Vec<u32>,
}

impl Repairs {
    /// Record which repair moved which ray (the trace); off by default.
    pub fn set_logging(&mut self, on: bool) {
        self.log = on.then(Vec::new);
    }

    /// Logging only: remember the progress of `rays` before a repair runs.
    fn snapshot(&mut self, rays: &Rays, candidates: impl Iterator<Item = u32>) {
        if self.log.is_some() {
            self.before.clear();
            self.before
                .extend(candidates.map(|r| (r, progress_key(rays, r))));
        }
    }

    /// Logging only: log as moved by `kind` (or by `kind_at(k)` for the
    /// k-th candidate) the remembered rays whose progress changed.
    fn log_moved(&mut self, rays: &Rays, kind_at: impl Fn(usize) -> RepairKind) {
        if let Some(log) = &mut self.log {
            for (k, &(r, key)) in self.before.iter().enumerate() {
                if progress_key(rays, r) != key {
                    log.push((r, kind_at(k)));
                }
            }
        }
    }

    pub fn bytes(&self) -> usize {
        4 * self.ties.capacity()
            + 8 * self.waits.capacity()
            + self.graph.bytes()
            + self.repass.bytes()
            + 4 * self.pixels.capacity()
    }

    /// Runs the repairs of `it.input.repairs` on what row 17 left
    /// (`advanced` rays advanced by the rule), in this order: the rays the
    /// rule cannot move (CPU step, watchdog), the wait cycles, the re-pass
    /// of ties and cycles, the RLE update, the no-progress repair, the next
    /// entries. Adds its counts to `summary`; returns the rays it advanced.
    pub fn after_step(
        &mut self,
        it: Iteration<'_, '_, '_>,
        advanced: usize,
        summary: &mut PeelSummary,
    ) -> Result<usize> {
        let set = it.input.repairs;
        if let Some(log) = &mut self.log {
            log.clear();
        }
        if set == RepairSet::NONE {
            return Ok(0);
        }
        let (input, view) = (it.input, &it.work.view);
        let (mut repaired, mut cpu_steps, mut watchdog_steps, mut given_up) = (0, 0, 0, 0);
        let log = &mut self.log;
        timed(&mut it.work.cpu_time, || {
            self.ties.clear();
            self.waits.clear();
            let mut exact = |r: u32, rays: &mut Rays, kind: RepairKind| {
                if cpu_step(view, input, rays.get_mut(r)) == Step::Advanced {
                    repaired += 1;
                    if let Some(log) = log.as_mut() {
                        log.push((r, kind));
                    }
                } else {
                    given_up += 1;
                }
            };
            for &(r, step) in &it.buffers.steps {
                match step {
                    Step::Advanced => {}
                    // Rule C: the exact CPU step at once (only with it on).
                    Step::Behind => {
                        cpu_steps += 1;
                        exact(r, it.rays, RepairKind::CpuStep);
                    }
                    Step::WaitsFor(cell) => {
                        let ray = &mut it.rays.rays[r as usize];
                        if set.watchdog && watchdog::overdue(ray, input.watchdog_waits) {
                            watchdog_steps += 1;
                            exact(r, it.rays, RepairKind::Watchdog);
                        } else {
                            self.waits.push((r, cell));
                        }
                    }
                    Step::Tie | Step::Blind | Step::Backward if set.edge_ties => self.ties.push(r),
                    // Without the re-pass these are waits like any other
                    // (the paper's rule); the watchdog bounds them too.
                    Step::Tie | Step::Blind | Step::Backward => {
                        let ray = &mut it.rays.rays[r as usize];
                        if set.watchdog && watchdog::overdue(ray, input.watchdog_waits) {
                            watchdog_steps += 1;
                            exact(r, it.rays, RepairKind::Watchdog);
                        }
                    }
                }
            }
        });
        summary.cpu_steps += cpu_steps;
        summary.watchdog_steps += watchdog_steps;
        summary.stuck_rays += given_up;
        let tie_count = self.ties.len();
        if set.wait_cycles {
            timed(&mut it.work.cpu_time, || {
                wait_cycles::find_wait_cycles(
                    it.rays,
                    &it.buffers.active_cells,
                    &self.waits,
                    &mut self.graph,
                    &mut self.ties,
                )
            });
            summary.deadlocked_rays += self.ties.len() - tie_count;
        }
        if !self.ties.is_empty() {
            let ties = std::mem::take(&mut self.ties);
            self.snapshot(it.rays, ties.iter().copied());
            self.ties = ties;
            let repass = edge_ties::repass(
                it.passes,
                input,
                it.work,
                it.rays,
                &mut it.buffers.cells,
                &self.ties,
                &mut self.repass,
            )?;
            self.log_moved(it.rays, |k| {
                if k < tie_count {
                    RepairKind::EdgeTie
                } else {
                    RepairKind::WaitCycle
                }
            });
            repaired += repass.advanced;
            summary.edge_tie_rays += tie_count;
            summary.edge_tie_passes += 1;
            summary.rendered_cells += repass.rendered_cells;
            summary.stuck_rays += repass.given_up;
            summary.cpu_steps += repass.cpu_steps;
        }
        // The RLE is updated before the no-progress test, which looks at the
        // rays still active.
        timed(&mut it.work.cpu_time, || {
            it.rle.retain(|r| it.rays.rays[r as usize].is_active())
        });
        if set.no_progress && advanced + repaired == 0 && !it.rle.is_empty() {
            self.snapshot(it.rays, it.rle.rays());
            let outcome = no_progress::resolve(
                it.passes,
                input,
                it.work,
                it.rays,
                it.rle,
                &it.buffers.active_cells,
                &mut self.repass,
            )?;
            self.log_moved(it.rays, |_| RepairKind::NoProgress);
            repaired += outcome.advanced;
            summary.stuck_resolutions += 1;
            summary.stuck_rays += outcome.given_up;
            summary.rendered_cells += outcome.rendered_cells;
            summary.cpu_steps += outcome.cpu_steps;
        }
        if input.all_reentries {
            let rays = &*it.rays;
            self.snapshot(
                rays,
                (0..rays.len() as u32).filter(|&r| rays.rays[r as usize].seeking_entry),
            );
            // The seekers reuse the ties' buffer.
            let found = every_reentry::peel_next_entries(
                it.passes,
                input,
                it.work,
                it.rays,
                &mut self.ties,
                &mut self.repass.filter,
            )?;
            self.log_moved(it.rays, |_| RepairKind::EveryReentry);
            if found.reentered > 0 {
                repaired += found.reentered;
                summary.reentries += found.reentered;
                summary.entry_peels += 1;
                let (rays, rle) = (&*it.rays, &mut *it.rle);
                timed(&mut it.work.cpu_time, || {
                    self.pixels.clear();
                    self.pixels.extend(rays.rays.iter().map(|r| r.pixel));
                    rle.rebuild_where(&self.pixels, |r| rays.rays[r as usize].is_active());
                });
            } else if found.peeled > 0 {
                summary.entry_peels += 1;
            }
        }
        Ok(repaired)
    }
}
