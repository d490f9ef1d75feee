//! The endpoint rules for J = ∫ e^{−τ} on a piece (step 3 of the parent
//! module): the trapezoid rule with up to three Euler–Maclaurin
//! corrections, each from T = e^{−τ} and its derivatives at the piece's two
//! ends only, taken where an a-priori bound puts the colour error below
//! [`TRAPEZOID_TOLERANCE`]; elsewhere the parent's Gauss rule is used.

use super::{Piece, TRAPEZOID_TOLERANCE};

/// The Euler–Maclaurin corrections the endpoint rule may take (the first
/// is the corrected trapezoid rule), and B₂ₖ/(2k)! for k = 1..=4: the k-th
/// correction's factor and, for k = p + 1, the error factor of p
/// corrections (with L^(2p+3) and max |T^(2p+2)|).
const EM_CORRECTIONS: usize = 3;
const EM_COEFFICIENTS: [f64; 4] = [1.0 / 12.0, -1.0 / 720.0, 1.0 / 30240.0, -1.0 / 1209600.0];
/// The derivatives of T needed: up to T^(2·EM_CORRECTIONS + 2).
const EM_ORDER: usize = 2 * EM_CORRECTIONS + 3;

/// C(n, k) for n < EM_ORDER (exact in f64).
const BINOMIALS: [[f64; EM_ORDER]; EM_ORDER] = {
    let mut c = [[0.0; EM_ORDER]; EM_ORDER];
    let mut n = 0;
    while n < EM_ORDER {
        c[n][0] = 1.0;
        let mut k = 1;
        while k <= n {
            c[n][k] = c[n - 1][k - 1] + c[n - 1][k];
            k += 1;
        }
        n += 1;
    }
    c
};

/// T⁽ⁿ⁾ for n ≤ `order` (< EM_ORDER) from T = `t` and T′ = g·T with g⁽ᵏ⁾
/// = `g[k]`: T⁽ⁿ⁺¹⁾ = Σₖ C(n, k) g⁽ᵏ⁾ T⁽ⁿ⁻ᵏ⁾ (Leibniz). With |g⁽ᵏ⁾| bounds
/// and t = 1 it gives bounds on |T⁽ⁿ⁾| (every term taken positive).
fn leibniz(t: f64, g: &[f64; EM_ORDER], order: usize) -> [f64; EM_ORDER] {
    let mut d = [0.0f64; EM_ORDER];
    d[0] = t;
    for n in 0..order {
        let mut sum = 0.0;
        for k in 0..=n {
            sum += BINOMIALS[n][k] * g[k] * d[n - k];
        }
        d[n + 1] = sum;
    }
    d
}

impl Piece {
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
    pub(super) fn transmittance_integral_corrected_trapezoid(
        &self,
        t_end: f64,
        steepest: f64,
    ) -> Option<f64> {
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
        let (mut factorial, mut r_power) = (1.0, 1.0);
        for (k, bound) in kappa_bound.iter_mut().enumerate().skip(1) {
            r_power *= r;
            *bound = factorial * r_power / ell;
            factorial *= k as f64;
        }
        let bounds = leibniz(1.0, &kappa_bound, EM_ORDER - 1);
        let corrections = (2..=EM_CORRECTIONS).find(|&p| {
            steepest * l.powi(2 * p as i32 + 3) * bounds[2 * p + 2] * EM_COEFFICIENTS[p].abs()
                <= TRAPEZOID_TOLERANCE
        })?;
        let ln_u1 = ln_u1.unwrap_or_else(|| self.u1.ln());
        // At each end: −κ⁽ᵏ⁾ = ln u/ℓ for k = 0, (−1)^(k−1)(k−1)!·(u′/u)ᵏ/ℓ
        // after, and T⁽ⁿ⁾ from them.
        let slope = (self.u1 - self.u0) / l;
        // Only T′ … T⁽²ᵖ⁻¹⁾ are used, which need g … g⁽²ᵖ⁻²⁾.
        let order = 2 * corrections - 1;
        let ends = |u: f64, ln_u: f64, t: f64| {
            let q = slope / u;
            let mut g = [0.0f64; EM_ORDER];
            g[0] = ln_u / ell;
            let mut factorial = 1.0;
            for (k, gk) in g.iter_mut().enumerate().take(order).skip(1) {
                let sign = if k % 2 == 1 { 1.0 } else { -1.0 };
                *gk = sign * factorial * q.powi(k as i32) / ell;
                factorial *= k as f64;
            }
            leibniz(t, &g, order)
        };
        let (d0, d1) = (ends(self.u0, self.ln_u0, 1.0), ends(self.u1, ln_u1, t_end));
        let mut j = 0.5 * l * (1.0 + t_end);
        for k in 1..=corrections {
            j -= EM_COEFFICIENTS[k - 1] * l.powi(2 * k as i32) * (d1[2 * k - 1] - d0[2 * k - 1]);
        }
        Some(j)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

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
}
