//! The exact integral of one segment, without sampling error: the truth for
//! the sampling error of §3.4.
//!
//! The model is the limit of the opacity-corrected sampling as Δs → 0. With
//! opacity a(v) per unit length ℓ, the extinction is κ = −ln(1 − a)/ℓ, and a
//! segment with data linear between its face values adds
//!
//! ```text
//! I += T_acc · ∫ κ(t) c(t) e^{−τ(t)} dt,   T_acc ·= e^{−τ(end)},   τ(t) = ∫ κ
//! ```
//!
//! (the paper's I += α·Cα·C, α −= α·Cα with Cα → κ dt). How it is computed:
//!
//! 1. The segment is split where the data value crosses a transfer-function
//!    breakpoint; on each piece colour c and opacity a are linear in t.
//! 2. On a piece, u = 1 − a is linear, so τ has a closed form through
//!    ∫ ln u = [u ln u − u] / u′ (evaluated as a divided difference that
//!    stays accurate when u is nearly constant).
//! 3. Integration by parts turns the emission into
//!    `c(p) − e^{−τ(q)} c(q) + c′ ∫ e^{−τ}`: only the smooth, bounded
//!    ∫ e^{−τ} dt is left, and only where the colour varies. It is computed
//!    by adaptive Simpson quadrature with Richardson correction to an
//!    absolute tolerance of `PIECE_TOLERANCE` on the piece's contribution.
//!
//! So every piece is exact up to `PIECE_TOLERANCE` (1e-9) plus f64 rounding;
//! a pixel of n pieces is within n · 1e-9 of the model's integral (below 1e-6
//! for rays of up to 1000 pieces). Opacity without correction (the paper's
//! literal mode) has no Δs → 0 limit; this integral is always the corrected
//! model's.

use crate::integrate::RayIntegral;
use crate::scene::TransferFunction;

/// Absolute error allowed on one piece's colour contribution (see module docs).
pub const PIECE_TOLERANCE: f64 = 1e-9;

/// Recursion limit of the adaptive quadrature: 2⁻⁴⁰ of a piece is far below
/// f64 resolution of any distance.
const MAX_DEPTH: u32 = 40;

/// Divided difference (F(b) − F(a)) / (b − a) of F(u) = u ln u − u on [0, 1]:
/// the mean of ln u over a linear u from a to b.
fn mean_log(a: f64, b: f64) -> f64 {
    if a == b {
        return if a > 0.0 { a.ln() } else { f64::NEG_INFINITY };
    }
    if a == 0.0 {
        return b.ln() - 1.0;
    }
    if b == 0.0 {
        return a.ln() - 1.0;
    }
    // (b ln b − a ln a)/(b − a) − 1 = ln b + ln(1 + r)/r − 1 with r = (b − a)/a.
    let r = (b - a) / a;
    b.ln() + r.ln_1p() / r - 1.0
}

/// One piece of a segment on which colour and opacity are linear in t.
struct Piece {
    length: f64,
    /// 1 − opacity per unit length at both ends.
    u0: f64,
    u1: f64,
    c0: [f64; 3],
    c1: [f64; 3],
    unit_length: f64,
}

impl Piece {
    /// Optical depth from the piece's start to distance s into it.
    fn depth(&self, s: f64) -> f64 {
        if s <= 0.0 {
            return 0.0;
        }
        let us = self.u0 + (self.u1 - self.u0) * (s / self.length);
        let m = mean_log(self.u0, us.clamp(0.0, 1.0));
        if m == f64::NEG_INFINITY {
            f64::INFINITY
        } else {
            -s * m / self.unit_length
        }
    }

    fn transmittance(&self, s: f64) -> f64 {
        (-self.depth(s)).exp()
    }

    /// ∫₀^length e^{−τ(s)} ds by adaptive Simpson to absolute `tol`.
    fn transmittance_integral(&self, tol: f64) -> f64 {
        let (a, b) = (0.0, self.length);
        let (fa, fb) = (1.0, self.transmittance(b));
        let m = 0.5 * (a + b);
        let fm = self.transmittance(m);
        let whole = (b - a) / 6.0 * (fa + 4.0 * fm + fb);
        self.simpson(a, b, fa, fm, fb, whole, tol, MAX_DEPTH)
    }

    #[allow(clippy::too_many_arguments)]
    fn simpson(
        &self,
        a: f64,
        b: f64,
        fa: f64,
        fm: f64,
        fb: f64,
        whole: f64,
        tol: f64,
        depth: u32,
    ) -> f64 {
        let m = 0.5 * (a + b);
        let (lm, rm) = (0.5 * (a + m), 0.5 * (m + b));
        let (flm, frm) = (self.transmittance(lm), self.transmittance(rm));
        let left = (m - a) / 6.0 * (fa + 4.0 * flm + fm);
        let right = (b - m) / 6.0 * (fm + 4.0 * frm + fb);
        let delta = left + right - whole;
        if depth == 0 || delta.abs() <= 15.0 * tol {
            // Richardson: the error of the halved rule is ≈ delta / 15.
            return left + right + delta / 15.0;
        }
        self.simpson(a, m, fa, flm, fm, left, 0.5 * tol, depth - 1)
            + self.simpson(m, b, fm, frm, fb, right, 0.5 * tol, depth - 1)
    }

    /// Composites the piece into `ray` exactly (see module docs, step 3).
    fn composite(&self, ray: &mut RayIntegral) {
        if self.u0 == 1.0 && self.u1 == 1.0 {
            return; // fully transparent: nothing emitted, nothing absorbed
        }
        let t_end = self.transmittance(self.length);
        let slope = [0, 1, 2].map(|k| (self.c1[k] - self.c0[k]) / self.length);
        let steepest = slope.iter().fold(0.0f64, |m, s| m.max(s.abs()));
        let j = if steepest > 0.0 {
            self.transmittance_integral(PIECE_TOLERANCE / steepest)
        } else {
            0.0
        };
        for (k, colour) in ray.color.iter_mut().enumerate() {
            let emitted = self.c0[k] - t_end * self.c1[k] + slope[k] * j;
            *colour += ray.transparency * emitted;
        }
        ray.transparency *= t_end;
        ray.samples += 1;
    }
}

/// Integrates the segment from `t0` (value `v0`) to `t1` (value `v1`)
/// exactly (to `PIECE_TOLERANCE` per piece) into `ray`.
pub fn integrate_segment(
    ray: &mut RayIntegral,
    t0: f64,
    v0: f64,
    t1: f64,
    v1: f64,
    tf: &TransferFunction,
) {
    if t1 <= t0 {
        return;
    }
    // Step 1: break the segment where v crosses a breakpoint of the table.
    let (lo, hi) = (v0.min(v1), v0.max(v1));
    let mut cuts: Vec<f64> = tf
        .rgb_points
        .iter()
        .map(|p| p.0)
        .chain(tf.opacity_points.iter().map(|p| p.0))
        .filter(|&x| x > lo && x < hi)
        .map(|x| t0 + (x - v0) / (v1 - v0) * (t1 - t0))
        .collect();
    cuts.sort_by(f64::total_cmp);
    cuts.dedup();
    let value_at = |t: f64| v0 + (v1 - v0) * ((t - t0) / (t1 - t0));
    let mut p = t0;
    for q in cuts.into_iter().chain(std::iter::once(t1)) {
        if q > p {
            // The table is linear inside the piece; its end values are
            // extrapolated from the quarter points so that a step in the
            // table exactly at a cut cannot leak into the wrong piece.
            let (x1, x2) = (value_at(p + 0.25 * (q - p)), value_at(p + 0.75 * (q - p)));
            let (a1, a2) = (tf.opacity(x1), tf.opacity(x2));
            let (k1, k2) = (tf.color(x1), tf.color(x2));
            let ends = |f1: f64, f2: f64| ((1.5 * f1 - 0.5 * f2), (1.5 * f2 - 0.5 * f1));
            let (a0, a1e) = ends(a1, a2);
            let mut c0 = [0.0; 3];
            let mut c1 = [0.0; 3];
            for k in 0..3 {
                let (s, e) = ends(k1[k], k2[k]);
                c0[k] = s;
                c1[k] = e;
            }
            let piece = Piece {
                length: q - p,
                u0: (1.0 - a0).clamp(0.0, 1.0),
                u1: (1.0 - a1e).clamp(0.0, 1.0),
                c0,
                c1,
                unit_length: tf.unit_length,
            };
            piece.composite(ray);
            p = q;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::integrate::IntegrationSettings;

    #[test]
    fn mean_log_is_the_mean_of_ln() {
        // ∫₀¹ ln(a + (b − a)s) ds by a fine midpoint rule, 1e-8 accurate
        // (second-order rule, 10⁵ steps, |ln''| ≤ 1/a² ≤ 100).
        for (a, b) in [(0.3, 0.9), (0.9, 0.3), (0.5, 0.5 + 1e-12), (0.1, 1.0)] {
            let n = 100_000;
            let mid: f64 = (0..n)
                .map(|i| (a + (b - a) * (i as f64 + 0.5) / n as f64).ln())
                .sum::<f64>()
                / n as f64;
            assert!(
                (mean_log(a, b) - mid).abs() < 1e-8,
                "{a} {b}: {} vs {mid}",
                mean_log(a, b)
            );
        }
        assert_eq!(mean_log(0.0, 1.0), -1.0);
    }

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
