//! Benchmark of the CPU reference (prints numbers; no timing is asserted):
//! 256×256 frames of the default scene, a 63³ rectilinear grid (Neghip's
//! geometry) and a warped grid of about LOX Post's cell count, in sampled and
//! exact mode, plus the schedule oracle on each.
//!
//! `cargo run --release --example reference_timing [-- SIZE]`
use curvipeel::frame::FrameConfig;
use curvipeel::grid::{synthetic, CurvilinearGrid};
use curvipeel::preprocess::PeelingMesh;
use curvipeel::reference::{self, oracle, Reentry, ReferenceMode, ReferenceOptions};
use curvipeel::scene::{CameraSpec, TransferFunction};
use std::time::Instant;

fn main() -> curvipeel::Result<()> {
    let size: usize = std::env::args()
        .nth(1)
        .and_then(|s| s.parse().ok())
        .unwrap_or(256);
    println!("threads {}", rayon::current_num_threads());
    let scenes: Vec<(&str, CurvilinearGrid)> = vec![
        ("default scene", synthetic::default_scene()),
        ("rectilinear 63^3", synthetic::rectilinear(63, 63, 63)),
        (
            "warped 47^3 (~Post's 102k cells)",
            synthetic::warped(47, 47, 47, 0.2),
        ),
    ];
    for (name, grid) in scenes {
        let t = Instant::now();
        let mesh = PeelingMesh::new(&grid);
        let prep = t.elapsed().as_secs_f64();
        let (lo, hi) = grid.scalar_range();
        let diag = grid.bounds().diagonal();
        // Opacity per unit length scaled so a ray through the whole grid
        // reaches about 1 − e⁻³ (some early termination, mostly full paths).
        let tf = TransferFunction::default_for_range(lo as f64, hi as f64, diag / 3.0, 0.95);
        let spec = CameraSpec::framing(&grid.bounds())
            .azimuth(30.0)
            .elevation(20.0);
        let mut config = FrameConfig::new(size, size, spec);
        config.integration.sample_distance = diag / 500.0;
        for mode in [ReferenceMode::Sampled, ReferenceMode::Exact] {
            let opts = ReferenceOptions::new(mode).with_reentry(Reentry::GlSingle);
            let f = reference::render_with(&grid, &mesh, &tf, &config, &opts)?;
            println!(
                "{name}: {} cells, {mode:?}: total {:.3} s (rays {:.3} s, mesh {:.3} s), rays hit {}, crossings {}, max/ray {}",
                grid.cell_count(),
                f.stats.total_s,
                f.stats.cpu_s,
                prep,
                f.summary.rays_hit,
                f.summary.crossings,
                f.summary.max_crossings_per_ray
            );
            if mode == ReferenceMode::Sampled {
                let t = Instant::now();
                let s = oracle::simulate(&f.paths, &oracle::OracleOptions::as_rendered());
                println!(
                    "  oracle: {} iterations, {} rendered cells, {} distinct, {:.3} s",
                    s.iterations,
                    s.rendered_cells,
                    s.distinct_cells,
                    t.elapsed().as_secs_f64()
                );
            }
        }
    }
    Ok(())
}
