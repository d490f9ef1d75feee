//! The interface of the repairs: [`Repair`], the stages it works in, and
//! what they see ([`Iteration`]) and share ([`Shared`], [`RepairLog`]).
//! Kept apart from the list (`repairs`, which names every repair), so
//! that the repairs import it and it imports none of them.

use super::repass::RepassBuffers;
use super::RepairKind;
use crate::error::Result;
use crate::peel::pass_backend::PassBackend;
use crate::peel::rays::{RayStatus, Rays};
use crate::peel::rle::ImageRle;
use crate::peel::state::{FrameWork, LoopBuffers, PeelInputs, PeelSummary, RayRule, Step};

/// One iteration of the loop, as the repairs see it after row 17.
pub struct Iteration<'a, 'i, 'f> {
    pub passes: &'a mut dyn PassBackend,
    pub input: &'a PeelInputs<'i>,
    pub work: &'a mut FrameWork<'f>,
    pub rays: &'a mut Rays,
    pub rle: &'a mut ImageRle,
    /// `active_cells` (this iteration's render list) and `steps` (what
    /// every ray that did not simply advance did, in ray order).
    pub buffers: &'a mut LoopBuffers,
    /// The frame's counts; each repair adds its own.
    pub summary: &'a mut PeelSummary,
}

/// One repair (see the table of `repairs`). Every method has a default
/// that does nothing; a repair overrides the stages it works in. Per
/// iteration the list runs the stages in this order, each over the
/// repairs in list order (`RepairList::order`, the table's):
///
/// 1. [`Repair::take`], per ray that row 17 left waiting, in ray order:
///    the first repair that takes the ray handles it (the rays the rule
///    cannot move: the CPU step, the watchdog; the ties for the re-pass;
///    the waits for the cycle search);
/// 2. [`Repair::before_repass`]: more rays for the re-pass (the wait
///    cycles);
/// 3. the own-cell re-pass of every queued ray, once (`repass`);
/// 4. [`Repair::after_repass`]: what is left (the no-progress repair, with
///    the RLE update it needs; the next entries).
pub trait Repair: Send {
    /// Which repair this is (its `--repairs` name, the trace's record).
    fn kind(&self) -> RepairKind;

    /// Its hooks into row 17 for a frame (with re-entry on or off,
    /// `FrameConfig::reentry`): add them to `rule`.
    fn hook_rule(&mut self, _reentry: bool, _rule: &mut RayRule) {}

    /// Stage 1: ray `r`, which row 17 left with `step` (never
    /// `Step::Advanced`); true when this repair takes it (later repairs
    /// are not asked).
    fn take(&mut self, _r: u32, _step: Step, _it: &mut Iteration, _sh: &mut Shared) -> bool {
        false
    }
    /// Whether [`Repair::take`] may take a step of `step`'s kind (its
    /// payload aside): where not, `take` returns false for it and changes
    /// nothing, and stage 1 does not ask (the list asks this once per kind
    /// and iteration). No default: a repair says which rays it wants.
    fn takes(&self, step: Step) -> bool;

    /// Stage 2, after every ray was offered.
    fn before_repass(&mut self, _it: &mut Iteration, _sh: &mut Shared) {}

    /// Stage 4, after the re-pass.
    fn after_repass(&mut self, _it: &mut Iteration, _sh: &mut Shared) -> Result<()> {
        Ok(())
    }

    /// Whether this repair bounds every wait (the watchdog): then an
    /// iteration that moved no ray still changes the state (waits are
    /// counted), and the iteration bound is a theorem, past it an error.
    fn bounds_every_wait(&self) -> bool {
        false
    }

    /// Whether this repair is the exact CPU step, which then backs the
    /// re-passes (rule B: a ray they leave without an exit takes it).
    fn steps_exactly(&self) -> bool {
        false
    }

    /// Bytes of scratch held (capacity), for `FrameStats::memory_mb`.
    fn bytes(&self) -> usize {
        0
    }
}

/// What the repairs of one iteration share: the rays row 17 and the
/// repairs advanced, the queue of the own-cell re-pass, its scratch, the
/// log, and whether the exact CPU step backs the re-passes.
#[derive(Default)]
pub struct Shared {
    /// Rays row 17 advanced this iteration.
    pub advanced: usize,
    /// Rays the repairs advanced so far this iteration.
    pub repaired: usize,
    /// Rays queued for the re-pass, in order, and which repair queued each.
    pub queue: Vec<u32>,
    pub queued_by: Vec<RepairKind>,
    pub scratch: RepassBuffers,
    pub log: RepairLog,
    /// The CPU-step repair is on (rule B backs the re-passes).
    pub exact_fallback: bool,
}

impl Shared {
    /// Queues ray `r` for this iteration's re-pass, for `kind`.
    pub fn queue_for_repass(&mut self, r: u32, kind: RepairKind) {
        self.queue.push(r);
        self.queued_by.push(kind);
    }
}

/// What identifies a ray's progress: segments, status, cell, position. A
/// repair that changed it moved the ray.
type ProgressKey = (u32, RayStatus, u32, u64);

fn progress_key(rays: &Rays, r: u32) -> ProgressKey {
    let ray = &rays.rays[r as usize];
    (ray.visits, ray.status, ray.cell, ray.distance.to_bits())
}

/// Which repair moved which ray this iteration, in the order the repairs
/// ran (the trace; off unless recording). Observation only.
#[derive(Default)]
pub struct RepairLog {
    moved: Option<Vec<(u32, RepairKind)>>,
    /// Progress keys of the rays a repair is about to try.
    before: Vec<(u32, ProgressKey)>,
}

impl RepairLog {
    /// This iteration's (ray, repair that moved it).
    pub fn entries(&self) -> &[(u32, RepairKind)] {
        self.moved.as_deref().unwrap_or(&[])
    }

    pub fn push(&mut self, r: u32, kind: RepairKind) {
        if let Some(moved) = &mut self.moved {
            moved.push((r, kind));
        }
    }

    /// Remembers the progress of `rays` before a repair runs.
    pub fn snapshot(&mut self, rays: &Rays, candidates: impl Iterator<Item = u32>) {
        if self.moved.is_some() {
            self.before.clear();
            self.before
                .extend(candidates.map(|r| (r, progress_key(rays, r))));
        }
    }

    /// Logs as moved by `kind_at(k)` (for the k-th remembered ray) the
    /// remembered rays whose progress changed.
    pub fn log_moved(&mut self, rays: &Rays, kind_at: impl Fn(usize) -> RepairKind) {
        if let Some(moved) = &mut self.moved {
            for (k, &(r, key)) in self.before.iter().enumerate() {
                if progress_key(rays, r) != key {
                    moved.push((r, kind_at(k)));
                }
            }
        }
    }

    /// Records from now on (`on`), or not.
    pub fn set_recording(&mut self, on: bool) {
        self.moved = on.then(Vec::new);
    }

    pub(super) fn begin_iteration(&mut self) {
        if let Some(moved) = &mut self.moved {
            moved.clear();
        }
    }
}
