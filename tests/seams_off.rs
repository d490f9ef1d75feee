//! `--seams on|off` on the closed form of a small periodic grid: an annulus
//! of 2 × 8 × 1 cells (r ∈ [1, 2], z ∈ [0, 1]; node plane j = 8 repeats
//! j = 0, the seam is the half-plane y = 0, x ∈ [1, 2]), seen in parallel
//! projection straight along −y, so every pixel's ray is the line
//! (x, ·, z) with x and z known in closed form.
//!
//! The geometry: a ray with 1 < x < 2 and 0 < z < 1 meets the plane y = 0
//! inside the seam quadrilateral (the inner octagon's rightmost point is
//! its vertex (1, 0), the outer one's (2, 0), so no such ray meets the hole
//! and each is inside the annulus at y = 0). With the seam joined it
//! crosses from cell j = 0 into j = 7 there; with the seam off it leaves
//! the grid there and its only later front-facing hull face is the seam
//! face of j = 7 at the same place, so §3.2's GL_GREATER pass (the
//! farthest entry) re-enters it exactly there. No other ray touches the
//! seam. So the count is the pixel centres with x ∈ (1, 2), z ∈ (0, 1).
//!
//! Needs EGL + Mesa for the GL half; fails loudly without them.

use curvipeel::frame::FrameConfig;
use curvipeel::grid::{multiblock, stiff, CurvilinearGrid};
use curvipeel::peel::PeelingRenderer;
use curvipeel::preprocess::seams::SeamMode;
use curvipeel::preprocess::PeelingMesh;
use curvipeel::reference::{self, oracle, Reentry, ReferenceMode, ReferenceOptions};
use curvipeel::scene::{CameraSpec, TransferFunction};

const CELLS: [usize; 3] = [2, 8, 1];
/// Image size and half-height of the parallel view: pixel centres at
/// ±(2m + 1)·h/N from the view axis, never on an edge of the seam's
/// triangles (x = 1, 1.5, 2; z = 0, 1; the diagonals z = 2(x − 1) and
/// z = 2(x − 1.5)), nor on the edge-on planes x = 0, z = 0, z = 1.
const N: usize = 32;
const HALF_HEIGHT: f64 = 2.5;

fn annulus() -> CurvilinearGrid {
    stiff::o_grid(CELLS, 1.0, 2.0, 1.0)
}

/// Looking along −y at the annulus' centre, view up +z.
fn config() -> FrameConfig {
    let camera = CameraSpec {
        position: [0.0, 10.0, 0.5],
        focal_point: [0.0, 0.0, 0.5],
        view_up: [0.0, 0.0, 1.0],
        view_angle: 30.0,
        parallel_projection: true,
        parallel_scale: HALF_HEIGHT,
    };
    let mut c = FrameConfig::new(N, N, camera);
    c.integration.sample_distance = 0.05;
    c
}

/// The closed form: pixel centres at offsets (m + ½)·2h/N, m ∈ −N/2..N/2,
/// from the focal point, along x (the set is symmetric, so which way the
/// image's x axis points does not matter) and along z.
fn seam_rays_of_the_geometry() -> usize {
    let centres: Vec<f64> = (0..N)
        .map(|m| (m as f64 + 0.5 - N as f64 / 2.0) * 2.0 * HALF_HEIGHT / N as f64)
        .collect();
    let columns = centres.iter().filter(|&&x| 1.0 < x && x < 2.0).count();
    let rows = centres
        .iter()
        .filter(|&&dz| 0.0 < 0.5 + dz && 0.5 + dz < 1.0)
        .count();
    columns * rows
}

/// A transparent transfer function: no ray terminates early.
fn transparent() -> TransferFunction {
    TransferFunction::constant([1.0; 3], 0.0)
}

/// (rays ending at the seam, of them re-entering there, rays crossing it
/// from j = 0 into j = 7 inside the grid), from the reference's paths with
/// the GL's one re-entry.
fn reference_counts(grid: &CurvilinearGrid, mesh: &PeelingMesh) -> (usize, usize, usize) {
    let options = ReferenceOptions::new(ReferenceMode::Exact).with_reentry(Reentry::GlSingle);
    let frame = reference::render_with(grid, mesh, &transparent(), &config(), &options)
        .unwrap_or_else(|e| panic!("{e}"));
    let j = |cell: u32| mesh.lattice.cell_coords(cell)[1];
    let (mut ended, mut reentered, mut crossed) = (0, 0, 0);
    for p in frame.paths.iter().flatten() {
        ended += usize::from(reference::ends_at_open_seam(p, mesh));
        reentered += usize::from(reference::reenters_at_open_seam(p, mesh));
        crossed += usize::from(p.crossings.windows(2).any(|w| {
            w[0].followed
                && w[1].followed
                && w[0].entry == w[1].entry
                && j(w[0].cell) == 0
                && j(w[1].cell) == CELLS[1] - 1
        }));
    }
    (ended, reentered, crossed)
}

#[test]
fn the_annulus_has_the_closed_form_count_of_seam_rays() {
    let expected = seam_rays_of_the_geometry();
    // 7 columns (x = 1.016 … 1.953) × 6 rows (z = 0.11 … 0.89).
    assert_eq!(expected, 7 * 6);
    let grid = annulus();
    let joined = PeelingMesh::with_seam_mode(&grid, SeamMode::On);
    let open = PeelingMesh::with_seam_mode(&grid, SeamMode::Off);
    // The seam: 2 × 1 face pairs, joined in one mesh, on the hull in the other.
    assert_eq!(
        joined.seams.report().matched_face_pairs,
        CELLS[0] * CELLS[2]
    );
    assert!(joined.open_seams.is_empty());
    assert!(open.seams.is_empty(), "{:?}", open.seams.report());
    assert_eq!(
        open.open_seams.report().matched_face_pairs,
        CELLS[0] * CELLS[2]
    );
    assert_eq!(open.seams.report().open_face_pairs, CELLS[0] * CELLS[2]);
    assert_eq!(
        open.hull_triangles().len(),
        PeelingMesh::new(&grid).hull_triangles().len()
    );
    assert_eq!(open.seam_mode(), SeamMode::Off);
    // Seams on: no ray ends at the seam; the geometry's rays cross it.
    assert_eq!(reference_counts(&grid, &joined), (0, 0, expected));
    // Seams off: they end there and re-enter there; none crosses inside.
    assert_eq!(reference_counts(&grid, &open), (expected, expected, 0));
}

/// The GL loop sees the same: opening the seam gives exactly the
/// geometry's rays a re-entry (the rays through the hole have one either
/// way), and its iterations and rendered cells stay the oracle's.
#[test]
fn the_gl_loop_re_enters_at_the_open_seam_as_the_oracle_says() {
    let grid = annulus();
    let config = config();
    let tf = transparent();
    let mut with_reentry = Vec::new();
    for mode in SeamMode::ALL {
        let mesh = PeelingMesh::with_seam_mode(&grid, mode);
        let options = ReferenceOptions::new(ReferenceMode::Sampled).with_reentry(Reentry::GlSingle);
        let frame = reference::render_with(&grid, &mesh, &tf, &config, &options)
            .unwrap_or_else(|e| panic!("{e}"));
        let s = oracle::simulate(&frame.paths, &oracle::OracleOptions::as_rendered());
        let mut gl = PeelingRenderer::new(&grid, mesh).unwrap_or_else(|e| panic!("{e}"));
        let (_, stats) = gl.render(&config, &tf).unwrap_or_else(|e| panic!("{e}"));
        assert_eq!(
            (stats.peel.iterations, stats.peel.rendered_cells),
            (s.iterations, s.rendered_cells),
            "seams {mode}: GL against the oracle"
        );
        with_reentry.push(stats.rays_with_reentry);
    }
    assert_eq!(
        with_reentry[1] - with_reentry[0],
        seam_rays_of_the_geometry(),
        "rays with a re-entry, seams on / off: {with_reentry:?}"
    );
}

/// Seams off leaves only a block's own seam open: split radially into two
/// blocks (i = 0..1 and 1..2), the interface at r = 1.5 stays joined
/// (8 × 1 face pairs), and each block's seam face opens (1 pair each).
#[test]
fn block_interfaces_stay_joined_with_the_seams_off() {
    let whole = annulus();
    let blocks = multiblock::split_at_planes(&whole, 0, &[1]).unwrap();
    let parts = multiblock::assemble(whole.name(), whole.kind(), blocks, whole.scalar_name())
        .unwrap_or_else(|e| panic!("{e}"));
    let on = PeelingMesh::with_seam_mode(&parts, SeamMode::On)
        .seams
        .report();
    let off = PeelingMesh::with_seam_mode(&parts, SeamMode::Off);
    assert_eq!(on.matched_face_pairs, CELLS[1] * CELLS[2] + 2);
    assert_eq!(off.seams.report().matched_face_pairs, CELLS[1] * CELLS[2]);
    assert_eq!(off.seams.report().open_face_pairs, 2);
    assert_eq!(off.open_seams.report().matched_face_pairs, 2);
}

#[test]
fn the_flag_names_itself_when_wrong() {
    assert_eq!(SeamMode::parse("off", "--seams").unwrap(), SeamMode::Off);
    let e = SeamMode::parse("maybe", "--seams").unwrap_err().to_string();
    assert!(e.contains("--seams") && e.contains("maybe"), "{e}");
}
