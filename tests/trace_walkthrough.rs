//! `curvipeel trace` and the worked example of docs/walkthrough.md.
//!
//! The trace only observes: its last accumulated image must be the frame
//! `render` draws, bit for bit, and its counts the frame's. Its per-ray
//! verdicts are checked against its own pictures, which the renderer's ID
//! pass draws afresh after the frame (so a loop that moved a ray that did
//! not see its own cell, or a trace that mislabelled it, fails). The
//! walkthrough's generated section is regenerated and compared byte for
//! byte with the committed file.
//!
//! Needs EGL + Mesa: fails loudly naming the Debian packages when missing.
//! Small on purpose: a 3×3×3 grid at 64² (well under a second per trace).

use curvipeel::harness::trace::{self, images, walkthrough, RayEvent, Trace};
use curvipeel::peel::{mesh_for_rendering, PeelingRenderer, RepairSet};
use std::collections::BTreeMap;

/// Every 23rd ray of the example frame, in image coordinates (a spread of
/// rays over the whole footprint, plus the example's own three).
fn spread_of_rays() -> Vec<(usize, usize)> {
    let (grid, config, tf) = walkthrough::example();
    let mut r =
        PeelingRenderer::new(&grid, mesh_for_rendering(&grid)).unwrap_or_else(|e| panic!("{e}"));
    r.render(&config, &tf).unwrap_or_else(|e| panic!("{e}"));
    let mut out: Vec<(usize, usize)> = r
        .rays()
        .iter()
        .step_by(23)
        .map(|ray| {
            let p = ray.pixel as usize;
            (p % config.width, config.height - 1 - p / config.width)
        })
        .collect();
    out.extend(walkthrough::RAYS);
    out
}

fn traced(repairs: RepairSet) -> (Trace, curvipeel::frame::Image, curvipeel::frame::FrameStats) {
    let (grid, config, tf) = walkthrough::example();
    let t = trace::trace(&grid, &config, &tf, repairs, &spread_of_rays())
        .unwrap_or_else(|e| panic!("{e}"));
    let mut r =
        PeelingRenderer::new(&grid, mesh_for_rendering(&grid)).unwrap_or_else(|e| panic!("{e}"));
    r.set_repairs(repairs);
    let (image, stats) = r.render(&config, &tf).unwrap_or_else(|e| panic!("{e}"));
    (t, image, stats)
}

/// Checks one trace against the independent render of the same frame.
fn check_against_render(
    t: &Trace,
    image: &curvipeel::frame::Image,
    stats: &curvipeel::frame::FrameStats,
) {
    // The observation changes nothing: same iterations, cells, image bits.
    assert_eq!(t.iterations, stats.peel.iterations);
    assert_eq!(t.rendered_cells, stats.peel.rendered_cells);
    assert_eq!(
        t.counters.len(),
        stats.peel.iterations + 1,
        "the entry and every iteration"
    );
    assert_eq!(
        t.images.last().unwrap().image,
        image.to_rgb8(),
        "the trace's last accumulated image is not the rendered frame"
    );
    assert_eq!(t.counters[0].rays_before, stats.rays);
    assert_eq!(t.counters[0].events.get("entering"), Some(&stats.rays));
    for pair in t.counters.windows(2) {
        // Every ray active at the start of an iteration has exactly one
        // event in it, and the rays after one are the rays before the next.
        let c = &pair[1];
        assert_eq!(
            c.events.values().sum::<usize>(),
            c.rays_before,
            "iteration {}",
            c.iteration
        );
        assert_eq!(
            pair[0].rays_after, c.rays_before,
            "iteration {}",
            c.iteration
        );
        // A repair either moved a ray or gave it up; both are logged by repair.
        let repaired = ["repaired", "given-up"]
            .iter()
            .map(|e| c.events.get(e).copied().unwrap_or(0))
            .sum::<usize>();
        assert_eq!(
            c.repaired_by.values().sum::<usize>(),
            repaired,
            "iteration {}",
            c.iteration
        );
    }
    assert_eq!(
        t.counters.last().unwrap().rays_after,
        0,
        "every ray finished or was given up"
    );
    // Row 17 seen from the pictures: a ray moves on only when the pass shows
    // its own cell at its pixel; a waiting ray waits for the cell it sees,
    // which is not its own.
    let mut checked = BTreeMap::<&str, usize>::new();
    for ray in &t.rays {
        for r in &ray.records {
            match r.event {
                RayEvent::Moving
                | RayEvent::Done
                | RayEvent::TerminatedEarly
                | RayEvent::Reentering
                    if r.iteration > 0 =>
                {
                    assert_eq!(
                        r.sees_cell, r.cell_before,
                        "ray ({}, {}) {r:?}",
                        ray.x, ray.y
                    );
                }
                RayEvent::Waiting => {
                    assert_eq!(r.waits_for, r.sees_cell, "ray ({}, {}) {r:?}", ray.x, ray.y);
                    assert_ne!(
                        r.sees_cell, r.cell_before,
                        "ray ({}, {}) {r:?}",
                        ray.x, ray.y
                    );
                    assert_eq!(r.cell_after, r.cell_before, "a waiting ray keeps its cell");
                }
                RayEvent::Entering => assert_eq!(r.sees_cell, r.cell_after, "entry cell"),
                _ => {}
            }
            *checked.entry(r.event.name()).or_default() += 1;
        }
    }
    // The spread must have exercised both verdicts (else the check is empty).
    assert!(
        checked.get("moving").copied().unwrap_or(0) > 20,
        "{checked:?}"
    );
    assert!(
        checked.get("waiting").copied().unwrap_or(0) > 5,
        "{checked:?}"
    );
}

#[test]
fn trace_observes_the_frame_without_changing_it() {
    let (t, image, stats) = traced(RepairSet::default());
    check_against_render(&t, &image, &stats);
    assert!(t.deadlock.is_none());
}

#[test]
fn literal_trace_shows_where_the_waits_deadlock() {
    let (t, image, stats) = traced(RepairSet::NONE);
    check_against_render(&t, &image, &stats);
    let d = t
        .deadlock
        .as_ref()
        .expect("this view deadlocks under the paper's rules");
    // The deadlock the trace reports is the one `render --literal` reports.
    assert_eq!(d.unfinished_rays, stats.unfinished_rays);
    assert!(d.unfinished_rays > 0);
    let last = t.counters.last().unwrap();
    assert_eq!(last.iteration, d.iteration);
    assert_eq!(last.events.get("deadlocked"), Some(&d.unfinished_rays));
    assert_eq!(d.waits.values().sum::<usize>(), d.unfinished_rays);
    // At least one of them is held by the rasteriser's edge tie, the cause
    // the walkthrough names.
    assert!(d.waits.contains_key("waiting-tie"), "{:?}", d.waits);
}

#[test]
fn trace_writes_pictures_json_and_an_animation() {
    let (grid, config, tf) = walkthrough::example();
    let t = trace::trace(
        &grid,
        &config,
        &tf,
        RepairSet::default(),
        &walkthrough::RAYS,
    )
    .unwrap_or_else(|e| panic!("{e}"));
    let dir = std::env::temp_dir().join(format!("curvipeel-trace-test-{}", std::process::id()));
    let files = images::write_trace(&t, &dir).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(files.len(), 5 * t.counters.len() + 2);
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("trace.json")).unwrap()).unwrap();
    assert_eq!(json["iterations"], t.iterations);
    assert_eq!(
        json["rays"].as_array().unwrap().len(),
        walkthrough::RAYS.len()
    );
    // The active cells of each iteration, as many as the counters say.
    let cells = json["active_cells"].as_array().unwrap();
    assert_eq!(cells.len(), t.counters.len());
    for (c, list) in t.counters.iter().zip(cells) {
        assert_eq!(list.as_array().unwrap().len(), c.active_cells);
    }
    // The animation: one frame per observed iteration.
    let decoder = png::Decoder::new(std::io::BufReader::new(
        std::fs::File::open(dir.join("trace.png")).unwrap(),
    ));
    let reader = decoder.read_info().unwrap();
    let control = reader.info().animation_control.expect("an animated PNG");
    assert_eq!(control.num_frames as usize, t.counters.len());
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn a_pixel_without_a_ray_or_outside_the_image_is_refused_by_flag() {
    let (grid, config, tf) = walkthrough::example();
    for pixel in [(0, 0), (64, 3)] {
        let e = trace::trace(&grid, &config, &tf, RepairSet::default(), &[pixel])
            .err()
            .unwrap_or_else(|| panic!("{pixel:?} accepted"))
            .to_string();
        assert!(
            e.contains("--ray") && e.contains(&format!("{},{}", pixel.0, pixel.1)),
            "{e}"
        );
    }
}

#[test]
fn walkthrough_update_replaces_only_the_marked_section() {
    let dir = std::env::temp_dir().join(format!("curvipeel-walkthrough-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let with = dir.join("with.md");
    let section = format!("{}\nnew\n{}\n", walkthrough::BEGIN, walkthrough::END);
    std::fs::write(
        &with,
        format!(
            "before\n{}\nold\n{}\nafter\n",
            walkthrough::BEGIN,
            walkthrough::END
        ),
    )
    .unwrap();
    walkthrough::update_file(&with, &section).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(
        std::fs::read_to_string(&with).unwrap(),
        format!("before\n{section}after\n")
    );
    let without = dir.join("without.md");
    std::fs::write(&without, "no markers\n").unwrap();
    let e = walkthrough::update_file(&without, &section)
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("--walkthrough") && e.contains("without.md"),
        "{e}"
    );
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn walkthrough_example_matches_the_committed_docs() {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/docs/walkthrough.md");
    let doc = std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{path}: {e}"));
    let committed = walkthrough::extract(&doc).unwrap_or_else(|| {
        panic!(
            "{path} lacks the worked example's markers ({} … {})",
            walkthrough::BEGIN,
            walkthrough::END
        )
    });
    let fresh = walkthrough::generate().unwrap_or_else(|e| panic!("{e}"));
    if fresh != committed {
        let out = std::env::temp_dir().join("walkthrough-example.md");
        std::fs::write(&out, &fresh).ok();
        let line = fresh
            .lines()
            .zip(committed.lines())
            .position(|(a, b)| a != b)
            .map_or("the length".to_string(), |n| {
                format!("line {} of the section", n + 1)
            });
        panic!(
            "docs/walkthrough.md's worked example no longer matches what `trace` generates \
             (first difference at {line}; the fresh section is in {}). If the change in the \
             code is intended, regenerate it with `{}` and commit the file.",
            out.display(),
            walkthrough::COMMAND
        );
    }
}
