//! The frame's cost model: a frame's CPU seconds as the sum over its kinds
//! of work of (how many) × (what one costs), each unit cost measured alone
//! (`peel::unit_costs`) and each count from the frame's own counters
//! (`PeelSummary`):
//!
//! | part (threads) | term | count |
//! |---|---|---|
//! | GL (drawing thread + raster threads) | pass | exit passes (one per iteration, one per band) and the two entry passes |
//! | | triangle | triangles drawn by the exit passes |
//! | | fragment | the window area of those triangles (px², an estimate of their pixel centres) |
//! | | read-back pixel | pixels the exit passes cleared, drew and read |
//! | | re-pass | re-passes of the repairs |
//! | ray stepping (ray threads + calling thread outside GL) | ray visit | live rays row 17 visited, summed over iterations |
//! | | segment | segments (cells left through the LUT) |
//! | | TF piece | pieces of the transfer function integrated in closed form |
//!
//! Per frame it says, for each term, the count, the isolated unit cost,
//! the *realised* unit cost (the isolated one scaled by its part's
//! measured CPU seconds over the part's modelled ones: inside the frame a
//! unit costs that much, on the assumption that all terms of a part are
//! off by the same factor — the part, not the term, is what the thread
//! clocks measure), the term's CPU seconds, the **floor** (the isolated
//! costs summed over the cores: no schedule of this work on this machine
//! takes less wall time) and which term dominates.

use crate::frame::{FrameStats, PeelSummary};
use crate::peel::unit_costs::UnitCosts;
use crate::thread_cpu::ThreadCpu;
use serde::Serialize;
use std::fmt::Write;

/// Which measured part of the frame a term's work runs in.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
pub enum Part {
    /// The drawing thread's GL calls and llvmpipe's raster threads.
    Gl,
    /// The ray threads and the calling thread outside GL calls.
    Rays,
}

/// One term of the model in one frame.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Term {
    pub name: &'static str,
    pub part: Part,
    pub count: f64,
    /// CPU seconds per unit, measured alone.
    pub isolated_s: f64,
    /// CPU seconds per unit inside the frame (see the module docs).
    pub realised_s: f64,
}

impl Term {
    /// The term's CPU seconds at its isolated unit cost.
    pub fn isolated_total_s(&self) -> f64 {
        self.count * self.isolated_s
    }
    /// The term's CPU seconds at its realised unit cost.
    pub fn realised_total_s(&self) -> f64 {
        self.count * self.realised_s
    }
}

/// The model of one frame.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct FrameModel {
    pub terms: Vec<Term>,
    /// Each part's measured CPU seconds and its modelled (isolated) ones.
    pub gl_measured_s: f64,
    pub gl_modelled_s: f64,
    pub rays_measured_s: f64,
    pub rays_modelled_s: f64,
    /// The frame's wall seconds, its cores and the isolated costs over them.
    pub wall_s: f64,
    pub cores: usize,
    pub floor_s: f64,
    /// The term with the most realised CPU seconds.
    pub dominant: &'static str,
}

/// The work counts of a frame, one per term, in the model's order.
pub fn counts(peel: &PeelSummary) -> [(&'static str, Part, f64); 8] {
    [
        ("pass", Part::Gl, (peel.exit_passes + 2) as f64),
        ("triangle", Part::Gl, peel.drawn_triangles as f64),
        ("fragment", Part::Gl, peel.fragments as f64),
        ("read-back pixel", Part::Gl, peel.pass_pixels as f64),
        ("re-pass", Part::Gl, peel.edge_tie_passes as f64),
        ("ray visit", Part::Rays, peel.ray_visits as f64),
        ("segment", Part::Rays, peel.segments as f64),
        ("TF piece", Part::Rays, peel.pieces as f64),
    ]
}

/// The model of a frame with counts `peel`, per-thread CPU seconds `cpu`,
/// under the unit costs `units`.
pub fn model(peel: &PeelSummary, cpu: &ThreadCpu, units: &UnitCosts) -> FrameModel {
    let unit = |name: &str| match name {
        "pass" => units.pass_s,
        "triangle" => units.triangle_s,
        "fragment" => units.fragment_s,
        "read-back pixel" => units.readback_pixel_s,
        "re-pass" => units.repass_s,
        "ray visit" => units.ray_visit_s,
        "segment" => units.segment_s,
        _ => units.piece_s,
    };
    let mut terms: Vec<Term> = counts(peel)
        .into_iter()
        .map(|(name, part, count)| Term {
            name,
            part,
            count,
            isolated_s: unit(name),
            realised_s: unit(name),
        })
        .collect();
    let modelled = |part: Part, terms: &[Term]| -> f64 {
        terms
            .iter()
            .filter(|t| t.part == part)
            .map(Term::isolated_total_s)
            .sum()
    };
    let (gl_modelled_s, rays_modelled_s) =
        (modelled(Part::Gl, &terms), modelled(Part::Rays, &terms));
    let (gl_measured_s, rays_measured_s) = (cpu.gl_calls_s + cpu.raster_s, cpu.rays_s);
    for t in &mut terms {
        let (measured, modelled) = match t.part {
            Part::Gl => (gl_measured_s, gl_modelled_s),
            Part::Rays => (rays_measured_s, rays_modelled_s),
        };
        if modelled > 0.0 {
            t.realised_s = t.isolated_s * measured / modelled;
        }
    }
    let cores = cpu.cores.max(1);
    let floor_s = (gl_modelled_s + rays_modelled_s) / cores as f64;
    let dominant = terms
        .iter()
        .max_by(|a, b| a.realised_total_s().total_cmp(&b.realised_total_s()))
        .map_or("none", |t| t.name);
    FrameModel {
        terms,
        gl_measured_s,
        gl_modelled_s,
        rays_measured_s,
        rays_modelled_s,
        wall_s: cpu.wall_s,
        cores,
        floor_s,
        dominant,
    }
}

/// A unit cost in the unit that reads best (ns, µs or ms).
fn per_unit(s: f64) -> String {
    if s >= 1e-3 {
        format!("{:.2} ms", s * 1e3)
    } else if s >= 1e-6 {
        format!("{:.2} µs", s * 1e6)
    } else {
        format!("{:.1} ns", s * 1e9)
    }
}

impl FrameModel {
    /// The model's lines (newline-ended), each prefixed with `indent`.
    pub fn describe(&self, indent: &str) -> String {
        let mut out = String::new();
        let _ = writeln!(
            out,
            "{indent}{:<16} {:>11} {:>10} {:>10} {:>9}",
            "term", "count", "isolated", "realised", "CPU s"
        );
        let total: f64 = self.terms.iter().map(Term::realised_total_s).sum();
        for t in &self.terms {
            let share = if total > 0.0 {
                100.0 * t.realised_total_s() / total
            } else {
                0.0
            };
            let _ = writeln!(
                out,
                "{indent}{:<16} {:>11.0} {:>10} {:>10} {:>9.3} {:>4.0} %",
                t.name,
                t.count,
                per_unit(t.isolated_s),
                per_unit(t.realised_s),
                t.realised_total_s(),
                share
            );
        }
        let ratio = |m: f64, i: f64| if i > 0.0 { m / i } else { 0.0 };
        let _ = writeln!(
            out,
            "{indent}GL (drawing thread + raster) measured {:.3} s, isolated costs {:.3} s ({:.2}×); \
             ray stepping measured {:.3} s, isolated costs {:.3} s ({:.2}×)",
            self.gl_measured_s,
            self.gl_modelled_s,
            ratio(self.gl_measured_s, self.gl_modelled_s),
            self.rays_measured_s,
            self.rays_modelled_s,
            ratio(self.rays_measured_s, self.rays_modelled_s),
        );
        let _ = writeln!(
            out,
            "{indent}floor (isolated costs over {} cores) {:.3} s; frame {:.3} s = {:.2}× the floor; \
             dominant term: {}",
            self.cores,
            self.floor_s,
            self.wall_s,
            ratio(self.wall_s, self.floor_s),
            self.dominant
        );
        out
    }
}

/// The unit costs in one line.
pub fn describe_units(u: &UnitCosts) -> String {
    format!(
        "measured alone at {}x{}: pass {}, triangle {}, fragment {}, read-back pixel {}, \
         re-pass {}, ray visit {}, segment {}, TF piece {}",
        u.width,
        u.height,
        per_unit(u.pass_s),
        per_unit(u.triangle_s),
        per_unit(u.fragment_s),
        per_unit(u.readback_pixel_s),
        per_unit(u.repass_s),
        per_unit(u.ray_visit_s),
        per_unit(u.segment_s),
        per_unit(u.piece_s),
    )
}

/// The model of a frame's statistics.
pub fn of_frame(stats: &FrameStats, units: &UnitCosts) -> FrameModel {
    model(&stats.peel, &stats.thread_cpu, units)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The model's arithmetic on made-up numbers: each part's terms are
    /// scaled by measured / modelled, the floor is the isolated seconds
    /// over the cores, and the dominant term is the largest realised one.
    #[test]
    fn realised_costs_scale_each_part_to_its_measurement() {
        let peel = PeelSummary {
            exit_passes: 98,
            drawn_triangles: 500,
            ray_visits: 4000,
            ..Default::default()
        };
        let cpu = ThreadCpu {
            gl_calls_s: 0.2,
            raster_s: 0.1,
            rays_s: 0.1,
            wall_s: 0.5,
            cores: 2,
            ..Default::default()
        };
        let units = UnitCosts {
            pass_s: 1e-3,
            triangle_s: 1e-4,
            ray_visit_s: 1e-5,
            ..Default::default()
        };
        let m = model(&peel, &cpu, &units);
        // GL modelled: 100 passes · 1 ms + 500 · 0.1 ms = 0.15 s; measured 0.3 s.
        assert!((m.gl_modelled_s - 0.15).abs() < 1e-12);
        let pass = &m.terms[0];
        assert!((pass.realised_s - 2e-3).abs() < 1e-12);
        // Rays modelled 0.04 s, measured 0.1 s: ×2.5.
        let visit = m.terms.iter().find(|t| t.name == "ray visit").unwrap();
        assert!((visit.realised_s - 2.5e-5).abs() < 1e-15);
        assert!((m.floor_s - 0.095).abs() < 1e-12);
        assert_eq!(m.dominant, "pass");
        assert!(m.describe("").contains("dominant term: pass"));
    }
}
