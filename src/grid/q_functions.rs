//! Scalars from a PLOT3D solution, with VTK's function numbers and
//! definitions (`vtkMultiBlockPLOT3DReader::Compute*`): ratio of specific
//! heats γ = 1.4 (an OVERFLOW file's own free-stream gaminf, as VTK takes
//! it) and gas constant R = 1, VTK's defaults. Like VTK, a density of
//! exactly 0 is replaced by 1 before dividing. A function that needs γ is
//! refused when the file's γ is not a ratio of specific heats (> 1; VTK
//! computes with it anyway and returns nonsense, e.g. for gaminf = 0).
//!
//! | number | name                 | definition (v = (ρu, ρv, ρw)/ρ, p = (γ−1)(e − ½ρ|v|²)) |
//! |--------|----------------------|---------------------------------------------------------|
//! | 1–5    | Q1…Q5                | the raw components ρ, ρu, ρv, ρw, e (curvipeel's numbers: the Fortran index of PLOT3D's Q array; VTK has no scalar number for ρu, ρv, ρw) |
//! | 100    | density              | ρ                                                       |
//! | 110    | pressure             | p                                                       |
//! | 111    | pressure coefficient | (p − 1/γ) / (½ M∞²), M∞ = the header's fsmach            |
//! | 112    | Mach number          | √(|v|² / a²), a² = γ(γ−1)(e/ρ − ½|v|²)                  |
//! | 113    | sound speed          | √(γ p / ρ)                                              |
//! | 120    | temperature          | p / (ρ R)                                               |
//! | 130    | enthalpy             | γ (e/ρ − ½|v|²)                                         |
//! | 144    | kinetic energy       | ½|v|²                                                   |
//! | 153    | velocity magnitude   | |v|                                                     |
//! | 163    | stagnation energy    | e                                                       |
//! | 170    | entropy              | c_v ln((p/p∞) / (ρ/ρ∞)^γ), c_v = R/(γ−1), ρ∞ = 1, p∞ = 1/γ |
//!
//! Not offered: 140 (VTK labels it internal energy but returns the stagnation
//! energy e, the same as 163) and 184 swirl (needs the vorticity, a
//! derivative on the grid, not a pointwise function of Q).

use super::plot3d::solution::Plot3dSolution;
use crate::error::{Error, Result};

/// Ratio of specific heats (VTK's `Gamma` default).
pub const GAMMA: f64 = 1.4;
/// Gas constant (VTK's `R` default).
pub const GAS_CONSTANT: f64 = 1.0;

pub const DENSITY: u32 = 100;
pub const PRESSURE: u32 = 110;
pub const PRESSURE_COEFFICIENT: u32 = 111;
pub const MACH_NUMBER: u32 = 112;
pub const SOUND_SPEED: u32 = 113;
pub const TEMPERATURE: u32 = 120;
pub const ENTHALPY: u32 = 130;
pub const KINETIC_ENERGY: u32 = 144;
pub const VELOCITY_MAGNITUDE: u32 = 153;
pub const STAGNATION_ENERGY: u32 = 163;
pub const ENTROPY: u32 = 170;

/// Every function number [`evaluate`] accepts, with its name.
pub const FUNCTIONS: &[(u32, &str)] = &[
    (1, "Q1 density"),
    (2, "Q2 x momentum"),
    (3, "Q3 y momentum"),
    (4, "Q4 z momentum"),
    (5, "Q5 stagnation energy"),
    (DENSITY, "density"),
    (PRESSURE, "pressure"),
    (PRESSURE_COEFFICIENT, "pressure coefficient"),
    (MACH_NUMBER, "Mach number"),
    (SOUND_SPEED, "sound speed"),
    (TEMPERATURE, "temperature"),
    (ENTHALPY, "enthalpy"),
    (KINETIC_ENERGY, "kinetic energy"),
    (VELOCITY_MAGNITUDE, "velocity magnitude"),
    (STAGNATION_ENERGY, "stagnation energy"),
    (ENTROPY, "entropy"),
];

/// The name of a function number, if [`evaluate`] knows it.
pub fn name(function: u32) -> Option<&'static str> {
    FUNCTIONS.iter().find(|f| f.0 == function).map(|f| f.1)
}

/// The conserved variables of one node and what VTK derives from them.
struct State {
    rho: f64,
    m: [f64; 3],
    e: f64,
}

impl State {
    /// |v|², with VTK's guard against ρ = 0.
    fn v2(&self) -> f64 {
        let rr = 1.0 / self.rho;
        self.m.iter().map(|c| (c * rr) * (c * rr)).sum()
    }
    fn pressure(&self, gamma: f64) -> f64 {
        (gamma - 1.0) * (self.e - 0.5 * self.rho * self.v2())
    }
}

/// Evaluates function `function` at every node of `q`; returns the values
/// (as f32, the renderer's scalar type) and the function's name. An unknown
/// number, or a value that is not finite (e.g. the Mach number where
/// a² ≤ 0), is an error naming the Q file, the node and the value.
pub fn evaluate(function: u32, q: &Plot3dSolution) -> Result<(Vec<f32>, &'static str)> {
    let fname = name(function).ok_or_else(|| {
        Error::setting(
            "function",
            format!(
                "a PLOT3D function number, one of {}",
                FUNCTIONS
                    .iter()
                    .map(|f| format!("{} ({})", f.0, f.1))
                    .collect::<Vec<_>>()
                    .join(", ")
            ),
            format!("{function}"),
        )
    })?;
    if function == PRESSURE_COEFFICIENT && q.fsmach == 0.0 {
        return Err(Error::format(
            &q.path,
            "a non-zero free-stream Mach number (header fsmach) for the pressure coefficient",
            "fsmach = 0",
        ));
    }
    let needs_gamma = matches!(
        function,
        PRESSURE
            | PRESSURE_COEFFICIENT
            | MACH_NUMBER
            | SOUND_SPEED
            | TEMPERATURE
            | ENTHALPY
            | ENTROPY
    );
    if needs_gamma && !(q.gamma > 1.0 && q.gamma.is_finite()) {
        return Err(Error::format(
            &q.path,
            format!(
                "a ratio of specific heats γ > 1 (the free-stream gaminf) for PLOT3D function \
                 {function} ({fname}); functions 1–5, 100, 144, 153 and 163 need none"
            ),
            format!("γ = {}", q.gamma),
        ));
    }
    let f: fn(&State, &Plot3dSolution) -> f64 = match function {
        1 | DENSITY => |s, _| s.rho,
        2 => |s, _| s.m[0],
        3 => |s, _| s.m[1],
        4 => |s, _| s.m[2],
        5 | STAGNATION_ENERGY => |s, _| s.e,
        PRESSURE => |s, q| s.pressure(q.gamma),
        PRESSURE_COEFFICIENT => {
            |s, q| (s.pressure(q.gamma) - 1.0 / q.gamma) / (0.5 * q.fsmach * q.fsmach)
        }
        MACH_NUMBER => |s, q| {
            let (g, v2) = (q.gamma, s.v2());
            let a2 = g * (g - 1.0) * (s.e / s.rho - 0.5 * v2);
            (v2 / a2).sqrt()
        },
        SOUND_SPEED => |s, q| (q.gamma * s.pressure(q.gamma) / s.rho).sqrt(),
        TEMPERATURE => |s, q| s.pressure(q.gamma) / (s.rho * GAS_CONSTANT),
        ENTHALPY => |s, q| q.gamma * (s.e / s.rho - 0.5 * s.v2()),
        KINETIC_ENERGY => |s, _| 0.5 * s.v2(),
        VELOCITY_MAGNITUDE => |s, _| s.v2().sqrt(),
        ENTROPY => |s, q| {
            let g = q.gamma;
            let (rho_inf, p_inf) = (1.0, 1.0 / g);
            let cv = GAS_CONSTANT / (g - 1.0);
            cv * ((s.pressure(g) / p_inf) / (s.rho / rho_inf).powf(g)).ln()
        },
        _ => unreachable!("every number in FUNCTIONS has a definition"),
    };
    let mut out = Vec::with_capacity(q.node_count());
    for n in 0..q.node_count() {
        // Density 0 → 1, as VTK does, only where the function divides by it;
        // the raw components (1, 100) report ρ as stored.
        let raw_rho = q.rho[n];
        let s = State {
            rho: if raw_rho != 0.0 || matches!(function, 1 | DENSITY) {
                raw_rho
            } else {
                1.0
            },
            m: [q.rho_u[n], q.rho_v[n], q.rho_w[n]],
            e: q.e[n],
        };
        let v = f(&s, q) as f32;
        if !v.is_finite() {
            let [i, j, k] = q.node_ijk(n);
            return Err(Error::format(
                &q.path,
                format!("finite values of PLOT3D function {function} ({fname}) in f32"),
                format!(
                    "{} at node (i, j, k) = ({i}, {j}, {k}) of block {} (ρ = {}, ρu = {}, ρv = {}, ρw = {}, e = {})",
                    f(&s, q), q.block, q.rho[n], q.rho_u[n], q.rho_v[n], q.rho_w[n], q.e[n]
                ),
            ));
        }
        out.push(v);
    }
    Ok((out, fname))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::grid::plot3d::format::{Endian, Plot3dLayout, Precision};
    use approx::assert_relative_eq;

    /// One node with ρ = 2, v = (1, 2, 2) (|v| = 3), e = 14, so that
    /// p = 0.4·(14 − ½·2·9) = 2 and every function has a closed form.
    fn one_node(fsmach: f64) -> Plot3dSolution {
        Plot3dSolution {
            path: "test.q".into(),
            layout: Plot3dLayout {
                endian: Endian::Little,
                precision: Precision::F64,
                record_markers: false,
                multi_block: false,
                iblank: false,
            },
            block: 0,
            block_count: 1,
            dims: [1, 1, 1],
            fsmach,
            alpha: 0.0,
            re: 1.0,
            time: 0.0,
            gamma: GAMMA,
            rho: vec![2.0],
            rho_u: vec![2.0],
            rho_v: vec![4.0],
            rho_w: vec![4.0],
            e: vec![14.0],
            trailing_padding: 0,
        }
    }

    fn at(f: u32, q: &Plot3dSolution) -> f64 {
        evaluate(f, q).unwrap().0[0] as f64
    }

    #[test]
    fn closed_forms_at_one_node() {
        let q = one_node(2.0);
        // f32 output: relative 1e-6 is a few ulps of f32 (2^-23 ≈ 1.2e-7).
        let eps = 1e-6;
        assert_relative_eq!(at(100, &q), 2.0, max_relative = eps);
        assert_relative_eq!(at(110, &q), 2.0, max_relative = eps);
        assert_relative_eq!(at(111, &q), (2.0 - 1.0 / 1.4) / 2.0, max_relative = eps);
        // a² = 1.4·0.4·(7 − 4.5) = 1.4
        assert_relative_eq!(at(112, &q), 3.0 / 1.4f64.sqrt(), max_relative = eps);
        assert_relative_eq!(at(113, &q), (1.4f64 * 2.0 / 2.0).sqrt(), max_relative = eps);
        assert_relative_eq!(at(120, &q), 1.0, max_relative = eps);
        assert_relative_eq!(at(130, &q), 1.4 * 2.5, max_relative = eps);
        assert_relative_eq!(at(144, &q), 4.5, max_relative = eps);
        assert_relative_eq!(at(153, &q), 3.0, max_relative = eps);
        assert_relative_eq!(at(163, &q), 14.0, max_relative = eps);
        let entropy = 2.5 * ((2.0 * 1.4) / 2f64.powf(1.4)).ln();
        assert_relative_eq!(at(170, &q), entropy, max_relative = eps);
        for (f, v) in [(1, 2.0), (2, 2.0), (3, 4.0), (4, 4.0), (5, 14.0)] {
            assert_eq!(at(f, &q), v, "raw component {f}");
        }
    }

    #[test]
    fn an_overflow_gamma_enters_every_function_that_needs_it() {
        // The same node with γ = 1.2 (an OVERFLOW file's gaminf): p = 0.2·(14 − 9) = 1.
        let q = Plot3dSolution {
            gamma: 1.2,
            ..one_node(2.0)
        };
        let eps = 1e-6;
        assert_relative_eq!(at(110, &q), 1.0, max_relative = eps);
        assert_relative_eq!(at(111, &q), (1.0 - 1.0 / 1.2) / 2.0, max_relative = eps);
        // a² = 1.2·0.2·(7 − 4.5) = 0.6
        assert_relative_eq!(at(112, &q), 3.0 / 0.6f64.sqrt(), max_relative = eps);
        assert_relative_eq!(at(113, &q), (1.2f64 * 1.0 / 2.0).sqrt(), max_relative = eps);
        assert_relative_eq!(at(120, &q), 0.5, max_relative = eps);
        assert_relative_eq!(at(130, &q), 1.2 * 2.5, max_relative = eps);
        let entropy = (1.0 / 0.2) * ((1.0 * 1.2) / 2f64.powf(1.2)).ln();
        assert_relative_eq!(at(170, &q), entropy, max_relative = eps);
        // γ plays no part in the others.
        assert_relative_eq!(at(153, &q), 3.0, max_relative = eps);
    }

    #[test]
    fn a_gamma_that_is_no_ratio_of_specific_heats_is_refused_where_needed() {
        // The public OVERFLOW sample's header holds gaminf = 0.
        let q = Plot3dSolution {
            gamma: 0.0,
            ..one_node(2.0)
        };
        let e = evaluate(110, &q).unwrap_err().to_string();
        for part in ["test.q", "γ > 1", "function 110 (pressure)", "found γ = 0"] {
            assert!(e.contains(part), "{part:?} missing from: {e}");
        }
        // Density and velocity need no γ.
        assert_eq!(at(100, &q), 2.0);
        assert_eq!(at(153, &q), 3.0);
    }

    #[test]
    fn unknown_function_names_flag_and_number() {
        let e = evaluate(999, &one_node(1.0)).unwrap_err().to_string();
        assert!(
            e.starts_with("function:") && e.contains("999") && e.contains("153"),
            "{e}"
        );
    }

    #[test]
    fn non_finite_result_is_an_error_naming_the_node() {
        // e = 4.5 leaves no internal energy: a² = 0, Mach = 3/0 = ∞.
        let mut q = one_node(1.0);
        q.e[0] = 4.5;
        let e = evaluate(MACH_NUMBER, &q).unwrap_err().to_string();
        assert!(
            e.contains("test.q") && e.contains("(0, 0, 0)") && e.contains("Mach"),
            "{e}"
        );
    }

    #[test]
    fn pressure_coefficient_needs_fsmach() {
        let e = evaluate(PRESSURE_COEFFICIENT, &one_node(0.0))
            .unwrap_err()
            .to_string();
        assert!(e.contains("fsmach = 0"), "{e}");
    }
}
