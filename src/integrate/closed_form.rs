//! Segment integration without sampling (the default; `--integration
//! closed-form`): the exact integral of the opacity-corrected model along a
//! segment whose data value is linear between its two face values (§3.4's
//! model as Δs → 0).
//!
//! With opacity a(v) per unit length ℓ the extinction is κ = −ln(1 − a)/ℓ,
//! and a segment adds
//!
//! ```text
//! I += T_acc · ∫ κ(t) c(t) e^{−τ(t)} dt,   T_acc ·= e^{−τ(end)},   τ(t) = ∫ κ
//! ```
//!
//! (the paper's I += α·Cα·C, α −= α·Cα with Cα → κ dt). How:
//!
//! 1. The segment is split where the value crosses a control point of the
//!    transfer function; on each piece colour c and opacity a are linear in
//!    t. Pieces (and whole segments) of zero opacity are skipped: they
//!    neither emit nor absorb.
//! 2. On a piece u = 1 − a is linear, so τ is in closed form through
//!    ∫ ln u = [u ln u − u] / u′ (a divided difference that stays accurate
//!    when u is nearly constant).
//! 3. Integration by parts turns the emission into
//!    `c(p) − e^{−τ(q)} c(q) + c′ ∫ e^{−τ}`: only the smooth, bounded,
//!    monotone J = ∫ e^{−τ} dt is left, and only where the colour varies.
//!    [`EmissionRule::Gauss`] (the renderer's) takes J by the trapezoid
//!    rule with one endpoint-derivative correction, or with two
//!    (Euler–Maclaurin), when its a-priori bound is below
//!    [`TRAPEZOID_TOLERANCE`] (short and smooth pieces: no evaluation
//!    beyond the ends), else by 4-point Gauss–Legendre on sub-pieces cut so that
//!    on each the optical depth and the relative change of u are at most
//!    [`GAUSS_SUBPIECE_RHO`];
//!    [`EmissionRule::Adaptive`] (the exact reference's) by adaptive Simpson
//!    to a stated tolerance.
//!
//! **Error bound of the Gauss rule.** On a sub-piece of length h the rule's
//! error is h⁹(4!)⁴/(9·(8!)³)·J⁽⁸⁾(ξ) = 2.9e-10 · h · max|d⁸e^{−g}/dx⁸| with
//! x = s/h and g(x) = τ(hx); with g′ and the relative change of u at most
//! 1/2 the derivative stays below about 40, so the error on J is below
//! 1.2e-8·h, and on the colour below 1.2e-8 · |Δc| per sub-piece, |Δc| ≤ 1
//! the colour change across it. `gauss_rule_meets_its_bound` measures it
//! against the adaptive rule over random pieces (found below 1e-9).

use super::RayIntegral;
use crate::scene::TransferFunction;
use smallvec::SmallVec;

mod euler_maclaurin;

/// How J = ∫ e^{−τ} is taken on a piece (see module docs, step 3).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum EmissionRule {
    /// 4-point Gauss–Legendre on sub-pieces (fixed cost, stated bound).
    Gauss,
    /// Adaptive Simpson with Richardson correction to an absolute
    /// tolerance on the piece's colour contribution.
    Adaptive { tolerance: f64 },
}

/// The most optical depth and relative change of u = 1 − a on one
/// sub-piece of the Gauss rule.
pub const GAUSS_SUBPIECE_RHO: f64 = 0.5;

/// The most colour error per piece the corrected trapezoid rule may make
/// (its a-priori bound, see the `euler_maclaurin` module);
/// below the Gauss rule's own bound, so the stated bound is unchanged.
pub const TRAPEZOID_TOLERANCE: f64 = 1e-9;

/// At most this many sub-pieces per piece (reached only where u nearly
/// vanishes, i.e. opacity per unit length → 1, where e^{−τ} drops to 0 and
/// J no longer depends on the rule).
const MAX_SUBPIECES: usize = 64;

/// Recursion limit of the adaptive quadrature: 2⁻⁴⁰ of a piece is far below
/// f64 resolution of any distance.
const MAX_DEPTH: u32 = 40;

/// Gauss–Legendre nodes on [−1, 1] and weights, 4 points.
const GAUSS_NODES: [f64; 4] = [
    -0.861_136_311_594_052_6,
    -0.339_981_043_584_856_3,
    0.339_981_043_584_856_3,
    0.861_136_311_594_052_6,
];
const GAUSS_WEIGHTS: [f64; 4] = [
    0.347_854_845_137_453_9,
    0.652_145_154_862_546_1,
    0.652_145_154_862_546_1,
    0.347_854_845_137_453_9,
];

/// Divided difference (F(b) − F(a)) / (b − a) of F(u) = u ln u − u on [0, 1]:
/// the mean of ln u over a linear u from a to b.
pub fn mean_log(a: f64, b: f64) -> f64 {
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
    /// ln u0, once per piece (each depth evaluation then takes one ln_1p).
    ln_u0: f64,
}

impl Piece {
    /// Optical depth from the piece's start to distance s into it.
    fn depth(&self, s: f64) -> f64 {
        if s <= 0.0 {
            return 0.0;
        }
        let us = (self.u0 + (self.u1 - self.u0) * (s / self.length)).clamp(0.0, 1.0);
        let m = if self.u0 > 0.0 && us > 0.0 && us != self.u0 {
            // mean_log(u0, us) = ln u0 + ln(1 + r)·(1 + 1/r) − 1, r = (us − u0)/u0.
            let r = (us - self.u0) / self.u0;
            let l = r.ln_1p();
            self.ln_u0 + l + l / r - 1.0
        } else {
            mean_log(self.u0, us)
        };
        if m == f64::NEG_INFINITY {
            f64::INFINITY
        } else {
            -s * m / self.unit_length
        }
    }

    fn transmittance(&self, s: f64) -> f64 {
        (-self.depth(s)).exp()
    }

    /// J = ∫₀^length e^{−τ(s)} ds by the 4-point Gauss rule on sub-pieces.
    fn transmittance_integral_gauss(&self, total_depth: f64) -> f64 {
        let u_min = self.u0.min(self.u1);
        let relative_change = if u_min > 0.0 {
            (self.u1 - self.u0).abs() / u_min
        } else {
            f64::INFINITY
        };
        let rho = total_depth.max(relative_change);
        let n = if rho.is_finite() {
            ((rho / GAUSS_SUBPIECE_RHO).ceil() as usize).clamp(1, MAX_SUBPIECES)
        } else {
            MAX_SUBPIECES
        };
        let h = self.length / n as f64;
        let mut sum = 0.0;
        for k in 0..n {
            let mid = (k as f64 + 0.5) * h;
            let part: f64 = GAUSS_NODES
                .iter()
                .zip(GAUSS_WEIGHTS)
                .map(|(&x, w)| w * self.transmittance(mid + 0.5 * h * x))
                .sum();
            sum += 0.5 * h * part;
        }
        sum
    }

    /// J by adaptive Simpson to absolute `tol`.
    fn transmittance_integral_adaptive(&self, tol: f64) -> f64 {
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

    /// Composites the piece into `ray` (see module docs, step 3).
    fn composite(&self, ray: &mut RayIntegral, rule: EmissionRule) {
        if self.u0 == 1.0 && self.u1 == 1.0 {
            return; // fully transparent: nothing emitted, nothing absorbed
        }
        let total_depth = self.depth(self.length);
        let t_end = (-total_depth).exp();
        let slope = [0, 1, 2].map(|k| (self.c1[k] - self.c0[k]) / self.length);
        let steepest = slope.iter().fold(0.0f64, |m, s| m.max(s.abs()));
        let j = if steepest == 0.0 {
            0.0
        } else {
            match rule {
                EmissionRule::Gauss => self
                    .transmittance_integral_corrected_trapezoid(t_end, steepest)
                    .unwrap_or_else(|| self.transmittance_integral_gauss(total_depth)),
                EmissionRule::Adaptive { tolerance } => {
                    self.transmittance_integral_adaptive(tolerance / steepest)
                }
            }
        };
        for (k, colour) in ray.color.iter_mut().enumerate() {
            let emitted = self.c0[k] - t_end * self.c1[k] + slope[k] * j;
            *colour += ray.transparency * emitted;
        }
        ray.transparency *= t_end;
        ray.samples += 1;
    }
}

/// Whether the opacity is zero over the whole value range [lo, hi]: the
/// table is piecewise linear, so its largest value there is at an end or
/// at a control point inside.
fn transparent_over(tf: &TransferFunction, lo: f64, hi: f64) -> bool {
    let points = &tf.opacity_points;
    let first = points.partition_point(|p| p.0 <= lo);
    let last = points.partition_point(|p| p.0 < hi);
    tf.opacity(lo) <= 0.0
        && tf.opacity(hi) <= 0.0
        && points[first..last.max(first)].iter().all(|p| p.1 <= 0.0)
}

/// The control points of both tables strictly inside (lo, hi), ascending,
/// each once, handed to `f` (no allocation).
fn for_each_control_point(tf: &TransferFunction, lo: f64, hi: f64, mut f: impl FnMut(f64)) {
    let rgb = &tf.rgb_points;
    let opa = &tf.opacity_points;
    let (mut i, rgb_end) = (
        rgb.partition_point(|p| p.0 <= lo),
        rgb.partition_point(|p| p.0 < hi),
    );
    let (mut j, opa_end) = (
        opa.partition_point(|p| p.0 <= lo),
        opa.partition_point(|p| p.0 < hi),
    );
    let mut last = f64::NAN;
    while i < rgb_end || j < opa_end {
        let x = if j >= opa_end || (i < rgb_end && rgb[i].0 <= opa[j].0) {
            i += 1;
            rgb[i - 1].0
        } else {
            j += 1;
            opa[j - 1].0
        };
        if x != last {
            f(x);
            last = x;
        }
    }
}

/// Integrates the segment from `t0` (value `v0`) to `t1` (value `v1`) into
/// `ray`, exactly up to the emission `rule`'s error (see module docs).
pub fn integrate_segment(
    ray: &mut RayIntegral,
    t0: f64,
    v0: f64,
    t1: f64,
    v1: f64,
    tf: &TransferFunction,
    rule: EmissionRule,
) {
    if t1 <= t0 {
        return;
    }
    let (lo, hi) = (v0.min(v1), v0.max(v1));
    if transparent_over(tf, lo, hi) {
        return;
    }
    let value_at = |t: f64| v0 + (v1 - v0) * ((t - t0) / (t1 - t0));
    let mut piece = |p: f64, q: f64| {
        // The table is linear inside the piece; its end values are
        // extrapolated from the quarter points so that a step in the
        // table exactly at a cut cannot leak into the wrong piece.
        let (x1, x2) = (value_at(p + 0.25 * (q - p)), value_at(p + 0.75 * (q - p)));
        let ([a1, a2], [k1, k2]) = tf.lookup_pair(x1, x2);
        let ends = |f1: f64, f2: f64| ((1.5 * f1 - 0.5 * f2), (1.5 * f2 - 0.5 * f1));
        let (a_start, a_end) = ends(a1, a2);
        let (u0, u1) = (
            (1.0 - a_start).clamp(0.0, 1.0),
            (1.0 - a_end).clamp(0.0, 1.0),
        );
        if u0 == 1.0 && u1 == 1.0 {
            return;
        }
        let mut c0 = [0.0; 3];
        let mut c1 = [0.0; 3];
        for k in 0..3 {
            (c0[k], c1[k]) = ends(k1[k], k2[k]);
        }
        Piece {
            length: q - p,
            u0,
            u1,
            c0,
            c1,
            unit_length: tf.unit_length,
            ln_u0: u0.ln(),
        }
        .composite(ray, rule);
    };
    // Step 1: cut where v crosses a control point; cuts in t order.
    let mut p = t0;
    let to_t = |x: f64| t0 + (x - v0) / (v1 - v0) * (t1 - t0);
    if v1 >= v0 {
        for_each_control_point(tf, lo, hi, |x| {
            let q = to_t(x).clamp(p, t1);
            if q > p {
                piece(p, q);
                p = q;
            }
        });
    } else {
        // Falling values meet the control points in descending order.
        let mut cuts: SmallVec<[f64; 16]> = SmallVec::new();
        for_each_control_point(tf, lo, hi, |x| cuts.push(x));
        for &x in cuts.iter().rev() {
            let q = to_t(x).clamp(p, t1);
            if q > p {
                piece(p, q);
                p = q;
            }
        }
    }
    if t1 > p {
        piece(p, t1);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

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

    /// Constant medium: exactly 1 − (1 − a)^L whatever the rule (no
    /// colour slope, so J is not even needed).
    #[test]
    fn constant_medium_is_closed_form() {
        let tf = TransferFunction::constant([1.0, 0.5, 0.25], 0.3);
        for rule in [
            EmissionRule::Gauss,
            EmissionRule::Adaptive { tolerance: 1e-9 },
        ] {
            let mut r = RayIntegral::default();
            integrate_segment(&mut r, 0.2, 1.0, 2.55, 1.0, &tf, rule);
            let expected = 1.0 - 0.7f64.powf(2.35);
            assert!((r.opacity() - expected).abs() < 1e-14);
            assert!((r.color[2] - 0.25 * expected).abs() < 1e-14);
        }
    }

    /// The Gauss rule against the adaptive one (tolerance 1e-12) on
    /// segments of a varying colour and opacity map, values rising and
    /// falling, lengths 1e-4–20 and opacities per unit length up to 0.99:
    /// the colour and opacity differences stay below the stated 1.2e-8 per
    /// sub-piece (here bounded by 1.2e-8 · 64 pieces = 7.7e-7 per segment;
    /// the measured maximum is printed and is far lower).
    #[test]
    fn gauss_rule_meets_its_bound() {
        let mut worst: f64 = 0.0;
        let mut short_worst: f64 = 0.0;
        let mut seed = 0x9E37_79B9_7F4A_7C15u64;
        let mut next = || {
            seed ^= seed << 13;
            seed ^= seed >> 7;
            seed ^= seed << 17;
            (seed >> 11) as f64 / (1u64 << 53) as f64
        };
        for case in 0..400 {
            let max_opacity = [0.05, 0.4, 0.9, 0.99][case % 4];
            let tf = TransferFunction::default_for_range(0.0, 4.0, 1.0, max_opacity);
            let length = 1e-4 * 2e5f64.powf(next());
            let (v0, v1) = (4.0 * next(), 4.0 * next());
            let t0 = 10.0 * next();
            let mut gauss = RayIntegral::default();
            integrate_segment(
                &mut gauss,
                t0,
                v0,
                t0 + length,
                v1,
                &tf,
                EmissionRule::Gauss,
            );
            let mut exact = RayIntegral::default();
            integrate_segment(
                &mut exact,
                t0,
                v0,
                t0 + length,
                v1,
                &tf,
                EmissionRule::Adaptive { tolerance: 1e-12 },
            );
            let e = (0..3)
                .map(|k| (gauss.color[k] - exact.color[k]).abs())
                .fold((gauss.opacity() - exact.opacity()).abs(), f64::max);
            worst = worst.max(e);
            if length < 0.05 {
                short_worst = short_worst.max(e);
            }
        }
        eprintln!(
            "fixed rules, largest difference from the adaptive rule: {worst:.2e} \
             (segments under 0.05: {short_worst:.2e})"
        );
        assert!(worst < 7.7e-7, "{worst:e}");
        // Short segments take the corrected trapezoid rule (bound 1e-9 per
        // piece, at most 3 pieces here: the map has 3 colour points) or the
        // Gauss rule: 3e-9 plus the adaptive rule's own 1e-12 and rounding.
        assert!(short_worst < 3.1e-9, "{short_worst:e}");
    }

    /// Zero-opacity ranges are skipped, whole or in part: a segment whose
    /// values all map to opacity 0 leaves the ray untouched, and one that
    /// only partly does equals the integral over its opaque part alone.
    #[test]
    fn transparent_ranges_are_skipped() {
        let tf = TransferFunction {
            rgb_points: vec![(0.0, [1.0, 0.0, 0.0]), (10.0, [0.0, 0.0, 1.0])],
            opacity_points: vec![(0.0, 0.0), (5.0, 0.0), (10.0, 0.5)],
            unit_length: 1.0,
        };
        let mut r = RayIntegral::default();
        integrate_segment(&mut r, 0.0, 1.0, 3.0, 4.0, &tf, EmissionRule::Gauss);
        assert_eq!(r, RayIntegral::default());
        // v = t on [0, 10]: the part t < 5 is transparent.
        let mut whole = RayIntegral::default();
        integrate_segment(&mut whole, 0.0, 0.0, 10.0, 10.0, &tf, EmissionRule::Gauss);
        let mut tail = RayIntegral::default();
        integrate_segment(&mut tail, 5.0, 5.0, 10.0, 10.0, &tf, EmissionRule::Gauss);
        for k in 0..3 {
            assert!((whole.color[k] - tail.color[k]).abs() < 1e-12);
        }
        assert!((whole.transparency - tail.transparency).abs() < 1e-12);
        assert!(whole.opacity() > 0.5);
    }
}
