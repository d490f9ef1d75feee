//! The fast frame draws and integrates differently from the paper, never
//! decides differently: each drawing option (one draw into two
//! attachments instead of the paper's two passes, the CPU exit-face cull,
//! the scissor box of the live rays) gives the very same image bits and
//! counts as the paper's drawing; the rays stepped in parallel give the
//! same bits on any thread count; and closed-form integration brings the
//! frame closer to the exact reference than the paper's sampling does.
//!
//! Needs EGL + Mesa and the datasets: fails loudly, naming the Debian
//! packages or saying where the data goes, when either is missing.

mod common;

use common::differing_pixels;
use curvipeel::frame::{FrameConfig, FrameStats, ValueFormat};
use curvipeel::grid::datasets::{self, Dataset};
use curvipeel::integrate::IntegrationMethod;
use curvipeel::metrics;
use curvipeel::peel::{mesh_for_rendering, PassCount, PeelingRenderer, Pipeline};
use curvipeel::reference::{self, Reentry, ReferenceMode, ReferenceOptions};
use curvipeel::scene::presets::{preset, PresetKind};
use curvipeel::scene::TransferFunction;

/// 128² keeps each frame well under a second; every option still meets
/// thousands of rays, edge ties, re-entries (LOX Post) and the seam.
const SIZE: usize = 128;

fn setup(dataset: Dataset) -> (PeelingRenderer, FrameConfig, TransferFunction) {
    let grid = datasets::load(dataset, &common::data()).unwrap_or_else(|e| panic!("{e}"));
    let p = preset(PresetKind::from_dataset_name(dataset.key()), &grid);
    let renderer =
        PeelingRenderer::new(&grid, mesh_for_rendering(&grid)).unwrap_or_else(|e| panic!("{e}"));
    let mut config = FrameConfig::new(SIZE, SIZE, p.camera);
    config.integration.sample_distance = p.sample_distance;
    (renderer, config, p.transfer)
}

fn counts(s: &FrameStats) -> (usize, usize, usize, usize, usize) {
    (
        s.peel.iterations,
        s.peel.rendered_cells,
        s.rays,
        s.peel.edge_tie_passes,
        s.peel.cpu_steps,
    )
}

/// Bit-identical, no tolerance: none of the options may change what any
/// ray sees. One draw writes the same fragments as the two passes (same
/// triangles, same order, same depth test); the CPU cull removes only
/// triangles the GL would cull; the scissor only leaves out pixels no live
/// ray reads.
#[test]
fn each_drawing_option_gives_the_papers_bits() {
    for (dataset, value_formats) in [
        (
            Dataset::BluntFin,
            &[ValueFormat::R32F, ValueFormat::Unorm8][..],
        ),
        (Dataset::Post, &[ValueFormat::R32F][..]),
    ] {
        let (mut renderer, mut config, tf) = setup(dataset);
        for &values in value_formats {
            config.value_format = values;
            for method in [IntegrationMethod::Sampled, IntegrationMethod::ClosedForm] {
                config.integration.method = method;
                renderer.set_pipeline(Pipeline::LITERAL);
                let (paper, paper_stats) = renderer.render(&config, &tf).unwrap();
                let variants = [
                    (
                        "one draw",
                        Pipeline {
                            passes: PassCount::One,
                            ..Pipeline::LITERAL
                        },
                    ),
                    (
                        "CPU cull",
                        Pipeline {
                            cpu_cull: true,
                            ..Pipeline::LITERAL
                        },
                    ),
                    (
                        "scissor",
                        Pipeline {
                            scissor: true,
                            ..Pipeline::LITERAL
                        },
                    ),
                    ("all (the default)", Pipeline::default()),
                ];
                for (name, pipeline) in variants {
                    renderer.set_pipeline(pipeline);
                    let (image, stats) = renderer.render(&config, &tf).unwrap();
                    let what = format!("{dataset} {values:?} {method:?}, {name}");
                    assert_eq!(differing_pixels(&paper, &image), 0, "{what}: pixels differ");
                    assert_eq!(counts(&paper_stats), counts(&stats), "{what}: counts");
                    if pipeline.cpu_cull {
                        // Half the triangles of an active cell face the eye;
                        // the margin keeps the near-edge-on ones (many in
                        // Blunt Fin's thin boundary-layer cells: 66 % are
                        // drawn at 128², against 50 % on Neghip at 256²), so
                        // the cull must leave out at least a fifth.
                        assert!(
                            stats.peel.drawn_triangles < paper_stats.peel.drawn_triangles * 8 / 10,
                            "{what}: the cull drew {} of {} triangles",
                            stats.peel.drawn_triangles,
                            paper_stats.peel.drawn_triangles
                        );
                    }
                    if pipeline.scissor {
                        assert!(
                            stats.peel.pass_pixels < paper_stats.peel.pass_pixels,
                            "{what}: scissor"
                        );
                    }
                }
            }
        }
    }
}

/// The rays of an iteration are stepped on rayon's threads; each reads
/// only its own pixel and writes only itself, so 1, 2 and 3 threads give
/// the same bits (no tolerance).
#[test]
fn same_bits_on_any_rayon_thread_count() {
    let (mut renderer, config, tf) = setup(Dataset::Post);
    let mut images = Vec::new();
    for threads in [1, 2, 3] {
        renderer.set_threads(Some(threads)).unwrap();
        let (image, stats) = renderer.render(&config, &tf).unwrap();
        images.push((threads, image, counts(&stats)));
    }
    for (threads, image, c) in &images[1..] {
        assert_eq!(
            differing_pixels(&images[0].1, image),
            0,
            "{threads} threads vs 1"
        );
        assert_eq!(images[0].2, *c, "{threads} threads vs 1: counts");
    }
}

/// Against the exact reference (same paths as the GL's single re-entry,
/// adaptive quadrature to 1e-9 per piece), the closed-form frame's RGBA
/// RMSE must stay below 0.01/255 (3.9e-5: the fast-frame issue's bound;
/// what is left is the 24-bit depth quantisation of entry and exit
/// distances and f32 data values, measured at 3e-7–5e-7 on the VTK
/// benchmark views at 256²), and below the paper's sampling at the same
/// sample distance (which adds its sampling error on top).
#[test]
fn closed_form_is_closer_to_the_exact_reference_than_sampling() {
    for dataset in [Dataset::BluntFin, Dataset::Post] {
        let (mut renderer, mut config, tf) = setup(dataset);
        let grid = renderer.grid().clone();
        let truth = reference::render_with(
            &grid,
            renderer.mesh(),
            &tf,
            &config,
            &ReferenceOptions::new(ReferenceMode::Exact).with_reentry(Reentry::GlSingle),
        )
        .unwrap();
        let mut rmse = Vec::new();
        for method in [IntegrationMethod::ClosedForm, IntegrationMethod::Sampled] {
            config.integration.method = method;
            let (image, _) = renderer.render(&config, &tf).unwrap();
            rmse.push(metrics::compare(&image, &truth.image).unwrap().rgba.rmse);
        }
        assert!(
            rmse[0] <= 0.01 / 255.0,
            "{dataset}: closed-form RMSE {:e}",
            rmse[0]
        );
        assert!(
            rmse[0] < rmse[1],
            "{dataset}: closed form {:e} vs sampled {:e}",
            rmse[0],
            rmse[1]
        );
    }
}

/// `render --frames 3 --azimuth-step 2` renders three frames in one
/// process and reports the first and the median of the others; the
/// statistics say how the frame was drawn and what it cost outside the
/// frame; `--pipeline paper` is the paper's drawing and sampling.
#[test]
fn render_reports_frames_pipeline_and_setup_times() {
    let dir = common::scratch_dir("render_frames");
    for (extra, expect) in [
        (&["--frames", "3", "--azimuth-step", "2"][..], "1 draw (IDs + values) per iteration, closed-form integration"),
        (&["--pipeline", "paper"][..], "2 passes (IDs, then values) per iteration, sampled integration, CPU exit-face cull off, scissor off"),
    ] {
        let stats_path = dir.join("stats.json");
        let out = std::process::Command::new(env!("CARGO_BIN_EXE_curvipeel"))
            .args(["render", "--dataset", "bluntfin", "--size", "64"])
            .arg("--data-dir")
            .arg(common::data_dir())
            .arg("--out")
            .arg(dir.join("frame.png"))
            .arg("--stats")
            .arg(&stats_path)
            .args(extra)
            .output()
            .expect("runs the binary");
        assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
        let stats: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(&stats_path).unwrap()).unwrap();
        let pipeline = stats["pipeline"].as_str().unwrap();
        assert!(pipeline.starts_with(expect), "{pipeline}");
        for key in ["read_s", "preprocess_s", "context_s", "compile_s", "upload_s", "warmup_s"] {
            assert!(stats["setup"][key].as_f64().is_some(), "setup.{key} missing: {stats}");
        }
        if extra[0] == "--frames" {
            assert_eq!(stats["frames"]["count"], 3);
            assert_eq!(stats["frames"]["frames_s"].as_array().unwrap().len(), 3);
            assert_eq!(stats["frames"]["first_s"], stats["total_s"]);
        } else {
            assert!(stats.get("frames").is_none());
        }
    }
    let bad = std::process::Command::new(env!("CARGO_BIN_EXE_curvipeel"))
        .args(["render", "--passes", "3"])
        .output()
        .unwrap();
    assert!(!bad.status.success());
    assert!(String::from_utf8_lossy(&bad.stderr).contains("--passes"));
}

/// `sweep --camera F --tf F` rotates the given camera with the given
/// transfer function (one dataset): with Table 1 (a)'s own files the CSV
/// is that of the plain sweep apart from the timing columns; with two
/// datasets the flags are refused, naming the flag.
#[test]
fn sweep_takes_a_camera_and_a_transfer_function() {
    let dir = common::scratch_dir("sweep_camera_tf");
    let views = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("reference");
    let run = |out: &str, extra: &[&std::ffi::OsStr]| {
        let o = std::process::Command::new(env!("CARGO_BIN_EXE_curvipeel"))
            .args([
                "sweep",
                "--dataset",
                "bluntfin",
                "--step",
                "180",
                "--sizes",
                "32",
            ])
            .arg("--out")
            .arg(dir.join(out))
            .args(extra)
            .output()
            .unwrap();
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        // Columns without the times (time_s, gl_s, cpu_s: 4th–6th).
        std::fs::read_to_string(dir.join(out).join("sweep.csv"))
            .unwrap()
            .lines()
            .map(|l| {
                let f: Vec<&str> = l.split(',').collect();
                [&f[..3], &f[6..]].concat().join(",")
            })
            .collect::<Vec<_>>()
    };
    let plain = run("plain", &[]);
    let camera = views.join("views/a_bluntfin.json");
    let tf = views.join("tf/bluntfin.json");
    let given = run(
        "given",
        &[
            "--camera".as_ref(),
            camera.as_os_str(),
            "--tf".as_ref(),
            tf.as_os_str(),
        ],
    );
    assert_eq!(plain, given);
    assert!(plain.len() >= 3, "{plain:?}");
    let two = std::process::Command::new(env!("CARGO_BIN_EXE_curvipeel"))
        .args(["sweep", "--dataset", "bluntfin,post", "--camera"])
        .arg(&camera)
        .output()
        .unwrap();
    assert!(!two.status.success());
    assert!(String::from_utf8_lossy(&two.stderr).contains("--camera"));
}
