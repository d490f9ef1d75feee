//! The paper's §4.1 count: "It takes 184 iterations to render the neghip …
//! for an almost diagonal view". Neghip is rectilinear with 63³ cells; only
//! its geometry decides the schedule when no ray terminates early, so the
//! grid here is `synthetic::rectilinear(63, 63, 63)` with a transparent
//! transfer function. The view was found by `examples/neghip_view_search.rs`
//! and is explained in reference/neghip_184.md.

use curvipeel::frame::FrameConfig;
use curvipeel::grid::synthetic;
use curvipeel::preprocess::PeelingMesh;
use curvipeel::reference::{
    self, oracle, Reentry, ReferenceFrame, ReferenceMode, ReferenceOptions,
};
use curvipeel::scene::{CameraSpec, TransferFunction};
use std::path::Path;

fn schedule(spec: CameraSpec) -> (ReferenceFrame, oracle::Schedule) {
    let grid = synthetic::rectilinear(63, 63, 63);
    let mesh = PeelingMesh::new(&grid);
    let tf = TransferFunction::constant([1.0; 3], 0.0);
    let config = FrameConfig::new(256, 256, spec);
    let opts = ReferenceOptions::new(ReferenceMode::Sampled).with_reentry(Reentry::GlSingle);
    let f = reference::render_with(&grid, &mesh, &tf, &config, &opts).unwrap();
    let s = oracle::simulate(&f.paths, &oracle::OracleOptions::as_rendered());
    (f, s)
}

/// The recorded view takes exactly the paper's 184 iterations, drawing every
/// one of the 250,047 cells. The count is not a single ray's length (the
/// longest crosses 122 cells) but the waiting of §3.3; it stays below the
/// Manhattan bound 187 because the perspective cone straddles the plane
/// d_x = 0 (rays run both ways in x), see the .md.
#[test]
fn recorded_view_takes_184_iterations() {
    let spec = CameraSpec::load(Path::new("reference/neghip_184.camera.json")).unwrap();
    let (f, s) = schedule(spec);
    assert_eq!(
        s.iterations,
        184,
        "{:?}",
        (s.rendered_cells, s.distinct_cells, s.longest_ray)
    );
    assert_eq!(s.distinct_cells, 63 * 63 * 63);
    assert_eq!(s.deadlocked_rays, 0);
    assert!(s.longest_ray < 184);
    let (mut left, mut right) = (0, 0);
    for py in 0..256 {
        for px in 0..256 {
            if f.paths[py * 256 + px].is_some() {
                let d = f.camera.pixel_ray(px, py).1;
                left += usize::from(d.x < 0.0);
                right += usize::from(d.x > 0.0);
            }
        }
    }
    println!(
        "recorded view: {} iterations, {} rendered cells, longest ray {}, rays with d_x<0: {left}, d_x>0: {right}",
        s.iterations, s.rendered_cells, s.longest_ray
    );
    assert!(left > 0 && right > 0, "the cone must straddle d_x = 0");
}

/// The diagonal view itself (azimuth 45°, elevation 35.26° from the default
/// framing), orthographic and perspective: every ray in one octant, and the
/// count is the maximal Manhattan distance, 3·63 − 2 = 187 (§4.1's rule).
#[test]
fn diagonal_view_takes_the_manhattan_bound() {
    let grid = synthetic::rectilinear(63, 63, 63);
    for parallel in [true, false] {
        let spec = CameraSpec {
            parallel_projection: parallel,
            ..CameraSpec::framing(&grid.bounds())
        }
        .azimuth(45.0)
        .elevation(35.26);
        let (_, s) = schedule(spec);
        println!(
            "diagonal, parallel {parallel}: {} iterations, {} rendered cells, longest ray {}",
            s.iterations, s.rendered_cells, s.longest_ray
        );
        assert_eq!(s.iterations, 187, "parallel {parallel}");
    }
}
