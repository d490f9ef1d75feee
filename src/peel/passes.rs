//! The GL passes of Figure 6: building and uploading a triangle list, and
//! drawing it shaded with triangle IDs (rows 3 and 12), with data values
//! (rows 6 and 15), or in line mode (Figure 4(a)); reading back IDs, depth
//! and values (rows 4, 5, 13, 14, 16).
//!
//! The grid's nodes (position re-centred in f64 then rounded to f32, and the
//! scalar) are uploaded once per grid. Each pass draws a *compacted* index
//! list of whole triangles, re-uploaded with `glBufferData`, together with the
//! list of their triangle IDs in a shader storage buffer that the ID shader
//! reads at `gl_PrimitiveID`. The notes' measurements (§3) found re-uploading
//! a compacted list as fast as or faster than every alternative
//! (multi-draw, per-cell draws, static buffers), and upload bandwidth
//! negligible next to drawing.
//!
//! Every pass sets the whole GL state it depends on explicitly: dithering,
//! blending, sRGB, scissor, stencil, multisampling and polygon offset off;
//! front face CCW (`PeelingMesh` winds triangles CCW seen from outside their
//! cell, so a front face is a face whose outward normal points at the eye);
//! the requested culling, depth test and polygon mode.

use crate::error::{Error, Result};
use crate::frame::{DepthFormat, ValueFormat};
use crate::gl::{check_gl, Attachment, GlContext, OffscreenTarget, Program};
use crate::grid::CurvilinearGrid;
use crate::preprocess::{triangle_corner_offsets, PeelingMesh, TRIANGLES_PER_CELL};
use glam::Mat4;
use glow::HasContext;

/// Which faces the rasteriser drops (Figure 2).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Cull {
    /// Back-face culling: the faces turned toward the eye remain, entry
    /// faces (Figure 2(b); §3.2 rows 1–7).
    Back,
    /// Front-face culling: the faces turned away remain, exit faces
    /// (Figure 2(c); §3.3 rows 8–19).
    Front,
    /// No culling (line-mode illustrations).
    None,
}

/// The depth test of a pass and the depth it clears to.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum DepthTest {
    /// GL_LESS, depth cleared to 1: the nearest surface.
    Less,
    /// GL_GREATER, depth cleared to 0: the farthest surface (§3.2 re-entry).
    Greater,
}

/// Filled triangles or their edges (glPolygonMode GL_LINE, Figure 4(a)).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Fill {
    Solid,
    Lines,
}

/// Everything a pass's result depends on besides the triangles and camera.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct PassState {
    pub cull: Cull,
    pub depth: DepthTest,
    pub fill: Fill,
}

impl PassState {
    /// §3.2 entry passes: back-face culling; LESS for the first entry,
    /// GREATER for the potential re-entry.
    pub const ENTRY: PassState = PassState {
        cull: Cull::Back,
        depth: DepthTest::Less,
        fill: Fill::Solid,
    };
    pub const REENTRY: PassState = PassState {
        cull: Cull::Back,
        depth: DepthTest::Greater,
        fill: Fill::Solid,
    };
    /// §3.3 peeling passes: front-face culling, LESS: the nearest exit face.
    pub const EXIT: PassState = PassState {
        cull: Cull::Front,
        depth: DepthTest::Less,
        fill: Fill::Solid,
    };
    /// Re-passes (`stuck`): no culling, LESS, with the cell filter: the
    /// nearest crossing of the ray's own cell boundary beyond its position.
    pub const OWN_CELL: PassState = PassState {
        cull: Cull::None,
        depth: DepthTest::Less,
        fill: Fill::Solid,
    };
}

/// One vertex of the streamed triangle lists: node position (re-centred,
/// f32), the node's scalar, and the triangle's ID (flat, the same at all
/// three corners).
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Vertex {
    pub position: [f32; 3],
    pub value: f32,
    pub id: u32,
}

/// Where triangle corners come from: the grid's nodes (x, y, z, scalar as
/// f32) and, per relative triangle, its three corners as corner numbers
/// di + 2·dj + 4·dk of the cell, for right-handed (`[0]`) and left-handed
/// (`[1]`) cells: the same winding as `PeelingMesh::triangle_nodes`, without
/// its per-triangle arithmetic.
///
/// A cell goes to the GL as 12 vertices and 36 indices. Vertex `rel` is a
/// copy of one corner of triangle `rel` carrying that triangle's ID, and is
/// its *provoking* (last) vertex, so the flat ID attribute of the triangle
/// is its own; the other two corners of a triangle use any copy of the
/// right corner (same position and value; their IDs are not read). The
/// indexed draw lets the GL shade each copy once: the notes measured the
/// cost of a pass in vertex processing, and 36 separate vertices per cell
/// cost about twice as much.
#[derive(Clone, Debug)]
pub struct TriangleSource {
    corners: [[[u8; 3]; 12]; 2],
    /// Which corner the copy `rel` stands at.
    copy_corner: [[u8; 12]; 2],
    /// The three vertices (copies 0..12) of triangle `rel`, in winding order,
    /// rotated so that copy `rel` comes last.
    local: [[[u8; 3]; 12]; 2],
    /// Node-index offset of each corner number from the cell's first node.
    corner_offset: [u32; 8],
    node_dims: [usize; 3],
    cell_dims: [usize; 3],
    /// Per cell: 1 when left-handed (windings flipped), else 0.
    handedness: Vec<u8>,
    nodes: Vec<[f32; 4]>,
}

/// Picks for each of the 12 triangles the corner its own copy stands at, so
/// that every corner of the cell has a copy, and the local vertex triples.
fn copy_layout(corners: &[[u8; 3]; 12]) -> ([u8; 12], [[u8; 3]; 12]) {
    // Depth-first search over the 3¹² choices; the first cover is found
    // within a few hundred steps.
    fn search(t: usize, corners: &[[u8; 3]; 12], choice: &mut [u8; 12], covered: u8) -> bool {
        if t == 12 {
            return covered == 0xFF;
        }
        // Corners still uncovered must be reachable by the triangles left.
        let reachable = corners[t..]
            .iter()
            .flatten()
            .fold(covered, |m, &c| m | (1 << c));
        if reachable != 0xFF {
            return false;
        }
        for k in 0..3 {
            choice[t] = corners[t][k];
            if search(t + 1, corners, choice, covered | (1 << choice[t])) {
                return true;
            }
        }
        false
    }
    let mut choice = [0u8; 12];
    assert!(
        search(0, corners, &mut choice, 0),
        "every cell corner lies on some triangle"
    );
    let copy_of = |corner: u8| choice.iter().position(|&c| c == corner).expect("covered") as u8;
    let local = std::array::from_fn(|t| {
        let c = corners[t];
        // Rotate (a, b, c) → keeps the winding; bring the own copy last.
        let k = c.iter().position(|&x| x == choice[t]).expect("own corner");
        let rotated = [c[(k + 1) % 3], c[(k + 2) % 3], c[k]];
        [copy_of(rotated[0]), copy_of(rotated[1]), t as u8]
    });
    (choice, local)
}

impl TriangleSource {
    pub fn new(grid: &CurvilinearGrid, mesh: &PeelingMesh) -> TriangleSource {
        let node_dims = grid.node_dims();
        let mut corners = [[[0u8; 3]; 12]; 2];
        for rel in 0..TRIANGLES_PER_CELL {
            let c = triangle_corner_offsets(rel).map(|d| (d[0] + 2 * d[1] + 4 * d[2]) as u8);
            corners[0][rel as usize] = c;
            corners[1][rel as usize] = [c[0], c[2], c[1]];
        }
        let (right_copies, right_local) = copy_layout(&corners[0]);
        let (left_copies, left_local) = copy_layout(&corners[1]);
        let corner_offset = std::array::from_fn(|n| {
            let d = [n & 1, (n >> 1) & 1, (n >> 2) & 1];
            (d[0] + node_dims[0] * (d[1] + node_dims[1] * d[2])) as u32
        });
        let (_, positions) = grid.gl_positions();
        let nodes = positions
            .iter()
            .zip(grid.scalars())
            .map(|(p, &s)| [p[0], p[1], p[2], s])
            .collect();
        TriangleSource {
            corners,
            copy_corner: [right_copies, left_copies],
            local: [right_local, left_local],
            corner_offset,
            node_dims,
            cell_dims: mesh.lattice.cells,
            handedness: mesh
                .cell_orientation
                .iter()
                .map(|&o| u8::from(o < 0))
                .collect(),
            nodes,
        }
    }

    #[inline]
    fn first_node(&self, cell: u32) -> u32 {
        let c = cell as usize;
        let i = c % self.cell_dims[0];
        let j = (c / self.cell_dims[0]) % self.cell_dims[1];
        let k = c / (self.cell_dims[0] * self.cell_dims[1]);
        (i + self.node_dims[0] * (j + self.node_dims[1] * k)) as u32
    }

    #[inline]
    fn vertex(&self, node: u32, id: u32) -> Vertex {
        let n = self.nodes[node as usize];
        Vertex {
            position: [n[0], n[1], n[2]],
            value: n[3],
            id,
        }
    }

    /// Bytes of the node copy, for `FrameStats::memory_mb`.
    pub fn bytes(&self) -> usize {
        16 * self.nodes.capacity() + self.handedness.capacity()
    }
}

/// A compacted, indexed triangle list built on the CPU for one pass and
/// reused across iterations without reallocating. Triangle k is
/// `indices[3k..3k+3]`; its last vertex carries its ID.
#[derive(Default, Debug)]
pub struct TriangleStream {
    pub vertices: Vec<Vertex>,
    pub indices: Vec<u32>,
}

impl TriangleStream {
    pub fn clear(&mut self) {
        self.vertices.clear();
        self.indices.clear();
    }

    pub fn triangle_count(&self) -> usize {
        self.indices.len() / 3
    }

    /// The three vertices of triangle k, in winding order.
    pub fn triangle(&self, k: usize) -> [Vertex; 3] {
        std::array::from_fn(|i| self.vertices[self.indices[3 * k + i] as usize])
    }

    /// Adds one triangle by ID (three vertices of its own).
    #[inline]
    pub fn push_triangle(&mut self, source: &TriangleSource, triangle: u32) {
        let cell = triangle / TRIANGLES_PER_CELL;
        let rel = (triangle % TRIANGLES_PER_CELL) as usize;
        let hand = source.handedness[cell as usize] as usize;
        let base = source.first_node(cell);
        for &c in &source.corners[hand][rel] {
            self.indices.push(self.vertices.len() as u32);
            let v = source.vertex(base + source.corner_offset[c as usize], triangle);
            self.vertices.push(v);
        }
    }

    /// The 12 vertex copies of a cell; returns the index of the first.
    #[inline]
    fn push_copies(&mut self, source: &TriangleSource, cell: u32, hand: usize) -> u32 {
        let first = self.vertices.len() as u32;
        let base = source.first_node(cell);
        for (rel, &corner) in source.copy_corner[hand].iter().enumerate() {
            let node = base + source.corner_offset[corner as usize];
            self.vertices
                .push(source.vertex(node, cell * TRIANGLES_PER_CELL + rel as u32));
        }
        first
    }

    /// Adds all twelve triangles of a cell (what §3.3 renders per active cell).
    #[inline]
    pub fn push_cell(&mut self, source: &TriangleSource, cell: u32) {
        let hand = source.handedness[cell as usize] as usize;
        let first = self.push_copies(source, cell, hand);
        for tri in &source.local[hand] {
            self.indices.extend_from_slice(&[
                first + tri[0] as u32,
                first + tri[1] as u32,
                first + tri[2] as u32,
            ]);
        }
    }

    /// Bytes held (capacity), for `FrameStats::memory_mb`.
    pub fn bytes(&self) -> usize {
        self.vertices.capacity() * std::mem::size_of::<Vertex>() + 4 * self.indices.capacity()
    }
}

/// What the re-passes filter by, per pixel (y·width + x): the cell whose
/// fragments are kept (`NO_TRIANGLE`: pixel unfiltered) and the window
/// depth they must lie beyond.
#[derive(Clone, Copy, Debug)]
pub struct CellFilter<'a> {
    pub cells: &'a [u32],
    pub floors: &'a [f32],
}

/// A single-level, NEAREST-filtered 2D texture (integer textures need
/// NEAREST to be complete).
fn filter_texture(
    gl: &glow::Context,
    internal: u32,
    width: usize,
    height: usize,
) -> Result<glow::Texture> {
    // SAFETY: texture creation on the current context.
    unsafe {
        let tex = gl
            .create_texture()
            .map_err(|e| Error::Gl(format!("glCreateTextures: {e}")))?;
        gl.bind_texture(glow::TEXTURE_2D, Some(tex));
        gl.tex_storage_2d(glow::TEXTURE_2D, 1, internal, width as i32, height as i32);
        gl.tex_parameter_i32(
            glow::TEXTURE_2D,
            glow::TEXTURE_MIN_FILTER,
            glow::NEAREST as i32,
        );
        gl.tex_parameter_i32(
            glow::TEXTURE_2D,
            glow::TEXTURE_MAG_FILTER,
            glow::NEAREST as i32,
        );
        Ok(tex)
    }
}

fn as_bytes<T: Copy>(v: &[T]) -> &[u8] {
    // SAFETY: only used with u32 and the padding-free repr(C) Vertex.
    unsafe { std::slice::from_raw_parts(v.as_ptr() as *const u8, std::mem::size_of_val(v)) }
}

/// The GL side of the renderer: one context, the two programs, the
/// streamed vertex buffer, the offscreen target, and the CPU copies of the
/// last readbacks.
pub struct GridPasses {
    context: GlContext,
    id_program: Program,
    value_program: Program,
    u_vp_id: glow::UniformLocation,
    u_vp_value: glow::UniformLocation,
    u_normalise: glow::UniformLocation,
    u_range: glow::UniformLocation,
    u_filter_id: glow::UniformLocation,
    u_filter_value: glow::UniformLocation,
    vao: glow::VertexArray,
    vertex_buffer: glow::Buffer,
    index_buffer: glow::Buffer,
    target: Option<OffscreenTarget>,
    /// Per pixel: the cell filter (R32UI; NO_TRIANGLE = unfiltered).
    held_cells: Option<glow::Texture>,
    /// Per pixel: the depth floor of the cell filter (R32F).
    depth_floor: Option<glow::Texture>,
    cell_filter: bool,
    uploaded_triangles: usize,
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
    /// Creates a context, compiles the programs and sets up the vertex
    /// layout of `Vertex`: position (location 0), value (1), triangle ID
    /// (2, an integer attribute: glVertexAttribIPointer, exact for 32 bits).
    pub fn new(grid: &CurvilinearGrid) -> Result<GridPasses> {
        let context = GlContext::new()?;
        let gl = context.gl();
        let vertex = include_str!("../../glsl/triangle.vert");
        let id_program = Program::new(
            gl,
            "triangle ID program",
            vertex,
            include_str!("../../glsl/triangle_id.frag"),
        )?;
        let value_program = Program::new(
            gl,
            "triangle value program",
            vertex,
            include_str!("../../glsl/triangle_value.frag"),
        )?;
        let stride = std::mem::size_of::<Vertex>() as i32;
        // SAFETY: vertex-array setup on the current context; offsets match
        // the repr(C) layout of Vertex (12 + 4 + 4 bytes).
        unsafe {
            let vao = gl
                .create_vertex_array()
                .map_err(|e| Error::Gl(format!("glCreateVertexArrays: {e}")))?;
            gl.bind_vertex_array(Some(vao));
            let vertex_buffer = gl
                .create_buffer()
                .map_err(|e| Error::Gl(format!("glCreateBuffers: {e}")))?;
            gl.bind_buffer(glow::ARRAY_BUFFER, Some(vertex_buffer));
            gl.enable_vertex_attrib_array(0);
            gl.vertex_attrib_pointer_f32(0, 3, glow::FLOAT, false, stride, 0);
            gl.enable_vertex_attrib_array(1);
            gl.vertex_attrib_pointer_f32(1, 1, glow::FLOAT, false, stride, 12);
            gl.enable_vertex_attrib_array(2);
            gl.vertex_attrib_pointer_i32(2, 1, glow::UNSIGNED_INT, stride, 16);
            let index_buffer = gl
                .create_buffer()
                .map_err(|e| Error::Gl(format!("glCreateBuffers: {e}")))?;
            gl.bind_buffer(glow::ELEMENT_ARRAY_BUFFER, Some(index_buffer));
            // The flat triangle ID comes from the last vertex of each
            // triangle (GL's default; set explicitly, glow has no wrapper).
            context.provoking_vertex_last()?;
            check_gl(gl, "vertex layout")?;
            Ok(GridPasses {
                u_vp_id: id_program.uniform(gl, "u_view_projection")?,
                u_vp_value: value_program.uniform(gl, "u_view_projection")?,
                u_normalise: value_program.uniform(gl, "u_normalise")?,
                u_range: value_program.uniform(gl, "u_range")?,
                u_filter_id: id_program.uniform(gl, "u_cell_filter")?,
                u_filter_value: value_program.uniform(gl, "u_cell_filter")?,
                id_program,
                value_program,
                vao,
                vertex_buffer,
                index_buffer,
                target: None,
                held_cells: None,
                depth_floor: None,
                cell_filter: false,
                uploaded_triangles: 0,
                scalar_range: grid.scalar_range(),
                ids: Vec::new(),
                depth: Vec::new(),
                values: Vec::new(),
                byte_scratch: Vec::new(),
                context,
            })
        }
    }

    pub fn context(&self) -> &GlContext {
        &self.context
    }

    /// Makes the context current and (re)creates the target when the frame
    /// size or formats changed.
    pub fn prepare(
        &mut self,
        width: usize,
        height: usize,
        depth: DepthFormat,
        value: ValueFormat,
    ) -> Result<()> {
        self.context.make_current()?;
        let gl = self.context.gl();
        self.cell_filter = false;
        if let Some(t) = &self.target {
            if t.matches(width, height, depth, value) {
                return Ok(());
            }
            t.delete(gl);
            self.target = None;
        }
        for tex in [self.held_cells.take(), self.depth_floor.take()]
            .into_iter()
            .flatten()
        {
            // SAFETY: a texture this object created.
            unsafe { gl.delete_texture(tex) };
        }
        self.target = Some(OffscreenTarget::new(gl, width, height, depth, value)?);
        self.held_cells = Some(filter_texture(gl, glow::R32UI, width, height)?);
        self.depth_floor = Some(filter_texture(gl, glow::R32F, width, height)?);
        check_gl(gl, "cell-filter textures")
    }

    /// The cell filter of the re-passes: with `Some`, the following ID and
    /// value passes keep at each filtered pixel (cell ≠ `NO_TRIANGLE`) only
    /// the fragments of that cell lying beyond its depth floor (window depth
    /// strictly greater); `None` restores ordinary passes.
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
        // SAFETY: both slices hold w·h 4-byte texels, the textures' size and
        // formats.
        unsafe {
            gl.pixel_store_i32(glow::UNPACK_ALIGNMENT, 4);
            for (unit, tex, format, ty, bytes) in [
                (
                    glow::TEXTURE0,
                    self.held_cells,
                    glow::RED_INTEGER,
                    glow::UNSIGNED_INT,
                    as_bytes(cells),
                ),
                (
                    glow::TEXTURE1,
                    self.depth_floor,
                    glow::RED,
                    glow::FLOAT,
                    as_bytes(floors),
                ),
            ] {
                gl.active_texture(unit);
                gl.bind_texture(glow::TEXTURE_2D, tex);
                gl.tex_sub_image_2d(
                    glow::TEXTURE_2D,
                    0,
                    0,
                    0,
                    w as i32,
                    h as i32,
                    format,
                    ty,
                    glow::PixelUnpackData::Slice(Some(bytes)),
                );
            }
        }
        self.cell_filter = true;
        check_gl(gl, "cell-filter upload")
    }

    fn target(&self) -> Result<&OffscreenTarget> {
        self.target
            .as_ref()
            .ok_or_else(|| Error::Gl("pass drawn before GridPasses::prepare".into()))
    }

    /// Uploads a compacted triangle list (vertices and indices) with
    /// glBufferData (Figure 6 rows 2, 7, 18: the render list).
    pub fn upload(&mut self, stream: &TriangleStream) -> Result<()> {
        let gl = self.context.gl();
        self.uploaded_triangles = stream.triangle_count();
        if self.uploaded_triangles == 0 {
            return Ok(());
        }
        // SAFETY: upload of a plain repr(C) slice into a buffer we own.
        unsafe {
            gl.bind_buffer(glow::ARRAY_BUFFER, Some(self.vertex_buffer));
            gl.buffer_data_u8_slice(
                glow::ARRAY_BUFFER,
                as_bytes(&stream.vertices),
                glow::STREAM_DRAW,
            );
            gl.bind_vertex_array(Some(self.vao));
            gl.bind_buffer(glow::ELEMENT_ARRAY_BUFFER, Some(self.index_buffer));
            gl.buffer_data_u8_slice(
                glow::ELEMENT_ARRAY_BUFFER,
                as_bytes(&stream.indices),
                glow::STREAM_DRAW,
            );
        }
        check_gl(gl, "triangle list upload")
    }

    /// Sets every piece of GL state a pass depends on, clears, and draws the
    /// uploaded list.
    fn draw(&self, attachment: Attachment, state: PassState) -> Result<()> {
        let gl = self.context.gl();
        let target = self.target()?;
        target.bind(gl, attachment);
        // SAFETY: state changes, clear and a draw of the uploaded vertices
        // on the current context.
        unsafe {
            gl.disable(glow::DITHER);
            gl.disable(glow::BLEND);
            gl.disable(glow::FRAMEBUFFER_SRGB);
            gl.disable(glow::SCISSOR_TEST);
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
            gl.clear_depth_f64(clear_depth);
            gl.polygon_mode(
                glow::FRONT_AND_BACK,
                match state.fill {
                    Fill::Solid => glow::FILL,
                    Fill::Lines => glow::LINE,
                },
            );
            match attachment {
                // 0xFFFFFFFF: no triangle.
                Attachment::Ids => gl.clear_color(1.0, 1.0, 1.0, 1.0),
                Attachment::Values => gl.clear_color(0.0, 0.0, 0.0, 0.0),
            }
            gl.clear(glow::COLOR_BUFFER_BIT | glow::DEPTH_BUFFER_BIT);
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

    fn set_program(
        &self,
        program: Program,
        view_projection: &glow::UniformLocation,
        filter: &glow::UniformLocation,
        vp: &Mat4,
    ) {
        let gl = self.context.gl();
        // SAFETY: uniforms of the program being bound; texture units 0 and
        // 1 hold the cell-filter textures the shaders sample when filtering.
        unsafe {
            gl.use_program(Some(program.program));
            gl.uniform_matrix_4_f32_slice(Some(view_projection), false, &vp.to_cols_array());
            gl.uniform_1_i32(Some(filter), i32::from(self.cell_filter));
            gl.active_texture(glow::TEXTURE0);
            gl.bind_texture(glow::TEXTURE_2D, self.held_cells);
            gl.active_texture(glow::TEXTURE1);
            gl.bind_texture(glow::TEXTURE_2D, self.depth_floor);
            gl.active_texture(glow::TEXTURE0);
        }
    }

    /// ID pass: draw the uploaded list shaded with triangle IDs, then read
    /// IDs (rows 4/13) and depth (rows 5/14) into `self.ids`, `self.depth`.
    pub fn id_pass(&mut self, view_projection: &Mat4, state: PassState) -> Result<()> {
        self.set_program(
            self.id_program,
            &self.u_vp_id,
            &self.u_filter_id,
            view_projection,
        );
        self.draw(Attachment::Ids, state)?;
        let gl = self.context.gl();
        let target = self.target.as_ref().expect("drawn above");
        target.read_ids(gl, &mut self.ids)?;
        target.read_depth(gl, &mut self.depth)?;
        // SAFETY: glFinish has no preconditions; the GL clock stops after it.
        unsafe { gl.finish() };
        Ok(())
    }

    /// Value pass: draw the uploaded list shaded with data values and read
    /// them (rows 6/16) into `self.values`, in scalar units.
    pub fn value_pass(&mut self, view_projection: &Mat4, state: PassState) -> Result<()> {
        let gl = self.context.gl();
        let target = self.target()?;
        let normalise = target.value_format == ValueFormat::Unorm8;
        let (lo, hi) = self.scalar_range;
        let inv = if hi > lo { 1.0 / (hi - lo) } else { 0.0 };
        self.set_program(
            self.value_program,
            &self.u_vp_value,
            &self.u_filter_value,
            view_projection,
        );
        // SAFETY: uniforms of the bound value program.
        unsafe {
            gl.uniform_1_i32(Some(&self.u_normalise), i32::from(normalise));
            gl.uniform_2_f32(Some(&self.u_range), lo, inv);
        }
        self.draw(Attachment::Values, state)?;
        let target = self.target.as_ref().expect("drawn above");
        target.read_values(
            gl,
            self.scalar_range,
            &mut self.byte_scratch,
            &mut self.values,
        )?;
        // SAFETY: as in id_pass.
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
                gl.delete_buffer(self.vertex_buffer);
                gl.delete_buffer(self.index_buffer);
                gl.delete_vertex_array(self.vao);
                gl.delete_program(self.id_program.program);
                gl.delete_program(self.value_program.program);
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::grid::synthetic;

    /// The fast triangle source must wind every triangle exactly as
    /// `PeelingMesh::triangle_nodes` (the §3.1 reference, up to a rotation of
    /// the three corners, which keeps the winding), for right- and
    /// left-handed cells, and the provoking (last) vertex of each triangle
    /// must carry its ID.
    #[test]
    fn streams_match_mesh_triangles() {
        for mirror in [false, true] {
            let mut g = synthetic::warped(3, 4, 2, 0.1);
            if mirror {
                g = synthetic::mirrored_x(&g);
            }
            let m = PeelingMesh::new(&g);
            let source = TriangleSource::new(&g, &m);
            let (_, pos) = g.gl_positions();
            let check = |got: [Vertex; 3], t: u32| {
                let nodes = m.triangle_nodes(t);
                let expect: Vec<[f32; 4]> = nodes
                    .iter()
                    .map(|&n| [pos[n][0], pos[n][1], pos[n][2], g.scalars()[n]])
                    .collect();
                let got4: Vec<[f32; 4]> = got
                    .iter()
                    .map(|v| [v.position[0], v.position[1], v.position[2], v.value])
                    .collect();
                let rotation = (0..3).find(|&k| (0..3).all(|i| got4[i] == expect[(i + k) % 3]));
                assert!(rotation.is_some(), "triangle {t}: {got4:?} vs {expect:?}");
                assert_eq!(got[2].id, t, "triangle {t}: provoking vertex ID");
            };
            let mut s = TriangleStream::default();
            for cell in 0..m.cell_count() as u32 {
                s.push_cell(&source, cell);
            }
            assert_eq!(s.triangle_count(), m.triangle_count());
            assert_eq!(s.vertices.len(), 12 * m.cell_count());
            for t in 0..m.triangle_count() as u32 {
                check(s.triangle(t as usize), t);
            }
            let mut one = TriangleStream::default();
            one.push_triangle(&source, 17);
            check(one.triangle(0), 17);
        }
    }
}
