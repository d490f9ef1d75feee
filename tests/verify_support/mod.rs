//! What the `verify_*` tests share: a GL frame with its per-ray record, the
//! CPU reference frames it is measured against, and the crack count between
//! the two. Each test crate compiles its own copy (hence `dead_code`).
#![allow(dead_code)]

use curvipeel::frame::{FrameConfig, FrameStats, Image};
use curvipeel::grid::CurvilinearGrid;
use curvipeel::metrics::{self, ImageError};
use curvipeel::peel::{PeelingRenderer, RayStatus};
use curvipeel::preprocess::PeelingMesh;
use curvipeel::reference::{
    self, OracleOptions, Reentry, ReferenceFrame, ReferenceMode, ReferenceOptions, Schedule,
};
use curvipeel::scene::TransferFunction;

/// One GL frame and what the debug hooks recorded about each of its rays.
pub struct GlFrame {
    pub image: Image,
    pub stats: FrameStats,
    /// Per pixel: the cells the GL ray exited, in order (`ray_paths()`),
    /// `None` where the entry pass saw no triangle.
    pub paths: Vec<Option<Vec<u32>>>,
    /// Per pixel: how the GL ray ended, and where (distance along the ray
    /// of the last face it crossed, from the 24- or 32-bit depth buffer).
    pub status: Vec<Option<RayStatus>>,
    pub end_distance: Vec<Option<f64>>,
}

/// Renders one frame on the GL with path recording on.
pub fn render_gl(
    renderer: &mut PeelingRenderer,
    config: &FrameConfig,
    tf: &TransferFunction,
) -> GlFrame {
    renderer.set_record_paths(true);
    let (image, stats) = renderer
        .render(config, tf)
        .unwrap_or_else(|e| panic!("{e}"));
    let pixels = config.width * config.height;
    let mut paths = vec![None; pixels];
    for (pixel, path) in renderer.ray_paths() {
        paths[pixel as usize] = Some(path);
    }
    let mut status = vec![None; pixels];
    let mut end_distance = vec![None; pixels];
    for r in renderer.rays() {
        status[r.pixel as usize] = Some(r.status);
        end_distance[r.pixel as usize] = Some(r.distance);
    }
    GlFrame {
        image,
        stats,
        paths,
        status,
        end_distance,
    }
}

/// A GL renderer for `grid` with the seam table (what `curvipeel render` uses).
pub fn gl_renderer(grid: &CurvilinearGrid) -> PeelingRenderer {
    PeelingRenderer::new(grid, PeelingMesh::with_seams(grid)).unwrap_or_else(|e| panic!("{e}"))
}

/// The reference with the GL's single re-entry (first and farthest entry),
/// sampled exactly as the GL samples: the same paths and, up to the GL's
/// quantisation, the same termination points; the input of the oracle.
pub fn reference_as_gl(
    grid: &CurvilinearGrid,
    tf: &TransferFunction,
    config: &FrameConfig,
) -> (ReferenceFrame, Schedule) {
    let mesh = PeelingMesh::with_seams(grid);
    let options = ReferenceOptions::new(ReferenceMode::Sampled).with_reentry(Reentry::GlSingle);
    let f = reference::render_with(grid, &mesh, tf, config, &options).unwrap();
    let s = reference::simulate(&f.paths, &OracleOptions::as_rendered());
    (f, s)
}

/// The exact reference (no sampling error) with re-entry rule `reentry`.
pub fn reference_exact(
    grid: &CurvilinearGrid,
    tf: &TransferFunction,
    config: &FrameConfig,
    reentry: Reentry,
) -> ReferenceFrame {
    let mesh = PeelingMesh::with_seams(grid);
    let options = ReferenceOptions {
        keep_paths: false,
        ..ReferenceOptions::new(ReferenceMode::Exact).with_reentry(reentry)
    };
    reference::render_with(grid, &mesh, tf, config, &options).unwrap()
}

pub fn error(a: &Image, b: &Image) -> ImageError {
    metrics::compare(a, b).unwrap()
}

/// What a ray may lack on the GL and still not be a crack, as path length
/// in pixel footprints. The GL decides coverage after snapping vertices to
/// 1/256 px (llvmpipe's SUBPIXEL_BITS = 8, see the notes on headless GL), so
/// a pixel centre within a few 1/256 px of an edge may fall on either side
/// of it where the exact reference says otherwise. Such a ray leaves (or
/// enters) through the neighbouring face and misses the corner of a cell: a
/// chord of about d / sin θ for a ray at distance d from the edge meeting
/// the face at angle θ — up to 0.09 px for d = 4/256 px and θ ≥ 10°. 0.1 px
/// bounds that; a crack loses the rest of the ray behind the gap, or all
/// of it. (Measured on the real datasets: at most 0.062 px.)
pub const SLIVER_PX: f64 = 0.1;

/// Rays the GL path loses against the reference (§3.1's cracks and what
/// else could end a ray too soon), and the harmless differences beside them.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Cracks {
    /// Rays the reference finds crossing at least one cell.
    pub reference_rays: usize,
    /// Of those, rays for which the GL has no ray at all (its entry pass saw
    /// no triangle at that pixel) although the reference crosses more than a
    /// sliver: a crack in the hull.
    pub missed: usize,
    /// GL rays that ended — left the grid or were given up — short of the
    /// reference's last cell by more than a sliver, without having reached
    /// the termination opacity: a crack inside the grid (or a stuck ray).
    pub ended_early: usize,
    /// Rays missed, or ended short of the reference's last cell, by a sliver
    /// (≤ `SLIVER_PX` of path length): the pixel centre lies within rounding
    /// of a hull edge. Not cracks; counted and reported.
    pub missed_slivers: usize,
    pub short_by_a_sliver: usize,
    /// Rays that reach the reference's last cell but skip cells on the way:
    /// the ray passes within rounding of an edge or vertex where several
    /// cells meet, the GL steps to the face it sees and the exact ray clips
    /// the cells between (entry slivers included). The GL still integrates
    /// that stretch, in the next segment.
    pub skipped_corners: usize,
    /// The longest sliver that was missed, in pixel footprints, and the
    /// longest stretch skipped at corners.
    pub longest_sliver_px: f64,
    pub longest_skip_px: f64,
    /// GL rays that reached the termination opacity after fewer cells than
    /// the reference (the threshold crossed one cell sooner because the
    /// quantised segment ends sum differently): not a crack, counted to show
    /// how rare it is.
    pub terminated_sooner: usize,
    /// Of the rays short by a sliver, those the GL's stuck-ray guard gave up
    /// on there (in a corner cell the exact ray does not cross).
    pub stuck_at_a_sliver: usize,
    /// GL rays whose cell sequence equals the reference's exactly.
    pub same_path: usize,
    /// Rays the reference itself lost (a cell without exit); 0 on a valid grid.
    pub reference_lost: usize,
    /// The first few cracks: (pixel, reference cells, GL cells, missing
    /// length in pixel footprints).
    pub examples: Vec<(usize, usize, usize, f64)>,
}

impl Cracks {
    /// Rays missed or ended early: what must be 0.
    pub fn cracks(&self) -> usize {
        self.missed + self.ended_early
    }
}

/// World size of pixel (px, py) at distance t along its ray: the distance
/// to the neighbouring pixel's ray at the same t.
fn pixel_footprint(camera: &curvipeel::scene::Camera, pixel: usize, t: f64) -> f64 {
    let (px, py) = (pixel % camera.width, pixel / camera.width);
    let nx = if px + 1 < camera.width {
        px + 1
    } else {
        px - 1
    };
    let (o0, d0) = camera.pixel_ray(px, py);
    let (o1, d1) = camera.pixel_ray(nx, py);
    ((o1 + t * d1) - (o0 + t * d0)).length()
}

/// One step of the 24-bit depth buffer at distance t along the pixel's ray,
/// as a distance: the quantisation of the GL's distances (a 32-bit float
/// depth near 1, where the scenes lie, has the same 2⁻²⁴ step).
fn depth_step(camera: &curvipeel::scene::Camera, pixel: usize, t: f64) -> f64 {
    let (px, py) = (pixel % camera.width, pixel / camera.width);
    let (o, d) = camera.pixel_ray(px, py);
    let w = camera.window_depth(o + t * d);
    let step = 0.5f64.powi(24);
    camera.depth_to_distance(px, py, (w + step).min(1.0)) - t
}

/// Compares every ray the reference (rendered with `Reentry::GlSingle`, so
/// that its integrated cells are the ones the GL follows) finds crossing the
/// grid with the GL's ray at the same pixel.
pub fn count_cracks(reference: &ReferenceFrame, gl: &GlFrame) -> Cracks {
    let mut c = Cracks::default();
    for (pixel, path) in reference.paths.iter().enumerate() {
        let Some(path) = path else { continue };
        let followed: Vec<_> = path.crossings.iter().filter(|x| x.followed).collect();
        if followed.is_empty() {
            continue;
        }
        c.reference_rays += 1;
        c.reference_lost += usize::from(path.lost);
        let expected: Vec<u32> = followed.iter().map(|x| x.cell).collect();
        let got = gl.paths[pixel].as_deref().unwrap_or(&[]);
        if got == expected {
            c.same_path += 1;
            continue;
        }
        // Length of a crossing in footprints of this pixel at its depth.
        let px_length = |x: &curvipeel::reference::Crossing| {
            let t = 0.5 * (x.t_in + x.t_out);
            (x.t_out - x.t_in) / pixel_footprint(&reference.camera, pixel, t)
        };
        if got.is_empty() {
            let missing: f64 = followed.iter().map(|x| px_length(x)).sum();
            if missing <= SLIVER_PX {
                c.missed_slivers += 1;
                c.longest_sliver_px = c.longest_sliver_px.max(missing);
            } else {
                c.missed += 1;
                if c.examples.len() < 8 {
                    c.examples.push((pixel, expected.len(), 0, missing));
                }
            }
            continue;
        }
        if got.len() >= expected.len() {
            // Longer (a sliver the reference missed) or as long: not lost.
            continue;
        }
        if gl.status[pixel] == Some(RayStatus::Opaque) {
            c.terminated_sooner += 1;
            continue;
        }
        // The tail: what the reference crosses beyond the GL ray's end.
        // Where the GL's last cell is on the reference path, the crossings
        // after it (exact lengths); where it is not (the GL stepped into a
        // corner cell the exact ray does not cross), the distance from the
        // GL's end to the reference's, less one step of the depth buffer it
        // was read from.
        let last = *got.last().unwrap();
        let on_path = expected.iter().rposition(|&x| x == last);
        let tail_from = on_path.map_or(expected.len(), |k| k + 1);
        let tail = match on_path {
            Some(_) => followed[tail_from..].iter().map(|x| px_length(x)).sum(),
            None => {
                let end = followed.last().unwrap().t_out;
                let gl_end = gl.end_distance[pixel].unwrap();
                let step = depth_step(&reference.camera, pixel, end);
                (end - gl_end - step).max(0.0) / pixel_footprint(&reference.camera, pixel, end)
            }
        };
        let skipped: f64 = followed[..tail_from]
            .iter()
            .filter(|x| !got.contains(&x.cell))
            .map(|x| px_length(x))
            .sum();
        if tail > SLIVER_PX {
            c.ended_early += 1;
            if c.examples.len() < 8 {
                c.examples.push((pixel, expected.len(), got.len(), tail));
            }
            continue;
        }
        if on_path.is_none() || tail > 0.0 {
            c.short_by_a_sliver += 1;
            c.stuck_at_a_sliver += usize::from(gl.status[pixel] == Some(RayStatus::Stuck));
            c.longest_sliver_px = c.longest_sliver_px.max(tail);
        }
        if skipped > 0.0 {
            c.skipped_corners += 1;
            c.longest_skip_px = c.longest_skip_px.max(skipped);
        }
    }
    c
}
