//! The repairs: what the peeling loop does on top of Figure 6's rules so
//! that it finishes on real grids. None is in the paper; each module's doc
//! names the failure it repairs and the measurement that shows it
//! (reference/stability.md).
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
//! Each is a [`Repair`]; [`RepairList`] holds those of a `RepairSet`, gives
//! row 17 their hooks for a frame ([`RepairList::begin_frame`]: the
//! `RayRule`) and runs them at one place per iteration, after row 17
//! ([`RepairList::after_step`]). The core (`peel::core`) and the rule
//! (`peel::rule`) know only this interface. Every repair is one entry of
//! the table below (`repairs!`, [`registry`]): its module, kind, name,
//! trace label, place in the order, default, counters and constructor; a
//! new repair is its module plus one entry (and a field of `PeelSummary`
//! for a counter of its own). With `RepairSet::NONE` the list is empty,
//! the rule has no hooks, and the loop is Figure 6 literally.

#[macro_use]
mod registry;
pub mod filtered;
pub mod repair;
pub mod repass;

mod set;
pub use repair::{Iteration, Repair, RepairLog, Shared};
pub use set::RepairSet;

// The table of the repairs (`registry`): one entry per repair, in the
// order `--repairs` and the statistics list them.
repairs! {
    /// The own-cell re-pass of a ray in an edge tie (or blind, or backward).
    EdgeTie => edge_ties {
        name: "edge-ties",
        label: "its exit from the own-cell re-pass (an edge tie, a blind or a backward ray)",
        order: 0,
        default: true,
        counters: [edge_tie_rays: "rays of ties or edge-on faces", edge_tie_passes: "re-passes"],
        make: Box::new(edge_ties::EdgeTies),
    },
    /// The same re-pass, for a ray on a cycle of waits.
    WaitCycle => wait_cycles {
        name: "wait-cycles",
        label: "its exit from the own-cell re-pass (a ray on a cycle of waits)",
        order: 3,
        default: true,
        counters: [deadlocked_rays: "rays on wait cycles"],
        make: Box::<wait_cycles::WaitCycles>::default(),
    },
    /// The exact CPU step for rule C (own exit in front, non-convex cell).
    CpuStep => cpu_step {
        name: "cpu-step",
        label: "the exact CPU step (rules B, C: the GL cannot move it)",
        order: 1,
        default: true,
        counters: [cpu_steps: "CPU steps (rules B, C)", off_grid_rays: "off-grid look-ups"],
        make: Box::new(cpu_step::CpuStep),
    },
    /// The exact CPU step the watchdog ordered for a ray that waited too long (rule D).
    Watchdog => watchdog {
        name: "watchdog",
        label: "the exact CPU step after waiting too long (rule D)",
        order: 2,
        default: true,
        counters: [watchdog_steps: "CPU steps (rule D)"],
        make: Box::new(watchdog::Watchdog),
    },
    /// The no-progress repair of an iteration that advanced no ray.
    NoProgress => no_progress {
        name: "no-progress",
        label: "the no-progress repair of an iteration that advanced no ray",
        order: 4,
        default: true,
        counters: [stuck_resolutions: "iterations"],
        make: Box::<no_progress::NoProgress>::default(),
    },
    /// The hull entry peel that found a ray's next entry.
    EveryReentry => every_reentry {
        name: "every-reentry",
        label: "its next entry from the hull entry peel",
        order: 5,
        default: false,
        counters: [reentries: "re-entries", entry_peels: "entry peels"],
        make: Box::<every_reentry::EveryReentry>::default(),
    },
}

use super::rays::RayStatus;
use super::state::{timed, RayRule, Step};
use crate::error::Result;
use cpu_step::{exact_steps, ExactSteps};
use repass::Cells;

/// The repairs of a `RepairSet`, in the order they run, and their scratch.
pub struct RepairList {
    set: RepairSet,
    list: Vec<Box<dyn Repair>>,
    shared: Shared,
}

impl RepairList {
    /// The order of the list, the table's `order` (see [`Repair`] for
    /// the stages). In stage 1 the edge ties take the tied, blind and
    /// backward rays before the watchdog counts waits (so, with them on,
    /// those rays never wait), the CPU step takes the rays behind (rule C),
    /// the watchdog the overdue waits (rule D), the wait cycles record the
    /// other waits; the hooks into row 17 are asked in the same order (edge
    /// ties before the CPU step).
    pub fn order() -> Vec<RepairKind> {
        let mut kinds = RepairKind::ALL.to_vec();
        kinds.sort_by_key(|k| k.order());
        kinds
    }

    pub fn new(set: RepairSet) -> RepairList {
        let mut list = RepairList {
            set,
            list: Vec::new(),
            shared: Shared::default(),
        };
        list.rebuild();
        list
    }

    /// Runs the repairs of `set` from now on (the log is kept).
    pub fn configure(&mut self, set: RepairSet) {
        if set != self.set {
            self.set = set;
            self.rebuild();
        }
    }

    fn rebuild(&mut self) {
        let set = self.set;
        self.list.clear();
        for kind in RepairList::order() {
            if set.contains(kind) {
                self.list.push(kind.make());
            }
        }
        self.shared.exact_fallback = self.list.iter().any(|r| r.steps_exactly());
    }

    /// The set this list runs.
    pub fn set(&self) -> RepairSet {
        self.set
    }

    /// The repairs on, by their `--repairs` names, in the order they run.
    pub fn names(&self) -> Vec<&'static str> {
        self.list.iter().map(|r| r.kind().name()).collect()
    }

    /// Record which repair moved which ray (the trace); off by default.
    pub fn set_logging(&mut self, on: bool) {
        self.shared.log.set_recording(on);
    }

    /// This iteration's (ray, repair that moved it), when logging.
    pub fn log(&self) -> &[(u32, RepairKind)] {
        self.shared.log.entries()
    }

    /// Row 17's hooks for a frame (re-entry on or off): those of the
    /// repairs on, in list order (`RayRule::PAPER` when none is).
    pub fn begin_frame(&mut self, reentry: bool) -> RayRule {
        let mut rule = RayRule::PAPER;
        for repair in &mut self.list {
            repair.hook_rule(reentry, &mut rule);
        }
        rule
    }

    /// Whether a repair bounds every wait (the watchdog): then an
    /// iteration that moved no ray still changes the state, and past the
    /// iteration bound is an error (`watchdog::past_bound`). The core asks.
    pub fn bounds_every_wait(&self) -> bool {
        self.list.iter().any(|r| r.bounds_every_wait())
    }

    pub fn bytes(&self) -> usize {
        self.list.iter().map(|r| r.bytes()).sum::<usize>()
            + 4 * self.shared.queue.capacity()
            + self.shared.queued_by.capacity()
            + self.shared.scratch.bytes()
    }

    /// Runs the repairs on what row 17 left (`advanced` rays advanced by
    /// the rule), stage by stage (see [`Repair`]). Adds their counts to
    /// `it.summary`; returns the rays they advanced. With no repair it
    /// does nothing.
    pub fn after_step(&mut self, mut it: Iteration<'_, '_, '_>, advanced: usize) -> Result<usize> {
        let sh = &mut self.shared;
        sh.log.begin_iteration();
        if self.list.is_empty() {
            return Ok(0);
        }
        sh.advanced = advanced;
        sh.repaired = 0;
        sh.queue.clear();
        sh.queued_by.clear();
        // Stage 1, per ray. (The steps and the clock are moved out for the
        // loop, which lends the whole iteration to the repairs.)
        let steps = std::mem::take(&mut it.buffers.steps);
        let mut clock = std::mem::take(&mut it.work.cpu_time);
        timed(&mut clock, || {
            // Per kind of step, the repairs that may take it, in list order.
            let offered_to = STEP_KINDS.map(|kind| {
                let mut mask = 0u32;
                for (i, repair) in self.list.iter().enumerate() {
                    if repair.takes(kind) {
                        mask |= 1 << i;
                    }
                }
                mask
            });
            for (k, &(r, step)) in steps.iter().enumerate() {
                // The states of the rays a few steps ahead are fetched
                // while this one is handled (a hint; the same results).
                if let Some(&(ahead, _)) = steps.get(k + PREFETCH_AHEAD) {
                    it.rays.prefetch(ahead);
                }
                let mut asked = offered_to[step_kind(step)];
                while asked != 0 {
                    let i = asked.trailing_zeros() as usize;
                    asked &= asked - 1;
                    if self.list[i].take(r, step, &mut it, sh) {
                        break;
                    }
                }
            }
        });
        it.work.cpu_time = clock;
        it.buffers.steps = steps;
        // Stage 2.
        for repair in &mut self.list {
            repair.before_repass(&mut it, sh);
        }
        // Stage 3: the re-pass of ties and cycles.
        if !sh.queue.is_empty() {
            repass_queued(&mut it, sh)?;
        }
        // Stage 4.
        for repair in &mut self.list {
            repair.after_repass(&mut it, sh)?;
        }
        Ok(sh.repaired)
    }
}

/// One step of each kind (the payload aside), in [`step_kind`]'s order.
const STEP_KINDS: [Step; 6] = [
    Step::Advanced,
    Step::WaitsFor(0),
    Step::Tie,
    Step::Blind,
    Step::Behind,
    Step::Backward,
];

/// `step`'s index in [`STEP_KINDS`].
fn step_kind(step: Step) -> usize {
    match step {
        Step::Advanced => 0,
        Step::WaitsFor(_) => 1,
        Step::Tie => 2,
        Step::Blind => 3,
        Step::Behind => 4,
        Step::Backward => 5,
    }
}

/// How many waiting rays ahead stage 1 asks for a ray's state: enough to
/// cover a memory load's latency with the few repairs' work per ray.
const PREFETCH_AHEAD: usize = 16;

/// Stage 3 of [`RepairList`]: the re-pass (`repass`) of the rays the edge ties and the
/// wait cycles queued, their own cells drawn once. Filtered, a pixel shows
/// its own cell or nothing: a ray it leaves without an exit takes the exact
/// CPU step when that repair is on (rule B), else it is given up. Counted:
/// `edge_tie_passes` (the re-passes), the cells drawn, the CPU steps.
fn repass_queued(it: &mut Iteration<'_, '_, '_>, sh: &mut Shared) -> Result<()> {
    sh.log.snapshot(it.rays, sh.queue.iter().copied());
    let (drawn, advanced) = sh.scratch.own_cell_pass(
        it.passes,
        it.input,
        it.work,
        it.rays,
        &sh.queue,
        Cells::OwnCells(&mut it.buffers.cells),
    )?;
    let left = &sh.scratch.left;
    let fallback = sh.exact_fallback;
    let exact = timed(&mut it.work.cpu_time, || {
        if fallback {
            exact_steps(
                &it.work.view,
                it.input,
                it.rays,
                left.iter().copied(),
                |_| {},
            )
        } else {
            for &r in left {
                it.rays.rays[r as usize].status = RayStatus::Stuck;
            }
            ExactSteps {
                given_up: left.len(),
                ..ExactSteps::default()
            }
        }
    });
    let queued_by = &sh.queued_by;
    sh.log.log_moved(it.rays, |k| queued_by[k]);
    sh.repaired += advanced + exact.advanced;
    let summary = &mut *it.summary;
    summary.edge_tie_passes += 1;
    summary.rendered_cells += drawn;
    summary.stuck_rays += exact.given_up;
    summary.cpu_steps += exact.taken;
    Ok(())
}

/// The default set (`RepairSet::default()`).
impl Default for RepairList {
    fn default() -> Self {
        RepairList::new(RepairSet::default())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The table is whole: distinct names and labels, an order that is a
    /// permutation of the list's places, and every constructor makes the
    /// repair of its entry.
    #[test]
    fn the_table_is_whole() {
        let all = RepairKind::ALL;
        let mut orders: Vec<usize> = all.iter().map(|k| k.order()).collect();
        orders.sort_unstable();
        assert_eq!(orders, (0..all.len()).collect::<Vec<_>>());
        for (i, a) in all.iter().enumerate() {
            assert!(!a.label().is_empty() && !a.name().is_empty(), "{a:?}");
            assert_eq!(a.make().kind(), *a, "the constructor of {a:?}");
            for b in &all[i + 1..] {
                assert_ne!(a.name(), b.name());
                assert_ne!(a.label(), b.label());
            }
            let summary = crate::frame::PeelSummary::default();
            assert!(!a.counters(&summary).is_empty(), "{a:?} counts nothing");
        }
        assert!(all.len() <= 32, "a RepairSet is 32 bits");
    }

    /// The empty list is Figure 6: no repair, no hook into row 17, and
    /// nothing that turns the loop's own end off.
    #[test]
    fn the_empty_list_is_figure_6() {
        let mut list = RepairList::new(RepairSet::NONE);
        assert!(list.names().is_empty());
        assert!(!list.bounds_every_wait());
        for reentry in [false, true] {
            let rule = list.begin_frame(reentry);
            assert!(rule.hold_backs().is_empty());
            assert!(rule.hull_exit.is_none());
        }
        assert!(list.log().is_empty());
    }

    /// Stage 1 asks, per kind of step, exactly the repairs whose `take`
    /// handles that kind, in list order: the ties, blind and backward rays
    /// the edge ties first (then the watchdog, where the edge ties are
    /// off), the rays behind the CPU step, the waits the watchdog and then
    /// the cycle search; an advanced ray nobody. `STEP_KINDS` and
    /// `step_kind` agree.
    #[test]
    fn stage_one_offers_each_kind_of_step_to_the_repairs_that_take_it() {
        let all = RepairList::new(RepairSet::ALL);
        let offered = |step: Step| -> Vec<&'static str> {
            all.list
                .iter()
                .filter(|r| r.takes(step))
                .map(|r| r.kind().name())
                .collect()
        };
        assert!(offered(Step::Advanced).is_empty());
        assert_eq!(offered(Step::WaitsFor(7)), ["watchdog", "wait-cycles"]);
        for tied in [Step::Tie, Step::Blind, Step::Backward] {
            assert_eq!(offered(tied), ["edge-ties", "watchdog"], "{tied:?}");
        }
        assert_eq!(offered(Step::Behind), ["cpu-step"]);
        for (k, kind) in STEP_KINDS.iter().enumerate() {
            assert_eq!(step_kind(*kind), k, "{kind:?}");
        }
        assert_eq!(step_kind(Step::WaitsFor(12345)), 1);
        assert!(all.list.len() <= 32, "stage 1's masks are 32 bits");
    }

    /// The list runs in the stated order whatever the set, and each switch
    /// turns exactly its repair on: the hooks into row 17 are edge ties'
    /// then the CPU step's, the hull exit is every re-entry's (and only
    /// with re-entry on), the watchdog alone bounds every wait.
    #[test]
    fn the_repairs_run_in_the_stated_order() {
        let all = RepairList::new(RepairSet::ALL);
        assert_eq!(
            all.names(),
            [
                "edge-ties",
                "cpu-step",
                "watchdog",
                "wait-cycles",
                "no-progress",
                "every-reentry"
            ]
        );
        for name in RepairKind::ALL.iter().map(|k| k.name()) {
            let mut list = RepairList::new(RepairSet::parse(name).unwrap());
            assert_eq!(list.names(), [name]);
            assert_eq!(list.bounds_every_wait(), name == "watchdog", "{name}");
            assert_eq!(list.shared.exact_fallback, name == "cpu-step", "{name}");
            let rule = list.begin_frame(true);
            let holds = usize::from(name == "edge-ties" || name == "cpu-step");
            assert_eq!(rule.hold_backs().len(), holds, "{name}");
            assert_eq!(rule.hull_exit.is_some(), name == "every-reentry", "{name}");
            assert!(list.begin_frame(false).hull_exit.is_none(), "{name}");
        }
        let mut both = RepairList::new(RepairSet::parse("cpu-step,edge-ties").unwrap());
        assert_eq!(both.names(), ["edge-ties", "cpu-step"]);
        assert_eq!(both.begin_frame(true).hold_backs().len(), 2);
        // Switching sets rebuilds the list.
        both.configure(RepairSet::NONE);
        assert!(both.names().is_empty());
        assert!(both.begin_frame(true).hold_backs().is_empty());
    }
}
