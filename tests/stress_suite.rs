//! Issue 6's stress suite: every stiff or extreme case (src/harness/stress.rs)
//! rendered by the GL peeling loop and by the exact CPU reference at 64²,
//! with the table printed. A case fails when its frame errors, panics,
//! passes its iteration bound, gives up a ray or exceeds its stated error
//! bound (each bound and its reason are in harness::stress). Needs GL (Mesa
//! llvmpipe + EGL); without it the first render fails with what to install.

use curvipeel::harness::stress;

/// 64²: small enough for the whole table in seconds on 2 cores, large
/// enough that every case has hundreds of rays.
const SIZE: usize = 64;

#[test]
fn every_stress_case_terminates_within_its_bounds() {
    let rows: Vec<_> = stress::cases(SIZE).iter().map(stress::run_case).collect();
    let table = stress::table(&rows);
    println!("{table}");
    assert!(rows.iter().all(|r| r.passed()), "{table}");
    // Every case rendered rays (an empty view would pass vacuously).
    for r in &rows {
        assert!(r.rays > 0, "{}: no ray entered the grid", r.name);
    }
}

/// Issue 6.6: the grid at 1e6 from the origin renders like the same grid at
/// the origin. Both go through `gl_positions` (re-centred in f64), so the
/// f32 coordinates the GL sees are identical up to the rounding of the
/// re-centring subtraction (1e6 − 1e6 + 1e-3·p is exact to ~1e-10 of a
/// cell): the images must agree to less than one 8-bit level.
#[test]
fn far_from_the_origin_renders_like_at_the_origin() {
    let d = stress::offset_pair(SIZE).unwrap();
    println!("offset 1e6 vs origin: max |d| = {d:.3e}");
    assert!(d < 1.0 / 255.0, "max difference {d}");
}

/// Issue 6.1: the dented grid's non-convex cells are found at the default
/// tolerance (a dent of 0.1 folds by 0.099 > 1e-2; stiff::dented says half
/// of the 16 cells fold).
#[test]
fn dented_cells_are_classified_non_convex() {
    let g = curvipeel::grid::stiff::dented(4, 4, 0.1);
    let (default, fine) = stress::non_convex_counts(&g);
    assert_eq!(
        default,
        curvipeel::grid::stiff::dented_non_convex_cells(4, 4).len()
    );
    assert!(fine >= default);
}

/// Issue 6.3, and a check that the suite can fail: without the hull entry
/// peel (§3.2's single GREATER re-entry) the serpentine's middle layers are
/// skipped, far beyond the case's bound.
#[test]
fn the_serpentine_needs_every_reentry() {
    let mut cases = stress::cases(SIZE);
    let case = cases
        .iter_mut()
        .find(|c| c.name.starts_with("serpentine"))
        .expect("the serpentine case");
    case.every_reentry = false;
    let row = stress::run_case(case);
    println!(
        "serpentine with one re-entry: max |d| = {:.3e}",
        row.max_abs
    );
    assert!(row.max_abs > 10.0 * case.max_abs, "{row:?}");
}

/// Issue 6.5: past its iteration bound a frame ends with an error, never a
/// hang: a bound of 2 on a view that takes 5 iterations (see the table).
#[test]
fn past_the_iteration_bound_the_frame_fails() {
    let cases = stress::cases(SIZE);
    let case = cases
        .iter()
        .find(|c| c.name.starts_with("long thin"))
        .expect("the long_thin case");
    let (_, gl, stats) = stress::render_gl(case).unwrap();
    assert!(stats.peel.iterations > 2, "{stats:?}");
    assert!(gl.iteration_bound() >= stats.peel.iterations);
    let mut gl = curvipeel::peel::PeelingRenderer::new(
        &case.grid,
        curvipeel::peel::mesh_for_rendering(&case.grid),
    )
    .unwrap();
    gl.set_max_iterations(2);
    let err = gl.render(&case.config, &case.tf).unwrap_err().to_string();
    assert!(err.contains("bound of 2 iterations"), "{err}");
}

/// stiff::dented_interior: a node pushed down by 0.3 is inward for the
/// layer-0 cells below it and outward for the layer-1 cells above. A
/// corner pushed inward *on* the face's q0–q2 diagonal folds a valley
/// (`dented`'s cells i ≡ j mod 2); pushed outward *off* the diagonal it
/// folds a valley too (the face bends along the diagonal towards the cell). So layer 0 is
/// non-convex at i ≡ j, layer 1 at i ≢ j: 8 + 8 of the 32 cells.
#[test]
fn dented_interior_has_valleys_in_both_layers() {
    let g = curvipeel::grid::stiff::dented_interior(4, 4, 0.3);
    let mesh = curvipeel::preprocess::PeelingMesh::new(&g);
    let tol = curvipeel::preprocess::convexity::ConvexityTolerance::for_grid(
        &g,
        curvipeel::preprocess::convexity::ConvexityTolerance::DEFAULT_RELATIVE,
    );
    let found = curvipeel::preprocess::convexity::classify(&g, &mesh, tol).non_convex;
    let mut expected: Vec<u32> = curvipeel::grid::stiff::dented_non_convex_cells(4, 4);
    expected.extend(
        (0..16u32)
            .filter(|c| (c % 4) % 2 != (c / 4) % 2)
            .map(|c| 16 + c),
    );
    assert_eq!(found, expected);
}

/// `stress --check` at the recorded size (96) exits 0: every case's
/// iterations and rendered cells lie in the bounds of
/// reference/stress_recorded.json (measured on llvmpipe and softpipe and
/// on views turned 1–2°); at another size it refuses, naming it.
#[test]
fn stress_check_holds_at_the_recorded_size() {
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_curvipeel"))
        .args(["stress", "--check"])
        .output()
        .unwrap();
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(
        out.status.success(),
        "{text}{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let recorded = stress::cases(96).len();
    assert_eq!(
        text.lines().filter(|l| l.starts_with("check ")).count(),
        2 * recorded,
        "{text}"
    );
    assert!(!text.contains("OUTSIDE"), "{text}");
    let refused = std::process::Command::new(env!("CARGO_BIN_EXE_curvipeel"))
        .args(["stress", "--check", "--size", "64", "--item", "7"])
        .output()
        .unwrap();
    assert!(!refused.status.success());
    assert!(String::from_utf8_lossy(&refused.stderr).contains("--size 96"));
}
