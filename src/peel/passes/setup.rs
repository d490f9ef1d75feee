//! The set-up of the GL side, outside every frame: the context, the
//! programs (compiled once, with and without the cell filter), the static
//! vertex buffer (§3.1, uploaded once per grid, or shared with another
//! context of the share group), the offscreen target a frame size needs
//! with its warm-up draws, and their deletion.

use crate::error::{Error, Result};
use crate::frame::{DepthFormat, ValueFormat};
use crate::gl::texture::nearest_texture_2d;
use crate::gl::{check_gl, Attachment, GlContext, OffscreenTarget, Program, ShareGroup};
use crate::grid::CurvilinearGrid;
use crate::peel::geometry::{StaticGeometry, TriangleList, Vertex};
use crate::peel::pass_state::{PassCount, PassState};
use crate::peel::passes::{as_bytes, GridPasses};
use glam::Mat4;
use glow::HasContext;
use std::time::Instant;

/// Cells per chunk of the static vertex upload: 2¹⁶ cells, 12 MiB of vertices.
const UPLOAD_CHUNK_CELLS: u32 = 1 << 16;

/// A linked program and the uniforms the passes set.
pub(super) struct PassProgram {
    pub(super) program: Program,
    pub(super) view_projection: glow::UniformLocation,
    /// None where the program does not read the ID (the value program
    /// without the cell filter: the linker drops the uniform).
    pub(super) id_offset: Option<glow::UniformLocation>,
    /// The value programs' normalisation (None for the ID program).
    pub(super) normalise: Option<(glow::UniformLocation, glow::UniformLocation)>,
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
            include_str!("../../../glsl/id_encoding.glsl"),
            include_str!("../../../glsl/cell_filter.glsl"),
            fragment_main
        );
        let name = format!("{name}{}", if filter { " (cell filter)" } else { "" });
        let program = Program::new(
            gl,
            &name,
            include_str!("../../../glsl/triangle.vert"),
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
            include_str!("../../../glsl/triangle_id.frag"),
            false,
        )?;
        let value_program = both(
            "triangle value program",
            include_str!("../../../glsl/triangle_value.frag"),
            true,
        )?;
        let id_value_program = both(
            "triangle ID and value program",
            include_str!("../../../glsl/triangle_id_value.frag"),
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
                context,
            })
        }
    }

    /// Makes the context current and (re)creates the target when the frame
    /// size or formats changed; a new target is warmed up (every shader
    /// variant a frame uses drawn once, so the first timed frame does not
    /// pay llvmpipe's JIT). The region is reset to the whole target.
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
        self.delete_target();
        let gl = self.context.gl();
        self.target = Some(OffscreenTarget::new(gl, width, height, depth, value)?);
        let context = &self.context;
        self.held_cells = Some(nearest_texture_2d(context, glow::R32UI, width, height)?);
        self.depth_floor = Some(nearest_texture_2d(context, glow::R32F, width, height)?);
        check_gl(gl, "cell-filter textures")?;
        self.warm_up()?;
        self.setup.warmup_s = started.elapsed().as_secs_f64();
        Ok(())
    }

    /// Deletes the frame-sized objects (the target and the cell filter's
    /// textures), the context current: before a new size, and on drop.
    fn delete_target(&mut self) {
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
        for state in [
            PassState::ENTRY,
            PassState::REENTRY,
            PassState::EXIT,
            PassState::OWN_CELL,
        ] {
            for filter in [false, true] {
                self.cell_filter = filter;
                // One draw per pass (`Both`) and the paper's two.
                for attachment in [Attachment::Both, Attachment::Ids, Attachment::Values] {
                    self.draw_and_read(&vp, state, attachment)?;
                }
            }
        }
        self.cell_filter = false;
        self.upload(&TriangleList::default())?;
        check_gl(self.context.gl(), "warm-up draws")
    }
}

impl Drop for GridPasses {
    fn drop(&mut self) {
        // The context's destruction frees every object; delete explicitly
        // anyway when it can be made current, to keep drivers' bookkeeping short.
        if self.context.make_current().is_ok() {
            self.delete_target();
            let gl = self.context.gl();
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
