//! Delta Wing (synthetic stand-in): a grid built in code in place of the NASA
//! Delta Wing dataset of the paper's Table 2, which could not be obtained
//! (see reference/data/PROVENANCE.md).
//!
//! **This is not the real dataset.** It has the real one's size — 56×54×70
//! nodes, (55·53·69 =) 201,135 cells, the number Table 2 prints — and the
//! same kind of geometry, so that Table 1 row (c) and Figure 12 (e)–(f) can
//! be run on a grid of the right size and shape; its numbers say nothing
//! about the paper's. Every output that shows it carries [`NAME`], which
//! says so.
//!
//! **Geometry.** A half-span grid (the symmetry plane y = 0 bounds it, as in
//! most delta-wing CFD) wrapped around a thin delta wing, in chord units and
//! scaled by [`CHORD`] at the end:
//!
//! - planform: apex at the origin, leading edges swept by [`SWEEP_DEG`], root
//!   chord 1 along +x, so the local semi-span is x·tan(90° − sweep);
//! - section: a thin ellipse, half-thickness 3% of the local semi-span
//!   (conical; 2.2% chord thick at the trailing edge). Ahead of the apex and
//!   in the wake the inner boundary continues as a thin "needle" and a thin
//!   "sheet" (real C-grids collapse there onto a wake cut; a stand-in without
//!   seams keeps a small hole instead, see below);
//! - index space: i (56 nodes) runs around the half section from the upper
//!   symmetry plane over the leading edge to the lower one, j (54) from the
//!   wing surface out to a circular far field of radius [`FAR_FIELD`], k (70)
//!   downstream from 0.3 chord ahead of the apex to 0.7 chord behind the
//!   trailing edge;
//! - each k-plane is a body-fitted section grid: nested ellipses
//!   (A·sin ν, B·cos ν) from the section out to a circle, *similar* from
//!   station to station near the wall, then circles out to the far field
//!   (see `section_axes`). Nested lines never cross, so every cell is
//!   right-handed (positive Jacobian); similar lines make every face planar,
//!   so every cell is convex, as the real datasets' cells are. Tests check
//!   both at every cell;
//! - spacing clusters toward the wall (geometric in j, first cell ~4e-4
//!   chord), toward the leading edge (uniform ν on a thin ellipse), and
//!   toward apex and trailing edge (in k): cell volumes span orders of
//!   magnitude, as in a real CFD grid.
//!
//! The wing is a hole in the grid: a ray that crosses the wing (or the thin
//! needle and sheet) leaves the grid and re-enters, the one re-entry per ray
//! the paper describes for its curvilinear datasets (§3.2). The outer hull
//! (half cylinder, symmetry plane, end planes) is convex, so a ray has no
//! other re-entry.
//!
//! **Field.** Flow speed |u| of a model of leading-edge vortex flow at 20°
//! angle of attack: free stream, plus on each wing half a primary vortex
//! (Lamb–Oseen swirl with a jet along its core) over the upper surface at
//! 65% of the local semi-span, and a weaker counter-rotating secondary
//! vortex outboard of it; both start at the apex and sit on straight lines
//! swept back from it (conical flow), their cores grow with the local span,
//! and the primary one "breaks down" near the trailing edge (jet turns into
//! a wake, core widens). The other wing half enters as the mirror image, so
//! the symmetry plane is one. Only y ≥ 0 is gridded.

use super::{CurvilinearGrid, GridKind};
use glam::DVec3;

/// The name every output shows: it says that this is not the real dataset.
pub const NAME: &str = "Delta Wing (synthetic stand-in)";
/// Short key for file names and command lines.
pub const KEY: &str = "deltawing";
/// Nodes along i (around the section), j (wall normal), k (downstream): the
/// real Delta Wing's dimensions.
pub const NODE_DIMS: [usize; 3] = [56, 54, 70];
/// World units per root chord. With 10, Table 1's sample distance 0.1 for
/// view (c) is 1% of the chord, as 0.5 is about 2% of Blunt Fin's extent.
pub const CHORD: f64 = 10.0;
/// Leading-edge sweep (a slender delta wing: vortex lift, vortex breakdown).
pub const SWEEP_DEG: f64 = 70.0;
/// Far-field radius in chords (the half cylinder around the wing).
pub const FAR_FIELD: f64 = 0.8;
/// Grid extent downstream, in chords: from 0.3 ahead of the apex to 0.7
/// behind the trailing edge.
pub const X_RANGE: (f64, f64) = (-0.3, 1.7);
/// Half-thickness of the section per unit of local semi-span (a conical
/// wing: 2.2% chord thick at the trailing edge).
pub const THICKNESS_RATIO: f64 = 0.03;

/// Index of the leading-edge node along i: 30 intervals over the upper
/// surface (where the vortices are), 25 under the lower one.
const LEADING_EDGE_I: usize = 30;
/// Semi-span of the inner boundary where the wing has none (needle ahead of
/// the apex): keeps every cell of finite size.
const MIN_SEMI_SPAN: f64 = 0.02;
/// Last node (along j) of the similar near-wall layer; beyond it circles.
const LAYER_J: usize = 34;
/// Semi-axes of the layer's last ellipse (a circle), per local semi-span.
const LAYER_EXTENT: f64 = 1.5;
/// Wall clustering in j: first interval ≈ β/(e^β − 1)/34 ≈ 2.3e-3 of the
/// layer's growth (≈ 4e-4 chord at the trailing edge).
const WALL_STRETCH: f64 = 4.0;

/// tan(90° − sweep): semi-span per unit chord.
fn span_slope() -> f64 {
    (90.0 - SWEEP_DEG).to_radians().tan()
}

/// Semi-span of the wing's planform at station x (chords): zero ahead of the
/// apex, x·tan(90° − Λ) on the wing, the trailing edge's behind it.
pub fn planform_semi_span(x: f64) -> f64 {
    span_slope() * x.clamp(0.0, 1.0)
}

/// Semi-span s of the inner boundary (wing, needle or sheet): the planform's,
/// rounded off to at least `MIN_SEMI_SPAN` near the apex.
fn inner_semi_span(x: f64) -> f64 {
    planform_semi_span(x).hypot(MIN_SEMI_SPAN)
}

/// One-sided clustering toward η = 0: g(0) = 0, g(1) = 1, g' grows by e^β.
fn cluster_start(eta: f64, beta: f64) -> f64 {
    (beta * eta).exp_m1() / beta.exp_m1()
}

/// Station x_k (chords) of node plane k: 8 intervals ahead of the apex
/// (finer toward it), 40 on the wing (finer at apex and trailing edge,
/// ratio 1:9), 21 in the wake (finer toward the trailing edge).
fn station(k: usize) -> f64 {
    const UPSTREAM: usize = 8;
    const WING: usize = 40;
    const WAKE: usize = NODE_DIMS[2] - 1 - UPSTREAM - WING;
    if k <= UPSTREAM {
        let eta = k as f64 / UPSTREAM as f64;
        X_RANGE.0 * cluster_start(1.0 - eta, 2.65)
    } else if k <= UPSTREAM + WING {
        // x = η − κ·sin(2πη)/(2π): dx/dη = 1 − κ·cos(2πη), 0.2 at the ends.
        let eta = (k - UPSTREAM) as f64 / WING as f64;
        let kappa = 0.8;
        eta - kappa * (std::f64::consts::TAU * eta).sin() / std::f64::consts::TAU
    } else {
        let eta = (k - UPSTREAM - WING) as f64 / WAKE as f64;
        1.0 + (X_RANGE.1 - 1.0) * cluster_start(eta, 2.45)
    }
}

/// Angle ν of node column i: 0 on the upper symmetry plane, π/2 at the
/// leading edge (node `LEADING_EDGE_I`), π on the lower symmetry plane.
fn section_angle(i: usize) -> f64 {
    use std::f64::consts::FRAC_PI_2;
    let lower = NODE_DIMS[0] - 1 - LEADING_EDGE_I;
    if i <= LEADING_EDGE_I {
        FRAC_PI_2 * i as f64 / LEADING_EDGE_I as f64
    } else {
        FRAC_PI_2 * (1.0 + (i - LEADING_EDGE_I) as f64 / lower as f64)
    }
}

/// Semi-axes (A, B) of the j-th grid line of the section at station x, in
/// chords; its nodes are (y, z) = (A·sin ν_i, B·cos ν_i).
///
/// Near the wall (j ≤ `LAYER_J`) the lines are ellipses *similar* from
/// station to station: both axes are the local semi-span s times functions
/// of j alone, from the section (s, 0.03·s) to a circle of radius 1.5·s.
/// Beyond, circles grow geometrically to the far field. So a grid line's
/// chords point the same way at every station, every face between two
/// stations is a planar trapezoid and every cell is a convex prismatoid:
/// like the real datasets (whose cells are convex to 1e-3 of their size),
/// unlike a naive blend of a growing wing into a fixed far field, whose
/// twisted faces fold 30% of the cells by more than that. Both axes grow
/// with j, so lines never cross.
fn section_axes(x: f64, j: usize) -> (f64, f64) {
    let s = inner_semi_span(x);
    if j <= LAYER_J {
        let eta = j as f64 / LAYER_J as f64;
        let a = s * (1.0 + (LAYER_EXTENT - 1.0) * cluster_start(eta, WALL_STRETCH));
        // Aspect B/A from the wing's 0.03 to 1 (a circle), quadratic in η so
        // that the near-wall lines hug the thin section.
        let aspect = THICKNESS_RATIO + (1.0 - THICKNESS_RATIO) * eta * eta;
        (a, aspect * a)
    } else {
        let inner = LAYER_EXTENT * s;
        let eta = (j - LAYER_J) as f64 / (NODE_DIMS[1] - 1 - LAYER_J) as f64;
        let r = inner * (FAR_FIELD / inner).powf(eta);
        (r, r)
    }
}

/// Node (i, j) of the body-fitted section grid at station x, as (y, z).
fn section_node(x: f64, i: usize, j: usize) -> (f64, f64) {
    let (a, b) = section_axes(x, j);
    let nu = section_angle(i);
    (a * nu.sin(), b * nu.cos())
}

fn smoothstep(e0: f64, e1: f64, v: f64) -> f64 {
    let t = ((v - e0) / (e1 - e0)).clamp(0.0, 1.0);
    t * t * (3.0 - 2.0 * t)
}

/// Builds the stand-in: 56×54×70 nodes, 201,135 cells, scalar = speed.
pub fn stand_in() -> CurvilinearGrid {
    let [ni, nj, nk] = NODE_DIMS;
    let mut positions = Vec::with_capacity(ni * nj * nk);
    for k in 0..nk {
        let x = station(k);
        for j in 0..nj {
            for i in 0..ni {
                let (y, z) = section_node(x, i, j);
                positions.push(CHORD * DVec3::new(x, y, z));
            }
        }
    }
    let scalars = positions.iter().map(|&p| speed(p) as f32).collect();
    CurvilinearGrid::new(
        NAME,
        GridKind::Curvilinear,
        NODE_DIMS,
        positions,
        scalars,
        "speed |u| of a model vortex flow (synthetic)",
        None,
    )
    .expect("the stand-in's nodes and field are finite by construction")
}

// ---------------------------------------------------------------------------
// The field: a model of leading-edge vortex flow.

/// Angle of attack of the free stream (vortex flow is strong at 20°).
pub const ANGLE_OF_ATTACK_DEG: f64 = 20.0;

/// A straight vortex from the apex: core at (`span_fraction`, `height`) ×
/// the local semi-span, swirl peak `swirl` (× free stream) at the core
/// radius, jet `jet` (× free stream) along the core before breakdown.
struct Vortex {
    span_fraction: f64,
    height: f64,
    core_per_span: f64,
    swirl: f64,
    jet: f64,
    breaks_down: bool,
}

const PRIMARY: Vortex = Vortex {
    span_fraction: 0.65,
    height: 0.18,
    core_per_span: 0.10,
    swirl: 1.2,
    jet: 1.5,
    breaks_down: true,
};

const SECONDARY: Vortex = Vortex {
    span_fraction: 0.85,
    height: 0.06,
    core_per_span: 0.04,
    swirl: -0.35,
    jet: 0.0,
    breaks_down: false,
};

/// Where the primary vortex breaks down, in chords (jet → wake, core ×2.5).
const BREAKDOWN: (f64, f64) = (0.8, 1.0);

impl Vortex {
    /// Velocity induced at p (chords, either half of the wing: the vortex
    /// lies over y > 0; the caller mirrors it for the other half).
    fn velocity(&self, p: DVec3) -> DVec3 {
        let slope = span_slope();
        let axis = DVec3::new(1.0, self.span_fraction * slope, self.height * slope).normalize();
        let along = p.dot(axis);
        if along <= 0.0 {
            return DVec3::ZERO;
        }
        // Conical growth: the core radius follows the local semi-span at the
        // station where the core passes (the trailing edge's behind it).
        let station = along * axis.x;
        let mut core = self.core_per_span * planform_semi_span(station) + 0.005;
        let mut jet = self.jet;
        if self.breaks_down {
            let b = smoothstep(BREAKDOWN.0, BREAKDOWN.1, station);
            core *= 1.0 + 1.5 * b;
            jet += b * (-0.6 - self.jet);
        }
        // Swirl and jet fade in over the first 10% of chord from the apex.
        let onset = smoothstep(0.0, 0.1, station);
        let radial = p - along * axis;
        let r = radial.length();
        // Lamb–Oseen: v(r) = V·(1.398·r_c/r)·(1 − exp(−1.2564 r²/r_c²)),
        // peak V at r = r_c; finite (→ 0) on the axis.
        let swirl = if r > 1e-12 {
            let q = r / core;
            self.swirl * 1.398 / q * (1.0 - (-1.2564 * q * q).exp())
        } else {
            0.0
        };
        let tangent = if r > 1e-12 {
            axis.cross(radial / r)
        } else {
            DVec3::ZERO
        };
        let axial = jet * (-(r / core).powi(2)).exp();
        onset * (swirl * tangent + axial * axis)
    }
}

/// Model velocity at p (chords): free stream + vortices of both halves.
fn velocity(p: DVec3) -> DVec3 {
    let alpha = ANGLE_OF_ATTACK_DEG.to_radians();
    let free_stream = DVec3::new(alpha.cos(), 0.0, alpha.sin());
    let mirror = DVec3::new(1.0, -1.0, 1.0);
    let half = |q: DVec3| PRIMARY.velocity(q) + SECONDARY.velocity(q);
    // Mirror image u'(p) = M·u(M·p), M = diag(1, −1, 1): the other half's
    // vortices, counter-rotating, so that v = 0 on the symmetry plane.
    free_stream + half(p) + mirror * half(mirror * p)
}

/// The stand-in's scalar at a world position: flow speed |u| in units of the
/// free-stream speed.
pub fn speed(p_world: DVec3) -> f64 {
    velocity(p_world / CHORD).length()
}

/// Core position of the primary vortex at station x (chords), in world
/// units: (x, 0.65·s(x), 0.18·s(x))·CHORD, for 0 ≤ x ≤ 1 (tests, framing).
pub fn primary_core(x: f64) -> DVec3 {
    let s = planform_semi_span(x);
    CHORD * DVec3::new(x, PRIMARY.span_fraction * s, PRIMARY.height * s)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::preprocess::PeelingMesh;

    #[test]
    fn has_the_real_datasets_size() {
        let g = stand_in();
        assert_eq!(g.node_dims(), [56, 54, 70]);
        // Table 2 of the paper: Delta Wing, curvilinear, 201,135 cells.
        assert_eq!(g.cell_count(), 201_135);
        assert_eq!(g.kind(), GridKind::Curvilinear);
        assert!(g.name().contains("synthetic stand-in"), "{}", g.name());
    }

    /// Trilinear Jacobian det[∂x/∂i, ∂x/∂j, ∂x/∂k] at each of a cell's eight
    /// corners, from the three edges that meet there (oriented +i, +j, +k).
    fn corner_jacobians(g: &CurvilinearGrid, c: [usize; 3]) -> [f64; 8] {
        std::array::from_fn(|n| {
            let d = [n & 1, (n >> 1) & 1, (n >> 2) & 1];
            let p = |o: [usize; 3]| g.position(c[0] + o[0], c[1] + o[1], c[2] + o[2]);
            let at = p(d);
            let edge = |axis: usize| {
                let mut o = d;
                o[axis] = 1 - d[axis];
                let e = p(o) - at;
                if d[axis] == 1 {
                    -e
                } else {
                    e
                }
            };
            edge(0).dot(edge(1).cross(edge(2)))
        })
    }

    #[test]
    fn every_cell_is_valid_and_right_handed() {
        let g = stand_in();
        assert!(g.scalars().iter().all(|s| s.is_finite()));
        assert!(g.positions().iter().all(|p| p.is_finite()));
        let [ci, cj, ck] = g.cell_dims();
        let mut worst = f64::INFINITY;
        let (mut v_min, mut v_max) = (f64::INFINITY, 0.0_f64);
        for k in 0..ck {
            for j in 0..cj {
                for i in 0..ci {
                    let jac = corner_jacobians(&g, [i, j, k]);
                    let mean = jac.iter().sum::<f64>() / 8.0;
                    // Positive at every corner, relative to the cell's own
                    // size: a corner Jacobian of a few % of the mean means a
                    // nearly flat corner, still valid but suspicious.
                    worst = worst.min(jac.iter().cloned().fold(f64::INFINITY, f64::min) / mean);
                    v_min = v_min.min(mean);
                    v_max = v_max.max(mean);
                }
            }
        }
        eprintln!(
            "stand-in: worst corner Jacobian / cell mean {worst:.3}, cell volumes {v_min:.3e}..{v_max:.3e}"
        );
        assert!(
            worst > 0.0,
            "a cell corner has a non-positive Jacobian ({worst})"
        );
        // The same check the renderer makes (§3.1): no left-handed cell.
        assert_eq!(PeelingMesh::new(&g).left_handed_cells(), 0);
        // Clustering toward the wall: CFD grids' cell volumes span several
        // orders of magnitude; demand at least three so that the stand-in
        // exercises many tiny cells beside large ones as a real grid does.
        assert!(
            v_max / v_min > 1e3,
            "cell volumes only span {:.1}×",
            v_max / v_min
        );
    }

    #[test]
    fn every_cell_is_convex() {
        // Every node of a cell on the inner side of each of its 12 §3.1
        // triangles' planes (wound CCW from outside). Faces are planar by
        // construction, so what remains is rounding: 1e-9 of the cell's
        // longest edge is ~1e7 f64 ulps, far above rounding and far below
        // the 1e-3 at which a fold starts to matter for peeling (§3.3).
        let g = stand_in();
        let mesh = PeelingMesh::new(&g);
        let p = g.positions();
        let mut worst = f64::NEG_INFINITY;
        for cell in 0..mesh.cell_count() as u32 {
            let nodes = mesh.cell_nodes(cell).map(|n| p[n]);
            let longest = (0..8)
                .flat_map(|a| (0..3).map(move |axis| (a, a ^ (1 << axis))))
                .map(|(a, b)| (nodes[a] - nodes[b]).length())
                .fold(0.0, f64::max);
            for rel in 0..12 {
                let [a, b, c] = mesh.triangle_nodes(cell * 12 + rel).map(|n| p[n]);
                let normal = (b - a).cross(c - a).normalize();
                for q in &nodes {
                    worst = worst.max((*q - a).dot(normal) / longest);
                }
            }
        }
        assert!(worst < 1e-9, "a cell folds by {worst:e} of its size");
    }

    #[test]
    fn outer_boundary_is_the_far_field_half_cylinder() {
        let g = stand_in();
        let [ni, nj, nk] = g.node_dims();
        for k in [0, nk / 2, nk - 1] {
            for i in 0..ni {
                let p = g.position(i, nj - 1, k) / CHORD;
                // Radius exact up to rounding (1e-12 chords).
                assert!((p.y.hypot(p.z) - FAR_FIELD).abs() < 1e-12, "{p}");
                assert!(p.y >= -1e-12);
            }
        }
        let b = g.bounds();
        assert!((b.min.x - CHORD * X_RANGE.0).abs() < 1e-9);
        assert!((b.max.x - CHORD * X_RANGE.1).abs() < 1e-9);
    }

    #[test]
    fn wall_nodes_lie_on_the_wing_section() {
        let g = stand_in();
        // At the trailing-edge plane the wall row (j = 0) spans the wing's
        // semi-span at the leading-edge node and is 2.2% chord thick.
        let [ni, _, nk] = g.node_dims();
        let k_te = (0..nk).find(|&k| (station(k) - 1.0).abs() < 1e-12).unwrap();
        let tip = g.position(LEADING_EDGE_I, 0, k_te) / CHORD;
        assert!((tip.y - span_slope()).abs() < 1e-3, "{tip}");
        let top = g.position(0, 0, k_te) / CHORD;
        let bottom = g.position(ni - 1, 0, k_te) / CHORD;
        let half_thickness = THICKNESS_RATIO * inner_semi_span(1.0);
        assert!((top.z - half_thickness).abs() < 1e-12, "{top}");
        assert!((bottom.z + half_thickness).abs() < 1e-12, "{bottom}");
    }

    #[test]
    fn field_has_a_vortex_over_the_upper_surface() {
        // Far from the wing the flow is the free stream: speed 1 to within
        // the vortices' far field (a few % at the outer boundary).
        let far = speed(CHORD * DVec3::new(0.5, 0.0, -FAR_FIELD));
        assert!((far - 1.0).abs() < 0.05, "far-field speed {far}");
        // Ahead of the apex there is no vortex at all: exactly free stream.
        let ahead = speed(CHORD * DVec3::new(-0.2, 0.1, 0.1));
        assert!((ahead - 1.0).abs() < 1e-12, "{ahead}");
        // On the primary core at mid-chord the jet adds 1.5 along the core.
        let core = speed(primary_core(0.5));
        assert!(core > 2.0, "core speed {core}");
        // The grid's fastest node at mid-chord lies near that core, above
        // the wing (z > 0), not below it.
        let g = stand_in();
        let [ni, nj, nk] = g.node_dims();
        let k = (0..nk)
            .min_by(|&a, &b| {
                (station(a) - 0.5)
                    .abs()
                    .total_cmp(&(station(b) - 0.5).abs())
            })
            .unwrap();
        let fastest = (0..nj)
            .flat_map(|j| (0..ni).map(move |i| (i, j)))
            .max_by(|a, b| {
                let s = |(i, j): (usize, usize)| g.scalars()[g.node_index(i, j, k)];
                s(*a).total_cmp(&s(*b))
            })
            .unwrap();
        let p = g.position(fastest.0, fastest.1, k);
        let expect = primary_core(station(k));
        // Within two core radii (0.1·s + 0.005 chords each).
        let radius = CHORD * (0.1 * planform_semi_span(station(k)) + 0.005);
        assert!(
            p.z > 0.0 && (p - expect).length() < 2.0 * radius,
            "{p} vs {expect}"
        );
    }

    #[test]
    fn builds_the_same_bits_twice() {
        let (a, b) = (stand_in(), stand_in());
        assert_eq!(a.positions(), b.positions());
        assert_eq!(a.scalars(), b.scalars());
    }
}
