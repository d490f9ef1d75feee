//! What one frame takes and gives, shared by the GL peeling renderer and the
//! CPU reference: the frame configuration, the image and the statistics.

use crate::error::{Error, Result};
use crate::integrate::IntegrationSettings;
use crate::scene::CameraSpec;
use serde::Serialize;
use std::path::Path;

/// Depth-buffer format of the GL passes. The paper's card had 24-bit fixed
/// point; 32-bit float is offered for the error-against-time study.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
pub enum DepthFormat {
    Depth24,
    Depth32F,
}

/// Format of the data-value pass: R32F (exact), or 8 bits as a 2004 card's
/// RGBA8 framebuffer would have held it (values normalised to the scalar range).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
pub enum ValueFormat {
    R32F,
    Unorm8,
}

/// Everything a frame needs besides the grid and the transfer function.
#[derive(Clone, Debug)]
pub struct FrameConfig {
    pub width: usize,
    pub height: usize,
    pub camera: CameraSpec,
    pub integration: IntegrationSettings,
    pub depth_format: DepthFormat,
    pub value_format: ValueFormat,
    /// Take the GL_GREATER re-entry into account (§3.2); off reproduces Figure 3(a).
    pub reentry: bool,
    /// §4.2's mitigation: a segment is never shorter than this (world units).
    pub min_segment_length: Option<f64>,
}

impl FrameConfig {
    pub fn new(width: usize, height: usize, camera: CameraSpec) -> Self {
        FrameConfig {
            width,
            height,
            camera,
            integration: IntegrationSettings::default(),
            depth_format: DepthFormat::Depth24,
            value_format: ValueFormat::R32F,
            reentry: true,
            min_segment_length: None,
        }
    }

    /// Rejects sizes and sampling the renderer cannot honour.
    pub fn validate(&self, max_size: usize) -> Result<()> {
        if self.width == 0 || self.height == 0 || self.width > max_size || self.height > max_size {
            return Err(Error::setting(
                "size",
                format!("width and height in 1..={max_size}"),
                format!("{}x{}", self.width, self.height),
            ));
        }
        let ds = self.integration.sample_distance;
        if !(ds > 0.0 && ds.is_finite()) {
            return Err(Error::setting(
                "sample_distance",
                "a finite distance > 0",
                format!("{ds}"),
            ));
        }
        let t = self.integration.termination_opacity;
        if !(t > 0.0 && t <= 1.0) {
            return Err(Error::setting(
                "termination",
                "an opacity in (0, 1]",
                format!("{t}"),
            ));
        }
        self.camera.validate("camera")
    }
}

/// A rendered image: premultiplied RGB and accumulated opacity per pixel,
/// row 0 at the *bottom* (glReadPixels order), index y·width + x.
#[derive(Clone, Debug, PartialEq)]
pub struct Image {
    pub width: usize,
    pub height: usize,
    pub rgba: Vec<[f32; 4]>,
}

impl Image {
    pub fn new(width: usize, height: usize) -> Image {
        Image {
            width,
            height,
            rgba: vec![[0.0; 4]; width * height],
        }
    }

    /// 8-bit RGB over a black background (the paper's figures), top row first.
    pub fn to_rgb8(&self) -> image::RgbImage {
        image::RgbImage::from_fn(self.width as u32, self.height as u32, |x, y| {
            let row = self.height - 1 - y as usize;
            let p = self.rgba[row * self.width + x as usize];
            image::Rgb([to_u8(p[0]), to_u8(p[1]), to_u8(p[2])])
        })
    }

    /// 8-bit RGBA: premultiplied colour and opacity, top row first. Used by
    /// `compare`, which measures RGB and alpha.
    pub fn to_rgba8(&self) -> image::RgbaImage {
        image::RgbaImage::from_fn(self.width as u32, self.height as u32, |x, y| {
            let row = self.height - 1 - y as usize;
            let p = self.rgba[row * self.width + x as usize];
            image::Rgba([to_u8(p[0]), to_u8(p[1]), to_u8(p[2]), to_u8(p[3])])
        })
    }

    /// Writes the image as PNG (RGB over black).
    pub fn save_png(&self, path: &Path) -> Result<()> {
        if let Some(dir) = path.parent() {
            if !dir.as_os_str().is_empty() {
                std::fs::create_dir_all(dir).map_err(|e| Error::io(dir, e))?;
            }
        }
        self.to_rgb8()
            .save(path)
            .map_err(|e| Error::Other(format!("{}: cannot write PNG: {e}", path.display())))
    }
}

fn to_u8(v: f32) -> u8 {
    (v.clamp(0.0, 1.0) * 255.0).round() as u8
}

/// Times spent before the first frame, reported beside it (seconds).
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize)]
pub struct SetupTimes {
    pub read_s: f64,
    pub preprocess_s: f64,
    pub context_s: f64,
    pub compile_s: f64,
    pub upload_s: f64,
    pub warmup_s: f64,
}

/// The frame times of `render --frames N`, all in one process.
#[derive(Clone, Debug, Default, PartialEq, Serialize)]
pub struct FrameSeries {
    pub count: usize,
    pub first_s: f64,
    /// The median of the frames after the first.
    pub median_s: f64,
    pub frames_s: Vec<f64>,
}

impl FrameSeries {
    /// From the first frame's time and the later ones' (at least one).
    pub fn new(first_s: f64, mut later: Vec<f64>) -> FrameSeries {
        let mut frames_s = vec![first_s];
        frames_s.extend_from_slice(&later);
        later.sort_by(f64::total_cmp);
        FrameSeries {
            count: frames_s.len(),
            first_s,
            median_s: later[later.len() / 2],
            frames_s,
        }
    }
}

/// `render --replay`: the frame's GL part and CPU part each measured alone
/// (`peel::replay`), medians over the rounds, beside the frame drawn one
/// pass per iteration that was recorded for them. In that frame the two
/// take turns; `frame_over_bound` is the job's frame (`total_s`) over the
/// larger of the two: 1.0 would be a perfect overlap.
#[derive(Clone, Debug, Default, PartialEq, Serialize)]
pub struct ReplayTimes {
    pub rounds: usize,
    /// The same frame, one pass per iteration on one GL context, not recorded.
    pub one_pass_s: f64,
    /// Every recorded upload, cell filter and pass drawn and read back
    /// again, no ray work.
    pub gl_alone_s: f64,
    /// Figure 6 with every pass answered from the recording, no GL call.
    pub cpu_alone_s: f64,
    /// CPU seconds over wall seconds of each replay (median round's).
    pub gl_alone_cores: f64,
    pub cpu_alone_cores: f64,
    /// The CPU replay's loop parts (median round's): where the ray work
    /// goes with no GL beside it (its `draw_s` is the recorded passes
    /// handed over, no GL).
    pub cpu_alone_phases: LoopPhases,
    /// The job's frame (the median of its later frames with `--frames`,
    /// else the first) over max(gl_alone_s, cpu_alone_s).
    pub frame_s: f64,
    pub frame_over_bound: f64,
    /// The one-pass frame over the same bound.
    pub one_pass_over_bound: f64,
    /// The two parts' CPU seconds over the machine's cores: no overlap of
    /// the same work can take less wall time (the target's bound,
    /// max(GL alone, CPU alone), assumes the cores for both at once).
    pub cores: usize,
    pub cpu_seconds_floor_s: f64,
    /// Passes in the recording, and what it held.
    pub passes: usize,
    pub recording_mb: f64,
}

/// How the peeling loop ended. With every repair on it always finishes (or
/// fails past its stated bound: a bug); with fewer (`render --literal`,
/// `--repairs`) it may stop with rays that never finished, and says where.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize)]
#[serde(tag = "reason", rename_all = "snake_case")]
pub enum LoopEnd {
    /// Every ray finished: the render list became empty (Figure 6 row 19).
    #[default]
    Finished,
    /// Iteration `iteration` advanced no ray: the next one would draw the
    /// same cells, read the same pixels and repeat it exactly, forever (the
    /// paper's waits deadlocked). The loop stops there.
    NoProgress {
        iteration: usize,
        unfinished_rays: usize,
    },
    /// The loop reached its iteration bound at `iteration` (without the
    /// watchdog the stated bound of reference/stability.md §5 does not hold,
    /// so this is a stop, not an error).
    Bound {
        iteration: usize,
        unfinished_rays: usize,
    },
}

impl LoopEnd {
    /// Rays that never finished.
    pub fn unfinished_rays(&self) -> usize {
        match *self {
            LoopEnd::Finished => 0,
            LoopEnd::NoProgress {
                unfinished_rays, ..
            }
            | LoopEnd::Bound {
                unfinished_rays, ..
            } => unfinished_rays,
        }
    }

    /// In words, for the printed summary.
    pub fn describe(&self) -> String {
        match *self {
            LoopEnd::Finished => "finished: every ray left the grid or became opaque".into(),
            LoopEnd::NoProgress {
                iteration,
                unfinished_rays,
            } => format!(
                "stopped at iteration {iteration}: no ray advanced (deadlock: the next iteration \
                 would repeat it exactly); {unfinished_rays} rays never finished"
            ),
            LoopEnd::Bound {
                iteration,
                unfinished_rays,
            } => format!(
                "stopped at iteration {iteration}: the iteration bound; {unfinished_rays} rays \
                 never finished"
            ),
        }
    }
}

/// Counts of one frame's peeling (`peel::core`'s, re-exported as
/// `peel::PeelSummary`): the Table 1 columns of the loop and every count of
/// the repairs. Here beside [`LoopEnd`] so that [`FrameStats`] embeds it
/// without `frame` importing `peel`.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize)]
pub struct PeelSummary {
    pub iterations: usize,
    pub rendered_cells: usize,
    pub distinct_cells: usize,
    /// How the loop ended: every ray finished, or the loop stopped with rays
    /// that never finished (without the repairs that prevent it).
    #[serde(rename = "loop_end")]
    pub end: LoopEnd,
    /// Rays a repair gave up on (no exit found even by it).
    pub stuck_rays: usize,
    /// Iterations in which no ray advanced and the no-progress repair ran.
    pub stuck_resolutions: usize,
    /// Rays whose exit came from a tie re-pass, and the re-passes drawn.
    pub edge_tie_rays: usize,
    pub edge_tie_passes: usize,
    /// Waiting rays on a cycle of waits, resolved by the same re-pass.
    pub deadlocked_rays: usize,
    /// Segments computed by the exact CPU step for rules B and C, and the
    /// CPU steps the watchdog (rule D) ordered (not included in the first).
    pub cpu_steps: usize,
    pub watchdog_steps: usize,
    /// Re-entries found by the hull entry peel, and the peels drawn.
    pub reentries: usize,
    pub entry_peels: usize,
    /// Rays ended on a neighbour cycle (see `max_segments`).
    pub cycled_rays: usize,
    /// Rays the CPU step found off the grid (see `repairs::cpu_step`).
    pub off_grid_rays: usize,
    /// Triangles the exit passes sent to the GL, and those the CPU cull
    /// left out (`Pipeline::cpu_cull`), both summed over the iterations.
    pub drawn_triangles: usize,
    pub culled_triangles: usize,
    /// Pixels the exit passes cleared, drew and read (`Pipeline::scissor`).
    pub pass_pixels: usize,
    /// Exit passes drawn as bands of rows (`Pipeline::bands`; 0 when every
    /// iteration drew one pass).
    pub band_passes: usize,
    /// The work counts of the cost model (`cost_model`): rays row 17
    /// visited, summed over the iterations (every live ray of the RLE, each
    /// iteration); segments integrated (every ray's cells exited) and the
    /// pieces of the transfer function they were integrated in (closed
    /// form; samples when sampled); and the exit passes' fragments, the
    /// window area of the triangles drawn in px² (an estimate: their pixel
    /// centres, not counted by the GL).
    pub ray_visits: usize,
    /// Exit passes drawn: one per iteration, one per band of a banded one.
    pub exit_passes: usize,
    pub segments: usize,
    pub pieces: usize,
    pub fragments: usize,
}

/// The wall seconds of the calling thread in each part of the peeling
/// loop (Figure 6 rows 10–19), summed over a frame's iterations (entry and
/// set-up not included). The parts run one after another: while one runs
/// on the calling thread alone (the active cells, the repairs' own work,
/// the RLE, the GL calls of a draw), the other core has only what that
/// part gives it.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize)]
pub struct LoopPhases {
    /// Rows 07/18: the cells the active rays hold: row 07 read on the ray
    /// threads, each row 18 read from the marks of the RLE update.
    pub active_cells_s: f64,
    /// Row 11: the CPU cull and the render list or the bands' lists (on
    /// the ray threads).
    pub render_list_s: f64,
    /// Rows 12–16 of the iterations drawn in one pass: upload, draw,
    /// readback (the calling thread, then llvmpipe's raster threads).
    pub draw_s: f64,
    /// Row 17 of those iterations: the ray steps (ray threads).
    pub step_s: f64,
    /// Rows 12–17 of the iterations drawn in bands, where the draw of one
    /// band and the steps of another run side by side (`peel::bands`).
    pub bands_s: f64,
    /// The repairs: their per-ray work, the wait-cycle search and the
    /// re-passes (calling thread, re-passes on the GL).
    pub repairs_s: f64,
    /// §3.2's RLE update, which also marks the cells of the rays left for
    /// row 18 (on the ray threads where the rays are many).
    pub rle_s: f64,
}

impl LoopPhases {
    pub fn total_s(&self) -> f64 {
        self.active_cells_s
            + self.render_list_s
            + self.draw_s
            + self.step_s
            + self.bands_s
            + self.repairs_s
            + self.rle_s
    }

    pub fn add(&self, o: &LoopPhases) -> LoopPhases {
        LoopPhases {
            active_cells_s: self.active_cells_s + o.active_cells_s,
            render_list_s: self.render_list_s + o.render_list_s,
            draw_s: self.draw_s + o.draw_s,
            step_s: self.step_s + o.step_s,
            bands_s: self.bands_s + o.bands_s,
            repairs_s: self.repairs_s + o.repairs_s,
            rle_s: self.rle_s + o.rle_s,
        }
    }

    /// One line: each part's wall seconds.
    pub fn describe(&self) -> String {
        format!(
            "active cells {:.3} s, render list {:.3} s, draw {:.3} s, steps {:.3} s, bands \
             (drawn and stepped together) {:.3} s, repairs {:.3} s, RLE {:.3} s = {:.3} s",
            self.active_cells_s,
            self.render_list_s,
            self.draw_s,
            self.step_s,
            self.bands_s,
            self.repairs_s,
            self.rle_s,
            self.total_s()
        )
    }
}

/// Which renderer made a frame; in the JSON as `"peel (GL)"` or
/// `"cpu-reference"`.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize)]
pub enum Renderer {
    /// The paper's parallel peeling on the GL (`peel::PeelingRenderer`).
    #[default]
    #[serde(rename = "peel (GL)")]
    PeelGl,
    /// The exact CPU reference (`reference`).
    #[serde(rename = "cpu-reference")]
    CpuReference,
}

impl Renderer {
    /// The name the statistics give it (the JSON value).
    pub fn as_str(self) -> &'static str {
        match self {
            Renderer::PeelGl => "peel (GL)",
            Renderer::CpuReference => "cpu-reference",
        }
    }
}

impl std::fmt::Display for Renderer {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.as_str())
    }
}

/// Statistics of one frame, printed and written as JSON (`--stats`). Keys
/// follow the paper's Table 1 columns. The peeling loop's counts are its
/// own [`PeelSummary`], flattened into the same JSON object (its `end` is
/// the key `loop_end`); the CPU reference fills the schedule columns with
/// the oracle's prediction (`reference::oracle`) and leaves the rest 0.
#[derive(Clone, Debug, Default, Serialize)]
pub struct FrameStats {
    pub renderer: Renderer,
    /// Iterations, rendered cells (Table 1 "# Rendered cells": the sum over
    /// iterations of the cells drawn), distinct cells, how the loop ended,
    /// and every count of the repairs (GL renderer; see `peel::repairs`).
    #[serde(flatten)]
    pub peel: PeelSummary,
    /// Pixels whose ray enters the grid.
    pub rays: usize,
    pub rays_with_reentry: usize,
    /// The rays that never finished when the loop stopped early (only
    /// without some repairs: `render --literal`; `peel.end` says where).
    pub unfinished_rays: usize,
    /// The repairs that ran on top of the paper's rules (GL renderer; see
    /// `peel::RepairSet`), in words.
    pub repairs: String,
    /// How this frame was computed: passes per iteration, integration,
    /// CPU cull, scissor (see `render --help`).
    pub pipeline: String,
    /// One frame, from the entry pass to the image (what `total_s` is);
    /// GL and CPU parts of it.
    pub gl_s: f64,
    pub cpu_s: f64,
    pub total_s: f64,
    /// Outside the frame: reading the files, pre-processing (§3.1), EGL
    /// context, shader compilation, static vertex upload, warm-up draws.
    pub setup: SetupTimes,
    pub gl_percent: f64,
    pub cpu_percent: f64,
    /// CPU seconds of the frame per thread over its wall seconds (see
    /// `thread_cpu`): how many cores it kept busy.
    pub cores_used: f64,
    /// The frame's CPU seconds per part: the drawing thread's GL calls,
    /// llvmpipe's raster threads, the ray stepping, other threads.
    pub thread_cpu: crate::thread_cpu::ThreadCpu,
    /// The calling thread's wall seconds per part of the loop (rows
    /// 10–19): where the frame runs one part at a time.
    pub loop_phases: LoopPhases,
    /// The algorithm's own data structures (Table 1 "Memory [MB]").
    pub memory_mb: f64,
    pub peak_rss_mb: f64,
    /// Threads that stepped the rays (`render --threads`, else
    /// `RAYON_NUM_THREADS`, else `thread_pools`' default for the cores, or
    /// `PeelingRenderer::set_threads`), and llvmpipe's raster
    /// threads (`LP_NUM_THREADS`, counted in /proc/self/task; 0 where that
    /// cannot be read or for the CPU reference). The image does not depend
    /// on either (tests/determinism_threads.rs).
    pub cpu_threads: usize,
    pub gl_threads: usize,
    pub sample_distance: f64,
    pub width: usize,
    pub height: usize,
    /// `render --frames N`: the first frame and the others (total_s is the
    /// first).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub frames: Option<FrameSeries>,
    /// Work that this scene did not need and that was left out, in words.
    pub skipped: Vec<String>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub error_rmse: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub error_max: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub reference_s: Option<f64>,
    /// `render --replay`: the GL part and the CPU part, each alone.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub replay: Option<ReplayTimes>,
    /// How the grid's faces are joined (`render`; `preprocess::joins`).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub joins: Option<crate::preprocess::joins::JoinReport>,
}

impl FrameStats {
    pub fn finish_percentages(&mut self) {
        let busy = self.gl_s + self.cpu_s;
        if busy > 0.0 {
            self.gl_percent = 100.0 * self.gl_s / busy;
            self.cpu_percent = 100.0 * self.cpu_s / busy;
        }
        self.peak_rss_mb = peak_rss_mb();
    }
}

/// llvmpipe's raster threads in this process: the threads named
/// `llvmpipe-N` in /proc/self/task (Linux; 0 elsewhere or before a context).
pub fn llvmpipe_threads() -> usize {
    let Ok(tasks) = std::fs::read_dir("/proc/self/task") else {
        return 0;
    };
    tasks
        .filter_map(|t| std::fs::read_to_string(t.ok()?.path().join("comm")).ok())
        .filter(|name| name.starts_with("llvmpipe-"))
        .count()
}

/// Peak resident set size of this process (Linux: VmHWM in /proc/self/status).
pub fn peak_rss_mb() -> f64 {
    std::fs::read_to_string("/proc/self/status")
        .ok()
        .and_then(|s| {
            s.lines()
                .find(|l| l.starts_with("VmHWM:"))
                .and_then(|l| l.split_whitespace().nth(1)?.parse::<f64>().ok())
        })
        .map_or(0.0, |kb| kb / 1024.0)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// `--stats` keeps one flat object: the loop's counts at the top level
    /// (no `peel` key), its end under `loop_end`, and the renderer's names
    /// as the scripts that read the JSON know them.
    #[test]
    fn the_json_keeps_flat_keys_and_the_renderer_names() {
        let mut s = FrameStats::default();
        s.peel.iterations = 7;
        s.peel.end = LoopEnd::NoProgress {
            iteration: 3,
            unfinished_rays: 2,
        };
        s.renderer = Renderer::CpuReference;
        let v = serde_json::to_value(&s).unwrap();
        assert_eq!(v["renderer"], "cpu-reference");
        assert_eq!(v["iterations"], 7);
        assert_eq!(v["loop_end"]["reason"], "no_progress");
        assert_eq!(v["loop_end"]["unfinished_rays"], 2);
        assert!(v.get("peel").is_none() && v.get("end").is_none(), "{v}");
        assert_eq!(
            serde_json::to_value(Renderer::PeelGl).unwrap(),
            Renderer::PeelGl.as_str()
        );
        assert_eq!(Renderer::PeelGl.to_string(), "peel (GL)");
    }
}
