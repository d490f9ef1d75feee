//! VTK's mappers on the same axes: the Bunyk ray caster
//! (`vtkUnstructuredGridVolumeRayCastMapper` with the exact linear ray
//! integrator) at several image sample distances, and projected tetrahedra
//! (`vtkProjectedTetrahedraMapper`), rendered by the project's script
//! `scripts/vtk_error_vs_time.py` in a Python that has `vtk`.
//!
//! Same data (this module writes the very grid curvipeel renders: nodes and
//! scalar), same camera (curvipeel's camera file is in vtkCamera's terms),
//! same transfer function ([`VtkTransfer`]: curvipeel's extinction, linear
//! in s as VTK's), same size, no early termination, over black. Timed in
//! the same run as curvipeel's frames, as the benchmark kit times VTK: the
//! median of frames 1–5 (each turned by 2° of azimuth) after frame 0; the
//! image for the error is rendered afterwards at the reference's camera.
//!
//! Bunyk's rays go through pixel corners, which the script moves onto the
//! pixel centres (half a sampled pixel of window-centre shift) so that the
//! error is not that of a half-pixel offset.

use super::vtk_model::VtkTransfer;
use super::{rgb_error, Changes, Point};
use crate::error::{Error, Result};
use crate::frame::Image;
use crate::grid::CurvilinearGrid;
use crate::scene::CameraSpec;
use glam::DVec3;
use serde::Deserialize;
use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::Command;

/// The script, in the crate's source folder (fixed at build time, as the
/// data directory's default).
pub const SCRIPT: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/scripts/vtk_error_vs_time.py");

/// Bunyk's image sample distances (pixels between rays; 0.5 casts 4 rays
/// per pixel, 2 one per 4 pixels).
pub const BUNYK_IMAGE_SAMPLE_DISTANCES: [f64; 4] = [0.5, 1.0, 2.0, 4.0];

/// Frames per VTK run: frame 0 and the 5 timed ones (the kit's).
pub const FRAMES: usize = 6;

#[derive(Deserialize)]
struct RunOut {
    name: String,
    first_frame_s: f64,
    median_frame_s: f64,
    min_frame_s: f64,
    max_frame_s: f64,
    frames_s: Vec<f64>,
    image: PathBuf,
}

#[derive(Deserialize)]
struct ScriptOut {
    vtk: String,
    tets: usize,
    runs: Vec<RunOut>,
    probe: Option<PathBuf>,
}

/// What VTK gave: its points (without errors yet), images, the probe values.
pub struct VtkOutcome {
    pub version: String,
    pub tets: usize,
    /// (point with error fields unset, its image)
    pub runs: Vec<(Point, Image)>,
    /// VTK's interpolant at the probe points: (value, inside the grid).
    pub probe: Vec<(f64, bool)>,
}

fn write_grid(grid: &CurvilinearGrid, path: &Path) -> Result<()> {
    let mut bytes = Vec::with_capacity(12 + grid.node_count() * 28);
    for d in grid.node_dims() {
        bytes.extend_from_slice(&(d as u32).to_le_bytes());
    }
    for p in grid.positions() {
        for c in p.to_array() {
            bytes.extend_from_slice(&c.to_le_bytes());
        }
    }
    for s in grid.scalars() {
        bytes.extend_from_slice(&s.to_le_bytes());
    }
    std::fs::write(path, bytes).map_err(|e| Error::io(path, e))
}

/// Runs the script with `python` on `grid` at `size`×`size` in `work`.
#[allow(clippy::too_many_arguments)]
pub fn run(
    python: &Path,
    script: &Path,
    grid: &CurvilinearGrid,
    camera: &CameraSpec,
    tf: &VtkTransfer,
    size: usize,
    probe_points: &[DVec3],
    work: &Path,
) -> Result<VtkOutcome> {
    std::fs::create_dir_all(work).map_err(|e| Error::io(work, e))?;
    let grid_path = work.join("grid.bin");
    write_grid(grid, &grid_path)?;
    let probe_path = work.join("probe_points.bin");
    let mut probe_bytes = Vec::new();
    for p in probe_points {
        for c in p.to_array() {
            probe_bytes.extend_from_slice(&c.to_le_bytes());
        }
    }
    std::fs::write(&probe_path, probe_bytes).map_err(|e| Error::io(&probe_path, e))?;
    let mut runs: Vec<serde_json::Value> = BUNYK_IMAGE_SAMPLE_DISTANCES
        .iter()
        .map(|isd| {
            serde_json::json!({"name": format!("bunyk_isd{isd}"), "mapper": "bunyk",
                               "image_sample_distance": isd})
        })
        .collect();
    runs.push(serde_json::json!({"name": "pt", "mapper": "pt"}));
    let job = serde_json::json!({
        "grid": grid_path,
        "camera": camera,
        "tf": {
            "opacity_points": tf.opacity_points.iter().map(|p| [p.0, p.1]).collect::<Vec<_>>(),
            "color_points": tf.color_points.iter()
                .map(|(s, c)| [*s, c[0], c[1], c[2]]).collect::<Vec<_>>(),
        },
        "size": size,
        "frames": FRAMES,
        "runs": runs,
        "out_dir": work,
        "probe_points": (!probe_points.is_empty()).then_some(&probe_path),
    });
    let job_path = work.join("job.json");
    let mut f = std::fs::File::create(&job_path).map_err(|e| Error::io(&job_path, e))?;
    f.write_all(job.to_string().as_bytes())
        .map_err(|e| Error::io(&job_path, e))?;
    let output = Command::new(python)
        .arg(script)
        .arg(&job_path)
        .output()
        .map_err(|e| Error::io(python, e))?;
    let stderr = String::from_utf8_lossy(&output.stderr);
    if !output.status.success() {
        return Err(Error::argument(
            "--vtk-python",
            format!(
                "a Python that runs {} (needs vtk and numpy)",
                script.display()
            ),
            format!(
                "{} ({}): {}",
                output.status,
                python.display(),
                tail(&stderr)
            ),
        ));
    }
    let out: ScriptOut = serde_json::from_slice(&output.stdout).map_err(|e| {
        Error::format(
            script,
            "one JSON object on stdout",
            format!("{e}: {}", tail(&stderr)),
        )
    })?;
    let mut points = Vec::new();
    for r in &out.runs {
        let bytes = std::fs::read(&r.image).map_err(|e| Error::io(&r.image, e))?;
        if bytes.len() != 3 * size * size {
            return Err(Error::format(
                &r.image,
                format!("{} bytes of RGB8", 3 * size * size),
                format!("{} bytes", bytes.len()),
            ));
        }
        let image = Image {
            width: size,
            height: size,
            rgba: bytes
                .chunks_exact(3)
                .map(|c| {
                    [
                        c[0] as f32 / 255.0,
                        c[1] as f32 / 255.0,
                        c[2] as f32 / 255.0,
                        0.0,
                    ]
                })
                .collect(),
        };
        let (renderer, label, isd) = match r.name.strip_prefix("bunyk_isd") {
            Some(isd) => (
                "VTK Bunyk",
                format!("ISD {isd} px"),
                isd.parse::<f64>().ok(),
            ),
            None => ("VTK PT", "PT".to_string(), None),
        };
        let later = r.frames_s.len().saturating_sub(1);
        points.push((
            Point {
                renderer: renderer.into(),
                curve: renderer.into(),
                label,
                size,
                changes: Changes::Error,
                sample_distance: isd,
                flags: format!(
                    "{} (first frame {:.3} s)",
                    if renderer == "VTK PT" {
                        "vtkProjectedTetrahedraMapper".to_string()
                    } else {
                        format!(
                            "vtkUnstructuredGridVolumeRayCastMapper Bunyk + linear integrator, \
                             ImageSampleDistance {}",
                            isd.unwrap_or(1.0)
                        )
                    },
                    r.first_frame_s
                ),
                time_median_s: r.median_frame_s,
                time_min_s: r.min_frame_s,
                time_max_s: r.max_frame_s,
                timed_frames: later,
                iterations: None,
                stuck_rays: None,
                rmse: f64::NAN,
                max_abs: f64::NAN,
                rmse_vtk_model: None,
            },
            image,
        ));
    }
    let probe = match &out.probe {
        Some(p) => {
            let bytes = std::fs::read(p).map_err(|e| Error::io(p, e))?;
            bytes
                .chunks_exact(16)
                .map(|c| {
                    let v = f64::from_le_bytes(c[..8].try_into().expect("8 bytes"));
                    let ok = f64::from_le_bytes(c[8..].try_into().expect("8 bytes"));
                    (v, ok > 0.5)
                })
                .collect()
        }
        None => Vec::new(),
    };
    Ok(VtkOutcome {
        version: out.vtk,
        tets: out.tets,
        runs: points,
        probe,
    })
}

/// The errors of VTK's points against `truth` and, if given, `vtk_model`.
pub fn score(
    runs: Vec<(Point, Image)>,
    truth: &Image,
    vtk_model: Option<&Image>,
) -> Result<Vec<Point>> {
    runs.into_iter()
        .map(|(mut p, image)| {
            (p.rmse, p.max_abs) = rgb_error(&image, truth)?;
            p.rmse_vtk_model = vtk_model
                .map(|m| rgb_error(&image, m).map(|e| e.0))
                .transpose()?;
            Ok(p)
        })
        .collect()
}

fn tail(s: &str) -> String {
    let lines: Vec<&str> = s.lines().collect();
    lines[lines.len().saturating_sub(8)..].join("\n")
}
