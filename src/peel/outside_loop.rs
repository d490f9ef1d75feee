//! The renderer outside its loop: the GL side readied for a frame (target,
//! pass count, band contexts), what the last frame left per ray, and
//! single passes for illustrations (Figure 4), checks and the GL floor
//! benchmark. The loop itself, Figure 6, is `PeelingRenderer::render`.

use super::geometry::TriangleList;
use super::{band_contexts, limits, PeelingRenderer};
use super::{Cull, DepthTest, Fill, PassState, RayState};
use crate::error::{Error, Result};
use crate::frame::FrameConfig;
use crate::preprocess::TRIANGLES_PER_CELL;
use glam::Mat4;
use std::time::Instant;

impl PeelingRenderer {
    /// Per-pixel number of cells the last frame's rays exited (0: no ray).
    pub fn ray_visits(&self) -> Vec<u32> {
        let c = self.passes.ids.len();
        self.rays.visits(c)
    }

    /// Per ray of the last frame (with `set_record_paths(true)`): its pixel
    /// and the cells it exited, in order.
    pub fn ray_paths(&self) -> Vec<(u32, Vec<u32>)> {
        match &self.rays.paths {
            None => Vec::new(),
            Some(p) => self
                .rays
                .rays
                .iter()
                .zip(p)
                .map(|(r, p)| (r.pixel, p.clone()))
                .collect(),
        }
    }

    /// Final state of every ray of the last frame, in pixel order.
    pub fn rays(&self) -> &[RayState] {
        &self.rays.rays
    }

    /// The GL floor of a frame (benchmarks): draws each recorded exit-pass
    /// triangle list in its region with the one-draw program, each draw
    /// ended by glFinish, no readback and no CPU work; returns the seconds.
    pub fn gl_floor(
        &mut self,
        config: &FrameConfig,
        lists: &[(TriangleList, Option<crate::gl::Region>)],
    ) -> Result<f64> {
        self.prepare_passes(config)?;
        let vp = self.camera(config).gl_view_projection();
        let started = Instant::now();
        for (list, region) in lists {
            self.passes.set_region(*region);
            self.passes.upload(list)?;
            self.passes.draw_only(&vp, PassState::EXIT)?;
        }
        self.passes.set_region(None);
        Ok(started.elapsed().as_secs_f64())
    }

    // ----- Lower-level passes, for illustrations (Figure 4) and checks -----

    /// Validates `config` and readies the GL side for it: the target (made
    /// and warmed up when the size or formats changed) and the pass count.
    pub(super) fn prepare_passes(&mut self, config: &FrameConfig) -> Result<()> {
        limits::check_image_size(config.width, config.height, self.gl_info())?;
        if !self.passes.holds_size(config.width, config.height) {
            limits::check_image_memory(
                config.width,
                config.height,
                limits::available_memory_bytes(),
            )?;
        }
        config.validate(self.gl_info().max_image_size())?;
        self.camera(config).check("camera")?;
        self.passes.prepare(
            config.width,
            config.height,
            config.depth_format,
            config.value_format,
        )?;
        self.passes.set_pass_count(self.pipeline.passes);
        self.prepare_band_contexts(config)
    }

    /// Whether some iteration may be drawn in bands by more than one GL
    /// context: no render list can hold more cells than the grid has.
    pub(super) fn band_contexts_needed(&self) -> bool {
        self.pipeline.banded() && self.geometry.cell_count() >= self.pipeline.band_cells
    }

    /// The other GL contexts of a banded pipeline (`Pipeline::gl_contexts`),
    /// started on first use, each with the static vertex buffer, and given
    /// the frame's target: set-up, outside the frame.
    pub(super) fn prepare_band_contexts(&mut self, config: &FrameConfig) -> Result<()> {
        self.band_contexts_left_out = None;
        let mut wanted = if self.band_contexts_needed() {
            self.pipeline.gl_contexts.max(1) - 1
        } else {
            0
        };
        // Each context started counts: one that is already there holds its
        // memory, a new one would take it.
        let more = wanted.saturating_sub(self.band_contexts.len());
        if more > 0 {
            let available = limits::available_memory_bytes().map(|a| a / more as u64);
            if let Some(why) = limits::band_context_shortfall(
                self.geometry.cell_count(),
                config.width,
                config.height,
                available,
            ) {
                self.band_contexts_left_out = Some(why);
                wanted = 0;
            }
        }
        self.band_contexts.truncate(wanted);
        while self.band_contexts.len() < wanted {
            let index = self.band_contexts.len() + 1;
            let context = band_contexts::BandContext::start(
                index,
                self.passes.shared_vertices(),
                self.passes.scalar_range,
            )?;
            self.band_contexts.push(context);
        }
        for context in &mut self.band_contexts {
            context.prepare(
                config.width,
                config.height,
                config.depth_format,
                config.value_format,
            )?;
        }
        // The calling thread's context is current again.
        self.passes.context().make_current()
    }

    fn one_pass_setup(&mut self, config: &FrameConfig, triangles: &[u32]) -> Result<Mat4> {
        self.prepare_passes(config)?;
        let limit = self.mesh.triangle_count() as u32;
        if let Some(&bad) = triangles.iter().find(|&&t| t >= limit) {
            return Err(Error::setting(
                "triangles",
                format!("triangle IDs below {limit}"),
                format!("{bad}"),
            ));
        }
        let vp = self.camera(config).gl_view_projection();
        let mut list = TriangleList::default();
        for &t in triangles {
            list.push_triangle(&self.geometry, t);
        }
        self.passes.upload(&list)?;
        Ok(vp)
    }

    /// Draws `triangles` shaded with their IDs; returns per pixel the ID
    /// (`gl::NO_TRIANGLE` where none) and the window depth.
    pub fn draw_triangle_ids(
        &mut self,
        config: &FrameConfig,
        triangles: &[u32],
        state: PassState,
    ) -> Result<(Vec<u32>, Vec<f32>)> {
        let vp = self.one_pass_setup(config, triangles)?;
        self.passes.id_pass(&vp, state)?;
        Ok((self.passes.ids.clone(), self.passes.depth.clone()))
    }

    /// Draws `triangles` shaded with the data values; returns them per pixel
    /// (0 where no triangle: check with the ID pass).
    pub fn draw_triangle_values(
        &mut self,
        config: &FrameConfig,
        triangles: &[u32],
        state: PassState,
    ) -> Result<Vec<f32>> {
        let vp = self.one_pass_setup(config, triangles)?;
        self.passes.value_pass(&vp, state)?;
        Ok(self.passes.values.clone())
    }

    /// Draws the edges of `triangles` (glPolygonMode GL_LINE), each in its
    /// triangle's ID, Figure 4(a).
    pub fn draw_triangle_lines(
        &mut self,
        config: &FrameConfig,
        triangles: &[u32],
        cull: Cull,
    ) -> Result<Vec<u32>> {
        let vp = self.one_pass_setup(config, triangles)?;
        self.passes.id_pass(
            &vp,
            PassState {
                cull,
                depth: DepthTest::Less,
                fill: Fill::Lines,
            },
        )?;
        Ok(self.passes.ids.clone())
    }

    /// All twelve triangles of each of `cells`.
    pub fn cell_triangles(cells: &[u32]) -> Vec<u32> {
        cells
            .iter()
            .flat_map(|&c| (0..TRIANGLES_PER_CELL).map(move |r| c * TRIANGLES_PER_CELL + r))
            .collect()
    }
}
