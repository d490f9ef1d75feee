//! Time per 256×256 frame of the parallel peeling renderer and its GL/CPU
//! split: Blunt Fin (Table 1 (a)) and the embedded default scene, with
//! their presets. A benchmark prints numbers; it asserts nothing about
//! speed. Run: `cargo bench --bench frame` (needs EGL + Mesa and, for Blunt
//! Fin, ../shared/data or $CURVIPEEL_DATA_DIR).

use curvipeel::frame::{FrameConfig, FrameStats};
use curvipeel::grid::datasets::{self, Dataset};
use curvipeel::grid::{synthetic, CurvilinearGrid};
use curvipeel::peel::PeelingRenderer;
use curvipeel::preprocess::PeelingMesh;
use curvipeel::scene::presets::{preset, PresetKind};

const SIZE: usize = 256;
const FRAMES: usize = 7;

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

fn bench(name: &str, grid: &CurvilinearGrid, kind: PresetKind) {
    let p = preset(kind, grid);
    let mut renderer = match PeelingRenderer::new(grid, PeelingMesh::with_seams(grid)) {
        Ok(r) => r,
        Err(e) => {
            eprintln!("{e}");
            std::process::exit(1);
        }
    };
    let mut config = FrameConfig::new(SIZE, SIZE, p.camera);
    config.integration.sample_distance = p.sample_distance;
    // One frame to warm up (shader JIT, buffer growth), then FRAMES timed.
    renderer
        .render(&config, &p.transfer)
        .expect("warm-up frame");
    let frames: Vec<FrameStats> = (0..FRAMES)
        .map(|_| renderer.render(&config, &p.transfer).expect("frame").1)
        .collect();
    let total = median(frames.iter().map(|s| s.total_s).collect());
    let gl = median(frames.iter().map(|s| s.gl_s).collect());
    let cpu = median(frames.iter().map(|s| s.cpu_s).collect());
    let s = &frames[0];
    println!(
        "{name:<24} {SIZE}x{SIZE}: {:7.1} ms/frame (median of {FRAMES}; GL {:6.1} ms = {:4.1} %, CPU {:6.1} ms = {:4.1} %), \
         {} iterations, {} rendered cells, {} rays, sample distance {:.3}, memory {:.2} MB",
        1e3 * total,
        1e3 * gl,
        100.0 * gl / (gl + cpu),
        1e3 * cpu,
        100.0 * cpu / (gl + cpu),
        s.iterations,
        s.rendered_cells,
        s.rays,
        s.sample_distance,
        s.memory_mb
    );
}

fn main() {
    println!("renderer: {}", {
        let ctx = curvipeel::gl::GlContext::new().unwrap_or_else(|e| {
            eprintln!("{e}");
            std::process::exit(1)
        });
        ctx.info().renderer.clone()
    });
    bench(
        "default scene",
        &synthetic::default_scene(),
        PresetKind::DefaultScene,
    );
    let dir = datasets::data_dir(None);
    match datasets::load(Dataset::BluntFin, &dir) {
        Ok(grid) => bench("Blunt Fin (Table 1 a)", &grid, PresetKind::BluntFin),
        Err(e) => {
            eprintln!("Blunt Fin: {e}");
            std::process::exit(1);
        }
    }
    println!("Table 1 (a), GeForce4 4200 Go: 1100 ms/frame (GPU 620 ms = 56.4 %, CPU 480 ms = 43.6 %), 75 iterations, 48,275 rendered cells");
}
