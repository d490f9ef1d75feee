//! The parallel peeling renderer (§3), on the GL pipeline, step by step as
//! the paper's Figure 6. Start at [`core::figure6`]: rows 01–19 in one
//! function, in order.
//!
//! | Figure 6  | what                                              | module       |
//! |-----------|---------------------------------------------------|--------------|
//! | 01–19     | the loop, literally                               | [`core`]     |
//! | 01–09     | entry and re-entry from the hull (§3.2)           | [`entry`]    |
//! | (§3.2)    | run-length encoding of image space (Levoy)        | [`rle`]      |
//! | 17        | what a ray does with what it sees (§3.3, §3.4)    | [`rule`]     |
//! | 3–6, 12–16| the GL passes: objects, draw and readback         | [`passes`]   |
//! |           | their GL state (culling, depth test, fill)        | [`pass_state`] |
//! |           | the static vertex buffer and per-pass index lists | [`geometry`] |
//! |           | the CPU cull of triangles that draw nothing       | [`cull`]     |
//! | —         | the repairs, on top of the rules (not in the paper) | [`repairs`] |
//! | —         | a frame's GL part and CPU part, each alone        | [`replay`]   |
//! | —         | set-up, per-ray results, single passes            | [`outside_loop`] |
//!
//! Shared types (frame constants, row 17's steps and hooks, buffers,
//! counts) are in [`state`], per-ray state in [`rays`], the options of a
//! frame (repairs, drawing pipeline, shortcuts) in [`options`]. Arrows
//! point one way; each file imports only files of the layers above it (a
//! `use` grep of every file of `peel/`):
//!
//! 1. `pass_state`, `geometry`, `rle`, `limits` (none of `peel`);
//! 2. `rays` (→ `rle`), `options` (→ `pass_state`), `passes` (→ `geometry`,
//!    `pass_state`), then `pass_backend` (the interface the loop draws
//!    through, → `passes`) and `pass_log` (the replays' wrapper of it);
//!    `cull` (→ `geometry`);
//! 3. `state` (→ `geometry`, `options`, `passes`, `rays`, `rle`);
//! 4. `rule` (→ `passes`, `rays`, `rle`, `state`), `entry`;
//! 5. `band_contexts` (→ `geometry`, `pass_state`, `passes`), then `bands`
//!    (→ `band_contexts`, `rule`, …);
//! 6. `repairs`: `filtered`, then `repass` (→ `filtered`, `rule`), then
//!    `repair` (the interface, → `repass`), then the repairs (→ `repair`,
//!    `cpu_step`, `filtered`, `repass`, `rule`), then the list (`repairs`
//!    itself and its table, → every repair; `RepairKind`, `RepairSet`);
//! 7. `observer` (what a watcher of the frame sees, → `repairs`, `state`),
//!    then `core` (→ `observer`, `repairs`, `rule`, `bands`, `entry`, …);
//! 8. this module (→ `core`, …); nothing in `peel` imports `core`;
//! 9. `replay` (→ this module, `passes`, `pass_log`): the renderer's
//!    recorded frame and its replays, GL alone and CPU alone; with
//!    `outside_loop` (the renderer's set-up and single passes) and
//!    `unit_costs`, the only files that import this one.
//!
//! Not in the paper, and needed on every real dataset ([`repairs`]): the
//! rasteriser hands a pixel centre within 1/256 px of a shared edge to
//! either triangle, and the paper's waits then deadlock (`render
//! --literal`: 22 % of Blunt Fin's rays, 95 % of LOX Post's, 98 % of
//! Neghip's never finish at 256²). The repairs re-pass the
//! tied rays' own cells, break wait cycles, take an exact CPU step where
//! the GL cannot move a ray, bound every wait, and (optionally) find every
//! re-entry; `RepairSet` selects them, `RepairSet::NONE` is the paper. With
//! the watchdog the loop is bounded by [`iteration_bound`] (an error
//! past it, never a hang; see reference/stability.md).
//!
//! Work a given scene does not need is left out, exactly (the image does
//! not change; tests compare bits), and said in `FrameStats::skipped`:
//! the GREATER re-entry passes when re-entry is off or the hull is convex,
//! the value passes when the transfer function is constant, integration
//! when it is fully transparent, and the all-cells entry passes when the eye
//! is outside the grid's bounds.

pub mod band_contexts;
pub mod bands;
pub mod core;
pub mod cull;
pub mod entry;
pub mod geometry;
pub mod limits;
pub mod observer;
pub mod options;
pub mod outside_loop;
pub mod pass_backend;
pub mod pass_log;
pub mod pass_state;
pub mod passes;
pub mod rays;
pub mod repairs;
pub mod replay;
pub mod rle;
pub mod rule;
pub mod state;
pub mod unit_costs;

pub use observer::IterationView;
pub use options::{Pipeline, Shortcuts};
pub use pass_state::{Cull, DepthTest, Fill, PassCount, PassState};
pub use rays::{RayState, RayStatus};
pub use repairs::watchdog::{iteration_bound, watchdog_waits};
pub use repairs::{RepairKind, RepairSet};
pub use state::Step;
pub use state::{LoopEnd, PeelSummary};

use crate::error::{Error, Result};
use crate::frame::{FrameConfig, FrameStats, Image};
use crate::grid::{Bounds, CurvilinearGrid};
use crate::preprocess::PeelingMesh;
use crate::scene::{Camera, TransferFunction};
use cull::ExitFaceCuller;
use geometry::{StaticGeometry, TriangleList};
use glam::DVec3;
use passes::GridPasses;
use rays::Rays;
use repairs::RepairList;
use rle::ImageRle;
use state::{FrameView, FrameWork, LoopBuffers, PeelInputs};
use std::time::{Duration, Instant};

/// The §3 renderer for one grid: GL context, uploaded nodes, preprocessed
/// mesh, and the buffers reused from frame to frame.
pub struct PeelingRenderer {
    grid: CurvilinearGrid,
    mesh: PeelingMesh,
    bounds: Bounds,
    origin: DVec3,
    /// The other GL contexts of a banded pipeline (`band_contexts`), in
    /// the share group of `passes`' context: declared first, so they are
    /// dropped (their threads joined) before it.
    band_contexts: Vec<band_contexts::BandContext>,
    passes: GridPasses,
    /// Why they were not started for this frame's size, when memory is
    /// short (`limits::band_context_shortfall`); said in `skipped`.
    band_contexts_left_out: Option<String>,
    geometry: StaticGeometry,
    culler: ExitFaceCuller,
    pipeline: Pipeline,
    pool: Option<rayon::ThreadPool>,
    hull: Vec<u32>,
    hull_list: TriangleList,
    hull_allows_reentry: bool,
    buffers: LoopBuffers,
    rays: Rays,
    rle: ImageRle,
    shortcuts: Shortcuts,
    /// The repairs a frame runs (the list is configured from the set at the
    /// start of every frame), and their scratch.
    repair_set: RepairSet,
    repairs: RepairList,
    record_paths: bool,
    max_iterations: Option<usize>,
    last_summary: PeelSummary,
    /// Cells non-convex at the default tolerance (§3.3; rule C applies).
    non_convex: Vec<u32>,
    /// The log the next frame's GL calls go to (`replay`: recorded, or
    /// answered from a recording): that frame draws through the passes
    /// wrapped in it (`pass_log::LoggedPasses`).
    pending_log: Option<pass_log::PassLog>,
}

/// The mesh to render a grid with: §3.1's cells and triangles with
/// coincident boundary faces connected (reference/stability.md §2: LOX
/// Post's j = 0 / 75 seam, multi-block interfaces), so rays cross seams
/// instead of ending or re-entering there; the same as
/// `PeelingMesh::with_seams`, which `render` and Table 1 call directly.
/// Costs one seam detection (36 ms on LOX Post). `PeelingMesh::new` leaves
/// the seams open (a ray leaving through a seam face re-enters through the
/// face that coincides with it, `rule::finish_segment`); it is what the
/// checks that need no renderer call (convexity counts, the fuzz targets'
/// mesh check), what the tests that compare open and connected seams
/// render, and what many tests render on synthetic single blocks, which
/// have no coincident boundary faces.
pub fn mesh_for_rendering(grid: &CurvilinearGrid) -> PeelingMesh {
    PeelingMesh::with_seams(grid)
}

impl PeelingRenderer {
    /// Uploads the grid and prepares the hull list (§3.1 is `mesh`).
    /// Fails with `Error::GlUnavailable` (naming the Debian packages) when
    /// there is no EGL/Mesa.
    pub fn new(grid: &CurvilinearGrid, mesh: PeelingMesh) -> Result<PeelingRenderer> {
        if mesh.cell_count() != grid.cell_count() {
            return Err(Error::grid(
                grid.name(),
                format!("a PeelingMesh of its {} cells", grid.cell_count()),
                format!("{} cells", mesh.cell_count()),
            ));
        }
        if mesh.triangle_count() >= u32::MAX as usize {
            return Err(Error::grid(
                grid.name(),
                "fewer than 2^32 − 1 triangles (IDs are 32-bit, 0xFFFFFFFF = none)",
                format!("{}", mesh.triangle_count()),
            ));
        }
        limits::check_grid_capacity(
            grid.name(),
            grid.cell_count(),
            limits::available_memory_bytes(),
        )?;
        let geometry = StaticGeometry::new(grid, &mesh);
        let passes = GridPasses::new(grid, &geometry)?;
        let hull = mesh.hull_triangles();
        let mut hull_list = TriangleList::default();
        for &t in &hull {
            hull_list.push_triangle(&geometry, t);
        }
        let hull_allows_reentry = entry::hull_allows_reentry(grid, &mesh, &hull);
        let bounds = grid.bounds();
        Ok(PeelingRenderer {
            grid: grid.clone(),
            origin: bounds.center(),
            bounds,
            passes,
            band_contexts: Vec::new(),
            band_contexts_left_out: None,
            geometry,
            culler: ExitFaceCuller::default(),
            pipeline: Pipeline::default(),
            // The ray threads, named so the frame's profile finds them.
            pool: Some(crate::thread_pools::ray_pool(
                crate::thread_pools::PoolSizes::from_environment().rays,
            )?),
            hull,
            hull_list,
            hull_allows_reentry,
            buffers: LoopBuffers::default(),
            rays: Rays::default(),
            rle: ImageRle::default(),
            shortcuts: Shortcuts::default(),
            repair_set: RepairSet::default(),
            repairs: RepairList::default(),
            record_paths: false,
            non_convex: crate::preprocess::convexity::classify(
                grid,
                &mesh,
                crate::preprocess::convexity::ConvexityTolerance::for_grid(
                    grid,
                    crate::preprocess::convexity::ConvexityTolerance::DEFAULT_RELATIVE,
                ),
            )
            .non_convex,
            last_summary: PeelSummary::default(),
            // None: the stated bound `repairs::watchdog::iteration_bound`.
            max_iterations: None,
            pending_log: None,
            mesh,
        })
    }

    pub fn grid(&self) -> &CurvilinearGrid {
        &self.grid
    }
    pub fn mesh(&self) -> &PeelingMesh {
        &self.mesh
    }
    pub fn gl_info(&self) -> &crate::gl::GlInfo {
        self.passes.context().info()
    }
    /// Every hull triangle (what the entry passes draw).
    pub fn hull_triangles(&self) -> &[u32] {
        &self.hull
    }
    /// Whether some ray could enter the grid twice (hull not convex).
    pub fn hull_allows_reentry(&self) -> bool {
        self.hull_allows_reentry
    }
    /// How frames are drawn (see [`Pipeline`]).
    pub fn set_pipeline(&mut self, p: Pipeline) {
        self.pipeline = p;
    }
    pub fn pipeline(&self) -> Pipeline {
        self.pipeline
    }
    /// Run the CPU work over rays on `threads` threads of its own (`None`:
    /// `RAYON_NUM_THREADS`, else the default of `thread_pools`). The image
    /// does not depend on it.
    pub fn set_threads(&mut self, threads: Option<usize>) -> Result<()> {
        let n = threads.unwrap_or(crate::thread_pools::PoolSizes::from_environment().rays);
        self.pool = Some(crate::thread_pools::ray_pool(n)?);
        Ok(())
    }
    /// GL set-up times (context, compilation, static upload, warm-up).
    pub fn gl_setup(&self) -> passes::GlSetupTimes {
        self.passes.setup
    }
    pub fn set_shortcuts(&mut self, s: Shortcuts) {
        self.shortcuts = s;
    }
    /// Which repairs run on top of the paper's rules (`RepairSet::NONE`:
    /// Figure 6 literally; the default: all but `every_reentry`).
    pub fn set_repairs(&mut self, set: RepairSet) {
        self.repair_set = set;
    }
    pub fn repairs(&self) -> RepairSet {
        self.repair_set
    }
    /// Lowers the iteration bound (past it a frame fails with an error, or,
    /// without the watchdog, stops: `LoopEnd::Bound`); the default is the
    /// stated bound `repairs::watchdog::iteration_bound`.
    pub fn set_max_iterations(&mut self, n: usize) {
        self.max_iterations = Some(n);
    }
    /// The iteration bound of this grid (stability.md §5).
    pub fn iteration_bound(&self) -> usize {
        let bound = iteration_bound(
            self.mesh.cell_count(),
            self.hull.len(),
            watchdog_waits(self.grid.cell_dims()),
        );
        self.max_iterations.map_or(bound, |m| m.min(bound))
    }
    /// Find every re-entry by peeling the hull's front faces in depth order
    /// (the every-re-entry repair; off by default: §3.2's single GREATER
    /// re-entry and the paper's schedule).
    pub fn set_every_reentry(&mut self, on: bool) {
        self.repair_set = self.repair_set.with(RepairKind::EveryReentry, on);
    }
    /// Cells classified non-convex at the default tolerance (sorted).
    pub fn non_convex_cells(&self) -> &[u32] {
        &self.non_convex
    }
    /// The peeling loop's counts of the last frame (CPU steps, watchdog,
    /// re-entries found by the entry peel, besides `FrameStats`).
    pub fn last_summary(&self) -> PeelSummary {
        self.last_summary
    }
    /// Debug hook: record the cells every ray exits, in order.
    pub fn set_record_paths(&mut self, on: bool) {
        self.record_paths = on;
    }

    /// The camera of a frame (positions relative to the grid's centre).
    pub fn camera(&self, config: &FrameConfig) -> Camera {
        Camera::new(
            config.camera,
            config.width,
            config.height,
            &self.bounds,
            self.origin,
        )
    }

    /// One frame: Figure 6 from row 1 to row 19.
    pub fn render(
        &mut self,
        config: &FrameConfig,
        tf: &TransferFunction,
    ) -> Result<(Image, FrameStats)> {
        self.render_impl(config, tf, None)
    }

    /// As `render`, calling `observer` after every peeling iteration.
    pub fn render_observed(
        &mut self,
        config: &FrameConfig,
        tf: &TransferFunction,
        observer: &mut dyn FnMut(&IterationView<'_>),
    ) -> Result<(Image, FrameStats)> {
        self.render_impl(
            config,
            tf,
            Some(observer::Observer {
                on_iteration: observer,
                entry: false,
            }),
        )
    }

    /// As `render_observed`, and the observer also sees the entry
    /// (iteration 0) and which repair moved which ray (the trace).
    pub fn render_traced(
        &mut self,
        config: &FrameConfig,
        tf: &TransferFunction,
        observer: &mut dyn FnMut(&IterationView<'_>),
    ) -> Result<(Image, FrameStats)> {
        self.repairs.set_logging(true);
        let out = self.render_impl(
            config,
            tf,
            Some(observer::Observer {
                on_iteration: observer,
                entry: true,
            }),
        );
        self.repairs.set_logging(false);
        out
    }

    fn render_impl(
        &mut self,
        config: &FrameConfig,
        tf: &TransferFunction,
        observer: Option<observer::Observer<'_>>,
    ) -> Result<(Image, FrameStats)> {
        // Outside the frame's clock: the target and the warm-up draws of
        // every shader variant (only when the size or formats changed).
        self.prepare_passes(config)?;
        let started = Instant::now();
        let threads_before = crate::thread_cpu::Snapshot::now();
        let camera = self.camera(config);
        let inside = camera.eye_inside(&self.bounds);
        let s = self.shortcuts;
        let mut skipped = Vec::new();

        // Decide what this scene needs; each skip is exact.
        let need_reentry = if config.reentry && self.repair_set.contains(RepairKind::EveryReentry) {
            skipped.push(
                "re-entry passes (GL_GREATER, §3.2 rows 8–9): every re-entry comes from the hull \
                 entry peel (the every-reentry repair)"
                    .to_string(),
            );
            false
        } else if !config.reentry {
            skipped
                .push("re-entry passes (GL_GREATER, §3.2 rows 8–9): re-entry is off".to_string());
            false
        } else if s.reentry_only_if_possible && !self.hull_allows_reentry {
            skipped.push(
                "re-entry passes (GL_GREATER, §3.2 rows 8–9): the hull is convex, no ray enters twice"
                    .to_string(),
            );
            false
        } else {
            true
        };
        let need_values = if s.values_only_if_needed && tf.is_constant() {
            skipped.push(
                "value passes (§3.2 row 6, §3.3 rows 15–16): the transfer function is constant"
                    .to_string(),
            );
            false
        } else {
            true
        };
        let integrate = if s.integrate_only_if_visible && tf.is_transparent() {
            skipped.push(
                "volume integration (§3.4, row 17): the transfer function is fully transparent"
                    .to_string(),
            );
            false
        } else {
            true
        };
        if self.pipeline.banded() && !self.band_contexts_needed() {
            skipped.push(format!(
                "exit passes in bands on {} GL contexts: the grid has {} cells, fewer than the {} \
                 active cells from which an iteration is drawn in bands",
                self.pipeline.gl_contexts,
                self.geometry.cell_count(),
                self.pipeline.band_cells
            ));
        }
        if let Some(why) = &self.band_contexts_left_out {
            skipped.push(format!(
                "exit passes in bands on {} GL contexts: {why}",
                self.pipeline.gl_contexts
            ));
        }
        let all_cells_entry = inside || !s.hull_entry_when_outside;
        if !all_cells_entry {
            skipped.push(
                "all-cells exit pass for rays starting inside a cell (footnote 2): the eye is outside \
                 the grid's bounds, the hull suffices"
                    .to_string(),
            );
        }

        let mut work = FrameWork {
            view: FrameView {
                view_projection: camera.gl_view_projection(),
                camera,
                settings: config.integration,
                min_segment_length: config.min_segment_length,
                tf,
                need_values,
                need_reentry,
                integrate,
                depth_tolerance: 8.0 * f32::EPSILON,
            },
            gl_time: state::Clock::default(),
            cpu_time: state::Clock::default(),
            phases: Default::default(),
        };

        // Rows 01–19: `core::figure6`.
        self.rays.clear(self.record_paths);
        let all_cells = all_cells_entry.then(|| {
            let mut list = TriangleList::default();
            // Every cell of every block (the void cells between the blocks
            // of a multi-block grid are no part of it).
            for cell in 0..self.mesh.cell_count() as u32 {
                if !self.mesh.is_void_cell(cell) {
                    list.push_cell(&self.geometry, cell);
                }
            }
            list
        });
        let lists = entry::EntryLists {
            hull: &self.hull_list,
            all_cells: all_cells.as_ref(),
        };
        // The repairs of this frame, and their hooks into row 17.
        self.repairs.configure(self.repair_set);
        let rule = self.repairs.begin_frame(config.reentry);
        let inputs = PeelInputs {
            grid: &self.grid,
            mesh: &self.mesh,
            geometry: &self.geometry,
            pipeline: self.pipeline,
            pool: self.pool.as_ref(),
            tf,
            rule,
            non_convex: &self.non_convex,
            watchdog_waits: watchdog_waits(self.grid.cell_dims()),
            hull: &self.hull_list,
            iteration_bound: self.iteration_bound(),
            max_segments: state::max_segments(self.mesh.cell_count(), self.hull.len()),
        };
        // The loop draws on the GL's passes, or, for a recorded or replayed
        // frame only, on them wrapped in its log (set after
        // `prepare_passes`: the warm-up draws are no part of the frame).
        let mut logged = None;
        let passes: &mut dyn pass_backend::PassBackend = match self.pending_log.take() {
            Some(log) => logged.insert(pass_log::LoggedPasses::new(&mut self.passes, log)),
            None => &mut self.passes,
        };
        let peeler = core::Peeler {
            passes,
            input: &inputs,
            rays: &mut self.rays,
            rle: &mut self.rle,
            buffers: &mut self.buffers,
            culler: &mut self.culler,
            repairs: &mut self.repairs,
            band_contexts: &mut self.band_contexts,
        };
        let frame = core::figure6(peeler, lists, &mut work, observer);
        // Back to the renderer, error or not.
        self.pending_log = logged.map(pass_log::LoggedPasses::into_log);
        let (entry, peel) = frame?;
        if entry.rays == 0 {
            return Err(Error::setting(
                "camera",
                "a view in which some pixel's ray enters the grid",
                format!(
                    "no ray enters the grid \"{}\" (position {:?}, focal point {:?})",
                    self.grid.name(),
                    config.camera.position,
                    config.camera.focal_point
                ),
            ));
        }

        self.last_summary = peel;
        let image = self.rays.image(config.width, config.height);
        let memory_bytes = self.rays.bytes()
            + self.rle.bytes()
            + self.buffers.bytes()
            + self.repairs.bytes()
            + self.hull_list.bytes()
            + self.culler.bytes()
            + all_cells.as_ref().map_or(0, |s| s.bytes())
            + self.passes.readback_bytes()
            // The node copy (x, y, z, scalar as f32) the culler projects.
            + self.geometry.bytes();
        let gl_setup = self.passes.setup;
        let mut stats = FrameStats {
            renderer: crate::frame::Renderer::PeelGl,
            peel,
            rays: entry.rays,
            rays_with_reentry: entry.rays_with_reentry,
            unfinished_rays: peel.end.unfinished_rays(),
            repairs: self.repair_set.describe(),
            pipeline: self.pipeline.describe(&config.integration),
            setup: crate::frame::SetupTimes {
                context_s: gl_setup.context_s,
                compile_s: gl_setup.compile_s,
                upload_s: gl_setup.upload_s,
                warmup_s: gl_setup.warmup_s,
                ..Default::default()
            },
            gl_s: work.gl_time.wall.as_secs_f64(),
            cpu_s: work.cpu_time.wall.as_secs_f64(),
            total_s: started.elapsed().as_secs_f64(),
            memory_mb: memory_bytes as f64 / (1024.0 * 1024.0),
            sample_distance: config.integration.sample_distance,
            width: config.width,
            height: config.height,
            skipped,
            ..Default::default()
        };
        // Where the CPU time went, per thread (after the image: the frame's
        // clock stopped at total_s).
        stats.thread_cpu = crate::thread_cpu::Snapshot::now().since(
            &threads_before,
            work.gl_time.thread_cpu,
            Duration::from_secs_f64(stats.total_s),
        );
        stats.cores_used = stats.thread_cpu.cores_used;
        stats.loop_phases = work.phases;
        stats.finish_percentages();
        stats.cpu_threads = state::in_pool(self.pool.as_ref(), rayon::current_num_threads);
        stats.gl_threads = crate::frame::llvmpipe_threads();
        Ok((image, stats))
    }
}
