//! The exact integral of one segment, without sampling error: the truth for
//! the sampling error of §3.4 and for the renderer's closed form.
//!
//! The model is the limit of the opacity-corrected sampling as Δs → 0; the
//! computation is `integrate::closed_form` (pieces of linear transfer
//! function, closed-form optical depth, emission by parts), with the one
//! integral left, ∫ e^{−τ} dt, taken by adaptive Simpson quadrature with
//! Richardson correction to an absolute tolerance of `PIECE_TOLERANCE` on
//! each piece's contribution, instead of the renderer's fixed Gauss rule.
//!
//! So every piece is exact up to `PIECE_TOLERANCE` (1e-9) plus f64 rounding;
//! a pixel of n pieces is within n · 1e-9 of the model's integral (below 1e-6
//! for rays of up to 1000 pieces). Opacity without correction (the paper's
//! literal mode) has no Δs → 0 limit; this integral is always the corrected
//! model's.

use crate::integrate::closed_form::{self, EmissionRule};
use crate::integrate::RayIntegral;
use crate::scene::TransferFunction;

/// Absolute error allowed on one piece's colour contribution (see module docs).
pub const PIECE_TOLERANCE: f64 = 1e-9;

/// Integrates the segment from `t0` (value `v0`) to `t1` (value `v1`)
/// exactly (to `PIECE_TOLERANCE` per piece) into `ray`: the renderer's
/// closed form (`integrate::closed_form`) with adaptive quadrature for the
/// emission instead of its fixed Gauss rule.
pub fn integrate_segment(
    ray: &mut RayIntegral,
    t0: f64,
    v0: f64,
    t1: f64,
    v1: f64,
    tf: &TransferFunction,
) {
    closed_form::integrate_segment(
        ray,
        t0,
        v0,
        t1,
        v1,
        tf,
        EmissionRule::Adaptive {
            tolerance: PIECE_TOLERANCE,
        },
    );
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::integrate::IntegrationSettings;

    /// Constant medium: exactly 1 − (1 − a)^L, like the corrected sampling.
    #[test]
    fn constant_medium_is_closed_form() {
        let tf = TransferFunction::constant([1.0, 0.5, 0.25], 0.3);
        let mut r = RayIntegral::default();
        integrate_segment(&mut r, 0.2, 1.0, 2.55, 1.0, &tf);
        let expected = 1.0 - 0.7f64.powf(2.35);
        assert!((r.opacity() - expected).abs() < 1e-14);
        assert!((r.color[2] - 0.25 * expected).abs() < 1e-14);
    }

    /// Varying colour and opacity: the corrected sampling converges to the
    /// exact integral as Δs → 0 (midpoint rule, error ∝ Δs²): with Δs = 1e-4
    /// on a unit-scale segment the difference is below 1e-6.
    #[test]
    fn sampling_converges_to_exact() {
        let tf = TransferFunction::default_for_range(0.0, 4.0, 1.0, 0.9);
        let mut exact = RayIntegral::default();
        integrate_segment(&mut exact, 0.3, 0.5, 2.0, 3.9, &tf);
        let mut errs = Vec::new();
        for ds in [1e-2, 1e-3, 1e-4] {
            let s = IntegrationSettings {
                sample_distance: ds,
                method: crate::integrate::IntegrationMethod::Sampled,
                termination_opacity: 1.0,
                ..Default::default()
            };
            let mut r = RayIntegral::default();
            r.integrate_segment(0.3, 0.5, 2.0, 3.9, &tf, &s);
            let e = (0..3)
                .map(|k| (r.color[k] - exact.color[k]).abs())
                .fold((r.opacity() - exact.opacity()).abs(), f64::max);
            errs.push(e);
        }
        assert!(errs[2] < 1e-6, "{errs:?}");
        // Second order: each 10× smaller step cuts the error ~100× (≥ 30×
        // allowed for the breakpoint crossing the sample grid).
        assert!(
            errs[1] < errs[0] / 30.0 && errs[2] < errs[1] / 30.0,
            "{errs:?}"
        );
    }
}
