//! The schedule oracle on rectilinear grids, where the paper states the
//! iteration count (§4.1): the cells along the axis for an axis view, and
//! the maximal Manhattan distance for other views.

use curvipeel::frame::FrameConfig;
use curvipeel::grid::synthetic;
use curvipeel::preprocess::PeelingMesh;
use curvipeel::reference::{self, oracle, ReferenceMode};
use curvipeel::scene::{CameraSpec, TransferFunction};
use glam::DVec3;

/// Transparent: no early termination, every ray runs through the grid.
fn clear() -> TransferFunction {
    TransferFunction::constant([1.0; 3], 0.0)
}

/// An n×m×k grid viewed orthographically along each axis: every ray crosses
/// one column, all columns advance together, so the loop takes exactly the
/// number of cells along the axis, each iteration draws one full layer, and
/// every cell is drawn once.
#[test]
fn axis_view_takes_the_cells_along_the_axis() {
    let dims = [5usize, 4, 3];
    let grid = synthetic::rectilinear(dims[0], dims[1], dims[2]);
    let mesh = PeelingMesh::new(&grid);
    let b = grid.bounds();
    // Cameras written out along each axis; the whole camera is moved off the
    // grid's symmetry planes so that no pixel centre lies on a grid plane.
    let shift = DVec3::new(0.0123, -0.0171, 0.0093);
    let ortho = |eye: [f64; 3], up: [f64; 3]| CameraSpec {
        position: (b.center() + shift + DVec3::from(eye)).to_array(),
        focal_point: (b.center() + shift).to_array(),
        view_up: up,
        view_angle: 30.0,
        parallel_projection: true,
        parallel_scale: 0.5 * b.diagonal(),
    };
    // (view, axis along which it looks)
    for (spec, axis) in [
        (ortho([0.0, 0.0, 20.0], [0.0, 1.0, 0.0]), 2),
        (ortho([0.0, 0.0, -20.0], [0.0, 1.0, 0.0]), 2),
        (ortho([20.0, 0.0, 0.0], [0.0, 1.0, 0.0]), 0),
        (ortho([-20.0, 0.0, 0.0], [0.0, 0.0, 1.0]), 0),
        (ortho([0.0, 20.0, 0.0], [1.0, 0.0, 0.0]), 1),
        (ortho([0.0, -20.0, 0.0], [0.0, 0.0, 1.0]), 1),
    ] {
        let config = FrameConfig::new(64, 64, spec);
        let f = reference::render(&grid, &mesh, &clear(), &config, ReferenceMode::Sampled).unwrap();
        let s = oracle::simulate(&f.paths, &oracle::OracleOptions::gl());
        let layer = grid.cell_count() / dims[axis];
        assert_eq!(s.iterations, dims[axis], "axis {axis}: {s:?}");
        assert_eq!(
            s.active_per_iteration,
            vec![layer; dims[axis]],
            "axis {axis}"
        );
        assert_eq!(s.rendered_cells, grid.cell_count());
        assert_eq!(s.distinct_cells, grid.cell_count());
        assert_eq!(s.waits, 0);
    }
}

/// The Manhattan level of a cell for rays whose direction has signs `sign`:
/// 1 + the number of unit steps from the nearest corner cell.
fn level(c: [usize; 3], dims: [usize; 3], sign: [bool; 3]) -> usize {
    1 + (0..3)
        .map(|a| if sign[a] { c[a] } else { dims[a] - 1 - c[a] })
        .sum::<usize>()
}

/// §4.1: on a rectilinear grid the iteration count is bounded by the
/// maximal Manhattan distance. With every ray's direction in one octant,
/// each step of a ray raises its cell's level (1 + Manhattan distance from
/// the nearest corner) by one, and a ray only ever waits for rays that lag
/// further behind their level; the ray that lags most therefore never waits,
/// and no ray holds a cell of level L after iteration L. So
///
///   longest ray ≤ iterations ≤ max level over the cells drawn,
///
/// the first because a ray crosses at most one cell per iteration. The
/// paper's "equal to the maximum Manhattan distance" is the upper bound
/// reached, and it is asserted too: a ray waits whenever a cell it passed is
/// held by a ray behind it, so the lag of the ray that entered at the nearest
/// corner spreads through every cell that rays share, sideways as well as
/// along the rays — even a near-axis view, whose rays cross only 7 cells,
/// takes the full 17 iterations of an 8×6×5 grid. Equality needs every kind
/// of step to occur all over the grid: with a small direction component the
/// lag spreads only where rays happen to cross that axis's planes (the
/// near-axis view of the 20×7×3 grid takes 13 iterations, not 28), so it is
/// asserted for the oblique views only. Checked on several grids and views,
/// orthographic and perspective, at 96².
#[test]
fn manhattan_distance_bounds_the_iterations() {
    let mut checked = 0;
    let mut equal = 0;
    for dims in [[8usize, 6, 5], [12, 12, 12], [20, 7, 3]] {
        let grid = synthetic::rectilinear(dims[0], dims[1], dims[2]);
        let mesh = PeelingMesh::new(&grid);
        // (azimuth, elevation, projections): a perspective view needs every
        // ray in one octant, so the near-axis view is orthographic only.
        let views = [
            (30.0, 20.0, &[true, false][..]),
            (45.0, 35.26, &[true, false][..]),
            (-70.0, 24.0, &[true, false][..]),
            (160.0, -50.0, &[true, false][..]),
            (10.0, 5.0, &[true][..]),
        ];
        for (az, el, projections) in views {
            for &parallel in projections {
                let spec = CameraSpec {
                    parallel_projection: parallel,
                    ..CameraSpec::framing(&grid.bounds())
                        .azimuth(az)
                        .elevation(el)
                };
                let config = FrameConfig::new(96, 96, spec);
                let f = reference::render(&grid, &mesh, &clear(), &config, ReferenceMode::Sampled)
                    .unwrap();
                // The octant of every ray (the bound needs one octant).
                let mut signs = None;
                let mut one_octant = true;
                for py in 0..96 {
                    for px in 0..96 {
                        if f.paths[py * 96 + px].is_some() {
                            let d = f.camera.pixel_ray(px, py).1;
                            let s = [d.x > 0.0, d.y > 0.0, d.z > 0.0];
                            one_octant &= *signs.get_or_insert(s) == s;
                        }
                    }
                }
                let what = format!("{dims:?} az {az} el {el} parallel {parallel}");
                let s = oracle::simulate(&f.paths, &oracle::OracleOptions::gl());
                assert!(s.longest_ray <= s.iterations, "{what}");
                if !one_octant {
                    // A wide perspective cone on a flat grid: levels are not
                    // monotone along every ray, the bound does not apply.
                    println!(
                        "{what}: iterations {} (rays in several octants)",
                        s.iterations
                    );
                    continue;
                }
                let sign = signs.unwrap();
                let max_level = f
                    .paths
                    .iter()
                    .flatten()
                    .flat_map(|p| p.crossings.iter())
                    .map(|c| level(mesh.lattice.cell_coords(c.cell), dims, sign))
                    .max()
                    .unwrap();
                println!(
                    "{what}: iterations {} longest ray {} max Manhattan level {max_level} waits {}",
                    s.iterations, s.longest_ray, s.waits
                );
                assert!(
                    s.iterations <= max_level,
                    "{what}: {} > {max_level}",
                    s.iterations
                );
                // Equality where the view crosses planes of every axis at a
                // fair rate (each |direction component| ≥ 0.2): then every
                // kind of step occurs in every region of the grid.
                let d = (DVec3::from(spec.focal_point) - DVec3::from(spec.position)).normalize();
                if d.abs().min_element() >= 0.2 {
                    assert_eq!(s.iterations, max_level, "{what}: the paper's equality");
                    equal += 1;
                }
                checked += 1;
                assert_eq!(s.deadlocked_rays, 0);
            }
        }
    }
    // 3 grids × 9 views, less the few whose perspective cone spans octants.
    assert!(
        checked >= 24,
        "only {checked} views had all rays in one octant"
    );
    assert!(equal >= 18, "equality checked on {equal} views only");
}
