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

use super::geometry::{StaticGeometry, TriangleList, Vertex};
use super::pass_log::{PassKey, PassLog};
use super::pass_state::{Cull, DepthTest, Fill, PassCount, PassState};
use crate::error::{Error, Result};
use crate::frame::{DepthFormat, ValueFormat};
use crate::gl::texture::nearest_texture_2d;
use crate::gl::{check_gl, Attachment, GlContext, OffscreenTarget, Program, Region, ShareGroup};
use crate::grid::CurvilinearGrid;
use glam::Mat4;
use glow::HasContext;
use std::time::Instant;

/// Cells per chunk of the static vertex upload: 2¹⁶ cells, 12 MiB of vertices.
const UPLOAD_CHUNK_CELLS: u32 = 1 << 16;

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

/// A linked program and the uniforms the passes set.
struct PassProgram {
    program: Program,
    view_projection: glow::UniformLocation,
    /// None where the program does not read the ID (the value program
    /// without the cell filter: the linker drops the uniform).
    id_offset: Option<glow::UniformLocation>,
    /// The value programs' normalisation (None for the ID program).
    normalise: Option<(glow::UniformLocation, glow::UniformLocation)>,
}

impl PassProgram {
    /// `fragment_main` is composed after the `#version` line (GLSL 3.30, the
    /// floor: `gl::info`), the ID encoding (`glsl/id_encoding.glsl`) and the
    /// shared cell-filter block (`glsl/cell_filter.glsl`), with the filter
    /// compiled in (`filter`, the re-passes: its two samplers get texture
    /// units 0 and 1 here) or out (ordinary passes: no discard, no texture
    /// fetch, which keeps llvmpipe's fragment path short).
    fn new(
        gl: &glow::Context,
        name: &str,
        fragment_main: &str,
        values: bool,
        filter: bool,
    ) -> Result<Self> {
        let fragment = format!(
            "#version 330 core\n#define CELL_FILTER {}\n{}\n{}\n{}",
            u8::from(filter),
            include_str!("../../glsl/id_encoding.glsl"),
            include_str!("../../glsl/cell_filter.glsl"),
            fragment_main
        );
        let name = format!("{name}{}", if filter { " (cell filter)" } else { "" });
        let program = Program::new(
            gl,
            &name,
            include_str!("../../glsl/triangle.vert"),
            &fragment,
        )?;
        if filter {
            // The units the passes bind the two cell-filter textures to
            // (`use_program`); GLSL 3.30 has no layout(binding).
            // SAFETY: uniforms of the linked program, set while it is bound.
            unsafe {
                gl.use_program(Some(program.program));
                for (sampler, unit) in [("u_held_cells", 0), ("u_depth_floor", 1)] {
                    gl.uniform_1_i32(Some(&program.uniform(gl, sampler)?), unit);
                }
                gl.use_program(None);
            }
        }
        Ok(PassProgram {
            view_projection: program.uniform(gl, "u_view_projection")?,
            // SAFETY: a query on a linked program.
            id_offset: unsafe { gl.get_uniform_location(program.program, "u_id_offset") },
            normalise: if values {
                Some((
                    program.uniform(gl, "u_normalise")?,
                    program.uniform(gl, "u_range")?,
                ))
            } else {
                None
            },
            program,
        })
    }
}

/// Set-up times of the GL side (reported beside the frame, never in it).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct GlSetupTimes {
    /// EGL display, context and glow loader.
    pub context_s: f64,
    /// Compiling and linking the six programs (three, each with and
    /// without the cell filter).
    pub compile_s: f64,
    /// Building and uploading the static vertex buffer (§3.1, once per grid).
    pub upload_s: f64,
    /// The last target (re)creation and the warm-up draws of every shader
    /// variant a frame uses.
    pub warmup_s: f64,
}

/// Writes the vertex buffer's bytes while it is bound to ARRAY_BUFFER.
type WriteVertices<'f> = Box<dyn FnOnce(&GlContext) -> Result<()> + 'f>;

/// Where a context's static vertex buffer comes from.
enum VertexSource<'f> {
    /// A buffer of this many bytes, written by the closure while bound to
    /// ARRAY_BUFFER.
    New(u64, WriteVertices<'f>),
    /// Another context's, in a context of its share group.
    Shared(SharedVertices),
}

/// A context's static vertex buffer as another thread names it to share it
/// (`GridPasses::shared_vertices`, `GridPasses::sharing`).
#[derive(Clone, Copy, Debug)]
pub struct SharedVertices {
    group: ShareGroup,
    buffer: glow::Buffer,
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
    /// While a frame is recorded or replayed (`replay`): what the GL calls
    /// are kept in, or answered from.
    pub(super) log: Option<PassLog>,
}

impl GridPasses {
    /// Creates a context, compiles the programs, and uploads the static
    /// vertex buffer of `geometry` (position at location 0, value at 1).
    pub fn new(grid: &CurvilinearGrid, geometry: &StaticGeometry) -> Result<GridPasses> {
        if 12 * geometry.cell_count() >= i32::MAX as usize {
            return Err(Error::grid(
                grid.name(),
                "fewer than 2^31 / 12 cells (the triangle ID is gl_VertexID, a signed 32-bit int)",
                format!("{} cells", geometry.cell_count()),
            ));
        }
        // The buffer is allocated once and filled in chunks of cells, so
        // the CPU never holds more than one chunk of it: at 2·10⁶ cells the
        // whole buffer is 366 MiB, a chunk 12 MiB (benches/scale).
        let cells = geometry.cell_count() as u32;
        let bytes = geometry.cell_count() as u64 * std::mem::size_of::<Vertex>() as u64 * 12;
        let fill = move |context: &GlContext| {
            let mut first = 0u32;
            while first < cells {
                let end = cells.min(first.saturating_add(UPLOAD_CHUNK_CELLS));
                let chunk = geometry.vertices_of(first..end);
                let offset = first as u64 * 12 * std::mem::size_of::<Vertex>() as u64;
                // Inside the buffer: offset + chunk ≤ bytes.
                context.buffer_sub_data(
                    glow::ARRAY_BUFFER,
                    offset,
                    as_bytes(&chunk),
                    "the static vertex buffer",
                )?;
                first = end;
            }
            Ok(())
        };
        GridPasses::with_vertex_buffer(
            VertexSource::New(bytes, Box::new(fill)),
            grid.scalar_range(),
        )
    }

    /// A context of `shared`'s share group with its static vertex buffer:
    /// programs, vertex array, index buffer and targets of its own, the
    /// vertices not copied (the band contexts). The context that made the
    /// buffer must outlive this one.
    pub fn sharing(shared: SharedVertices, scalar_range: (f32, f32)) -> Result<GridPasses> {
        GridPasses::with_vertex_buffer(VertexSource::Shared(shared), scalar_range)
    }

    /// This context's static vertex buffer, for [`GridPasses::sharing`].
    pub fn shared_vertices(&self) -> SharedVertices {
        SharedVertices {
            group: self.context.share_group(),
            buffer: self.vertex_buffer,
        }
    }

    /// As `new`, with any vertex buffer (the GL tests draw rectangles): the
    /// triangle ID of a triangle is its provoking (last) vertex's index.
    pub fn from_vertices(vertices: &[Vertex], scalar_range: (f32, f32)) -> Result<GridPasses> {
        let bytes = as_bytes(vertices);
        let fill = |context: &GlContext| {
            // SAFETY: the vertex buffer is bound to ARRAY_BUFFER and holds these bytes.
            unsafe {
                context
                    .gl()
                    .buffer_sub_data_u8_slice(glow::ARRAY_BUFFER, 0, bytes)
            };
            check_gl(context.gl(), "static vertex buffer upload")
        };
        GridPasses::with_vertex_buffer(
            VertexSource::New(bytes.len() as u64, Box::new(fill)),
            scalar_range,
        )
    }

    /// Creates the context and programs and the static vertex buffer: a new
    /// one (a failed allocation is an error naming the size) that its
    /// closure writes while it is bound to ARRAY_BUFFER, or another
    /// context's, in a context of its share group.
    fn with_vertex_buffer(
        source: VertexSource<'_>,
        scalar_range: (f32, f32),
    ) -> Result<GridPasses> {
        let started = Instant::now();
        let context = match &source {
            VertexSource::New(..) => GlContext::new()?,
            VertexSource::Shared(shared) => GlContext::sharing(shared.group)?,
        };
        let context_s = started.elapsed().as_secs_f64();
        let started = Instant::now();
        let gl = context.gl();
        let both = |name: &str, source: &str, values: bool| -> Result<[PassProgram; 2]> {
            Ok([
                PassProgram::new(gl, name, source, values, false)?,
                PassProgram::new(gl, name, source, values, true)?,
            ])
        };
        let id_program = both(
            "triangle ID program",
            include_str!("../../glsl/triangle_id.frag"),
            false,
        )?;
        let value_program = both(
            "triangle value program",
            include_str!("../../glsl/triangle_value.frag"),
            true,
        )?;
        let id_value_program = both(
            "triangle ID and value program",
            include_str!("../../glsl/triangle_id_value.frag"),
            true,
        )?;
        let compile_s = started.elapsed().as_secs_f64();
        let started = Instant::now();
        let stride = std::mem::size_of::<Vertex>() as i32;
        // SAFETY: vertex-array setup on the current context; offsets match
        // the repr(C) layout of Vertex (12 + 4 bytes).
        unsafe {
            let vao = gl
                .create_vertex_array()
                .map_err(|e| Error::Gl(format!("glCreateVertexArrays: {e}")))?;
            gl.bind_vertex_array(Some(vao));
            let (vertex_buffer, owns_vertex_buffer) = match source {
                VertexSource::New(bytes, fill) => {
                    let buffer = gl
                        .create_buffer()
                        .map_err(|e| Error::Gl(format!("glCreateBuffers: {e}")))?;
                    gl.bind_buffer(glow::ARRAY_BUFFER, Some(buffer));
                    context.buffer_data(
                        glow::ARRAY_BUFFER,
                        bytes,
                        None,
                        glow::STATIC_DRAW,
                        "the static vertex buffer (12 vertices of 16 B per cell)",
                    )?;
                    fill(&context)?;
                    (buffer, true)
                }
                // The name is the share group's: the same storage, bound
                // in this context's own vertex array.
                VertexSource::Shared(shared) => {
                    gl.bind_buffer(glow::ARRAY_BUFFER, Some(shared.buffer));
                    (shared.buffer, false)
                }
            };
            gl.enable_vertex_attrib_array(0);
            gl.vertex_attrib_pointer_f32(0, 3, glow::FLOAT, false, stride, 0);
            gl.enable_vertex_attrib_array(1);
            gl.vertex_attrib_pointer_f32(1, 1, glow::FLOAT, false, stride, 12);
            let index_buffer = gl
                .create_buffer()
                .map_err(|e| Error::Gl(format!("glCreateBuffers: {e}")))?;
            gl.bind_buffer(glow::ELEMENT_ARRAY_BUFFER, Some(index_buffer));
            // The flat triangle ID comes from the last vertex of each
            // triangle (GL's default; set explicitly, glow has no wrapper).
            context.provoking_vertex_last()?;
            check_gl(gl, "static vertex buffer")?;
            gl.finish();
            let upload_s = started.elapsed().as_secs_f64();
            Ok(GridPasses {
                id_program,
                value_program,
                id_value_program,
                vao,
                vertex_buffer,
                owns_vertex_buffer,
                index_buffer,
                target: None,
                held_cells: None,
                depth_floor: None,
                cell_filter: false,
                uploaded_triangles: 0,
                pass_count: PassCount::One,
                region: None,
                id_offset: 0,
                setup: GlSetupTimes {
                    context_s,
                    compile_s,
                    upload_s,
                    warmup_s: 0.0,
                },
                scalar_range,
                ids: Vec::new(),
                depth: Vec::new(),
                values: Vec::new(),
                byte_scratch: Vec::new(),
                log: None,
                context,
            })
        }
    }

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

    /// Makes the context current and (re)creates the target when the frame
    /// size or formats changed; a new target is warmed up (every shader
    /// variant a frame uses drawn once, so the first timed frame does not
    /// pay llvmpipe's JIT). The region is reset to the whole target.
    /// Whether the target already has this size (the frame allocates nothing new).
    pub fn holds_size(&self, width: usize, height: usize) -> bool {
        self.target
            .as_ref()
            .is_some_and(|t| t.width == width && t.height == height)
    }

    pub fn prepare(
        &mut self,
        width: usize,
        height: usize,
        depth: DepthFormat,
        value: ValueFormat,
    ) -> Result<()> {
        self.context.make_current()?;
        self.cell_filter = false;
        self.region = None;
        if let Some(t) = &self.target {
            if t.matches(width, height, depth, value) {
                return Ok(());
            }
        }
        let started = Instant::now();
        let gl = self.context.gl();
        if let Some(t) = self.target.take() {
            t.delete(gl);
        }
        for tex in [self.held_cells.take(), self.depth_floor.take()]
            .into_iter()
            .flatten()
        {
            // SAFETY: a texture this object created.
            unsafe { gl.delete_texture(tex) };
        }
        self.target = Some(OffscreenTarget::new(gl, width, height, depth, value)?);
        let context = &self.context;
        self.held_cells = Some(nearest_texture_2d(context, glow::R32UI, width, height)?);
        self.depth_floor = Some(nearest_texture_2d(context, glow::R32F, width, height)?);
        check_gl(gl, "cell-filter textures")?;
        self.warm_up()?;
        self.setup.warmup_s = started.elapsed().as_secs_f64();
        Ok(())
    }

    /// Draws the cube of cell 0 in every pass state and program a frame
    /// uses, with and without the cell filter (llvmpipe compiles a shader
    /// variant per state the first time it is drawn). Leaves the readbacks
    /// and the index buffer empty.
    fn warm_up(&mut self) -> Result<()> {
        let mut cube = TriangleList::default();
        // Cell 0's triangles: indices 0..12 of the static buffer suffice to
        // reach the rasteriser (the draw need not be meaningful).
        cube.indices
            .extend((0..12u32).flat_map(|i| [i, (i + 1) % 12, (i + 2) % 12]));
        self.upload(&cube)?;
        let vp = Mat4::IDENTITY;
        let saved = self.pass_count;
        for count in [PassCount::One, PassCount::Two] {
            self.pass_count = count;
            for state in [
                PassState::ENTRY,
                PassState::REENTRY,
                PassState::EXIT,
                PassState::OWN_CELL,
            ] {
                for filter in [false, true] {
                    self.cell_filter = filter;
                    self.pass(&vp, state, true)?;
                    self.pass(&vp, state, false)?;
                }
            }
        }
        self.pass_count = saved;
        self.cell_filter = false;
        self.upload(&TriangleList::default())?;
        check_gl(self.context.gl(), "warm-up draws")
    }

    /// The cell filter of the re-passes: with `Some`, the following passes
    /// keep at each filtered pixel (cell ≠ `NO_TRIANGLE`) only the fragments
    /// of that cell lying beyond its depth floor (window depth strictly
    /// greater); `None` restores ordinary passes. Only the rows of the
    /// pass's region are uploaded: no pixel outside it is drawn.
    pub fn set_cell_filter(&mut self, filter: Option<CellFilter<'_>>) -> Result<()> {
        if let Some(log) = &mut self.log {
            log.cell_filter(self.region, filter.map(|f| (f.cells, f.floors)))?;
            if log.serving() {
                self.cell_filter = filter.is_some();
                return Ok(());
            }
        }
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
        if let Some(log) = &mut self.log {
            log.upload(indices)?;
            if log.serving() {
                return Ok(());
            }
        }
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

    /// A pass: draws the uploaded list in `state` and reads IDs (rows 4/13)
    /// and depth (rows 5/14) into `self.ids`, `self.depth`, and, when
    /// `values`, the data values (rows 6/16) into `self.values` — in one
    /// draw, or in the paper's two (see [`PassCount`]).
    pub fn pass(&mut self, view_projection: &Mat4, state: PassState, values: bool) -> Result<()> {
        if values && self.pass_count == PassCount::One {
            self.draw_and_read(view_projection, state, Attachment::Both)
        } else {
            self.draw_and_read(view_projection, state, Attachment::Ids)?;
            if values {
                self.draw_and_read(view_projection, state, Attachment::Values)?;
            }
            Ok(())
        }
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

    /// The one draw/read sequence behind every pass; while a frame is
    /// replayed from a recording, the recorded readbacks instead (no GL),
    /// and while one is recorded, the readbacks kept as well (`replay`).
    fn draw_and_read(&mut self, vp: &Mat4, state: PassState, attachment: Attachment) -> Result<()> {
        let key = PassKey {
            view_projection: *vp,
            state,
            attachment,
            region: self.region,
            filtered: self.cell_filter,
        };
        if let Some(log) = self.log.as_mut().filter(|log| log.serving()) {
            let buffers = (&mut self.ids, &mut self.depth, &mut self.values);
            return log.serve_pass(key, buffers);
        }
        self.gl_draw_and_read(vp, state, attachment)?;
        if let Some(log) = &mut self.log {
            let buffers = (&self.ids[..], &self.depth[..], &self.values[..]);
            log.record_pass(key, buffers)?;
        }
        Ok(())
    }

    /// A recorded pass drawn and read again (the GL replay).
    pub(crate) fn replay_pass(
        &mut self,
        vp: &Mat4,
        state: PassState,
        attachment: Attachment,
    ) -> Result<()> {
        self.gl_draw_and_read(vp, state, attachment)
    }

    fn gl_draw_and_read(
        &mut self,
        vp: &Mat4,
        state: PassState,
        attachment: Attachment,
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
            target.read_ids(gl, region, &mut self.ids)?;
            target.read_depth(gl, region, &mut self.depth)?;
        }
        if attachment != Attachment::Ids {
            target.read_values(
                gl,
                region,
                self.scalar_range,
                &mut self.byte_scratch,
                &mut self.values,
            )?;
        }
        // SAFETY: glFinish has no preconditions; the GL clock stops after it.
        unsafe { gl.finish() };
        Ok(())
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
        if self.log.is_some() {
            return Err(Error::Gl(
                "a recorded or replayed frame is drawn one pass per iteration, not in bands".into(),
            ));
        }
        let normalise = self.target()?.value_format == ValueFormat::Unorm8;
        let attachment = if values {
            Attachment::Both
        } else {
            Attachment::Ids
        };
        let program = match attachment {
            Attachment::Both => &self.id_value_program,
            _ => &self.id_program,
        };
        let program = &program[usize::from(self.cell_filter)];
        self.use_program(program, vp, normalise);
        self.region = Some(region);
        self.draw(attachment, state)?;
        let gl = self.context.gl();
        let target = self.target.as_ref().expect("drawn above");
        target.read_ids_rows(gl, region, out.ids, out.first_row)?;
        target.read_depth_rows(gl, region, out.depth, out.first_row)?;
        if values {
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

impl Drop for GridPasses {
    fn drop(&mut self) {
        // The context's destruction frees every object; delete explicitly
        // anyway when it can be made current, to keep drivers' bookkeeping short.
        if self.context.make_current().is_ok() {
            let gl = self.context.gl();
            if let Some(t) = self.target.take() {
                t.delete(gl);
            }
            for tex in [self.held_cells.take(), self.depth_floor.take()]
                .into_iter()
                .flatten()
            {
                // SAFETY: a texture this object created.
                unsafe { gl.delete_texture(tex) };
            }
            // SAFETY: objects created by this GridPasses.
            unsafe {
                if self.owns_vertex_buffer {
                    gl.delete_buffer(self.vertex_buffer);
                }
                gl.delete_buffer(self.index_buffer);
                gl.delete_vertex_array(self.vao);
                for p in self
                    .id_program
                    .iter()
                    .chain(&self.value_program)
                    .chain(&self.id_value_program)
                {
                    gl.delete_program(p.program.program);
                }
            }
        }
    }
}
