//! Properties of the renderer that need no reference image: determinism,
//! exactness of every shortcut, handedness, observability, and clear errors
//! for bad input (library and CLI).
//!
//! Needs EGL + Mesa: fails loudly naming the Debian packages when missing.

use curvipeel::frame::LoopEnd;
use curvipeel::frame::{DepthFormat, FrameConfig, Image, ValueFormat};
use curvipeel::grid::{synthetic, CurvilinearGrid, GridKind};
use curvipeel::peel::{PeelingRenderer, RepairKind, RepairSet, Shortcuts};
use curvipeel::preprocess::PeelingMesh;
use curvipeel::scene::presets::{self, PresetKind};
use curvipeel::scene::{CameraSpec, TransferFunction};
use glam::DVec3;
use std::process::Command;

fn renderer(grid: &CurvilinearGrid) -> PeelingRenderer {
    PeelingRenderer::new(grid, PeelingMesh::new(grid)).unwrap_or_else(|e| panic!("{e}"))
}

/// A rectilinear 5×4×3 box with a linear field: a convex hull and a field
/// that the transfer function below maps to varying colour and opacity.
fn ramp_box() -> CurvilinearGrid {
    synthetic::from_fn(
        "ramp box",
        GridKind::Rectilinear,
        [5, 4, 3],
        |i, j, k| DVec3::new(i as f64, j as f64, k as f64),
        |p| p.x + 2.0 * p.y + 3.0 * p.z,
        "ramp",
    )
}

fn ramp_tf(grid: &CurvilinearGrid) -> TransferFunction {
    let (lo, hi) = grid.scalar_range();
    TransferFunction::default_for_range(lo as f64, hi as f64, 1.0, 0.6)
}

fn oblique(grid: &CurvilinearGrid, size: usize) -> FrameConfig {
    let spec = CameraSpec::framing(&grid.bounds())
        .azimuth(33.0)
        .elevation(21.0);
    FrameConfig::new(size, size, spec)
}

fn bits(image: &Image) -> Vec<u32> {
    image
        .rgba
        .iter()
        .flat_map(|p| p.map(f32::to_bits))
        .collect()
}

/// Bit-identical images; on failure, says how many pixels differ and where.
fn assert_same_bits(a: &Image, b: &Image, what: &str) {
    let differing: Vec<(usize, [f32; 4], [f32; 4])> = (0..a.rgba.len())
        .filter(|&i| a.rgba[i].map(f32::to_bits) != b.rgba[i].map(f32::to_bits))
        .map(|i| (i, a.rgba[i], b.rgba[i]))
        .collect();
    assert!(
        differing.is_empty(),
        "{what}: {} pixels differ, first {:?}",
        differing.len(),
        &differing[..differing.len().min(3)]
    );
}

#[test]
fn the_same_frame_twice_gives_the_same_bits() {
    let grid = synthetic::warped(6, 5, 4, 0.15);
    let tf = ramp_tf(&grid);
    let config = oblique(&grid, 96);
    let mut r = renderer(&grid);
    let (a, sa) = r.render(&config, &tf).unwrap();
    let (b, sb) = r.render(&config, &tf).unwrap();
    let (c, sc) = renderer(&grid).render(&config, &tf).unwrap();
    assert!(sa.rays > 1000, "the grid fills a good part of the image");
    assert_same_bits(&a, &b, "same renderer, second frame");
    assert_same_bits(&a, &c, "fresh renderer");
    for s in [&sb, &sc] {
        assert_eq!(
            (s.peel.iterations, s.peel.rendered_cells, s.rays),
            (sa.peel.iterations, sa.peel.rendered_cells, sa.rays)
        );
    }
}

/// Renders with all shortcuts and with `off` turned off; the images must be
/// bit-identical, and the shortcut must have been taken (named in `skipped`).
fn assert_shortcut_exact(
    grid: &CurvilinearGrid,
    config: &FrameConfig,
    tf: &TransferFunction,
    off: Shortcuts,
    skipped_words: &str,
) -> (Image, curvipeel::frame::FrameStats) {
    let mut r = renderer(grid);
    let (with, s_with) = r.render(config, tf).unwrap();
    r.set_shortcuts(off);
    let (without, s_without) = r.render(config, tf).unwrap();
    assert!(
        s_with.skipped.iter().any(|s| s.contains(skipped_words)),
        "shortcut \"{skipped_words}\" not taken: {:?}",
        s_with.skipped
    );
    assert!(!s_without.skipped.iter().any(|s| s.contains(skipped_words)));
    assert_same_bits(&with, &without, &format!("shortcut \"{skipped_words}\""));
    assert_eq!(s_with.peel.iterations, s_without.peel.iterations);
    (with, s_without)
}

#[test]
fn skipping_reentry_passes_on_a_convex_hull_changes_nothing() {
    let grid = ramp_box();
    let no_reentry_check = Shortcuts {
        reentry_only_if_possible: false,
        ..Shortcuts::default()
    };
    let (_, without) = assert_shortcut_exact(
        &grid,
        &oblique(&grid, 96),
        &ramp_tf(&grid),
        no_reentry_check,
        "the hull is convex",
    );
    // The GREATER passes ran and found nothing, as a convex hull implies.
    assert_eq!(without.rays_with_reentry, 0);
}

#[test]
fn skipping_value_passes_for_a_constant_transfer_function_changes_nothing() {
    let grid = synthetic::warped(6, 5, 4, 0.15);
    let tf = TransferFunction::constant([0.9, 0.6, 0.3], 0.3);
    let off = Shortcuts {
        values_only_if_needed: false,
        ..Shortcuts::default()
    };
    let (image, _) = assert_shortcut_exact(
        &grid,
        &oblique(&grid, 96),
        &tf,
        off,
        "transfer function is constant",
    );
    assert!(image.rgba.iter().any(|p| p[3] > 0.1), "something is drawn");
}

#[test]
fn skipping_integration_for_a_transparent_transfer_function_changes_nothing() {
    let grid = synthetic::warped(6, 5, 4, 0.15);
    let mut tf = ramp_tf(&grid);
    for p in &mut tf.opacity_points {
        p.1 = 0.0;
    }
    let off = Shortcuts {
        integrate_only_if_visible: false,
        ..Shortcuts::default()
    };
    let (image, stats) =
        assert_shortcut_exact(&grid, &oblique(&grid, 64), &tf, off, "fully transparent");
    assert!(image.rgba.iter().all(|p| *p == [0.0; 4]));
    assert!(stats.rays > 0);
}

#[test]
fn entering_through_the_hull_equals_entering_through_all_cells() {
    let grid = synthetic::warped(6, 5, 4, 0.15);
    let off = Shortcuts {
        hull_entry_when_outside: false,
        ..Shortcuts::default()
    };
    assert_shortcut_exact(
        &grid,
        &oblique(&grid, 96),
        &ramp_tf(&grid),
        off,
        "the hull suffices",
    );
}

#[test]
fn reentry_off_is_named_and_takes_no_reentry() {
    let grid = synthetic::default_scene();
    let preset = presets::preset(PresetKind::DefaultScene, &grid);
    let mut config = FrameConfig::new(64, 64, preset.camera);
    let tf = preset.transfer;
    let mut r = renderer(&grid);
    let (_, on) = r.render(&config, &tf).unwrap();
    config.reentry = false;
    let (_, off) = r.render(&config, &tf).unwrap();
    // The shell's inner wall is concave: from this view some rays leave
    // and come back.
    assert!(on.rays_with_reentry > 0, "{on:?}");
    assert_eq!(off.rays_with_reentry, 0);
    assert!(off.skipped.iter().any(|s| s.contains("re-entry is off")));
}

/// A left-handed grid (every cell's Jacobian negative) seen through the
/// mirrored camera must give the mirror image: culling follows each cell's
/// real orientation, not an assumed one. Pixel x of one image is pixel
/// W − 1 − x of the other (pixel centres mirror exactly); the rasteriser's
/// fill rule is not mirror-symmetric for pixel centres exactly on an edge
/// and depth interpolation may differ in the last bits, so the images are
/// compared within 1e-4 (20 bits of 8-bit output resolution below one
/// level) on all but 0.5 % of the pixels, and within 0.02 everywhere.
#[test]
fn a_mirrored_grid_renders_the_mirror_image() {
    let grid = synthetic::warped(6, 5, 4, 0.15);
    let mirrored = synthetic::mirrored_x(&grid);
    let m = PeelingMesh::new(&mirrored);
    assert_eq!(
        m.left_handed_cells(),
        m.cell_count(),
        "mirroring makes every cell left-handed"
    );
    let tf = ramp_tf(&grid);
    let config = oblique(&grid, 96);
    let mirror = |v: [f64; 3]| [-v[0], v[1], v[2]];
    let mut mirrored_config = config.clone();
    mirrored_config.camera.position = mirror(config.camera.position);
    mirrored_config.camera.focal_point = mirror(config.camera.focal_point);
    mirrored_config.camera.view_up = mirror(config.camera.view_up);
    let (a, sa) = renderer(&grid).render(&config, &tf).unwrap();
    let (b, sb) = renderer(&mirrored).render(&mirrored_config, &tf).unwrap();
    assert_eq!(sa.rays, sb.rays);
    let w = a.width;
    let (mut off, mut worst) = (0usize, 0.0f32);
    for y in 0..a.height {
        for x in 0..w {
            let p = a.rgba[y * w + x];
            let q = b.rgba[y * w + (w - 1 - x)];
            let d = (0..4).map(|c| (p[c] - q[c]).abs()).fold(0.0, f32::max);
            worst = worst.max(d);
            if d > 1e-4 {
                off += 1;
            }
        }
    }
    assert!(
        a.rgba.iter().filter(|p| p[3] > 0.05).count() > 1000,
        "the image shows the grid"
    );
    assert!(
        off * 200 <= w * a.height,
        "{off} pixels differ by more than 1e-4"
    );
    assert!(worst <= 0.02, "worst difference {worst}");
}

/// The paper's literal waits deadlock on a curved grid (rays that see a
/// neighbour's face through a rasterisation tie at a shared edge wait for
/// it, while the neighbour's rays wait for them); with the tie re-pass and
/// the wait-cycle search every ray finishes, none is given up, and no
/// iteration ever stalls. The literal loop stops at the first iteration
/// that advances no ray and says how many never finished.
#[test]
fn literal_waits_deadlock_and_the_tie_repass_resolves_them() {
    let grid = synthetic::default_scene();
    let preset = presets::preset(PresetKind::DefaultScene, &grid);
    let mut config = FrameConfig::new(128, 128, preset.camera);
    config.integration.sample_distance = preset.sample_distance;
    let mut r = renderer(&grid);
    let (_, fixed) = r.render(&config, &preset.transfer).unwrap();
    assert_eq!(fixed.peel.stuck_rays, 0, "{fixed:?}");
    assert_eq!(fixed.peel.stuck_resolutions, 0, "{fixed:?}");
    assert!(
        fixed.peel.edge_tie_rays > 0,
        "this view has ties: {fixed:?}"
    );
    assert_eq!(fixed.peel.end, LoopEnd::Finished, "{fixed:?}");
    r.set_repairs(RepairSet::NONE);
    let (_, literal) = r.render(&config, &preset.transfer).unwrap();
    // More than a tenth of the rays end up waiting forever.
    assert!(literal.unfinished_rays * 10 > literal.rays, "{literal:?}");
    assert!(literal.peel.iterations < fixed.peel.iterations);
    // It stopped at its last iteration, for want of progress, and nothing
    // but the paper's rules ran.
    assert_eq!(
        literal.peel.end,
        LoopEnd::NoProgress {
            iteration: literal.peel.iterations,
            unfinished_rays: literal.unfinished_rays
        }
    );
    assert_eq!(
        literal.peel.stuck_rays, 0,
        "no repair gave up on a ray: {literal:?}"
    );
    assert_eq!(
        (
            literal.peel.edge_tie_passes,
            literal.peel.cpu_steps,
            literal.peel.watchdog_steps
        ),
        (0, 0, 0),
        "{literal:?}"
    );
}

/// The watchdog alone (rule D) bounds every wait, the tied rays' too: on
/// the scene where the literal waits deadlock, every ray finishes, by CPU
/// steps the watchdog ordered. (A cap of 2,000 iterations, far above the
/// few hundred this takes, turns a wait the watchdog missed into a failed
/// frame instead of a run to the loose stated bound.)
#[test]
fn the_watchdog_alone_finishes_what_the_literal_rules_leave() {
    let grid = synthetic::default_scene();
    let preset = presets::preset(PresetKind::DefaultScene, &grid);
    let mut config = FrameConfig::new(128, 128, preset.camera);
    config.integration.sample_distance = preset.sample_distance;
    let mut r = renderer(&grid);
    r.set_repairs(RepairSet::NONE.with(RepairKind::Watchdog, true));
    r.set_max_iterations(2000);
    let (_, s) = r.render(&config, &preset.transfer).unwrap();
    assert_eq!(s.peel.end, LoopEnd::Finished, "{s:?}");
    assert!(s.peel.watchdog_steps > 0, "{s:?}");
    assert_eq!((s.peel.edge_tie_passes, s.peel.cpu_steps), (0, 0), "{s:?}");
}

/// The embedded default scene (what `curvipeel render` shows) against the
/// exact CPU reference: the GL loop takes exactly the oracle's iterations
/// (the paper's schedule on exact paths), and no channel differs by one
/// 8-bit level (thresholds as in tests/render_datasets.rs).
#[test]
fn the_default_scene_agrees_with_the_reference_and_its_oracle() {
    use curvipeel::reference::{self, OracleOptions, Reentry, ReferenceMode, ReferenceOptions};
    let grid = synthetic::default_scene();
    let p = presets::preset(PresetKind::DefaultScene, &grid);
    let mesh = PeelingMesh::with_seams(&grid);
    let mut config = FrameConfig::new(128, 128, p.camera);
    config.integration.sample_distance = p.sample_distance;
    let options = ReferenceOptions::new(ReferenceMode::Sampled).with_reentry(Reentry::GlSingle);
    let exact = reference::render_with(&grid, &mesh, &p.transfer, &config, &options).unwrap();
    let schedule = reference::simulate(&exact.paths, &OracleOptions::as_rendered());
    let (image, stats) = PeelingRenderer::new(&grid, mesh)
        .unwrap()
        .render(&config, &p.transfer)
        .unwrap();
    assert_eq!(stats.peel.iterations, schedule.iterations);
    assert_eq!(stats.rays_with_reentry, exact.summary.rays_with_reentry);
    let e = curvipeel::metrics::compare(&image, &exact.image).unwrap();
    assert!(e.rgba.max_abs < 1.0 / 255.0, "{:?}", e.rgba);
}

#[test]
fn the_observer_sees_every_iteration_and_the_final_image() {
    let grid = ramp_box();
    let mut r = renderer(&grid);
    let mut seen = Vec::new();
    let mut last = None;
    let (image, stats) = r
        .render_observed(&oblique(&grid, 64), &ramp_tf(&grid), &mut |view| {
            assert!(!view.active_cells.is_empty());
            assert!(
                view.active_cells.windows(2).all(|w| w[0] < w[1]),
                "sorted, each cell once"
            );
            seen.push(view.iteration);
            last = Some(view.image.clone());
        })
        .unwrap();
    assert_eq!(seen, (1..=stats.peel.iterations).collect::<Vec<_>>());
    assert_eq!(last.as_ref().map(bits), Some(bits(&image)));
}

/// A depth or value format other than the default renders close to the
/// default, and differently from it: a setting the renderer ignored would
/// give the default's bits and fail here.
#[test]
fn other_depth_and_value_formats_render_close_to_the_default() {
    let grid = synthetic::warped(6, 5, 4, 0.15);
    let tf = ramp_tf(&grid);
    let base = oblique(&grid, 64);
    let mut r = renderer(&grid);
    let (reference, _) = r.render(&base, &tf).unwrap();
    let pixels = reference.rgba.len();
    // (depth, values, most mean opacity difference, fewest pixels that
    // differ in tenths of the image). Measured at 58c1a73 on llvmpipe:
    for (depth, values, tolerance, tenths) in [
        // 32-bit float depth moves segment ends by ~1e-7 of the depth
        // range: a mean opacity difference of 6.6e-9, bounded at 2e-8 (3×);
        // 853 of 4096 pixels (21 %) differ in some bit, required ≥ 10 %.
        (DepthFormat::Depth32F, ValueFormat::R32F, 2e-8, 1),
        // 8-bit values are off by up to half a step of the scalar range
        // (1/510): a mean opacity difference of 1.4e-4, bounded at 5e-4
        // (3.5×); 1975 of 4096 pixels (48 %) differ, required ≥ 30 %.
        (DepthFormat::Depth24, ValueFormat::Unorm8, 5e-4, 3),
    ] {
        let mut c = base.clone();
        c.depth_format = depth;
        c.value_format = values;
        let (img, _) = r.render(&c, &tf).unwrap();
        let mean: f64 = img
            .rgba
            .iter()
            .zip(&reference.rgba)
            .map(|(p, q)| (p[3] - q[3]).abs() as f64)
            .sum::<f64>()
            / pixels as f64;
        assert!(
            mean <= tolerance,
            "{depth:?} {values:?}: mean opacity difference {mean}"
        );
        let differing = img
            .rgba
            .iter()
            .zip(&reference.rgba)
            .filter(|(p, q)| p.map(f32::to_bits) != q.map(f32::to_bits))
            .count();
        assert!(
            differing * 10 >= tenths * pixels,
            "{depth:?} {values:?}: only {differing} of {pixels} pixels differ from the \
             default's: is the format ignored?"
        );
    }
}

#[test]
fn bad_frames_are_clear_errors() {
    let grid = ramp_box();
    let tf = ramp_tf(&grid);
    let mut r = renderer(&grid);
    let good = oblique(&grid, 32);
    let limit = r.gl_info().max_image_size();
    let cases: Vec<(FrameConfig, &str)> = vec![
        (
            FrameConfig {
                width: 0,
                ..good.clone()
            },
            "size:",
        ),
        (
            FrameConfig {
                height: limit + 1,
                ..good.clone()
            },
            "size:",
        ),
        (
            {
                let mut c = good.clone();
                c.integration.sample_distance = 0.0;
                c
            },
            "sample_distance:",
        ),
        (
            {
                let mut c = good.clone();
                c.integration.sample_distance = -1.0;
                c
            },
            "sample_distance:",
        ),
        (
            {
                let mut c = good.clone();
                c.integration.termination_opacity = 1.5;
                c
            },
            "termination:",
        ),
        (
            {
                let mut c = good.clone();
                c.camera.focal_point = c.camera.position;
                c
            },
            "position different from focal_point",
        ),
        (
            {
                // Looking away from the grid: no ray enters.
                let mut c = good.clone();
                let p = DVec3::from(c.camera.position);
                let f = DVec3::from(c.camera.focal_point);
                c.camera.focal_point = (p + (p - f)).to_array();
                c
            },
            "no ray enters",
        ),
    ];
    // The library names its settings (the CLI maps them to its flags).
    for (config, words) in cases {
        let e = r.render(&config, &tf).expect_err(words).to_string();
        assert!(e.contains(words), "expected \"{words}\" in: {e}");
    }
    // The renderer still works after the errors.
    r.render(&good, &tf).unwrap();
}

fn curvipeel(args: &[&str]) -> (bool, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_curvipeel"))
        .args(args)
        .output()
        .expect("runs the binary");
    (
        out.status.success(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

#[test]
fn the_cli_rejects_bad_input_with_a_message_and_a_nonzero_exit() {
    let dir = std::env::temp_dir().join(format!("curvipeel-render-cli-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let bad_json = dir.join("bad.json");
    std::fs::write(&bad_json, "{ not json").unwrap();
    let missing = dir.join("missing.json");
    let out = dir.join("x.png");
    let (bad_s, missing_s, out_s) = (
        bad_json.to_str().unwrap(),
        missing.to_str().unwrap(),
        out.to_str().unwrap(),
    );
    for (args, words) in [
        (vec!["render", "--tf", bad_s, "--out", out_s], "bad.json"),
        (
            vec!["render", "--tf", missing_s, "--out", out_s],
            "missing.json",
        ),
        (
            vec!["render", "--camera", bad_s, "--out", out_s],
            "bad.json",
        ),
        (vec!["render", "--size", "0", "--out", out_s], "--size"),
        (vec!["render", "--size", "20000", "--out", out_s], "--size"),
        (
            vec!["render", "--sample-distance", "-0.5", "--out", out_s],
            "--sample-distance",
        ),
        (vec!["render", "--depth", "16", "--out", out_s], "--depth"),
        (
            vec![
                "render",
                "--azimuth",
                "180",
                "--elevation",
                "0",
                "--zoom",
                "0",
                "--out",
                out_s,
            ],
            "--zoom",
        ),
    ] {
        let (ok, stderr) = curvipeel(&args);
        assert!(!ok, "{args:?} succeeded");
        assert!(
            stderr.contains(words),
            "{args:?}: stderr lacks \"{words}\": {stderr}"
        );
        assert!(!stderr.contains("panicked"), "{args:?} panicked: {stderr}");
    }
    assert!(!out.exists(), "no image is written on error");
}

/// Figure 4's passes on the hull of a box with a linear field, viewed
/// orthographically straight down z (cells 8 px wide, edges on pixel
/// edges): the ID pass shows the top face's triangles (rel 10/11 of the top
/// layer), the value pass the field on the top face at each pixel centre
/// (the GL interpolates linearly, so it matches x + 2y + 3z there up to f32
/// rounding, 1e-4 of values up to ~20), the depth one constant (a flat face
/// parallel to the image), and line mode lights a fraction of the pixels
/// the filled faces cover.
#[test]
fn figure_4_passes_ids_values_depth_and_lines() {
    let grid = ramp_box();
    let mut r = renderer(&grid);
    let centre = grid.bounds().center();
    let spec = CameraSpec {
        position: [centre.x, centre.y, 30.0],
        focal_point: centre.to_array(),
        view_up: [0.0, 1.0, 0.0],
        view_angle: 30.0,
        parallel_projection: true,
        parallel_scale: 3.0,
    };
    let config = FrameConfig::new(64, 48, spec);
    let hull = r.hull_triangles().to_vec();
    let (ids, depth) = r
        .draw_triangle_ids(&config, &hull, curvipeel::peel::PassState::ENTRY)
        .unwrap();
    let values = r
        .draw_triangle_values(&config, &hull, curvipeel::peel::PassState::ENTRY)
        .unwrap();
    let cam = r.camera(&config);
    let lattice = r.mesh().lattice;
    let mut filled = 0;
    for py in 0..48 {
        for px in 0..64 {
            let p = py * 64 + px;
            let (o, d) = cam.pixel_ray(px, py);
            let (o, d) = (o + cam.origin, d);
            // The ray meets z = 3 (the top face) at:
            let t = (3.0 - o.z) / d.z;
            let hit = o + t * d;
            let inside = hit.x > 0.0 && hit.x < 5.0 && hit.y > 0.0 && hit.y < 4.0;
            if !inside {
                assert_eq!(ids[p], curvipeel::gl::NO_TRIANGLE, "pixel ({px},{py})");
                continue;
            }
            filled += 1;
            let cell = lattice.cell_id(hit.x as usize, hit.y as usize, 2);
            assert!(
                ids[p] == 12 * cell + 10 || ids[p] == 12 * cell + 11,
                "pixel ({px},{py}): {}",
                ids[p]
            );
            let exact = hit.x + 2.0 * hit.y + 3.0 * hit.z;
            assert!(
                (values[p] as f64 - exact).abs() < 1e-4,
                "pixel ({px},{py}): {} vs {exact}",
                values[p]
            );
            assert_eq!(
                depth[p],
                depth[(24 * 64 + 32) as usize],
                "flat face, one depth"
            );
        }
    }
    assert_eq!(filled, 40 * 32, "5 × 4 cells of 8 × 8 px");
    let lines = r
        .draw_triangle_lines(&config, &hull, curvipeel::peel::Cull::Back)
        .unwrap();
    let lit: Vec<usize> = (0..lines.len())
        .filter(|&p| lines[p] != curvipeel::gl::NO_TRIANGLE)
        .collect();
    // One-pixel lines along two edges and the diagonal of each 8 × 8 px
    // face light about 3 of every 8 of its pixels: well under half of
    // them, and well over a quarter.
    assert!(
        lit.len() * 2 < filled && lit.len() * 4 > filled,
        "{} line pixels of {filled}",
        lit.len()
    );
}

#[test]
fn the_cli_renders_and_writes_the_stats_keys() {
    let dir = std::env::temp_dir().join(format!("curvipeel-render-ok-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let (png, json) = (dir.join("default.png"), dir.join("stats.json"));
    let out = Command::new(env!("CARGO_BIN_EXE_curvipeel"))
        .args([
            "render",
            "--size",
            "64x48",
            "--no-reentry",
            "--depth",
            "32f",
            "--values",
            "u8",
        ])
        .args(["--termination", "0.95", "--out"])
        .arg(&png)
        .arg("--stats")
        .arg(&json)
        .output()
        .expect("runs the binary");
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(
        stdout.contains("iterations") && stdout.contains("re-entry is off"),
        "{stdout}"
    );
    let img = image::open(&png).expect("a PNG").to_rgb8();
    assert_eq!((img.width(), img.height()), (64, 48));
    let stats: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&json).unwrap()).unwrap();
    // The keys issue 3 asks for.
    for key in [
        "iterations",
        "rendered_cells",
        "distinct_cells",
        "rays",
        "rays_with_reentry",
        "gl_s",
        "cpu_s",
        "total_s",
        "gl_percent",
        "cpu_percent",
        "memory_mb",
        "peak_rss_mb",
        "sample_distance",
        "width",
        "height",
        "skipped",
    ] {
        assert!(stats.get(key).is_some(), "stats lack {key}: {stats}");
    }
    assert_eq!(stats["width"], 64);
    assert!(stats["iterations"].as_u64().unwrap() > 0);
}
