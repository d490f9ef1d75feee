//! Cell-to-cell traversal of one ray through the same triangles and the same
//! neighbour tables as the GL path (§3.1), exactly in f64.
//!
//! - Entry (§3.2, Figure 6 rows 1–7): every front-facing hull triangle along
//!   the ray, nearest first ([`HullBvh::front_hits`]).
//! - Peeling step (§3.3, rows 12–17): in the current cell, the exit is the
//!   nearest back-facing triangle of that cell at or beyond the entry
//!   distance — what GL_LESS with front-face culling shows when the cell is
//!   alone on the ray. The value there is the barycentric interpolation of
//!   the triangle's node scalars (GL's perspective-correct interpolation).
//! - Through the exit triangle to the next cell with
//!   `PeelingMesh::neighbor_cell` (LUT, then seam table); a hull
//!   triangle ends the run, and the next entry is the nearest front-facing
//!   hull triangle at or beyond that distance (every re-entry, not only the
//!   GL's one; [`Reentry`] chooses which runs are integrated).
//! - A viewpoint inside the grid (footnote 2) starts in the cell that
//!   contains the ray origin, found by the 12 triangle planes of the cell.

use super::hull_bvh::{EntryHit, HullBvh};
use crate::error::{Error, Result};
use crate::grid::CurvilinearGrid;
use crate::preprocess::{split_triangle_id, triangle_corner_offsets, PeelingMesh};
use crate::raycast::watertight::{intersect, Facing, RaySpace, RayVertex, TriangleHit};
use glam::DVec3;

/// Which entries of a ray are integrated. Every entry is traced either way,
/// because the cells of a skipped run still block other rays in the GL loop
/// (see `oracle`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize)]
pub enum Reentry {
    /// Only the first entry: FrameConfig::reentry = false, Figure 3(a).
    FirstOnly,
    /// The GL path's two passes (§3.2): the first entry (GL_LESS) and the
    /// farthest one (GL_GREATER), skipping any entries in between.
    GlSingle,
    /// Every entry: the exact model, what the GL path would show with a
    /// software entry list for more than one re-entry.
    All,
}

/// Marks the run that starts inside the grid (viewpoint inside, no entry face).
pub const INSIDE_START: u16 = u16::MAX;

/// One cell crossed by a ray: from its entry to its exit face.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Segment {
    pub cell: u32,
    /// Index of the entry (front-facing hull hit, nearest first) that began
    /// this run, or `INSIDE_START`.
    pub entry: u16,
    /// Whether this segment is integrated (its run is followed).
    pub followed: bool,
    pub t_in: f64,
    pub v_in: f64,
    pub t_out: f64,
    pub v_out: f64,
    /// The triangle of `cell` the ray leaves through.
    pub exit_triangle: u32,
}

/// What the visitor of a walk tells it after a segment.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Flow {
    Continue,
    /// Early ray termination: stop the walk here.
    Stop,
}

/// Facts about one walk besides its segments.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct WalkSummary {
    /// Front-facing hull triangles along the ray (t ≥ 0): the entries. The
    /// GL finds a re-entry exactly when this is ≥ 2.
    pub entries: u32,
    pub started_inside: bool,
    /// The walk met a cell it could not leave (no back-facing hit): a crack.
    pub lost: bool,
    /// The walk hit the step limit (a cycle in a broken grid).
    pub truncated: bool,
    /// The visitor stopped it (early ray termination).
    pub stopped: bool,
    /// Cells left through one of several back-facing hits (non-convex cells).
    pub nonconvex_exits: u32,
    /// Entries skipped because they lay inside a run (overlapping grids).
    pub skipped_entries: u32,
}

/// The reference's view of a grid: node positions relative to the GL's
/// re-centring origin, the 12 triangles of a cell as corner indices, and the
/// hull hierarchy.
pub struct Tracer<'a> {
    mesh: &'a PeelingMesh,
    scalars: &'a [f32],
    /// Node positions minus `origin`, as the GL gets them (but in f64).
    positions: Vec<DVec3>,
    /// For right-handed (index 0) and left-handed (index 1) cells: corner
    /// indices into `PeelingMesh::cell_nodes` of each relative triangle.
    local_triangles: [[[u8; 3]; 12]; 2],
    hull: HullBvh,
    /// Distance slack for re-entries that coincide with the exit up to
    /// rounding (1e-12 of the scene size).
    slack: f64,
    max_steps: usize,
}

impl<'a> Tracer<'a> {
    /// Prepares the grid relative to `origin` (the bounds' centre, as
    /// `CurvilinearGrid::gl_positions` uses). Checks that its triangle table
    /// reproduces `PeelingMesh::triangle_nodes` for every triangle, so that
    /// the reference provably uses the GL path's triangles and diagonals.
    pub fn new(grid: &'a CurvilinearGrid, mesh: &'a PeelingMesh, origin: DVec3) -> Result<Self> {
        if mesh.cell_count() != grid.cell_count() {
            return Err(Error::grid(
                grid.name(),
                format!("a PeelingMesh of {} cells", grid.cell_count()),
                format!("one of {} cells", mesh.cell_count()),
            ));
        }
        let positions: Vec<DVec3> = grid.positions().iter().map(|p| *p - origin).collect();
        let mut local_triangles = [[[0u8; 3]; 12]; 2];
        for (handed, table) in local_triangles.iter_mut().enumerate() {
            for (rel, slot) in table.iter_mut().enumerate() {
                let mut offs = triangle_corner_offsets(rel as u32);
                if handed == 1 {
                    offs.swap(1, 2);
                }
                *slot = offs.map(|d| (d[0] + 2 * d[1] + 4 * d[2]) as u8);
            }
        }
        for cell in 0..mesh.cell_count() as u32 {
            let nodes = mesh.cell_nodes(cell);
            let table = &local_triangles[handedness(mesh, cell)];
            for rel in 0..12u32 {
                let tri = 12 * cell + rel;
                let ours = table[rel as usize].map(|l| nodes[l as usize]);
                if ours != mesh.triangle_nodes(tri) {
                    return Err(Error::Other(format!(
                        "CPU reference: triangle {tri} has nodes {ours:?} here but {:?} in \
                         PeelingMesh::triangle_nodes; the two must agree",
                        mesh.triangle_nodes(tri)
                    )));
                }
            }
        }
        let hull_triangles = mesh
            .hull_triangles()
            .into_iter()
            .map(|t| (t, mesh.triangle_nodes(t).map(|n| positions[n])))
            .collect();
        let size = grid.bounds().diagonal();
        let cells = grid.cell_dims();
        Ok(Tracer {
            mesh,
            scalars: grid.scalars(),
            positions,
            local_triangles,
            hull: HullBvh::build(hull_triangles, size),
            slack: 1e-12 * size,
            // A ray through a valid grid crosses far fewer cells; the limit
            // only guarantees that a broken grid (a cycle) cannot hang a frame.
            max_steps: 2 * mesh.cell_count() + 16 * (cells[0] + cells[1] + cells[2]) + 64,
        })
    }

    pub fn hull_triangle_count(&self) -> usize {
        self.hull.len()
    }

    /// Node positions relative to the origin.
    pub fn positions(&self) -> &[DVec3] {
        &self.positions
    }

    /// Bytes held by the tracer (positions, hull hierarchy).
    pub fn memory_bytes(&self) -> usize {
        self.positions.len() * std::mem::size_of::<DVec3>()
            + self.hull.len() * (4 + 3 * std::mem::size_of::<DVec3>()) * 2
    }

    /// The cells whose bounding box (padded by the slack) contains any point
    /// of the box [lo, hi]: candidates for `containing_cell`.
    pub fn cells_near(&self, lo: DVec3, hi: DVec3) -> Vec<u32> {
        let pad = DVec3::splat(1e3 * self.slack);
        (0..self.mesh.cell_count() as u32)
            // Void cells of a multi-block grid hold no volume of the scene.
            .filter(|&c| !self.mesh.is_void_cell(c))
            .filter(|&c| {
                let (mut mn, mut mx) =
                    (DVec3::splat(f64::INFINITY), DVec3::splat(f64::NEG_INFINITY));
                for n in self.mesh.cell_nodes(c) {
                    mn = mn.min(self.positions[n]);
                    mx = mx.max(self.positions[n]);
                }
                (mn - pad).cmple(hi).all() && (mx + pad).cmpge(lo).all()
            })
            .collect()
    }

    /// The first of `candidates` that contains `p`: inside or on every one
    /// of its 12 triangle planes (exact for convex cells).
    pub fn containing_cell(&self, p: DVec3, candidates: &[u32]) -> Option<u32> {
        candidates.iter().copied().find(|&cell| {
            let nodes = self.mesh.cell_nodes(cell);
            let table = &self.local_triangles[handedness(self.mesh, cell)];
            table.iter().all(|t| {
                let [a, b, c] = t.map(|l| self.positions[nodes[l as usize]]);
                let n = (b - a).cross(c - a);
                n == DVec3::ZERO || n.dot(p - a) <= 0.0
            })
        })
    }

    /// Hits of the ray with the 12 triangles of `cell`. Each node is moved
    /// into ray space once, so shared vertices are bit-identical.
    fn cell_hits(&self, rs: &RaySpace, cell: u32) -> [Option<TriangleHit>; 12] {
        let nodes = self.mesh.cell_nodes(cell);
        let v: [RayVertex; 8] = nodes.map(|n| rs.vertex(self.positions[n]));
        let table = &self.local_triangles[handedness(self.mesh, cell)];
        table.map(|t| intersect(v[t[0] as usize], v[t[1] as usize], v[t[2] as usize]))
    }

    /// Scalar at barycentric `bary` of a triangle.
    fn value(&self, triangle: u32, bary: [f64; 3]) -> f64 {
        crate::raycast::barycentric_value(self.mesh, self.scalars, triangle, bary)
    }

    /// The exit of `cell` for a ray that entered it at `t_in`: the nearest
    /// back-facing hit at or beyond `t_in`; if rounding put the only exit a
    /// hair before `t_in`, the last one before it (clamped to `t_in`).
    /// Returns (triangle, t, value, number of back-facing hits).
    fn exit(&self, rs: &RaySpace, cell: u32, t_in: f64) -> Option<(u32, f64, f64, u32)> {
        let hits = self.cell_hits(rs, cell);
        let mut ahead: Option<(u32, TriangleHit)> = None;
        let mut behind: Option<(u32, TriangleHit)> = None;
        let mut backs = 0;
        for (rel, h) in hits.iter().enumerate() {
            let Some(h) = h else { continue };
            if h.facing != Facing::Back {
                continue;
            }
            backs += 1;
            let slot = if h.t >= t_in { &mut ahead } else { &mut behind };
            let better = match slot {
                None => true,
                Some((_, best)) if h.t >= t_in => h.t < best.t,
                Some((_, best)) => h.t > best.t,
            };
            if better {
                *slot = Some((rel as u32, *h));
            }
        }
        let (rel, h) = ahead.or(behind)?;
        let tri = 12 * cell + rel;
        Some((tri, h.t.max(t_in), self.value(tri, h.bary), backs))
    }

    /// Start of a run inside `cell` at t = 0: the value there is interpolated
    /// linearly between the line's entry into and exit from the cell (the
    /// same linear model as every other segment).
    fn inside_start(&self, rs: &RaySpace, cell: u32) -> f64 {
        let hits = self.cell_hits(rs, cell);
        let mut front: Option<(u32, TriangleHit)> = None;
        let mut back: Option<(u32, TriangleHit)> = None;
        for (rel, h) in hits.iter().enumerate() {
            let Some(h) = h else { continue };
            let slot = if h.facing == Facing::Front {
                &mut front
            } else {
                &mut back
            };
            let better = match slot {
                None => true,
                Some((_, b)) if h.facing == Facing::Front => (h.t <= 0.0, h.t) > (b.t <= 0.0, b.t),
                Some((_, b)) => (h.t >= 0.0, -h.t) > (b.t >= 0.0, -b.t),
            };
            if better {
                *slot = Some((rel as u32, *h));
            }
        }
        match (front, back) {
            (Some((fr, f)), Some((br, b))) if b.t > f.t => {
                let vf = self.value(12 * cell + fr, f.bary);
                let vb = self.value(12 * cell + br, b.bary);
                let s = ((0.0 - f.t) / (b.t - f.t)).clamp(0.0, 1.0);
                vf + s * (vb - vf)
            }
            (_, Some((br, b))) => self.value(12 * cell + br, b.bary),
            (Some((fr, f)), None) => self.value(12 * cell + fr, f.bary),
            (None, None) => self.scalars[self.mesh.cell_nodes(cell)[0]] as f64,
        }
    }

    /// Walks the ray (origin and unit direction relative to the origin of
    /// the tracer) through the grid and hands every crossed cell to `visit`,
    /// front to back. `start_cell` is the cell containing the ray origin when
    /// the viewpoint is inside the grid. `entries` is scratch space.
    pub fn walk(
        &self,
        origin: DVec3,
        dir: DVec3,
        reentry: Reentry,
        start_cell: Option<u32>,
        entries: &mut Vec<EntryHit>,
        mut visit: impl FnMut(&Segment) -> Flow,
    ) -> WalkSummary {
        let rs = RaySpace::new(origin, dir);
        self.hull.front_hits(origin, dir, entries);
        // Entry indices are u16 (INSIDE_START excluded); no real grid comes close.
        entries.truncate(INSIDE_START as usize - 1);
        let mut summary = WalkSummary {
            entries: entries.len() as u32,
            started_inside: start_cell.is_some(),
            ..Default::default()
        };
        let last_entry = entries.len().checked_sub(1);
        // Which runs are integrated (the first one always).
        let followed = |entry: u16, first: bool| match reentry {
            Reentry::All => true,
            Reentry::FirstOnly => first,
            Reentry::GlSingle => first || Some(entry as usize) == last_entry,
        };
        // The run to trace next: (cell, t_in, v_in, entry index, is first run).
        let mut run = match start_cell {
            Some(cell) => Some((cell, 0.0, self.inside_start(&rs, cell), INSIDE_START, true)),
            None => entries.first().map(|e| {
                let (cell, _) = split_triangle_id(e.triangle);
                (cell, e.t, self.value(e.triangle, e.bary), 0u16, true)
            }),
        };
        let mut steps = 0usize;
        while let Some((mut cell, mut t_in, mut v_in, entry, first)) = run.take() {
            let follow = followed(entry, first);
            // Trace this run cell by cell until it leaves the hull.
            let t_exit = loop {
                steps += 1;
                if steps > self.max_steps {
                    summary.truncated = true;
                    return summary;
                }
                let Some((tri, t_out, v_out, backs)) = self.exit(&rs, cell, t_in) else {
                    summary.lost = true;
                    return summary;
                };
                if backs > 1 {
                    summary.nonconvex_exits += 1;
                }
                let seg = Segment {
                    cell,
                    entry,
                    followed: follow,
                    t_in,
                    v_in,
                    t_out,
                    v_out,
                    exit_triangle: tri,
                };
                if visit(&seg) == Flow::Stop {
                    summary.stopped = true;
                    return summary;
                }
                // §3.1: the neighbour through the LUT, or across a seam by
                // the cell on its other side, as the GL loop steps
                // (`peel::rule`). By the cell, not the triangle: a seam
                // whose two sides are split along different diagonals (a
                // C-grid's cut, its index direction mirrored) has a cell
                // but no triangle behind it, and ending the run there would
                // drop everything beyond the cut.
                match self.mesh.neighbor_cell(tri) {
                    Some(next) => {
                        cell = next;
                        t_in = t_out;
                        v_in = v_out;
                    }
                    // An outer face: the run ends here.
                    None => break t_out,
                }
            };
            // Which runs are still needed: none after the first for
            // FirstOnly; none after the last followed one for GlSingle.
            let done = match reentry {
                Reentry::FirstOnly => true,
                Reentry::GlSingle => !first && follow,
                Reentry::All => false,
            };
            if done {
                break;
            }
            // §3.2 re-entry: the nearest front-facing hull triangle at or
            // beyond the exit, among the entries after this run's own.
            let from = if entry == INSIDE_START {
                0
            } else {
                entry as usize + 1
            };
            for (k, e) in entries.iter().enumerate().skip(from) {
                if e.t + self.slack >= t_exit {
                    let (cell, _) = split_triangle_id(e.triangle);
                    let t = e.t.max(t_exit);
                    run = Some((cell, t, self.value(e.triangle, e.bary), k as u16, false));
                    break;
                }
                summary.skipped_entries += 1;
            }
        }
        summary
    }
}

/// 0 for right-handed cells, 1 for left-handed (negative Jacobian) ones.
#[inline]
fn handedness(mesh: &PeelingMesh, cell: u32) -> usize {
    usize::from(
        mesh.cell_orientation
            .get(cell as usize)
            .copied()
            .unwrap_or(1)
            < 0,
    )
}
