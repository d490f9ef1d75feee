//! The CPU reference: an exact ray caster through the *same* model as the GL
//! peeling renderer, sharing nothing with the GL path but that model. It is
//! the truth that tests and error reports measure the GL path against.
//!
//! Same model means: the same cells and triangles (`PeelingMesh::triangle_nodes`,
//! same diagonals), the same neighbour tables (LUT and seam table), the same
//! camera rays (`Camera::pixel_ray`, distances from the ray origin exactly as
//! `Camera::depth_to_distance` measures them), data linear along each
//! segment between its entry and exit face values, and the same integration
//! (`RayIntegral::integrate_segment`, early termination between segments).
//! What differs is only what the GL quantises: distances are exact (no depth
//! buffer), values exact (no R32F/8-bit pass), intersections watertight.
//! `FrameConfig::depth_format`, `value_format` and `min_segment_length` (the
//! GL's precision settings and §4.2's mitigation for them) are therefore
//! not used here.
//!
//! Choices where the model leaves room, each the GL's behaviour made exact:
//!
//! - A cell's exit is its *nearest* back-facing hit at or beyond the entry
//!   distance (what GL_LESS shows for a lone cell). For convex cells it is
//!   the only one; for a non-convex cell the farthest would skip the cells
//!   the ray passes through in between. Such exits are counted
//!   (`ReferenceStats::nonconvex_exits`).
//! - Every entry is traced; which runs are integrated is [`Reentry`]: all by
//!   default, or the GL's first + farthest pair, or the first only.
//! - A viewpoint inside the grid starts each ray in the cell holding its
//!   origin, at the value interpolated along the ray between that cell's
//!   entry and exit faces (the same linear model as every segment).
//!
//! | step                                    | here                         |
//! |-----------------------------------------|------------------------------|
//! | exact ray–triangle test (Woop et al.)    | [`crate::raycast::watertight`] |
//! | entry / re-entry, §3.2 rows 1–9          | [`hull_bvh`], [`traverse`]   |
//! | cell to cell, §3.3 rows 12–18            | [`traverse`]                 |
//! | volume integration, §3.4 row 17          | `integrate`, [`exact`]       |
//! | a frame, in parallel over rays           | [`render`](mod@render)        |
//! | the GL loop's schedule, predicted        | [`oracle`]                   |
//!
//! A test against the GL renderer is a few lines:
//!
//! ```text
//! let r = reference::render(&grid, &mesh, &tf, &config, ReferenceMode::Sampled)?;
//! let e = metrics::compare(&gl.image, &r.image)?;
//! let s = reference::oracle::simulate(&r.paths, &OracleOptions::gl());
//! assert_eq!(gl.stats.iterations, s.iterations);
//! ```
//!
//! (for the schedule, render the reference with `Reentry::GlSingle`, the GL's
//! one re-entry; see [`oracle`]).

pub mod exact;
pub mod hull_bvh;
pub mod oracle;
pub mod render;
pub mod traverse;

pub use oracle::{simulate, OracleOptions, Schedule};
pub use render::{frame_camera, render, render_with};
pub use traverse::{Reentry, Segment, Tracer};

use crate::frame::{FrameStats, Image};
use crate::preprocess::PeelingMesh;
use crate::scene::Camera;
use serde::Serialize;

/// How the reference integrates each segment.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
pub enum ReferenceMode {
    /// Exactly the GL path's integration: `RayIntegral::integrate_segment`
    /// with the frame's sample distance, opacity correction and termination.
    Sampled,
    /// No sampling error: the exact integral of the opacity-corrected model
    /// along each segment, within `exact::PIECE_TOLERANCE` (1e-9) per piece
    /// of constant transfer-function slope (see [`exact`]); same early
    /// termination between segments.
    Exact,
}

/// Everything `render_with` can be told besides the frame configuration.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ReferenceOptions {
    pub mode: ReferenceMode,
    /// Which entries are integrated; `None` follows the frame configuration:
    /// every entry when `FrameConfig::reentry` is on, the first only when off.
    pub reentry: Option<Reentry>,
    /// Keep every ray's cell sequence in `ReferenceFrame::paths` (needed by
    /// the oracle; about 32 bytes per crossed cell).
    pub keep_paths: bool,
}

impl ReferenceOptions {
    pub fn new(mode: ReferenceMode) -> Self {
        ReferenceOptions {
            mode,
            reentry: None,
            keep_paths: true,
        }
    }
    pub fn with_reentry(mut self, reentry: Reentry) -> Self {
        self.reentry = Some(reentry);
        self
    }
}

/// One cell on a ray's path.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Crossing {
    pub cell: u32,
    /// Which entry began this run (nearest first), or `traverse::INSIDE_START`.
    pub entry: u16,
    /// Integrated (part of a followed run); cells of skipped runs are kept
    /// because in the GL loop they still block the rays behind them.
    pub followed: bool,
    pub t_in: f64,
    pub t_out: f64,
    pub exit_triangle: u32,
}

/// The cells one pixel's ray crossed, front to back, up to where it ended.
#[derive(Clone, Debug, Default, PartialEq, Serialize)]
pub struct RayPath {
    pub crossings: Vec<Crossing>,
    /// Front-facing hull triangles along the whole ray: the entries.
    pub entries: u32,
    pub started_inside: bool,
    /// Ended by early ray termination (accumulated opacity).
    pub terminated: bool,
    /// Ended in a cell without exit: a crack (never on a valid grid).
    pub lost: bool,
}

impl RayPath {
    /// Cells that were integrated, in order.
    pub fn followed_cells(&self) -> impl Iterator<Item = u32> + '_ {
        self.crossings.iter().filter(|c| c.followed).map(|c| c.cell)
    }

    /// The integrated crossings whose run ends at an unjoined seam face of
    /// `mesh` (`PeelingMesh::open_seams`, seams off), with the crossing after
    /// each, if any. The last crossing of a terminated ray ended inside its
    /// cell, not at its exit face, and is not one of them.
    fn open_seam_exits<'a>(
        &'a self,
        mesh: &'a PeelingMesh,
    ) -> impl Iterator<Item = (&'a Crossing, Option<&'a Crossing>)> + 'a {
        let last = self.crossings.len().saturating_sub(1);
        self.crossings
            .iter()
            .enumerate()
            .filter(move |&(i, c)| {
                c.followed
                    && !(self.terminated && i == last)
                    && mesh.is_open_seam_triangle(c.exit_triangle)
            })
            .map(|(i, c)| (c, self.crossings.get(i + 1)))
    }
}

/// Whether `path` leaves the grid at an unjoined seam face of `mesh` (seams
/// off): where the seams-on mesh would have crossed into the next cell.
pub fn ends_at_open_seam(path: &RayPath, mesh: &PeelingMesh) -> bool {
    path.open_seam_exits(mesh).next().is_some()
}

/// Whether `path` leaves at an unjoined seam face and its next integrated
/// run begins on the other side of that same face (§3.2's re-entry at the
/// seam): the cell the seams-on mesh would have crossed into, at the exit's
/// distance.
pub fn reenters_at_open_seam(path: &RayPath, mesh: &PeelingMesh) -> bool {
    path.open_seam_exits(mesh).any(|(exit, next)| {
        next.is_some_and(|n| {
            n.followed
                && n.entry != exit.entry
                && Some(n.cell) == mesh.open_seams.partner_cell(exit.exit_triangle)
                && (n.t_in - exit.t_out).abs() <= 1e-9 * exit.t_out.abs().max(1.0)
        })
    })
}

/// What the reference counted over a frame, beyond `FrameStats`.
#[derive(Clone, Debug, Default, PartialEq, Serialize)]
pub struct ReferenceStats {
    pub mode: Option<ReferenceMode>,
    pub reentry: Option<Reentry>,
    /// Rays that crossed at least one cell.
    pub rays_hit: usize,
    /// Rays with two or more entries: exactly those for which the GL's
    /// GL_LESS and GL_GREATER entry passes see different triangles.
    pub rays_with_reentry: usize,
    /// Rays that integrated more than one run.
    pub rays_reentered: usize,
    pub max_entries: u32,
    pub rays_started_inside: usize,
    pub terminated_rays: usize,
    /// Rays that met a cell without exit: cracks (0 on a valid grid).
    pub lost_rays: usize,
    /// Rays cut at the step limit (a neighbour cycle in a broken grid).
    pub truncated_rays: usize,
    /// Cell exits chosen among several back faces (non-convex cells).
    pub nonconvex_exits: u64,
    /// Entries skipped because they lay inside a run (overlapping grids).
    pub skipped_entries: u64,
    /// Cells crossed, summed over rays (integrated or not).
    pub crossings: u64,
    pub max_crossings_per_ray: usize,
    pub hull_triangles: usize,
}

/// A frame rendered by the reference.
#[derive(Clone, Debug)]
pub struct ReferenceFrame {
    pub image: Image,
    /// renderer `Renderer::CpuReference` ("cpu-reference"); rays,
    /// rays_with_reentry, cpu_s, total_s, memory_mb, sample_distance, width
    /// and height filled. The peeling
    /// schedule (iterations, cells) is not the reference's: see `oracle`.
    pub stats: FrameStats,
    pub summary: ReferenceStats,
    /// Per pixel (index y·width + x, row 0 at the bottom): the ray's path,
    /// `None` where it crossed no cell or paths were not kept.
    pub paths: Vec<Option<RayPath>>,
    /// The camera the frame was rendered with (for `pixel_ray` and friends).
    pub camera: Camera,
}
