//! The unit costs of the frame's cost model (`cost_model`), each measured
//! in isolation: the CPU seconds of every thread of the process (the
//! drawing thread, llvmpipe's raster threads, the ray threads) spent on
//! many repetitions of one kind of work, less what the same loop costs
//! without that work, per unit.
//!
//! GL units, on a GL context of their own (a vertex buffer of hand-made
//! triangles, the renderer's programs and formats, Figure 6's exit-pass
//! state: front faces culled, GL_LESS, IDs, depth and values read back):
//!
//! - **pass**: an iteration's fixed cost: upload of a one-triangle list,
//!   state, clears, draw, the three readbacks and the wait for the raster
//!   threads, in an 8×8 region;
//! - **read-back pixel**: the same pass over the whole target, less the
//!   pass, per pixel (its clears and its three reads);
//! - **triangle**: 16,384 triangles of about ½ px² each on as many pixels
//!   (one fragment each), less the pass and the pixels, per triangle;
//! - **fragment**: 8 layers of two triangles over the whole target, drawn
//!   back to front (every fragment passes the depth test and writes), less
//!   the pass and the pixels, per fragment;
//! - **re-pass**: a pass in the cell filter of the repairs (its upload in a
//!   16×16 region), the repairs' unit.
//!
//! CPU units, on the renderer's ray pool with its own grid, mesh and
//! transfer function (row 17 as the frame runs it, `rule::step_pieces`):
//!
//! - **ray visit**: a live ray that sees another cell's face in front of
//!   it and waits (read its pixel, compare, record the wait);
//! - **segment**: a ray that sees its own cell's exit and moves to the
//!   neighbour through the LUT, integration off, less a visit;
//! - **TF piece**: the closed form of a segment (`integrate_segment`) over
//!   random segments of about a cell's length through the grid's scalar
//!   range, per piece of the transfer function integrated.

use super::geometry::{TriangleList, Vertex};
use super::pass_backend::PassBackend;
use super::pass_state::PassState;
use super::passes::{CellFilter, GridPasses, Readback};
use super::rays::{RayState, Rays};
use super::state::{FrameView, PeelInputs, RayRule};
use super::{rule, PeelingRenderer};
use crate::error::Result;
use crate::frame::{DepthFormat, FrameConfig, ValueFormat};
use crate::gl::{Region, NO_TRIANGLE};
use crate::integrate::{IntegrationMethod, RayIntegral};
use crate::preprocess::TRIANGLES_PER_CELL;
use crate::scene::TransferFunction;
use glam::Mat4;
use serde::Serialize;

/// CPU seconds (all threads) per unit of work, each measured alone.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize)]
pub struct UnitCosts {
    /// An exit pass's fixed cost (an almost empty list).
    pub pass_s: f64,
    /// A triangle through llvmpipe (vertex work, setup, binning, raster).
    pub triangle_s: f64,
    /// A fragment (shaded, depth-tested, two colour writes).
    pub fragment_s: f64,
    /// A pixel of a pass's region: its clears and three readbacks.
    pub readback_pixel_s: f64,
    /// A live ray visited by row 17 that waits.
    pub ray_visit_s: f64,
    /// A segment's step to the next cell (LUT), beyond the visit.
    pub segment_s: f64,
    /// A segment's closed form, per piece of the transfer function.
    pub piece_s: f64,
    /// A re-pass of the repairs (filtered, small region).
    pub repass_s: f64,
    /// The target size the GL units were measured at.
    pub width: usize,
    pub height: usize,
}

/// CPU seconds of every thread of this process so far.
pub fn process_cpu_s() -> f64 {
    let mut ts = libc::timespec {
        tv_sec: 0,
        tv_nsec: 0,
    };
    // SAFETY: clock_gettime writes one timespec.
    if unsafe { libc::clock_gettime(libc::CLOCK_PROCESS_CPUTIME_ID, &mut ts) } != 0 {
        return 0.0;
    }
    ts.tv_sec as f64 + ts.tv_nsec as f64 * 1e-9
}

/// The least CPU seconds per repetition of `f` over `rounds` rounds of
/// `reps` (the least: another process can only add to a round).
fn per_rep(rounds: usize, reps: usize, mut f: impl FnMut() -> Result<()>) -> Result<f64> {
    let mut best = f64::INFINITY;
    for _ in 0..rounds {
        let start = process_cpu_s();
        for _ in 0..reps {
            f()?;
        }
        best = best.min((process_cpu_s() - start) / reps as f64);
    }
    Ok(best)
}

/// A back-facing (clockwise in window space) triangle with window corners
/// `corners` (pixels, y up) at window depth `depth`, as three vertices of
/// a `width`×`height` target whose view-projection is the identity.
fn window_triangle(corners: [[f32; 2]; 3], depth: f32, size: (usize, usize)) -> [Vertex; 3] {
    let (w, h) = (size.0 as f32, size.1 as f32);
    corners.map(|[x, y]| Vertex {
        position: [2.0 * x / w - 1.0, 2.0 * y / h - 1.0, 2.0 * depth - 1.0],
        value: 0.5,
    })
}

/// The GL units at `width`×`height` (see the module docs).
fn gl_units(width: usize, height: usize, depth: DepthFormat) -> Result<(f64, f64, f64, f64, f64)> {
    let size = (width, height);
    let mut vertices = Vec::new();
    // Triangle 0: one small triangle (the almost empty list).
    vertices.extend(window_triangle(
        [[1.2, 1.2], [1.2, 2.8], [2.8, 1.2]],
        0.5,
        size,
    ));
    // One small triangle around the centre of each of `small` pixels
    // (clockwise: x then y swapped), about ½ px² each.
    let small = (width * height).min(16_384);
    let first_small = vertices.len() as u32 / 3;
    for p in 0..small {
        let (x, y) = ((p % width) as f32, (p / width) as f32);
        vertices.extend(window_triangle(
            [[x + 0.1, y + 0.1], [x + 0.5, y + 0.9], [x + 0.9, y + 0.4]],
            0.5,
            size,
        ));
    }
    // 8 layers of two triangles over the whole target, back to front.
    let layers = 8;
    let first_big = vertices.len() as u32 / 3;
    let (w, h) = (width as f32, height as f32);
    for layer in 0..layers {
        let depth = 0.9 - 0.1 * layer as f32;
        vertices.extend(window_triangle(
            [[0.0, 0.0], [0.0, h], [w, 0.0]],
            depth,
            size,
        ));
        vertices.extend(window_triangle([[w, 0.0], [0.0, h], [w, h]], depth, size));
    }
    let mut passes = GridPasses::from_vertices(&vertices, (0.0, 1.0))?;
    passes.prepare(width, height, depth, ValueFormat::R32F)?;
    let list = |triangles: std::ops::Range<u32>| {
        let mut list = TriangleList::default();
        list.indices
            .extend(triangles.flat_map(|t| [3 * t, 3 * t + 1, 3 * t + 2]));
        list
    };
    let one = list(0..1);
    let smalls = list(first_small..first_small + small as u32);
    let bigs = list(first_big..first_big + 2 * layers);
    let vp = Mat4::IDENTITY;
    let pass = |passes: &mut GridPasses, list: &TriangleList, region: Region| {
        passes.set_region(Some(region));
        passes.upload(list)?;
        passes.pass(&vp, PassState::EXIT, true)
    };
    let corner = Region {
        x: 0,
        y: 0,
        width: 8.min(width),
        height: 8.min(height),
    };
    let whole = Region::whole(width, height);
    let pass_s = per_rep(3, 200, || pass(&mut passes, &one, corner))?;
    let whole_s = per_rep(3, 40, || pass(&mut passes, &one, whole))?;
    let pixels = (width * height) as f64;
    let pixel_s = ((whole_s - pass_s) / pixels).max(0.0);
    let small_s = per_rep(3, 20, || pass(&mut passes, &smalls, whole))?;
    let triangle_s = ((small_s - whole_s) / small as f64).max(0.0);
    let big_s = per_rep(3, 20, || pass(&mut passes, &bigs, whole))?;
    let fragment_s = ((big_s - whole_s) / (layers as f64 * pixels)).max(0.0);
    // A re-pass: the cell filter uploaded for a 16×16 box, then the pass.
    let filter_box = Region {
        x: 0,
        y: 0,
        width: 16.min(width),
        height: 16.min(height),
    };
    let cells = vec![NO_TRIANGLE - 1; width * height];
    let floors = vec![0.0f32; width * height];
    let repass_s = per_rep(3, 100, || {
        passes.set_region(Some(filter_box));
        passes.set_cell_filter(Some(CellFilter {
            cells: &cells,
            floors: &floors,
        }))?;
        passes.upload(&one)?;
        passes.pass(&vp, PassState::EXIT, true)?;
        passes.set_cell_filter(None)
    })?;
    Ok((pass_s, pixel_s, triangle_s, fragment_s, repass_s))
}

impl PeelingRenderer {
    /// Every unit cost of the model, measured alone at `config`'s size and
    /// depth format with `tf` (outside any frame: a GL context of its own
    /// for the GL units, this renderer's grid and ray pool for the CPU
    /// ones). Takes about a second.
    pub fn measure_unit_costs(
        &mut self,
        config: &FrameConfig,
        tf: &TransferFunction,
    ) -> Result<UnitCosts> {
        let (pass_s, readback_pixel_s, triangle_s, fragment_s, repass_s) =
            gl_units(config.width, config.height, config.depth_format)?;
        self.passes.context().make_current()?;
        let (ray_visit_s, segment_s) = self.ray_units(config, tf)?;
        let piece_s = self.piece_unit(tf);
        Ok(UnitCosts {
            pass_s,
            triangle_s,
            fragment_s,
            readback_pixel_s,
            ray_visit_s,
            segment_s,
            piece_s,
            repass_s,
            width: config.width,
            height: config.height,
        })
    }

    /// Row 17 over up to 65,536 rays: all waiting, then all seeing their
    /// own cell's exit with integration off; each repetition starts from
    /// fresh rays, whose making is timed alone and taken off.
    fn ray_units(&mut self, config: &FrameConfig, tf: &TransferFunction) -> Result<(f64, f64)> {
        let camera = self.camera(config);
        let view = FrameView {
            view_projection: camera.gl_view_projection(),
            camera,
            settings: config.integration,
            min_segment_length: None,
            tf,
            need_values: true,
            need_reentry: false,
            integrate: false,
            depth_tolerance: 8.0 * f32::EPSILON,
        };
        let inputs = PeelInputs {
            grid: &self.grid,
            mesh: &self.mesh,
            geometry: &self.geometry,
            pipeline: self.pipeline,
            pool: self.pool.as_ref(),
            tf,
            rule: RayRule::PAPER,
            non_convex: &self.non_convex,
            watchdog_waits: u32::MAX,
            hull: &self.hull_list,
            iteration_bound: usize::MAX,
            max_segments: usize::MAX,
        };
        let pixels = config.width * config.height;
        let n = pixels.min(65_536);
        let cells = self.mesh.cell_count() as u32;
        // Each ray holds cell k % cells (one with a neighbour through its
        // triangle 0 where the mesh has one); its pixel shows that cell's
        // triangle 0 (own exit) or the next cell's (a wait), in front.
        let own: Vec<u32> = (0..n as u32)
            .map(|k| (k % cells) * TRIANGLES_PER_CELL)
            .collect();
        let other: Vec<u32> = (0..n as u32)
            .map(|k| ((k + 1) % cells) * TRIANGLES_PER_CELL)
            .collect();
        let mut ids = vec![NO_TRIANGLE; pixels];
        let depth = vec![0.25f32; pixels];
        let values = vec![0.5f32; pixels];
        let mut rays = Rays::default();
        let fresh = |rays: &mut Rays| {
            rays.clear(false);
            for k in 0..n as u32 {
                rays.push(RayState::entering(k, k % cells, 0.0, 0.5, 0.5));
            }
        };
        let step = |ids: &[u32], rays: &mut Rays| {
            let readback = Readback {
                ids,
                depth: &depth,
                values: &values,
                first: 0,
            };
            let runs = [super::rle::Run {
                pixel: 0,
                ray: 0,
                len: n as u32,
            }];
            let pieces = rays.split_runs(&runs);
            let (advanced, others) = super::state::in_pool(inputs.pool, || {
                rule::step_pieces(&readback, &view, &inputs, pieces)
            });
            std::hint::black_box((advanced, others.len()));
        };
        let copy_s = per_rep(3, 5, || {
            fresh(&mut rays);
            Ok(())
        })?;
        ids[..n].copy_from_slice(&other);
        let wait_s = per_rep(3, 5, || {
            fresh(&mut rays);
            step(&ids, &mut rays);
            Ok(())
        })?;
        ids[..n].copy_from_slice(&own);
        let advance_s = per_rep(3, 5, || {
            fresh(&mut rays);
            step(&ids, &mut rays);
            Ok(())
        })?;
        let visit = ((wait_s - copy_s) / n as f64).max(0.0);
        let segment = ((advance_s - wait_s) / n as f64).max(0.0);
        Ok((visit, segment))
    }

    /// The closed form over 100,000 random segments of about a cell's
    /// length (the grid's diagonal over the cube root of its cells), their
    /// two values a random pair of the scalar range less than a tenth of
    /// it apart; per piece integrated.
    fn piece_unit(&self, tf: &TransferFunction) -> f64 {
        let bounds = self.grid.bounds();
        let length =
            (bounds.max - bounds.min).length() / (self.mesh.cell_count() as f64).cbrt().max(1.0);
        let (lo, hi) = self.grid.scalar_range();
        let (lo, hi) = (lo as f64, hi as f64);
        let mut seed = 0x9E37_79B9_7F4A_7C15u64;
        let mut next = move || {
            seed ^= seed << 13;
            seed ^= seed >> 7;
            seed ^= seed << 17;
            (seed >> 11) as f64 / (1u64 << 53) as f64
        };
        let segments: Vec<(f64, f64, f64)> = (0..100_000)
            .map(|_| {
                let v0 = lo + (hi - lo) * next();
                let v1 = (v0 + 0.1 * (hi - lo) * (next() - 0.5)).clamp(lo, hi);
                (length * (0.5 + next()), v0, v1)
            })
            .collect();
        let settings = crate::integrate::IntegrationSettings {
            method: IntegrationMethod::ClosedForm,
            ..Default::default()
        };
        let mut best = f64::INFINITY;
        for _ in 0..3 {
            let start = process_cpu_s();
            let mut pieces = 0u64;
            for &(l, v0, v1) in &segments {
                let mut ray = RayIntegral::default();
                ray.integrate_segment(0.0, v0, l, v1, tf, &settings);
                pieces += ray.samples as u64;
                std::hint::black_box(&ray);
            }
            let spent = process_cpu_s() - start;
            best = best.min(spent / pieces.max(1) as f64);
        }
        best
    }
}
