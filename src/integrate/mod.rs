//! §3.4 Volume integration, on the CPU (Figure 6, row 17).
//!
//! Two methods ([`IntegrationMethod`]): by default each segment is
//! integrated in closed form ([`closed_form`]: no sampling error, pieces of
//! zero opacity skipped); `--integration sampled` is the paper's sampling,
//! described here.
//!
//! Each ray segment between an entry and an exit face is sampled at a global
//! sample distance Δs, the data value interpolated linearly between the two
//! face values, and accumulated front to back with the paper's formula
//!
//! ```text
//! I += α · Cα[val] · C[val]        (α: the remaining transparency)
//! α −= α · Cα[val]
//! ```
//!
//! Samples sit on a grid fixed along the whole ray (multiples of Δs from the
//! ray origin), not restarted in every cell, so cell boundaries do not move
//! them. With opacity correction on (the default), each sample stands for the
//! piece of the segment between two grid lines, taken at its midpoint, and
//! its opacity is corrected to that piece's length ℓ:
//! `Cα = 1 − (1 − Cα_unit)^(ℓ / unit_length)`. A constant medium then gives
//! exactly the closed form `1 − exp(−κ L)` whatever Δs and whatever the
//! cells. With the correction off (`--no-opacity-correction`, the paper's
//! literal behaviour) a point sample sits at every multiple of Δs and uses the
//! table opacity as is.

pub mod closed_form;

use crate::scene::TransferFunction;

/// How a segment is integrated.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Serialize)]
pub enum IntegrationMethod {
    /// Exactly, per piece of linear transfer function (the default):
    /// closed-form optical depth, emission by a fixed Gauss rule with a
    /// stated bound ([`closed_form`]).
    #[default]
    ClosedForm,
    /// The paper's sampling on the global sample grid (§3.4).
    Sampled,
}

impl IntegrationMethod {
    pub fn name(self) -> &'static str {
        match self {
            IntegrationMethod::ClosedForm => "closed-form",
            IntegrationMethod::Sampled => "sampled",
        }
    }
}

/// Parameters of the integral that are fixed for a frame.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct IntegrationSettings {
    /// Closed form (default) or the paper's sampling.
    pub method: IntegrationMethod,
    /// Global sample distance Δs in world units.
    pub sample_distance: f64,
    /// Correct opacity to the sample length (on by default).
    pub opacity_correction: bool,
    /// Early ray termination at this accumulated opacity (§3.2, default 0.99).
    pub termination_opacity: f64,
}

impl Default for IntegrationSettings {
    fn default() -> Self {
        IntegrationSettings {
            method: IntegrationMethod::ClosedForm,
            sample_distance: 0.1,
            opacity_correction: true,
            termination_opacity: 0.99,
        }
    }
}

/// The state of one ray's integral: accumulated colour I and transparency α.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RayIntegral {
    pub color: [f64; 3],
    /// α in the paper: the transparency still left, 1 at the start.
    pub transparency: f64,
    /// Number of samples taken so far (for statistics).
    pub samples: u32,
}

impl Default for RayIntegral {
    fn default() -> Self {
        RayIntegral {
            color: [0.0; 3],
            transparency: 1.0,
            samples: 0,
        }
    }
}

impl RayIntegral {
    /// Accumulated opacity 1 − α.
    pub fn opacity(&self) -> f64 {
        1.0 - self.transparency
    }

    /// Early ray termination criterion.
    pub fn is_opaque(&self, settings: &IntegrationSettings) -> bool {
        self.opacity() >= settings.termination_opacity
    }

    /// One sample: the paper's compositing formula with opacity `alpha`.
    #[inline]
    fn composite(&mut self, rgb: [f64; 3], alpha: f64) {
        let w = self.transparency * alpha;
        self.color[0] += w * rgb[0];
        self.color[1] += w * rgb[1];
        self.color[2] += w * rgb[2];
        self.transparency -= w;
        self.samples += 1;
    }

    /// Integrates the segment from distance `t0` (value `v0`) to `t1`
    /// (value `v1`) along the ray, by `settings.method`. Segments must come
    /// front to back and may be empty (t1 ≤ t0, e.g. a cell thinner than
    /// the depth resolution). The closed form is the opacity-corrected
    /// model's limit; without opacity correction (the paper's literal
    /// per-sample opacity, which has no Δs → 0 limit) the segment is sampled.
    pub fn integrate_segment(
        &mut self,
        t0: f64,
        v0: f64,
        t1: f64,
        v1: f64,
        tf: &TransferFunction,
        settings: &IntegrationSettings,
    ) {
        if t1 <= t0 {
            return;
        }
        if settings.method == IntegrationMethod::ClosedForm && settings.opacity_correction {
            closed_form::integrate_segment(
                self,
                t0,
                v0,
                t1,
                v1,
                tf,
                closed_form::EmissionRule::Gauss,
            );
            return;
        }
        let ds = settings.sample_distance;
        let value_at = |t: f64| v0 + (v1 - v0) * ((t - t0) / (t1 - t0));
        if settings.opacity_correction {
            // Pieces between consecutive grid lines k·Δs, each sampled at its midpoint.
            let mut a = t0;
            while a < t1 {
                let mut next_line = ((a / ds).floor() + 1.0) * ds;
                if next_line <= a {
                    // a sat on a grid line up to rounding: step to the next one.
                    next_line += ds;
                }
                let b = next_line.min(t1);
                let len = b - a;
                if len > 0.0 {
                    let v = value_at(0.5 * (a + b));
                    // An opacity per unit length above 1 (a table built in
                    // code; files are checked) is fully opaque, as in the
                    // closed form: (1 − a)^x of a negative base would be NaN.
                    let unit_alpha = tf.opacity(v).clamp(0.0, 1.0);
                    let alpha = 1.0 - (1.0 - unit_alpha).powf(len / tf.unit_length);
                    if alpha > 0.0 {
                        self.composite(tf.color(v), alpha);
                    }
                }
                // Guard against a Δs so small that next_line does not move.
                a = if b > a { b } else { t1 };
            }
        } else {
            // Paper-literal: point samples at every multiple of Δs in [t0, t1).
            let mut k = (t0 / ds).ceil();
            loop {
                let t = k * ds;
                if t >= t1 {
                    break;
                }
                let v = value_at(t);
                let alpha = tf.opacity(v).clamp(0.0, 1.0);
                if alpha > 0.0 {
                    self.composite(tf.color(v), alpha);
                }
                k += 1.0;
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    /// Closed form: a constant medium of opacity a per unit length transmits
    /// (1 − a)^L = exp(−κ L) with κ = −ln(1 − a), whatever the sampling and
    /// however the ray is cut into segments.
    #[test]
    fn constant_medium_matches_closed_form() {
        let a = 0.3;
        let tf = TransferFunction::constant([1.0, 0.5, 0.25], a);
        for ds in [0.013, 0.1, 0.7, 5.0] {
            let s = IntegrationSettings {
                sample_distance: ds,
                method: IntegrationMethod::Sampled,
                ..Default::default()
            };
            let mut r = RayIntegral::default();
            // 2.35 units cut into three uneven segments.
            r.integrate_segment(0.2, 1.0, 0.9, 1.0, &tf, &s);
            r.integrate_segment(0.9, 1.0, 0.95, 1.0, &tf, &s);
            r.integrate_segment(0.95, 1.0, 2.55, 1.0, &tf, &s);
            let kappa = -(1.0f64 - a).ln();
            let expected = 1.0 - (-kappa * 2.35).exp();
            // Only f64 rounding separates the product of per-piece
            // transmittances from the closed form.
            assert_relative_eq!(r.opacity(), expected, max_relative = 1e-12);
            assert_relative_eq!(r.color[1], 0.5 * expected, max_relative = 1e-12);
        }
    }

    #[test]
    fn literal_mode_takes_point_samples_on_the_global_grid() {
        let tf = TransferFunction::constant([1.0; 3], 0.1);
        let s = IntegrationSettings {
            sample_distance: 0.25,
            method: IntegrationMethod::Sampled,
            opacity_correction: false,
            ..Default::default()
        };
        let mut r = RayIntegral::default();
        r.integrate_segment(0.1, 0.0, 1.1, 0.0, &tf, &s); // samples at 0.25, 0.5, 0.75, 1.0
        assert_eq!(r.samples, 4);
        assert_relative_eq!(r.transparency, 0.9f64.powi(4), max_relative = 1e-12);
    }
}
