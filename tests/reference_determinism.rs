//! Determinism: the same inputs give the same image bits and the same
//! paths, whatever the number of threads rayon uses.

use curvipeel::frame::FrameConfig;
use curvipeel::grid::synthetic;
use curvipeel::preprocess::PeelingMesh;
use curvipeel::reference::{self, ReferenceMode};
use curvipeel::scene::{CameraSpec, TransferFunction};

#[test]
fn one_thread_and_many_give_the_same_bits() {
    let grid = synthetic::default_scene();
    let mesh = PeelingMesh::new(&grid);
    let (lo, hi) = grid.scalar_range();
    let tf = TransferFunction::default_for_range(lo as f64, hi as f64, 0.5, 0.8);
    let spec = CameraSpec::framing(&grid.bounds())
        .azimuth(30.0)
        .elevation(25.0);
    let mut config = FrameConfig::new(64, 48, spec);
    config.integration.sample_distance = 0.02;
    for mode in [ReferenceMode::Sampled, ReferenceMode::Exact] {
        let many = reference::render(&grid, &mesh, &tf, &config, mode).unwrap();
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(1)
            .build()
            .unwrap();
        let one = pool.install(|| reference::render(&grid, &mesh, &tf, &config, mode).unwrap());
        assert_eq!(many.image, one.image, "{mode:?}");
        assert_eq!(many.paths, one.paths, "{mode:?}");
        assert!(many.summary.rays_hit > 500, "the view must show the scene");
    }
}
