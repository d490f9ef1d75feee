//! `curvipeel view`: a window to step through one frame of the method.
//!
//! The window is a viewer of the library's own results, not a second
//! renderer: a worker thread holds the `PeelingRenderer` (its own headless
//! EGL context, the process's one EGL display) and traces the frame
//! (`harness::trace`) whenever the camera or the rules change; the window
//! (winit + glutin on **GLX**, so it never opens a second EGL display)
//! shows the chosen picture of the chosen iteration as a texture, one texel
//! per window pixel at `--scale 1`, and draws the active cells' edges on top
//! with the renderer's own view-projection.
//!
//! Controls (the same [`Action`]s a script replays): left drag orbits
//! (azimuth, elevation: [`DEGREES_PER_PIXEL`]), the wheel zooms; → / ← (or
//! n / p) step through the iterations, Home / End jump to the entry and the
//! last one; 1–5 pick the layer (image, ids, depth, rays, cells); w toggles
//! the wireframe of the active cells; l switches between the repaired and the
//! literal rules; r resets the camera; q or Esc quits.
//!
//! A script (`--script FILE`) is one event per line, replayed in order, each
//! after the frame it depends on is traced, so a run is deterministic:
//! `key NAME` (right, left, home, end, 1–5, w, l, r, q), `drag DX DY`
//! (pixels), `scroll N` (wheel steps), `screenshot PATH` (the window's
//! framebuffer, read back before the swap, as PNG), `quit`; `#` starts a
//! comment.

pub mod gl;
pub mod window;

use crate::error::{Error, Result};
use crate::frame::FrameConfig;
use crate::grid::CurvilinearGrid;
use crate::peel::RepairSet;
use crate::scene::{CameraSpec, TransferFunction};
use std::path::{Path, PathBuf};

/// Degrees of azimuth (elevation) per pixel dragged right (down).
pub const DEGREES_PER_PIXEL: f64 = 0.5;
/// Zoom factor per wheel step.
pub const ZOOM_PER_STEP: f64 = 1.1;

/// Which of the trace's pictures the window shows.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Layer {
    Image,
    Ids,
    Depth,
    Rays,
    Cells,
}

impl Layer {
    pub fn name(self) -> &'static str {
        match self {
            Layer::Image => "image",
            Layer::Ids => "ids",
            Layer::Depth => "depth",
            Layer::Rays => "rays",
            Layer::Cells => "cells",
        }
    }
}

/// What a key, a mouse gesture or a script line asks for.
#[derive(Clone, Debug, PartialEq)]
pub enum Action {
    Next,
    Previous,
    First,
    Last,
    Show(Layer),
    ToggleWireframe,
    ToggleLiteral,
    ResetCamera,
    /// A drag by (dx, dy) window pixels.
    Orbit(f64, f64),
    /// Wheel steps (positive: closer).
    Zoom(f64),
    Screenshot(PathBuf),
    Quit,
}

impl Action {
    /// A key by its script name (also what the window maps keys to).
    pub fn from_key(name: &str) -> Option<Action> {
        Some(match name.to_ascii_lowercase().as_str() {
            "right" | "n" | "space" => Action::Next,
            "left" | "p" | "backspace" => Action::Previous,
            "home" => Action::First,
            "end" => Action::Last,
            "1" => Action::Show(Layer::Image),
            "2" => Action::Show(Layer::Ids),
            "3" => Action::Show(Layer::Depth),
            "4" => Action::Show(Layer::Rays),
            "5" => Action::Show(Layer::Cells),
            "w" => Action::ToggleWireframe,
            "l" => Action::ToggleLiteral,
            "r" => Action::ResetCamera,
            "q" | "escape" => Action::Quit,
            _ => return None,
        })
    }
}

/// Parses a script (see the module doc); errors name the file and line.
pub fn parse_script(text: &str, path: &Path) -> Result<Vec<Action>> {
    let mut out = Vec::new();
    for (n, line) in text.lines().enumerate() {
        let line = line.split('#').next().unwrap_or("").trim();
        if line.is_empty() {
            continue;
        }
        let bad = |expected: &str| {
            Error::argument(
                "--script",
                expected.to_string(),
                format!("{}:{}: {line}", path.display(), n + 1),
            )
        };
        let words: Vec<&str> = line.split_whitespace().collect();
        let number = |s: &str| s.parse::<f64>().ok().filter(|v| v.is_finite());
        let action = match words[..] {
            ["key", name] => Action::from_key(name)
                .ok_or_else(|| bad("a key: right, left, home, end, 1-5, w, l, r or q"))?,
            ["drag", dx, dy] => match (number(dx), number(dy)) {
                (Some(dx), Some(dy)) => Action::Orbit(dx, dy),
                _ => return Err(bad("drag DX DY (pixels)")),
            },
            ["scroll", n] => Action::Zoom(number(n).ok_or_else(|| bad("scroll N (wheel steps)"))?),
            ["screenshot", path] => Action::Screenshot(PathBuf::from(path)),
            ["quit"] => Action::Quit,
            _ => {
                return Err(bad(
                    "one of: key NAME, drag DX DY, scroll N, screenshot PATH, quit",
                ))
            }
        };
        out.push(action);
    }
    Ok(out)
}

/// What the window shows, apart from the pictures themselves.
#[derive(Clone, Debug, PartialEq)]
pub struct ViewState {
    pub camera: CameraSpec,
    pub home_camera: CameraSpec,
    pub literal: bool,
    pub layer: Layer,
    pub wireframe: bool,
    /// The iteration shown (0: the entry); clamped to the trace's.
    pub iteration: usize,
}

/// What an action changed: only the picture, or the frame (a new trace).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Effect {
    Redraw,
    Retrace,
    Screenshot,
    Quit,
}

impl ViewState {
    pub fn new(camera: CameraSpec) -> ViewState {
        ViewState {
            camera,
            home_camera: camera,
            literal: false,
            layer: Layer::Image,
            wireframe: false,
            // Past the end: the last iteration once traced.
            iteration: usize::MAX,
        }
    }

    pub fn repairs(&self) -> RepairSet {
        if self.literal {
            RepairSet::NONE
        } else {
            RepairSet::default()
        }
    }

    /// Applies `action`; `last` is the trace's last iteration.
    pub fn apply(&mut self, action: &Action, last: usize) -> Effect {
        self.iteration = self.iteration.min(last);
        match action {
            Action::Next => self.iteration = (self.iteration + 1).min(last),
            Action::Previous => self.iteration = self.iteration.saturating_sub(1),
            Action::First => self.iteration = 0,
            Action::Last => self.iteration = last,
            Action::Show(layer) => self.layer = *layer,
            Action::ToggleWireframe => self.wireframe = !self.wireframe,
            Action::ToggleLiteral => {
                self.literal = !self.literal;
                self.iteration = usize::MAX;
                return Effect::Retrace;
            }
            Action::ResetCamera => {
                self.camera = self.home_camera;
                return Effect::Retrace;
            }
            Action::Orbit(dx, dy) => {
                self.camera = self
                    .camera
                    .azimuth(dx * DEGREES_PER_PIXEL)
                    .elevation(dy * DEGREES_PER_PIXEL);
                return Effect::Retrace;
            }
            Action::Zoom(steps) => {
                self.camera = self.camera.zoom(ZOOM_PER_STEP.powf(*steps));
                return Effect::Retrace;
            }
            Action::Screenshot(_) => return Effect::Screenshot,
            Action::Quit => return Effect::Quit,
        }
        Effect::Redraw
    }
}

/// Everything `view` needs: the scene and how to show it.
pub struct ViewOptions {
    pub grid: CurvilinearGrid,
    pub config: FrameConfig,
    pub transfer: TransferFunction,
    /// Window pixels per image pixel (whole numbers keep texels exact).
    pub scale: u32,
    pub script: Option<Vec<Action>>,
    /// Whether the periodic seam is joined (`--seams`).
    pub seams: crate::preprocess::seams::SeamMode,
}

/// Opens the window and runs until quit. Without an X display (no
/// `DISPLAY`) it fails at once with an error that names Xvfb.
pub fn run(options: ViewOptions) -> Result<()> {
    if std::env::var_os("DISPLAY").is_none_or(|d| d.is_empty()) {
        return Err(no_display("DISPLAY is not set"));
    }
    window::run(options)
}

/// The error for a missing X display.
pub fn no_display(why: &str) -> Error {
    Error::Other(format!(
        "view needs an X display ({why}). On a machine without one, run it under Xvfb: \
         `xvfb-run -a curvipeel view …` (Debian package xvfb)"
    ))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn scripts_parse_and_bad_lines_name_file_and_line() {
        let p = Path::new("s.txt");
        let a = parse_script(
            "key right # next\n\ndrag 10 -4\nscroll 2\nscreenshot a.png\nquit\n",
            p,
        )
        .unwrap();
        assert_eq!(
            a,
            vec![
                Action::Next,
                Action::Orbit(10.0, -4.0),
                Action::Zoom(2.0),
                Action::Screenshot("a.png".into()),
                Action::Quit
            ]
        );
        for bad in ["key nope", "drag 1", "scroll x", "jump"] {
            let e = parse_script(bad, p).unwrap_err().to_string();
            assert!(e.contains("--script") && e.contains("s.txt:1"), "{e}");
        }
    }

    #[test]
    fn stepping_stays_inside_the_frame() {
        let spec = CameraSpec::framing(&crate::grid::synthetic::rectilinear(1, 1, 1).bounds());
        let mut s = ViewState::new(spec);
        assert_eq!(s.apply(&Action::Next, 5), Effect::Redraw);
        assert_eq!(s.iteration, 5, "starts at the last iteration");
        s.apply(&Action::First, 5);
        s.apply(&Action::Previous, 5);
        assert_eq!(s.iteration, 0);
        s.apply(&Action::Next, 5);
        assert_eq!(s.iteration, 1);
        assert_eq!(s.apply(&Action::ToggleLiteral, 5), Effect::Retrace);
        assert_eq!(s.repairs(), RepairSet::NONE);
        assert_eq!(s.apply(&Action::Orbit(20.0, 0.0), 5), Effect::Retrace);
        assert_eq!(s.camera, spec.azimuth(10.0).elevation(0.0));
    }
}
