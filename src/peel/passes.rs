//! The GL side of the passes of Figure 6: the static vertex buffer (uploaded
//! once per grid), the per-pass index list, the three programs, the
//! offscreen target, and the draw/read sequence every pass goes through:
//! set the whole state, clear, draw, read IDs (rows 4/13), depth (rows 5/14)
//! and values (rows 6/16).
//!
//! A pass draws in one of two ways ([`PassCount`]): one draw writing IDs and
//! values into two colour attachments under one depth test (the default),
//! or the paper's two passes, IDs then values, each with its own clear and
//! readback (`--passes 2`). Both give the same bits and counts
//! (tests/render_pipeline.rs, `each_drawing_option_gives_the_papers_bits`).
//! A pass clears, draws and reads only inside its [`Region`] (the scissor
//! box of the live rays, set by the peeling loop; the whole target by
//! default): pixels outside keep what the last pass there left.
//!
//! Every pass sets the whole GL state it depends on explicitly: dithering,
//! blending, sRGB, stencil, multisampling and polygon offset off; scissor on
//! at the region; front face CCW (`PeelingMesh` winds triangles CCW seen from
//! outside their cell, so a front face is a face whose outward normal points
//! at the eye); the requested culling, depth test and polygon mode.
//!
//! The context, programs, vertex buffer and target are made in `setup`,
//! outside the frame; this file is what a frame does with them.

mod setup;

pub use setup::{GlSetupTimes, SharedVertices};

use super::geometry::TriangleList;
use super::pass_state::{Cull, DepthTest, Fill, PassCount, PassState};
use crate::error::{Error, Result};
use crate::frame::ValueFormat;
use crate::gl::{check_gl, Attachment, GlContext, OffscreenTarget, Region};
use glam::Mat4;
use glow::HasContext;
use setup::PassProgram;

/// What the re-passes filter by, per pixel (y·width + x): the cell whose
/// fragments are kept (`NO_TRIANGLE`: pixel unfiltered) and the window
/// depth they must lie beyond.
#[derive(Clone, Copy, Debug)]
pub struct CellFilter<'a> {
    pub cells: &'a [u32],
    pub floors: &'a [f32],
}

fn as_bytes<T: Copy>(v: &[T]) -> &[u8] {
    // SAFETY: only used with u32, f32 and the padding-free repr(C) Vertex.
    unsafe { std::slice::from_raw_parts(v.as_ptr() as *const u8, std::mem::size_of_val(v)) }
}

/// The last readbacks, borrowed apart from the GL objects (which cannot be
/// shared between threads) so rays can read them in parallel: the whole
/// image, or one band of its rows (element 0 is pixel `first`).
#[derive(Clone, Copy)]
pub struct Readback<'a> {
    pub ids: &'a [u32],
    pub depth: &'a [f32],
    pub values: &'a [f32],
    /// The pixel index (y·width + x) of element 0.
    pub first: usize,
}

impl Readback<'_> {
    /// The triangle ID seen at `pixel` (an index into the whole image).
    #[inline]
    pub fn id(&self, pixel: usize) -> u32 {
        self.ids[pixel - self.first]
    }
    /// The window depth read at `pixel`.
    #[inline]
    pub fn depth(&self, pixel: usize) -> f32 {
        self.depth[pixel - self.first]
    }
    /// The data value read at `pixel` (only where values were read).
    #[inline]
    pub fn value(&self, pixel: usize) -> f32 {
        self.values[pixel - self.first]
    }
}

/// Where a pass of one band of rows reads back to: the rows from
/// `first_row` on of the ID, depth and value images (y·width + x less
/// first_row·width).
pub struct BandReadback<'a> {
    pub ids: &'a mut [u32],
    pub depth: &'a mut [f32],
    pub values: &'a mut [f32],
    pub first_row: usize,
}

/// The GL side of the renderer: one context, the programs, the static
/// vertex buffer and the per-pass index buffer, the offscreen target, and
/// the CPU copies of the last readbacks.
pub struct GridPasses {
    context: GlContext,
    /// Indexed by `usize::from(cell_filter)`: ordinary, filtered.
    id_program: [PassProgram; 2],
    value_program: [PassProgram; 2],
    id_value_program: [PassProgram; 2],
    vao: glow::VertexArray,
    vertex_buffer: glow::Buffer,
    /// False for a context that shares another's (`GridPasses::sharing`):
    /// that one deletes it.
    owns_vertex_buffer: bool,
    index_buffer: glow::Buffer,
    target: Option<OffscreenTarget>,
    /// Per pixel: the cell filter (R32UI; NO_TRIANGLE = unfiltered).
    held_cells: Option<glow::Texture>,
    /// Per pixel: the depth floor of the cell filter (R32F).
    depth_floor: Option<glow::Texture>,
    cell_filter: bool,
    uploaded_triangles: usize,
    pass_count: PassCount,
    region: Option<Region>,
    id_offset: u32,
    pub setup: GlSetupTimes,
    /// Scalar range (lo, hi) the 8-bit value format normalises to.
    pub scalar_range: (f32, f32),
    /// Last ID readback (NO_TRIANGLE where nothing was drawn), y·width + x.
    pub ids: Vec<u32>,
    /// Last depth readback, window depth in [0, 1].
    pub depth: Vec<f32>,
    /// Last value readback, de-normalised to scalar units.
    pub values: Vec<f32>,
    byte_scratch: Vec<u8>,
}

impl GridPasses {
    pub fn context(&self) -> &GlContext {
        &self.context
    }

    /// The last IDs, depths and values read back.
    pub fn readback(&self) -> Readback<'_> {
        Readback {
            ids: &self.ids,
            depth: &self.depth,
            values: &self.values,
            first: 0,
        }
    }

    /// One draw into two attachments, or the paper's two passes.
    pub fn set_pass_count(&mut self, count: PassCount) {
        self.pass_count = count;
    }

    pub fn pass_count(&self) -> PassCount {
        self.pass_count
    }

    /// Adds `offset` to every triangle ID the following passes write (0 in
    /// the renderer; the ID-encoding tests reach 32-bit IDs with it).
    pub fn set_id_offset(&mut self, offset: u32) {
        self.id_offset = offset;
    }

    /// Restricts the following passes' clears, draws and readbacks to
    /// `region` (`None`: the whole target).
    pub fn set_region(&mut self, region: Option<Region>) {
        self.region = region;
    }

    fn region(&self, target: &OffscreenTarget) -> Region {
        self.region
            .unwrap_or_else(|| Region::whole(target.width, target.height))
    }

    /// Whether the target already has this size (the frame allocates nothing new).
    pub fn holds_size(&self, width: usize, height: usize) -> bool {
        self.target
            .as_ref()
            .is_some_and(|t| t.width == width && t.height == height)
    }

    /// The cell filter of the re-passes: with `Some`, the following passes
    /// keep at each filtered pixel (cell ≠ `NO_TRIANGLE`) only the fragments
    /// of that cell lying beyond its depth floor (window depth strictly
    /// greater); `None` restores ordinary passes. Only the rows of the
    /// pass's region are uploaded: no pixel outside it is drawn.
    pub fn set_cell_filter(&mut self, filter: Option<CellFilter<'_>>) -> Result<()> {
        let gl = self.context.gl();
        let Some(CellFilter { cells, floors }) = filter else {
            self.cell_filter = false;
            return Ok(());
        };
        let target = self.target()?;
        let (w, h) = (target.width, target.height);
        if cells.len() != w * h || floors.len() != w * h {
            return Err(Error::Gl(format!(
                "cell filter of {} cells and {} floors for a {w}x{h} target",
                cells.len(),
                floors.len()
            )));
        }
        let rows = self.region(target);
        let texels = rows.y * w..(rows.y + rows.height) * w;
        // SAFETY: both slices hold w·h 4-byte texels, the textures' size and
        // formats, and the rows uploaded lie inside them.
        unsafe {
            gl.pixel_store_i32(glow::UNPACK_ALIGNMENT, 4);
            for (unit, tex, format, ty, bytes) in [
                (
                    glow::TEXTURE0,
                    self.held_cells,
                    glow::RED_INTEGER,
                    glow::UNSIGNED_INT,
                    as_bytes(&cells[texels.clone()]),
                ),
                (
                    glow::TEXTURE1,
                    self.depth_floor,
                    glow::RED,
                    glow::FLOAT,
                    as_bytes(&floors[texels.clone()]),
                ),
            ] {
                gl.active_texture(unit);
                gl.bind_texture(glow::TEXTURE_2D, tex);
                gl.tex_sub_image_2d(
                    glow::TEXTURE_2D,
                    0,
                    0,
                    rows.y as i32,
                    w as i32,
                    rows.height as i32,
                    format,
                    ty,
                    glow::PixelUnpackData::Slice(Some(bytes)),
                );
            }
        }
        self.cell_filter = true;
        check_gl(gl, "cell-filter upload")
    }

    /// The target's width in pixels (the row length of every readback).
    pub fn target_width(&self) -> Result<usize> {
        Ok(self.target()?.width)
    }

    fn target(&self) -> Result<&OffscreenTarget> {
        self.target
            .as_ref()
            .ok_or_else(|| Error::Gl("pass drawn before GridPasses::prepare".into()))
    }

    /// Uploads the index list of the following passes with glBufferData
    /// (Figure 6 rows 2, 7, 18: the render list).
    pub fn upload(&mut self, list: &TriangleList) -> Result<()> {
        self.upload_indices(&list.indices)
    }

    /// As `upload`, from the indices themselves (the GL replay's uploads).
    pub(crate) fn upload_indices(&mut self, indices: &[u32]) -> Result<()> {
        self.uploaded_triangles = indices.len() / 3;
        let gl = self.context.gl();
        if self.uploaded_triangles == 0 {
            return Ok(());
        }
        // SAFETY: upload of a u32 slice into a buffer we own.
        unsafe {
            gl.bind_vertex_array(Some(self.vao));
            gl.bind_buffer(glow::ELEMENT_ARRAY_BUFFER, Some(self.index_buffer));
        }
        let bytes = as_bytes(indices);
        self.context.buffer_data(
            glow::ELEMENT_ARRAY_BUFFER,
            bytes.len() as u64,
            Some(bytes),
            glow::STREAM_DRAW,
            "the triangle index list",
        )?;
        check_gl(gl, "triangle list upload")
    }

    /// Binds `program` with its uniforms and the cell-filter textures.
    fn use_program(&self, program: &PassProgram, vp: &Mat4, normalise: bool) {
        let gl = self.context.gl();
        let (lo, hi) = self.scalar_range;
        let inv = if hi > lo { 1.0 / (hi - lo) } else { 0.0 };
        // SAFETY: uniforms of the program being bound; texture units 0 and
        // 1 hold the cell-filter textures the shaders sample when filtering.
        unsafe {
            gl.use_program(Some(program.program.program));
            gl.uniform_matrix_4_f32_slice(
                Some(&program.view_projection),
                false,
                &vp.to_cols_array(),
            );
            if let Some(offset) = &program.id_offset {
                gl.uniform_1_u32(Some(offset), self.id_offset);
            }
            if let Some((u_normalise, u_range)) = &program.normalise {
                gl.uniform_1_i32(Some(u_normalise), i32::from(normalise));
                gl.uniform_2_f32(Some(u_range), lo, inv);
            }
            gl.active_texture(glow::TEXTURE0);
            gl.bind_texture(glow::TEXTURE_2D, self.held_cells);
            gl.active_texture(glow::TEXTURE1);
            gl.bind_texture(glow::TEXTURE_2D, self.depth_floor);
            gl.active_texture(glow::TEXTURE0);
        }
    }

    /// Sets every piece of GL state a pass depends on, clears the region of
    /// `attachment`'s buffers and the depth buffer, and draws the uploaded
    /// list.
    fn draw(&self, attachment: Attachment, state: PassState) -> Result<()> {
        let gl = self.context.gl();
        let target = self.target()?;
        let region = self.region(target);
        target.bind(gl, attachment);
        // SAFETY: state changes, clears and a draw of the uploaded indices
        // on the current context.
        unsafe {
            gl.disable(glow::DITHER);
            gl.disable(glow::BLEND);
            gl.disable(glow::FRAMEBUFFER_SRGB);
            gl.enable(glow::SCISSOR_TEST);
            gl.scissor(
                region.x as i32,
                region.y as i32,
                region.width as i32,
                region.height as i32,
            );
            gl.disable(glow::STENCIL_TEST);
            gl.disable(glow::MULTISAMPLE);
            gl.disable(glow::POLYGON_OFFSET_FILL);
            gl.disable(glow::POLYGON_OFFSET_LINE);
            gl.disable(glow::DEPTH_CLAMP);
            gl.disable(glow::RASTERIZER_DISCARD);
            gl.color_mask(true, true, true, true);
            gl.depth_mask(true);
            gl.enable(glow::DEPTH_TEST);
            gl.front_face(glow::CCW);
            match state.cull {
                Cull::Back => {
                    gl.enable(glow::CULL_FACE);
                    gl.cull_face(glow::BACK);
                }
                Cull::Front => {
                    gl.enable(glow::CULL_FACE);
                    gl.cull_face(glow::FRONT);
                }
                Cull::None => gl.disable(glow::CULL_FACE),
            }
            let (func, clear_depth) = match state.depth {
                DepthTest::Less => (glow::LESS, 1.0),
                DepthTest::Greater => (glow::GREATER, 0.0),
            };
            gl.depth_func(func);
            gl.polygon_mode(
                glow::FRONT_AND_BACK,
                match state.fill {
                    Fill::Solid => glow::FILL,
                    Fill::Lines => glow::LINE,
                },
            );
            // Draw buffer 0 holds the IDs (cleared to 0xFFFFFFFF, no
            // triangle), draw buffer 1 the values (cleared to 0).
            if attachment != Attachment::Values {
                gl.clear_buffer_f32_slice(glow::COLOR, 0, &[1.0; 4]);
            }
            if attachment != Attachment::Ids {
                gl.clear_buffer_f32_slice(glow::COLOR, 1, &[0.0; 4]);
            }
            gl.clear_buffer_f32_slice(glow::DEPTH, 0, &[clear_depth]);
            if self.uploaded_triangles > 0 {
                gl.bind_vertex_array(Some(self.vao));
                gl.draw_elements(
                    glow::TRIANGLES,
                    (3 * self.uploaded_triangles) as i32,
                    glow::UNSIGNED_INT,
                    0,
                );
            }
        }
        check_gl(gl, "pass draw")
    }

    /// The paper's ID pass alone (rows 3–5, 12–14).
    pub fn id_pass(&mut self, view_projection: &Mat4, state: PassState) -> Result<()> {
        self.draw_and_read(view_projection, state, Attachment::Ids)
    }

    /// The paper's value pass alone (rows 6, 15–16).
    pub fn value_pass(&mut self, view_projection: &Mat4, state: PassState) -> Result<()> {
        self.draw_and_read(view_projection, state, Attachment::Values)
    }

    /// The GL floor of a pass: the same draw as `pass` with IDs and values,
    /// ended by glFinish, without any readback (for benchmarks).
    pub fn draw_only(&mut self, view_projection: &Mat4, state: PassState) -> Result<()> {
        let normalise = self.target()?.value_format == ValueFormat::Unorm8;
        self.use_program(&self.id_value_program[0], view_projection, normalise);
        self.draw(Attachment::Both, state)?;
        // SAFETY: glFinish has no preconditions; the GL clock stops after it.
        unsafe { self.context.gl().finish() };
        Ok(())
    }

    /// The one draw/read sequence behind every pass: draws the uploaded
    /// list into `attachment` and reads it back into `self.ids`,
    /// `self.depth` (IDs and depth) and `self.values` (values), the whole
    /// image (the region's pixels read, the others kept).
    pub(crate) fn draw_and_read(
        &mut self,
        vp: &Mat4,
        state: PassState,
        attachment: Attachment,
    ) -> Result<()> {
        let pixels = self.target()?.pixel_count();
        let mut ids = std::mem::take(&mut self.ids);
        let mut depth = std::mem::take(&mut self.depth);
        let mut values = std::mem::take(&mut self.values);
        if attachment != Attachment::Values {
            ids.resize(pixels, 0);
            depth.resize(pixels, 0.0);
        }
        if attachment != Attachment::Ids {
            values.resize(pixels, 0.0);
        }
        let out = BandReadback {
            ids: &mut ids,
            depth: &mut depth,
            values: &mut values,
            first_row: 0,
        };
        let drawn = self.draw_and_read_rows(vp, state, attachment, out);
        (self.ids, self.depth, self.values) = (ids, depth, values);
        drawn
    }

    /// The one-draw pass (IDs and depth, and values when `values`) of the
    /// uploaded list inside `region`, read into `out`, which holds the rows
    /// of the band `region` lies in: the same draw and read as `pass` with
    /// one draw per pass, into buffers other threads may read while the
    /// next band is drawn.
    pub fn pass_band(
        &mut self,
        vp: &Mat4,
        state: PassState,
        values: bool,
        region: Region,
        out: BandReadback<'_>,
    ) -> Result<()> {
        self.region = Some(region);
        let attachment = if values {
            Attachment::Both
        } else {
            Attachment::Ids
        };
        self.draw_and_read_rows(vp, state, attachment, out)
    }

    /// Draws the uploaded list into `attachment` inside the region, reads
    /// the region back into the rows `out` holds (IDs and depth unless
    /// `Values`, values unless `Ids`), then waits for the GL (glFinish:
    /// the GL clock stops after it).
    fn draw_and_read_rows(
        &mut self,
        vp: &Mat4,
        state: PassState,
        attachment: Attachment,
        out: BandReadback<'_>,
    ) -> Result<()> {
        let normalise = self.target()?.value_format == ValueFormat::Unorm8;
        let program = match attachment {
            Attachment::Ids => &self.id_program,
            Attachment::Values => &self.value_program,
            Attachment::Both => &self.id_value_program,
        };
        let program = &program[usize::from(self.cell_filter)];
        self.use_program(program, vp, normalise);
        self.draw(attachment, state)?;
        let gl = self.context.gl();
        let target = self.target.as_ref().expect("drawn above");
        let region = self.region(target);
        if attachment != Attachment::Values {
            target.read_ids_rows(gl, region, out.ids, out.first_row)?;
            target.read_depth_rows(gl, region, out.depth, out.first_row)?;
        }
        if attachment != Attachment::Ids {
            target.read_values_rows(
                gl,
                region,
                self.scalar_range,
                &mut self.byte_scratch,
                out.values,
                out.first_row,
            )?;
        }
        // SAFETY: glFinish has no preconditions; the GL clock stops after it.
        unsafe { gl.finish() };
        Ok(())
    }

    /// Bytes of the readback buffers, for `FrameStats::memory_mb`.
    pub fn readback_bytes(&self) -> usize {
        4 * (self.ids.capacity() + self.depth.capacity() + self.values.capacity())
            + self.byte_scratch.capacity()
    }
}
