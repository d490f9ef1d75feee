//! A frame of the CPU reference: one exact ray per pixel, in parallel over
//! rays (rayon), each ray independent of every other, so the image is the
//! same bits whatever the thread count or scheduling.

use super::traverse::{Flow, Reentry, Tracer};
use super::{
    exact, Crossing, RayPath, ReferenceFrame, ReferenceMode, ReferenceOptions, ReferenceStats,
};
use crate::error::Result;
use crate::frame::{FrameConfig, FrameStats, Image};
use crate::grid::CurvilinearGrid;
use crate::integrate::RayIntegral;
use crate::preprocess::PeelingMesh;
use crate::scene::{Camera, TransferFunction};
use glam::DVec3;
use rayon::prelude::*;
use std::time::Instant;

/// Largest image side the reference accepts: the GL limit on this machine
/// (llvmpipe's MAX_RENDERBUFFER_SIZE), so both renderers reject the same
/// configurations.
pub const MAX_IMAGE_SIZE: usize = 16384;

/// The camera of a frame exactly as the GL path sets it up: positions
/// re-centred on the bounds' centre (`CurvilinearGrid::gl_positions`), the
/// clipping range from the bounds.
pub fn frame_camera(grid: &CurvilinearGrid, config: &FrameConfig) -> Camera {
    let bounds = grid.bounds();
    Camera::new(
        config.camera,
        config.width,
        config.height,
        &bounds,
        bounds.center(),
    )
}

/// Renders a frame with the reference (every entry integrated when
/// `config.reentry`, paths kept). See [`render_with`].
pub fn render(
    grid: &CurvilinearGrid,
    mesh: &PeelingMesh,
    tf: &TransferFunction,
    config: &FrameConfig,
    mode: ReferenceMode,
) -> Result<ReferenceFrame> {
    render_with(grid, mesh, tf, config, &ReferenceOptions::new(mode))
}

/// What one ray gives back.
struct RayOutcome {
    rgba: [f32; 4],
    path: Option<RayPath>,
    crossings: usize,
    entries: u32,
    runs: u32,
    inside: bool,
    terminated: bool,
    lost: bool,
    truncated: bool,
    nonconvex: u32,
    skipped: u32,
}

/// Renders a frame with the reference.
pub fn render_with(
    grid: &CurvilinearGrid,
    mesh: &PeelingMesh,
    tf: &TransferFunction,
    config: &FrameConfig,
    options: &ReferenceOptions,
) -> Result<ReferenceFrame> {
    let start = Instant::now();
    config.validate(MAX_IMAGE_SIZE)?;
    let camera = frame_camera(grid, config);
    camera.check("camera")?;
    let tracer = Tracer::new(grid, mesh, camera.origin)?;
    let reentry = options.reentry.unwrap_or(if config.reentry {
        Reentry::All
    } else {
        Reentry::FirstOnly
    });

    // Footnote 2: a viewpoint inside the grid starts each ray in the cell
    // that holds its origin. Candidates: cells near the near-plane rectangle.
    let inside_candidates = camera.eye_inside(&grid.bounds()).then(|| {
        let (w, h) = (config.width as f64, config.height as f64);
        let corners =
            [(0.0, 0.0), (w, 0.0), (0.0, h), (w, h)].map(|(x, y)| camera.unproject(x, y, 0.0));
        let lo = corners
            .iter()
            .fold(DVec3::splat(f64::INFINITY), |m, p| m.min(*p));
        let hi = corners
            .iter()
            .fold(DVec3::splat(f64::NEG_INFINITY), |m, p| m.max(*p));
        tracer.cells_near(lo, hi)
    });

    let settings = config.integration;
    let integrate = !tf.is_transparent();
    let (width, height) = (config.width, config.height);
    let rays_start = Instant::now();
    let outcomes: Vec<RayOutcome> = (0..width * height)
        .into_par_iter()
        .map_init(Vec::new, |scratch, index| {
            let (px, py) = (index % width, index / width);
            let (o, d) = camera.pixel_ray(px, py);
            let start_cell = inside_candidates
                .as_ref()
                .and_then(|c| tracer.containing_cell(o, c));
            let mut ray = RayIntegral::default();
            let mut crossings = Vec::new();
            let mut count = 0usize;
            let mut runs = 0u32;
            let mut last_run = None;
            let walk = tracer.walk(o, d, reentry, start_cell, scratch, |s| {
                count += 1;
                if options.keep_paths {
                    crossings.push(Crossing {
                        cell: s.cell,
                        entry: s.entry,
                        followed: s.followed,
                        t_in: s.t_in,
                        t_out: s.t_out,
                        exit_triangle: s.exit_triangle,
                    });
                }
                if !s.followed {
                    return Flow::Continue;
                }
                if last_run != Some(s.entry) {
                    last_run = Some(s.entry);
                    runs += 1;
                }
                if integrate {
                    // §3.4, Figure 6 row 17: integrate from entry to exit face.
                    match options.mode {
                        ReferenceMode::Sampled => {
                            ray.integrate_segment(s.t_in, s.v_in, s.t_out, s.v_out, tf, &settings)
                        }
                        ReferenceMode::Exact => {
                            exact::integrate_segment(&mut ray, s.t_in, s.v_in, s.t_out, s.v_out, tf)
                        }
                    }
                    // Early ray termination (§3.2), checked after each segment
                    // as the GL loop does after each iteration.
                    if ray.is_opaque(&settings) {
                        return Flow::Stop;
                    }
                }
                Flow::Continue
            });
            let path = (options.keep_paths && count > 0).then_some(RayPath {
                crossings,
                entries: walk.entries,
                started_inside: walk.started_inside,
                terminated: walk.stopped,
                lost: walk.lost,
            });
            RayOutcome {
                rgba: [
                    ray.color[0] as f32,
                    ray.color[1] as f32,
                    ray.color[2] as f32,
                    ray.opacity() as f32,
                ],
                path,
                crossings: count,
                entries: walk.entries,
                runs,
                inside: walk.started_inside && count > 0,
                terminated: walk.stopped,
                lost: walk.lost,
                truncated: walk.truncated,
                nonconvex: walk.nonconvex_exits,
                skipped: walk.skipped_entries,
            }
        })
        .collect();
    let rays_s = rays_start.elapsed().as_secs_f64();

    let mut image = Image::new(width, height);
    let mut summary = ReferenceStats {
        mode: Some(options.mode),
        reentry: Some(reentry),
        hull_triangles: tracer.hull_triangle_count(),
        ..Default::default()
    };
    let mut paths = Vec::with_capacity(outcomes.len());
    let mut path_bytes = 0usize;
    for (pixel, o) in image.rgba.iter_mut().zip(outcomes) {
        *pixel = o.rgba;
        let hit = o.crossings > 0;
        summary.rays_hit += usize::from(hit);
        summary.rays_with_reentry += usize::from(o.entries >= 2);
        summary.rays_reentered += usize::from(o.runs >= 2);
        summary.max_entries = summary.max_entries.max(o.entries);
        summary.rays_started_inside += usize::from(o.inside);
        summary.terminated_rays += usize::from(o.terminated);
        summary.lost_rays += usize::from(o.lost);
        summary.truncated_rays += usize::from(o.truncated);
        summary.nonconvex_exits += o.nonconvex as u64;
        summary.skipped_entries += o.skipped as u64;
        summary.crossings += o.crossings as u64;
        summary.max_crossings_per_ray = summary.max_crossings_per_ray.max(o.crossings);
        if let Some(p) = &o.path {
            path_bytes += p.crossings.capacity() * std::mem::size_of::<Crossing>();
        }
        paths.push(o.path);
    }
    let mut stats = FrameStats {
        renderer: crate::frame::Renderer::CpuReference,
        rays: summary.rays_hit,
        rays_with_reentry: summary.rays_with_reentry,
        cpu_s: rays_s,
        total_s: start.elapsed().as_secs_f64(),
        memory_mb: (tracer.memory_bytes() + path_bytes) as f64 / (1024.0 * 1024.0),
        sample_distance: settings.sample_distance,
        width,
        height,
        ..Default::default()
    };
    stats.finish_percentages();
    stats.cpu_threads = rayon::current_num_threads();
    Ok(ReferenceFrame {
        image,
        stats,
        summary,
        paths,
        camera,
    })
}
