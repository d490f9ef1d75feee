//! The stress cases (reference/stability.md): every stiff or extreme grid
//! with its view, transfer function, error bound and the reason for it,
//! and the offset pair of §6.

use super::StressCase;
use crate::frame::FrameConfig;
use crate::grid::{stiff, synthetic, CurvilinearGrid, GridKind};
use crate::metrics;
use crate::peel::{mesh_for_rendering, PeelingRenderer};
use crate::preprocess::PeelingMesh;
use crate::reference::Reentry;
use crate::scene::{CameraSpec, TransferFunction};
use glam::DVec3;

// Error bounds, each from what the GL quantises and the reference does not
// (both integrate the same segments the same way, `ReferenceMode::Sampled`).
/// Convex, well-conditioned cells: the GL differs from the reference only
/// by the 24-bit depth of each exit (≤ 6e-8 of the depth range per face)
/// and the R32F values; measured ≤ 9e-5 over the cases below (long_thin,
/// 1000 faces per ray). 1e-3 (a quarter of an 8-bit level) leaves a
/// factor 10 for other drivers' rounding and still fails on one wrong
/// segment (a cell's worth of opacity is ≥ 1e-2 in every case here).
const WELL_CONDITIONED: f64 = 1e-3;
/// Cases where rays take the exact CPU step, or where depth ties decide
/// the order of faces closer than a depth step, or rays run along faces:
/// the GL's path may differ from the reference's by a zero-length segment
/// or by the other side of a face (the same linear field): one 8-bit level.
const STIFF: f64 = 1.0 / 255.0;

fn linear(p: DVec3) -> f64 {
    p.x + 2.0 * p.y + 3.0 * p.z
}

/// The default TF over a grid's scalar range, reaching `opacity` per
/// `unit` of length (a fraction of the grid's diagonal, so that a ray
/// through the whole grid is neither clear nor opaque).
fn tf_for(grid: &CurvilinearGrid, opacity: f64) -> TransferFunction {
    let (lo, hi) = grid
        .scalars()
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &s| {
            (a.min(s as f64), b.max(s as f64))
        });
    TransferFunction::default_for_range(lo, hi, grid.bounds().diagonal(), opacity)
}

/// A perspective camera at `eye` looking at `focal`.
fn look(eye: DVec3, focal: DVec3, up: DVec3) -> CameraSpec {
    let mut spec = CameraSpec::framing(&crate::grid::Bounds {
        min: focal - DVec3::ONE,
        max: focal + DVec3::ONE,
    });
    spec.position = eye.into();
    spec.focal_point = focal.into();
    spec.view_up = up.into();
    spec
}

fn framed(grid: &CurvilinearGrid, azimuth: f64, elevation: f64) -> CameraSpec {
    CameraSpec::framing(&grid.bounds())
        .azimuth(azimuth)
        .elevation(elevation)
}

/// Sample distance: a tenth of the grid's smallest extent over its cells
/// (fine enough that sampling is not what is measured; both renderers
/// sample the same way anyway).
fn frame(grid: &CurvilinearGrid, size: usize, camera: CameraSpec) -> FrameConfig {
    let mut config = FrameConfig::new(size, size, camera);
    config.integration.sample_distance = grid.bounds().diagonal() / 200.0;
    config
}

#[allow(clippy::too_many_arguments)]
fn case(
    item: u8,
    name: &str,
    grid: CurvilinearGrid,
    config: FrameConfig,
    tf: TransferFunction,
    max_abs: f64,
    why: &'static str,
) -> StressCase {
    let mesh = mesh_for_rendering(&grid);
    StressCase {
        item,
        name: name.to_string(),
        grid,
        mesh,
        config,
        tf,
        every_reentry: false,
        reference_reentry: Reentry::GlSingle,
        max_abs,
        why,
    }
}

/// An axis-aligned orthographic view down −z of `grid` (unit cells from
/// the origin) whose pixel centres fall at x, y = `phase` + m/2 for
/// integers m: phase 0 puts them on vertices (x and y integer), on edges
/// and on faces seen edge-on; phase 0.25 strictly inside faces.
fn axis_view(grid: &CurvilinearGrid, size: usize, phase: f64) -> CameraSpec {
    let b = grid.bounds();
    let c = b.center();
    // Pixel size 0.5: the centre of pixel p is at focal − size/4 + (p + ½)/2.
    // For it to be phase + m/2: focal = phase + size/4 − 1/4 + k/2.
    let fx = (c.x * 2.0).round() / 2.0 + phase + (size as f64 / 4.0 - 0.25).fract();
    let fy = (c.y * 2.0).round() / 2.0 + phase + (size as f64 / 4.0 - 0.25).fract();
    let mut spec = CameraSpec::framing(&b);
    spec.parallel_projection = true;
    spec.parallel_scale = size as f64 / 4.0;
    spec.focal_point = [fx, fy, c.z];
    spec.position = [fx, fy, b.max.z + 10.0];
    spec.view_up = [0.0, 1.0, 0.0];
    spec
}

/// Every case of the table at `size`² pixels.
/// [`cases`] with every case's mesh built with the seams `seams` (GL and
/// reference alike, so the comparison stays one model).
pub fn cases_with_seams(size: usize, seams: crate::preprocess::seams::SeamMode) -> Vec<StressCase> {
    let mut cases = cases(size);
    if seams == crate::preprocess::seams::SeamMode::Off {
        for c in &mut cases {
            c.mesh = PeelingMesh::with_seam_mode(&c.grid, seams);
        }
    }
    cases
}

pub fn cases(size: usize) -> Vec<StressCase> {
    let mut out = Vec::new();

    // 1. Non-convex cells (Figure 8): half of the dented cells fold by 0.099.
    let g = stiff::dented(4, 4, 0.1);
    let cfg = frame(&g, size, framed(&g, 20.0, 35.0));
    let tf = tf_for(&g, 1.0);
    out.push(case(
        1,
        "dented 4x4x1, dent 0.1 (8 non-convex)",
        g,
        cfg,
        tf,
        STIFF,
        "rays in folded cells take the exact CPU step",
    ));

    // 1b. The same folds seen grazing: rays leave a fold's first triangle
    // and come back through its second (every re-entry followed).
    let g = stiff::dented(4, 4, 0.1);
    let cfg = frame(&g, size, framed(&g, 20.0, 4.0));
    let tf = tf_for(&g, 1.0);
    let mut sc = case(
        1,
        "dented 4x4x1 grazing 4°, every re-entry",
        g,
        cfg,
        tf,
        STIFF,
        "rays cross folds: leave and re-enter the same cell",
    );
    sc.every_reentry = true;
    sc.reference_reentry = Reentry::All;
    out.push(sc);

    // 1c. Folds between cells: grazing rays leave a valley cell and come
    // back into it inside the grid (rule C, the CPU step). A dent of 0.3
    // folds by 0.3/1.09 = 0.28: rays within ~15° of the top plane cross.
    for elevation in [8.0, 60.0] {
        let g = stiff::dented_interior(4, 4, 0.3);
        let b = g.bounds();
        let c = b.center();
        let d = b.diagonal();
        let e = f64::to_radians(elevation);
        let eye = c + DVec3::new(0.7 * e.cos(), 0.7 * e.cos() * 0.5, e.sin()) * 2.0 * d;
        let cfg = frame(&g, size, look(eye, c, DVec3::Z));
        let tf = tf_for(&g, 1.0);
        out.push(case(
            1,
            &format!("dented_interior 4x4x2 dent 0.3, {elevation}° elevation"),
            g,
            cfg,
            tf,
            STIFF,
            "rays re-entering a valley cell take the exact CPU step",
        ));
    }

    // 2. Periodic seam: an O-grid closes on itself at j = 0 / 16.
    let g = stiff::o_grid([3, 16, 2], 0.5, 1.0, 0.5);
    let cfg = frame(&g, size, framed(&g, 10.0, 40.0));
    let tf = tf_for(&g, 1.0);
    out.push(case(
        2,
        "o_grid 3x16x2 seam j=0/16",
        g,
        cfg,
        tf,
        WELL_CONDITIONED,
        "seam connected: rays cross it as an interior face",
    ));

    // 3. Many re-entries: a ray through the serpentine enters 5 times.
    let s = stiff::serpentine(5);
    let c = s.grid.bounds().center();
    let d = s.grid.bounds().diagonal();
    let cam = look(c + DVec3::new(0.15, 0.1, 1.0) * 2.5 * d, c, DVec3::Y);
    let tf = tf_for(&s.grid, 1.0);
    let cfg = frame(&s.grid, size, cam);
    let mut sc = case(
        3,
        "serpentine 5 layers (5 entries), every re-entry",
        s.grid,
        cfg,
        tf,
        WELL_CONDITIONED,
        "every entry interval found by the hull entry peel",
    );
    sc.every_reentry = true;
    sc.reference_reentry = Reentry::All;
    out.push(sc);

    // 4. Tiny and degenerate cells.
    let g = stiff::graded(60, 1e6);
    let cfg = frame(&g, size, framed(&g, 30.0, 25.0));
    let tf = tf_for(&g, 1.0);
    out.push(case(
        4,
        "graded 60x2x2 ratio 1e6",
        g.clone(),
        cfg.clone(),
        tf.clone(),
        STIFF,
        "cells below a depth step: ties decided by the CPU step",
    ));
    // §4.2's mitigation, on against the reference (which has none): at one
    // D24 step over the diagonal it changes nothing measurable; at 1e-3 of
    // the diagonal it lengthens each of the ≤ 62 segments of a ray by up to
    // l, an optical depth of ≤ 62 · 1e-3 · (1 per diagonal) = 0.062: bound 0.07.
    for (label, fraction, bound) in [
        ("diag/2^24", 1.0 / (1u64 << 24) as f64, STIFF),
        ("diag*1e-3", 1e-3, 0.07),
    ] {
        let mut cfg_min = cfg.clone();
        cfg_min.min_segment_length = Some(g.bounds().diagonal() * fraction);
        out.push(case(
            4,
            &format!("graded ratio 1e6, min_segment_length = {label}"),
            g.clone(),
            cfg_min,
            tf.clone(),
            bound,
            "§4.2 mitigation lengthens every segment shorter than l",
        ));
    }
    for (name, g) in [
        ("zero_volume_layer", stiff::zero_volume_layer()),
        (
            "o_grid collapsed axis r0=0",
            stiff::o_grid([3, 16, 2], 0.0, 1.0, 0.5),
        ),
    ] {
        let cfg = frame(&g, size, framed(&g, 25.0, 30.0));
        let tf = tf_for(&g, 1.0);
        out.push(case(
            4,
            name,
            g,
            cfg,
            tf,
            STIFF,
            "zero-area faces never rasterised; blocked rays take the CPU step",
        ));
    }
    let g = stiff::folded();
    let cfg = frame(&g, size, framed(&g, 25.0, 30.0));
    let tf = tf_for(&g, 1.0);
    out.push(case(
        4,
        "folded (inverted cell): termination only",
        g,
        cfg,
        tf,
        f64::INFINITY,
        "overlapping cells have no single-valued volume; both renderers cut the \
         neighbour cycle (the reference at its step limit): only termination is checked",
    ));

    // 5. A cyclic overlap: three sticks each above the next.
    let co = stiff::cyclic_overlap();
    let c = co.grid.bounds().center();
    let d = co.grid.bounds().diagonal();
    let cam = look(c + DVec3::new(0.0, 0.0, 2.0 * d), c, DVec3::Y);
    let tf = tf_for(&co.grid, 1.0);
    let cfg = frame(&co.grid, size, cam);
    let mut sc = case(
        5,
        "cyclic_overlap (3 sticks)",
        co.grid,
        cfg,
        tf,
        STIFF,
        "wait cycle: re-pass, then CPU step",
    );
    sc.every_reentry = true;
    sc.reference_reentry = Reentry::All;
    out.push(sc);

    // 6. Far from the origin: compared with the reference here, and with
    // the same grid at the origin in `offset_pair`.
    let g = stiff::offset_tiny(DVec3::splat(1e6), 1e-3);
    let cfg = frame(&g, size, framed(&g, 30.0, 30.0));
    let tf = tf_for(&g, 1.0);
    out.push(case(
        6,
        "offset_tiny 1e6, cells 1e-3",
        g,
        cfg,
        tf,
        WELL_CONDITIONED,
        "positions re-centred in f64 before f32",
    ));

    // 7. Extreme views, transfer functions and sizes.
    let g = synthetic::warped(6, 6, 6, 0.1);
    let b = g.bounds();
    let eye = b.center() + 0.13 * (b.max - b.min);
    let cam = look(eye, eye + DVec3::new(1.0, 0.4, -0.3), DVec3::Z);
    let cfg = frame(&g, size, cam);
    let tf = tf_for(&g, 1.0);
    out.push(case(
        7,
        "camera inside warped 6^3",
        g.clone(),
        cfg,
        tf.clone(),
        WELL_CONDITIONED,
        "rays start in the cell holding their near-plane origin",
    ));
    // A finer grid: cells of 1/24 of the extent, where the near plane's
    // depth precision matters.
    let fine = synthetic::warped(24, 24, 24, 0.1);
    let fb = fine.bounds();
    let eye = fb.center() + 0.13 * (fb.max - fb.min);
    let cam = look(eye, eye + DVec3::new(1.0, 0.4, -0.3), DVec3::Z);
    let fine_cfg = frame(&fine, size, cam);
    let fine_tf = tf_for(&fine, 1.0);
    out.push(case(
        7,
        "camera inside warped 24^3",
        fine,
        fine_cfg,
        fine_tf,
        WELL_CONDITIONED,
        "rays start in the cell holding their near-plane origin",
    ));
    let lin = synthetic::from_fn(
        "rectilinear 6^3 linear, outline inset",
        GridKind::Rectilinear,
        [6, 6, 6],
        // Interior node planes on integers (pixel centres on them); the
        // outer planes x, y = 0.2 and 5.8 off the centres: a ray exactly on
        // the hull's outline is inside or outside by convention (GL's fill
        // rule against the reference's watertight tie rule), not a fault.
        |i, j, k| {
            let inset = |n: usize| match n {
                0 => 0.2,
                6 => 5.8,
                n => n as f64,
            };
            DVec3::new(inset(i), inset(j), k as f64)
        },
        linear,
        "linear",
    );
    for (phase, what) in [(0.0, "vertices/edges/faces"), (0.25, "face interiors")] {
        let cfg = frame(&lin, size, axis_view(&lin, size, phase));
        let tf = tf_for(&lin, 1.0);
        out.push(case(
            7,
            &format!("axis-aligned ortho, pixel centres on {what}"),
            lin.clone(),
            cfg,
            tf,
            STIFF,
            "rays along faces: either side is a valid path through the same field",
        ));
    }
    let cfg = frame(&g, size, framed(&g, 0.0, 89.9));
    out.push(case(
        7,
        "grazing: warped 6^3 from 0.1° off the top",
        g.clone(),
        cfg,
        tf.clone(),
        STIFF,
        "faces seen almost edge-on",
    ));
    let cfg = frame(&g, size, framed(&g, 30.0, 30.0));
    out.push(case(
        7,
        "fully opaque TF (opacity 1e3 per unit)",
        g.clone(),
        cfg.clone(),
        TransferFunction::constant([0.9, 0.5, 0.2], 1e3),
        WELL_CONDITIONED,
        "first segment terminates every ray",
    ));
    out.push(case(
        7,
        "fully transparent TF",
        g,
        cfg,
        TransferFunction::constant([0.9, 0.5, 0.2], 0.0),
        0.0,
        "nothing integrated: both images are exactly zero",
    ));
    for g in [stiff::single_cell(), stiff::long_thin()] {
        let name = g.name().to_string();
        let cfg = frame(&g, size, framed(&g, 35.0, 25.0));
        let tf = tf_for(&g, 1.0);
        out.push(case(
            7,
            &name,
            g,
            cfg,
            tf,
            WELL_CONDITIONED,
            "plain convex cells",
        ));
    }
    out
}

/// reference/stability.md §6's second comparison: the offset grid against the same grid at
/// the origin, both on the GL (same camera relative to the grid). Returns
/// the largest RGBA difference.
pub fn offset_pair(size: usize) -> crate::Result<f64> {
    let far = stiff::offset_tiny(DVec3::splat(1e6), 1e-3);
    let near = stiff::offset_tiny(DVec3::ZERO, 1e-3);
    let mut images = Vec::new();
    for g in [&far, &near] {
        let cfg = frame(g, size, framed(g, 30.0, 30.0));
        let tf = tf_for(g, 1.0);
        let mut gl = PeelingRenderer::new(g, mesh_for_rendering(g))?;
        images.push(gl.render(&cfg, &tf)?.0);
    }
    Ok(metrics::compare(&images[0], &images[1])?.rgba.max_abs)
}
