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
/// (its a-priori bound, see `transmittance_integral_corrected_trapezoid`);
/// below the Gauss rule's own bound, so the stated bound is unchanged.
pub const TRAPEZOID_TOLERANCE: f64 = 1e-9;

/// The Euler–Maclaurin corrections the endpoint rule may take (the first
/// is the corrected trapezoid rule), and B₂ₖ/(2k)! for k = 1..=4: the k-th
/// correction's factor and, for k = p + 1, the error factor of p
/// corrections (with L^(2p+3) and max |T^(2p+2)|).
const EM_CORRECTIONS: usize = 3;
const EM_COEFFICIENTS: [f64; 4] = [1.0 / 12.0, -1.0 / 720.0, 1.0 / 30240.0, -1.0 / 1209600.0];
/// The derivatives of T needed: up to T^(2·EM_CORRECTIONS + 2).
const EM_ORDER: usize = 2 * EM_CORRECTIONS + 3;

/// T⁽ⁿ⁾ for n < EM_ORDER from T = `t` and T′ = g·T with g⁽ᵏ⁾ = `g[k]`:
/// T⁽ⁿ⁺¹⁾ = Σₖ C(n, k) g⁽ᵏ⁾ T⁽ⁿ⁻ᵏ⁾ (Leibniz). With |g⁽ᵏ⁾| bounds and t = 1
/// it gives bounds on |T⁽ⁿ⁾| (every term taken positive).
fn leibniz(t: f64, g: &[f64; EM_ORDER]) -> [f64; EM_ORDER] {
    let mut d = [0.0f64; EM_ORDER];
    d[0] = t;
    for n in 0..EM_ORDER - 1 {
        let mut binomial = 1.0;
        let mut sum = 0.0;
        for k in 0..=n {
            sum += binomial * g[k] * d[n - k];
            binomial = binomial * (n - k) as f64 / (k + 1) as f64;
        }
        d[n + 1] = sum;
    }
    d
}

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

    /// J by the trapezoid rule with its endpoint-derivative corrections
    /// (Euler–Maclaurin), which need no evaluation beyond the piece's ends
    /// (ln u and T there are known) — when an error bound allows, else
    /// `None`. First with one correction,
    /// L/2·(T(0) + T(L)) + L²/12·(T′(0) − T′(L)) with T′ = −κT, whose error
    /// is L⁵/720 · T⁗(ξ); where that is not small enough, with the next one
    /// or two too, − B₂ₖ/(2k)!·L²ᵏ·(T⁽²ᵏ⁻¹⁾(L) − T⁽²ᵏ⁻¹⁾(0)) (k = 2: + L⁴/720·
    /// (T‴(L) − T‴(0)); k = 3: − L⁶/30240·(…)), whose error with p
    /// corrections is |B₂ₚ₊₂|/(2p+2)!·L^(2p+3)·T^(2p+2)(ξ) (L⁷/30240 · T⁽⁶⁾,
    /// L⁹/1209600 · T⁽⁸⁾). With T = e^{−τ}, τ′ = κ, T⁽ⁿ⁾ = T·Yₙ(−κ,
    /// −κ′, …) (the complete Bell polynomial), so |T⁽ⁿ⁾| ≤ Yₙ(m₁, …, mₙ)
    /// with m₁ = −ln(u_min)/ℓ ≥ κ and mⱼ = (j−2)!·|u′|ʲ⁻¹/(u_minʲ⁻¹ ℓ) ≥
    /// |κ⁽ʲ⁻¹⁾| for κ = −ln(u)/ℓ with u linear. The piece's colour error
    /// |c′|·|ΔJ| is then at most max|Δc| times the rule's bound over L; the
    /// rule is taken only when that is below [`TRAPEZOID_TOLERANCE`]. (The
    /// further corrections replace most pieces' 4·n Gauss evaluations, each
    /// an ln_1p and an exp, by a few dozen products.)
    fn transmittance_integral_corrected_trapezoid(&self, t_end: f64, steepest: f64) -> Option<f64> {
        let u_min = self.u0.min(self.u1);
        if u_min <= 0.0 {
            return None;
        }
        let l = self.length;
        let du = (self.u1 - self.u0).abs() / l;
        let ell = self.unit_length;
        // ln u_min is ln u0 or ln u1, each taken once per piece (the same
        // bits as a second call: ln is a function).
        let ln_u1 = (u_min.to_bits() != self.u0.to_bits()).then(|| self.u1.ln());
        let ln_u_min = ln_u1.unwrap_or(self.ln_u0);
        let m1 = -ln_u_min / ell;
        let r = du / u_min;
        let (m2, m3, m4) = (r / ell, r * r / ell, 2.0 * r * r * r / ell);
        let bound = m1.powi(4) + 6.0 * m1 * m1 * m2 + 4.0 * m1 * m3 + 3.0 * m2 * m2 + m4;
        let kappa0 = -self.ln_u0 / ell;
        if steepest * l.powi(5) * bound / 720.0 <= TRAPEZOID_TOLERANCE {
            let kappa1 = -ln_u1.unwrap_or_else(|| self.u1.ln()) / ell;
            return Some(0.5 * l * (1.0 + t_end) + l * l / 12.0 * (-kappa0 + kappa1 * t_end));
        }
        // More corrections: the bounds Bₙ ≥ |T⁽ⁿ⁾| by the recurrence of
        // T′ = −κT (Leibniz), with |κ| ≤ m₁ and |κ⁽ᵏ⁾| ≤ (k−1)!·rᵏ/ℓ.
        let mut kappa_bound = [0.0f64; EM_ORDER];
        kappa_bound[0] = m1;
        let mut factorial = 1.0;
        for k in 1..EM_ORDER {
            kappa_bound[k] = factorial * r.powi(k as i32) / ell;
            factorial *= k as f64;
        }
        let bounds = leibniz(1.0, &kappa_bound);
        let corrections = (2..=EM_CORRECTIONS).find(|&p| {
            steepest * l.powi(2 * p as i32 + 3) * bounds[2 * p + 2] * EM_COEFFICIENTS[p].abs()
                <= TRAPEZOID_TOLERANCE
        })?;
        let ln_u1 = ln_u1.unwrap_or_else(|| self.u1.ln());
        // At each end: −κ⁽ᵏ⁾ = ln u/ℓ for k = 0, (−1)^(k−1)(k−1)!·(u′/u)ᵏ/ℓ
        // after, and T⁽ⁿ⁾ from them.
        let slope = (self.u1 - self.u0) / l;
        let ends = |u: f64, ln_u: f64, t: f64| {
            let q = slope / u;
            let mut g = [0.0f64; EM_ORDER];
            g[0] = ln_u / ell;
            let mut factorial = 1.0;
            for (k, gk) in g.iter_mut().enumerate().skip(1) {
                let sign = if k % 2 == 1 { 1.0 } else { -1.0 };
                *gk = sign * factorial * q.powi(k as i32) / ell;
                factorial *= k as f64;
            }
            leibniz(t, &g)
        };
        let (d0, d1) = (ends(self.u0, self.ln_u0, 1.0), ends(self.u1, ln_u1, t_end));
        let mut j = 0.5 * l * (1.0 + t_end);
        for k in 1..=corrections {
            j -= EM_COEFFICIENTS[k - 1] * l.powi(2 * k as i32) * (d1[2 * k - 1] - d0[2 * k - 1]);
        }
        Some(j)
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

    /// Where the endpoint rules take a piece, J is within their bound of
    /// the adaptive rule's (tolerance 1e-13): 4,000 random pieces of
    /// lengths 1e-3–3, opacities per unit length up to 0.99 over unit
    /// lengths 1e-4–1, colour changes up to 1; |Δc|·|ΔJ|/L must stay below
    /// TRAPEZOID_TOLERANCE (plus 1e-12 for the reference's own error and
    /// rounding), and the two-correction rule must take some pieces the
    /// one-correction rule leaves to Gauss.
    #[test]
    fn endpoint_rules_meet_their_bound() {
        let mut seed = 0x1234_5678_9ABC_DEF1u64;
        let mut next = || {
            seed ^= seed << 13;
            seed ^= seed >> 7;
            seed ^= seed << 17;
            (seed >> 11) as f64 / (1u64 << 53) as f64
        };
        let (mut second_rule, mut worst) = (0, 0.0f64);
        for _ in 0..4000 {
            let unit_length = 1e-4 * 1e4f64.powf(next());
            let length = 1e-3 * 3e3f64.powf(next());
            let (a0, a1) = (0.99 * next() * next(), 0.99 * next() * next());
            let (u0, u1) = (1.0 - a0, 1.0 - a1);
            let c0 = [next(), next(), next()];
            let c1 = [next(), next(), next()];
            let piece = Piece {
                length,
                u0,
                u1,
                c0,
                c1,
                unit_length,
                ln_u0: u0.ln(),
            };
            let t_end = (-piece.depth(length)).exp();
            let steepest = (0..3).fold(0.0f64, |m, k| m.max((c1[k] - c0[k]).abs() / length));
            let Some(j) = piece.transmittance_integral_corrected_trapezoid(t_end, steepest) else {
                continue;
            };
            let du = (u1 - u0).abs() / length;
            let r = du / u0.min(u1);
            let m1 = -u0.min(u1).ln() / unit_length;
            let (m2, m3, m4) = (
                r / unit_length,
                r * r / unit_length,
                2.0 * r * r * r / unit_length,
            );
            let one = m1.powi(4) + 6.0 * m1 * m1 * m2 + 4.0 * m1 * m3 + 3.0 * m2 * m2 + m4;
            if steepest * length.powi(5) * one / 720.0 > TRAPEZOID_TOLERANCE {
                second_rule += 1;
            }
            let exact = piece.transmittance_integral_adaptive(1e-13);
            let e = steepest * (j - exact).abs();
            worst = worst.max(e);
            assert!(
                e < TRAPEZOID_TOLERANCE + 1e-12,
                "{e:e} at length {length}, u {u0} {u1}"
            );
        }
        eprintln!(
            "endpoint rules: worst colour error {worst:.2e}; second rule {second_rule} pieces"
        );
        assert!(second_rule > 100, "{second_rule}");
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
