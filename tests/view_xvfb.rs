//! `curvipeel view` in a real X window, under an Xvfb this test starts
//! (a free display number chosen by Xvfb itself, `-displayfd`) and kills.
//! A scripted run steps through the frame, switches layers, the wireframe,
//! the camera and the rules, and takes screenshots (the window's
//! framebuffer read back before the swap); each is compared with the
//! library's offscreen trace of the same frame. Without a display `view`
//! must fail with an error naming Xvfb.
//!
//! Needs EGL + Mesa (the renderer) and Xvfb with Mesa's GLX (the window):
//! fails loudly naming the Debian packages when they are missing.

use curvipeel::frame::FrameConfig;
use curvipeel::harness::trace::{self, walkthrough, Trace};
use curvipeel::harness::view::DEGREES_PER_PIXEL;
use curvipeel::peel::RepairSet;
use curvipeel::scene::presets::{self, PresetKind};
use curvipeel::scene::CameraSpec;
use image::RgbImage;
use std::io::{BufRead, BufReader};
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};

const BIN: &str = env!("CARGO_BIN_EXE_curvipeel");
const SIZE: usize = 64;

/// Our Xvfb, killed when dropped (also when an assertion fails).
struct Xvfb {
    child: Child,
    display: String,
}

impl Drop for Xvfb {
    fn drop(&mut self) {
        let _ = self.child.kill();
        let _ = self.child.wait();
    }
}

fn start_xvfb() -> Xvfb {
    let mut child = Command::new("Xvfb")
        .args(["-displayfd", "1", "-screen", "0", "320x240x24", "-nolisten", "tcp"])
        .stdout(Stdio::piped())
        .stderr(Stdio::null())
        .spawn()
        .unwrap_or_else(|e| {
            panic!("cannot start Xvfb ({e}): install the Debian package xvfb (apt-get install -y xvfb)")
        });
    // Xvfb writes the display number it took once it accepts connections.
    let mut line = String::new();
    BufReader::new(child.stdout.take().expect("piped"))
        .read_line(&mut line)
        .expect("Xvfb's display number");
    let n: u32 = line
        .trim()
        .parse()
        .unwrap_or_else(|_| panic!("Xvfb did not report a display number (got {line:?})"));
    Xvfb {
        child,
        display: format!(":{n}"),
    }
}

/// The frame `view` shows with no scene flag: the 3×3×3 warped grid, the
/// generic preset's view, 64² (as `curvipeel trace`).
fn default_frame(
    camera: impl Fn(CameraSpec) -> CameraSpec,
) -> (
    curvipeel::grid::CurvilinearGrid,
    FrameConfig,
    curvipeel::scene::TransferFunction,
) {
    let grid = walkthrough::example_grid([3, 3, 3]);
    let p = presets::preset(PresetKind::Generic, &grid);
    let mut config = FrameConfig::new(SIZE, SIZE, camera(p.camera));
    config.integration.sample_distance = p.sample_distance;
    (grid, config, p.transfer)
}

fn offscreen(repairs: RepairSet, camera: impl Fn(CameraSpec) -> CameraSpec) -> Trace {
    let (grid, config, tf) = default_frame(camera);
    trace::trace(&grid, &config, &tf, repairs, &[]).unwrap_or_else(|e| panic!("{e}"))
}

fn load(path: &Path) -> RgbImage {
    image::open(path)
        .unwrap_or_else(|e| panic!("{}: {e}", path.display()))
        .to_rgb8()
}

/// Pixels whose largest channel difference exceeds `levels`.
fn differing(a: &RgbImage, b: &RgbImage, levels: u8) -> usize {
    assert_eq!(a.dimensions(), b.dimensions());
    a.pixels()
        .zip(b.pixels())
        .filter(|(p, q)| p.0.iter().zip(q.0).any(|(&x, y)| x.abs_diff(y) > levels))
        .count()
}

/// The screenshot must be the offscreen picture. Tolerance: none. The
/// window shows the RGB8 picture through a NEAREST-filtered texture at one
/// texel per pixel (`--scale 1`) into Xvfb's 24-bit visual, with dithering,
/// blending, sRGB and multisampling off: unorm8 → float → unorm8 is exact
/// by the GL spec, so no colour is changed by arithmetic, and a quad half a
/// pixel off would shift every edge. Any differing pixel is a bug.
fn assert_same(shot: &Path, expected: &RgbImage, what: &str) {
    let got = load(shot);
    let n = differing(&got, expected, 0);
    if n > 0 {
        let out = shot.with_extension("expected.png");
        expected.save(&out).ok();
        panic!(
            "{what}: the window's screenshot {} differs from the offscreen render in {n} pixels \
             (expected picture written to {})",
            shot.display(),
            out.display()
        );
    }
}

#[test]
fn view_under_xvfb_shows_the_offscreen_frame_and_exits_cleanly() {
    let xvfb = start_xvfb();
    let dir = std::env::temp_dir().join(format!("curvipeel-view-test-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let shot = |name: &str| -> PathBuf { dir.join(format!("{name}.png")) };
    let script = format!(
        "# the last iteration, accumulated image\n\
         screenshot {a}\n\
         key home\nkey right\nkey right\nkey right\n\
         screenshot {b}\n\
         key 2      # the ID buffer of iteration 3\n\
         screenshot {c}\n\
         key w      # and the active cells' wireframe\n\
         screenshot {d}\n\
         drag 60 0  # orbit: 60 px right\n\
         key end\nkey 1\nkey w\n\
         screenshot {e}\n\
         key l      # Figure 6's rules alone\n\
         screenshot {f}\n\
         quit\n",
        a = shot("a").display(),
        b = shot("b").display(),
        c = shot("c").display(),
        d = shot("d").display(),
        e = shot("e").display(),
        f = shot("f").display(),
    );
    let script_path = dir.join("script.txt");
    std::fs::write(&script_path, script).unwrap();
    let mut child = Command::new(BIN)
        .args([
            "view",
            "--size",
            &SIZE.to_string(),
            "--scale",
            "1",
            "--script",
        ])
        .arg(&script_path)
        .env("DISPLAY", &xvfb.display)
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .expect("runs the binary");
    // The script ends with quit, so the window must close by itself: a
    // hang is a failure, not a stuck CI job. 60 s is 100× what the run
    // takes on 2 cores (0.5 s).
    let started = std::time::Instant::now();
    while child.try_wait().expect("view's status").is_none() {
        if started.elapsed() > std::time::Duration::from_secs(60) {
            let _ = child.kill();
            let _ = child.wait();
            panic!("view did not exit within 60 s of a script that ends with quit");
        }
        std::thread::sleep(std::time::Duration::from_millis(50));
    }
    let out = child.wait_with_output().expect("view's output");
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(
        out.status.success(),
        "view failed ({}): {stderr}",
        out.status
    );
    assert!(stderr.contains("draws"), "the summary line: {stderr}");

    let repaired = offscreen(RepairSet::default(), |c| c);
    let last = repaired.images.len() - 1;
    assert_same(&shot("a"), &repaired.images[last].image, "final image");
    assert_same(&shot("b"), &repaired.images[3].image, "iteration 3, image");
    assert_same(&shot("c"), &repaired.images[3].ids, "iteration 3, IDs");
    // The wireframe: drawn over the IDs in yellow (1, 0.85, 0.1), along the
    // active cells' edges. Each of iteration 3's cells has 12 edges of
    // several pixels: far more than 1 % of the image changes, and nothing
    // but the line colour.
    let (c, d) = (load(&shot("c")), load(&shot("d")));
    let changed = differing(&c, &d, 0);
    assert!(
        changed > SIZE * SIZE / 100,
        "the wireframe changed only {changed} pixels"
    );
    for (p, q) in c.pixels().zip(d.pixels()) {
        if p != q {
            assert!(
                q.0[0] == 255 && q.0[1] > 200 && q.0[2] < 40,
                "a wireframe pixel {:?}",
                q.0
            );
        }
    }
    // The drag orbits by DEGREES_PER_PIXEL per pixel.
    let orbit = |c: CameraSpec| c.azimuth(60.0 * DEGREES_PER_PIXEL).elevation(0.0);
    let turned = offscreen(RepairSet::default(), orbit);
    assert_same(
        &shot("e"),
        &turned.images.last().unwrap().image,
        "after the drag",
    );
    let literal = offscreen(RepairSet::NONE, orbit);
    assert_same(
        &shot("f"),
        &literal.images.last().unwrap().image,
        "literal rules",
    );
    drop(xvfb);
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn view_without_a_display_names_xvfb() {
    let out = Command::new(BIN)
        .args(["view"])
        .env_remove("DISPLAY")
        .env_remove("WAYLAND_DISPLAY")
        .output()
        .expect("runs the binary");
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(!out.status.success());
    assert!(
        stderr.contains("Xvfb") && stderr.contains("xvfb-run"),
        "{stderr}"
    );
}
