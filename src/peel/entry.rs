//! §3.2 Entry and re-entry points, Figure 6 rows 1–9.
//!
//! The outer-hull triangles are rendered with back-face culling, so only
//! faces whose outward normal points at the eye remain: the faces through
//! which a ray *enters* the grid. With GL_LESS (depth cleared to 1) each
//! pixel keeps the nearest of them, the first entry; with GL_GREATER (depth
//! cleared to 0) the farthest, the potential re-entry. "A re-entry for a
//! pixel is found if flipping the depth test yields a different
//! Triangle_ID." Each of the two runs is an ID pass (IDs and depth read
//! back) and a value pass (data values read back).
//!
//! Figure 6 lists row 08 "Enable Front-Face Culling" before row 09 "Repeat
//! 3–7 once to determine ray re-entry"; the text of §3.2 says the re-entry
//! comes from flipping the *depth test* of the back-face-culled hull pass.
//! We follow the text: a front-face-culled GREATER pass would return the
//! farthest *exit* from the hull, not an entry. Row 08 is where the
//! peeling loop's front-face culling begins.
//!
//! Footnote 2, viewpoints inside the grid: the hull alone cannot say where
//! rays start, so all cells are rendered, front-face culled with GL_LESS:
//! the nearest exit face of any cell. A ray whose origin on the near plane
//! lies inside the cell of that exit face starts *there*, at distance 0,
//! with the data value interpolated trilinearly at its origin (the point is
//! found by inverting the cell's trilinear map with Newton's method); the
//! nearest hull entry face ahead of it, if any, is its re-entry. Every
//! other ray starts outside the grid and enters at the hull as usual. With
//! the eye outside the grid's bounds no near-plane point lies in a cell
//! (the near plane is in front of the bounds), so leaving the all-cells
//! pass out then is exact.

use super::geometry::TriangleList;
use super::pass_backend::PassBackend;
use super::pass_state::PassState;
use super::passes::Readback;
use super::rays::{RayState, Rays, Reentry};
use super::state::{timed, FrameView, FrameWork};
use crate::error::Result;
use crate::gl::NO_TRIANGLE;
use crate::grid::CurvilinearGrid;
use crate::preprocess::{PeelingMesh, TRIANGLES_PER_CELL};
use glam::{DMat3, DVec3};
use std::collections::HashMap;

/// What the entry passes found.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct EntrySummary {
    pub rays: usize,
    pub rays_with_reentry: usize,
    /// Rays that start inside a cell (viewpoint inside the grid).
    pub inside_rays: usize,
}

/// The triangle lists the entry passes draw.
pub struct EntryLists<'a> {
    pub hull: &'a TriangleList,
    /// All cells' triangles, only for viewpoints inside the grid's bounds.
    pub all_cells: Option<&'a TriangleList>,
}

/// Rows 1–9: creates one ray per pixel that sees the grid, in pixel order,
/// with its entry cell, distance, value and potential re-entry.
pub fn find_entries(
    passes: &mut dyn PassBackend,
    grid: &CurvilinearGrid,
    mesh: &PeelingMesh,
    lists: EntryLists<'_>,
    work: &mut FrameWork<'_>,
    rays: &mut Rays,
) -> Result<EntrySummary> {
    let mut summary = EntrySummary::default();
    // Rows 01–02: back-face culling; the render list is the hull.
    timed(&mut work.gl_time, || passes.upload(lists.hull))?;
    // Rows 03–05: IDs and depth of the nearest entry face (GL_LESS);
    // row 06: data values on those faces.
    timed(&mut work.gl_time, || {
        passes.pass(
            &work.view.view_projection,
            PassState::ENTRY,
            work.view.need_values,
        )
    })?;
    match lists.all_cells {
        // Row 07: every pixel that saw a triangle holds on to its cell.
        None => timed(&mut work.cpu_time, || {
            let readback = passes.readback();
            for (pixel, &id) in readback.ids.iter().enumerate() {
                if id != NO_TRIANGLE {
                    rays.push(entering_ray(&readback, &work.view, pixel, id));
                }
            }
        }),
        Some(all_cells) => {
            summary.inside_rays = inside_entries(passes, grid, mesh, all_cells, work, rays)?;
            timed(&mut work.gl_time, || passes.upload(lists.hull))?;
        }
    }
    summary.rays = rays.len();

    // Rows 08–09: the same passes with the depth test flipped to GL_GREATER
    // give the farthest entry face: a re-entry where its ID differs. (Rays
    // starting inside a cell already hold the nearest hull entry ahead.)
    if work.view.need_reentry && summary.rays > summary.inside_rays {
        timed(&mut work.gl_time, || {
            passes.pass(
                &work.view.view_projection,
                PassState::REENTRY,
                work.view.need_values,
            )
        })?;
        timed(&mut work.cpu_time, || {
            let readback = passes.readback();
            for ray in rays.rays.iter_mut() {
                let p = ray.pixel as usize;
                let id = readback.id(p);
                if ray.entered_through != NO_TRIANGLE
                    && id != NO_TRIANGLE
                    && id != ray.entered_through
                {
                    ray.reentry = Some(reentry_at(&readback, &work.view, p, id));
                }
            }
        });
    }
    summary.rays_with_reentry = rays.rays.iter().filter(|r| r.reentry.is_some()).count();
    Ok(summary)
}

/// A ray entering at the triangle `id` seen at `pixel` in the last passes.
fn entering_ray(readback: &Readback<'_>, view: &FrameView<'_>, pixel: usize, id: u32) -> RayState {
    let (x, y) = view.grid_xy(pixel);
    let distance = view
        .camera
        .depth_to_distance(x, y, readback.depth(pixel) as f64);
    let mut ray = RayState::entering(
        pixel as u32,
        id / TRIANGLES_PER_CELL,
        distance,
        readback.depth(pixel),
        view.value_at(readback, pixel),
    );
    ray.entered_through = id;
    ray
}

fn reentry_at(readback: &Readback<'_>, view: &FrameView<'_>, pixel: usize, id: u32) -> Reentry {
    let (x, y) = view.grid_xy(pixel);
    Reentry {
        triangle: id,
        distance: view
            .camera
            .depth_to_distance(x, y, readback.depth(pixel) as f64),
        depth: readback.depth(pixel),
        value: view.value_at(readback, pixel),
    }
}

/// Footnote 2: with the hull pass's results in `passes`, finds the rays
/// that start inside a cell (all cells, front-face culled, GL_LESS) and
/// creates every ray. Returns the number that start inside.
fn inside_entries(
    passes: &mut dyn PassBackend,
    grid: &CurvilinearGrid,
    mesh: &PeelingMesh,
    all_cells: &TriangleList,
    work: &mut FrameWork<'_>,
    rays: &mut Rays,
) -> Result<usize> {
    // Keep the hull entries: the next pass overwrites the readbacks.
    let hull = passes.readback();
    let hull_ids = hull.ids.to_vec();
    let hull_depth = hull.depth.to_vec();
    let hull_values = hull.values.to_vec();
    timed(&mut work.gl_time, || -> Result<()> {
        passes.upload(all_cells)?;
        passes.id_pass(&work.view.view_projection, PassState::EXIT)
    })?;
    let view = &work.view;
    let mut inside = 0;
    timed(&mut work.cpu_time, || {
        let exits = passes.readback().ids;
        for pixel in 0..exits.len() {
            let (x, y) = view.grid_xy(pixel);
            let hull_id = hull_ids[pixel];
            let hull_hit = (hull_id != NO_TRIANGLE).then(|| Reentry {
                triangle: hull_id,
                distance: view
                    .camera
                    .depth_to_distance(x, y, hull_depth[pixel] as f64),
                depth: hull_depth[pixel],
                value: if view.need_values {
                    hull_values[pixel]
                } else {
                    0.0
                },
            });
            let exit = exits[pixel];
            if exit != NO_TRIANGLE {
                let (origin, _) = view.camera.pixel_ray(x, y);
                let world = origin + view.camera.origin;
                if let Some((cell, value)) =
                    locate_near(grid, mesh, exit / TRIANGLES_PER_CELL, world)
                {
                    let mut ray = RayState::entering(pixel as u32, cell, 0.0, 0.0, value as f32);
                    ray.entered_through = NO_TRIANGLE;
                    // The nearest hull entry ahead is where it comes back.
                    ray.reentry = hull_hit.filter(|h| h.distance > 0.0);
                    rays.push(ray);
                    inside += 1;
                    continue;
                }
            }
            if let Some(h) = hull_hit {
                let mut ray = RayState::entering(
                    pixel as u32,
                    h.triangle / TRIANGLES_PER_CELL,
                    h.distance,
                    h.depth,
                    h.value,
                );
                ray.entered_through = h.triangle;
                rays.push(ray);
            }
        }
    });
    Ok(inside)
}

/// The cell holding `p` among `cell` and its 26 index neighbours, with the
/// scalar there. The nearest exit face seen at a pixel normally belongs to
/// the cell holding the ray's origin; within the rasteriser's snapping
/// distance of an edge or corner it may belong to a neighbour sharing it.
fn locate_near(
    grid: &CurvilinearGrid,
    mesh: &PeelingMesh,
    cell: u32,
    p: DVec3,
) -> Option<(u32, f64)> {
    if let Some(v) = value_inside_cell(grid, mesh, cell, p) {
        return Some((cell, v));
    }
    let lattice = mesh.lattice;
    let c = lattice.cell_coords(cell);
    for dk in -1i64..=1 {
        for dj in -1i64..=1 {
            for di in -1i64..=1 {
                let n = [c[0] as i64 + di, c[1] as i64 + dj, c[2] as i64 + dk];
                if (di, dj, dk) == (0, 0, 0)
                    || (0..3).any(|a| n[a] < 0 || n[a] >= lattice.cells[a] as i64)
                {
                    continue;
                }
                let id = lattice.cell_id(n[0] as usize, n[1] as usize, n[2] as usize);
                if let Some(v) = value_inside_cell(grid, mesh, id, p) {
                    return Some((id, v));
                }
            }
        }
    }
    None
}

/// The scalar at world point `p` if `p` lies in `cell`: inverts the cell's
/// trilinear map x(u, v, w) = Σ corners by Newton's method and interpolates
/// the corner scalars at (u, v, w). `None` when `p` is outside the cell or
/// the iteration does not converge (degenerate cell).
pub fn value_inside_cell(
    grid: &CurvilinearGrid,
    mesh: &PeelingMesh,
    cell: u32,
    p: DVec3,
) -> Option<f64> {
    let nodes = mesh.cell_nodes(cell);
    let x: [DVec3; 8] = nodes.map(|n| grid.positions()[n]);
    let s: [f64; 8] = nodes.map(|n| grid.scalars()[n] as f64);
    let weights = |u: DVec3| -> [f64; 8] {
        std::array::from_fn(|n| {
            let (di, dj, dk) = (n & 1, (n >> 1) & 1, (n >> 2) & 1);
            let f = |d: usize, t: f64| if d == 1 { t } else { 1.0 - t };
            f(di, u.x) * f(dj, u.y) * f(dk, u.z)
        })
    };
    let scale = (x[7] - x[0])
        .length()
        .max((x[6] - x[1]).length())
        .max(f64::MIN_POSITIVE);
    let mut u = DVec3::splat(0.5);
    for _ in 0..50 {
        let w = weights(u);
        let f = x.iter().zip(&w).fold(-p, |acc, (xn, wn)| acc + *wn * *xn);
        if f.length() <= 1e-12 * scale {
            let inside =
                u.cmpge(DVec3::splat(-1e-9)).all() && u.cmple(DVec3::splat(1.0 + 1e-9)).all();
            return inside.then(|| w.iter().zip(&s).map(|(wn, sn)| wn * sn).sum());
        }
        // Jacobian columns ∂x/∂u, ∂x/∂v, ∂x/∂w of the trilinear map: the
        // derivative of corner n's weight along one axis is ±1 times the
        // product of its factors along the other two.
        let mut jac = [DVec3::ZERO; 3];
        for (n, xn) in x.iter().enumerate() {
            let d = [n & 1, (n >> 1) & 1, (n >> 2) & 1];
            let factor = |b: usize| if d[b] == 1 { u[b] } else { 1.0 - u[b] };
            let sign = |b: usize| if d[b] == 1 { 1.0 } else { -1.0 };
            jac[0] += sign(0) * factor(1) * factor(2) * *xn;
            jac[1] += factor(0) * sign(1) * factor(2) * *xn;
            jac[2] += factor(0) * factor(1) * sign(2) * *xn;
        }
        let m = DMat3::from_cols(jac[0], jac[1], jac[2]);
        if m.determinant().abs() < 1e-300 {
            return None;
        }
        u -= m.inverse() * f;
        if !u.is_finite() || u.abs().max_element() > 10.0 {
            return None;
        }
    }
    None
}

/// Whether a ray can enter the grid more than once: false when the hull is
/// convex. Checked locally and conservatively: across every hull edge the
/// opposite vertex of the neighbouring hull triangle must lie on or behind
/// the triangle's plane (relative tolerance 1e-9); a degenerate hull
/// triangle, or an edge not shared by exactly two hull triangles (a seam,
/// a pinched hull), counts as "re-entry possible". For a closed, connected
/// hull without self-intersections local convexity is convexity
/// (Tietze–Nakajima), and a convex hull is entered once by every ray, so the
/// GREATER pass would find the same triangle as the LESS pass everywhere.
/// A hull of several pieces (blocks apart from each other, each convex)
/// is not connected: a ray may leave one piece and enter another, so it
/// counts as "re-entry possible" too.
pub fn hull_allows_reentry(grid: &CurvilinearGrid, mesh: &PeelingMesh, hull: &[u32]) -> bool {
    let p = grid.positions();
    let mut edges: HashMap<(usize, usize), Vec<(usize, usize)>> =
        HashMap::with_capacity(hull.len() * 2);
    let mut planes = Vec::with_capacity(hull.len());
    for (k, &t) in hull.iter().enumerate() {
        let v = mesh.triangle_nodes(t);
        let n = (p[v[1]] - p[v[0]]).cross(p[v[2]] - p[v[0]]);
        let scale = (p[v[1]] - p[v[0]]).length() * (p[v[2]] - p[v[0]]).length();
        if n.is_nan() || n.length() <= 1e-12 * scale {
            return true;
        }
        planes.push((n.normalize(), p[v[0]]));
        for e in 0..3 {
            let (a, b) = (v[e], v[(e + 1) % 3]);
            let opposite = v[(e + 2) % 3];
            edges
                .entry((a.min(b), a.max(b)))
                .or_default()
                .push((k, opposite));
        }
    }
    // Union–find over the hull's triangles, joined across shared edges.
    let mut piece: Vec<usize> = (0..hull.len()).collect();
    fn root(piece: &mut [usize], mut t: usize) -> usize {
        while piece[t] != t {
            piece[t] = piece[piece[t]];
            t = piece[t];
        }
        t
    }
    for sharing in edges.values() {
        if sharing.len() != 2 {
            return true;
        }
        for (this, other) in [(sharing[0], sharing[1]), (sharing[1], sharing[0])] {
            let (n, origin) = planes[this.0];
            let q = p[other.1];
            let reach = (q - origin).length();
            if n.dot(q - origin) > 1e-9 * reach {
                return true;
            }
        }
        let (a, b) = (
            root(&mut piece, sharing[0].0),
            root(&mut piece, sharing[1].0),
        );
        piece[a] = b;
    }
    let Some(first) = (!hull.is_empty()).then(|| root(&mut piece, 0)) else {
        return false;
    };
    (1..hull.len()).any(|t| root(&mut piece, t) != first)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::grid::{synthetic, GridKind};

    #[test]
    fn box_hull_is_convex_and_a_bent_shell_is_not() {
        let g = synthetic::rectilinear(3, 2, 4);
        let m = PeelingMesh::new(&g);
        assert!(!hull_allows_reentry(&g, &m, &m.hull_triangles()));
        let m2 = PeelingMesh::new(&synthetic::mirrored_x(&g));
        assert!(!hull_allows_reentry(
            &synthetic::mirrored_x(&g),
            &m2,
            &m2.hull_triangles()
        ));
        // The default scene is a thick quarter-shell: its inner wall is concave.
        let s = synthetic::default_scene();
        let ms = PeelingMesh::new(&s);
        assert!(hull_allows_reentry(&s, &ms, &ms.hull_triangles()));
    }

    /// Two boxes apart from each other: each piece of the hull is convex,
    /// but a ray through both enters twice.
    #[test]
    fn a_hull_of_two_pieces_allows_reentry() {
        use crate::grid::multiblock::{self, BlockData};
        let boxed = |z0: f64| {
            let g = synthetic::rectilinear(1, 1, 1);
            BlockData {
                node_dims: g.node_dims(),
                positions: g.positions().iter().map(|&p| p + DVec3::Z * z0).collect(),
                scalars: g.scalars().to_vec(),
                iblank: None,
            }
        };
        let one =
            multiblock::assemble("one", GridKind::Curvilinear, vec![boxed(0.0)], "s").unwrap();
        let m1 = PeelingMesh::with_seams(&one);
        assert!(!hull_allows_reentry(&one, &m1, &m1.hull_triangles()));
        let two = multiblock::assemble(
            "two apart",
            GridKind::Curvilinear,
            vec![boxed(0.0), boxed(1.5)],
            "s",
        )
        .unwrap();
        let m2 = PeelingMesh::with_seams(&two);
        assert!(hull_allows_reentry(&two, &m2, &m2.hull_triangles()));
    }

    #[test]
    fn newton_finds_points_in_a_warped_cell_and_rejects_outside_ones() {
        let g = synthetic::warped(2, 2, 2, 0.15);
        let m = PeelingMesh::new(&g);
        let cell = m.lattice.cell_id(1, 0, 1);
        let nodes = m.cell_nodes(cell);
        let centre = nodes.iter().map(|&n| g.positions()[n]).sum::<DVec3>() / 8.0;
        // The field is linear (x + 2y + 3z) in space and the corner scalars
        // are its values, so trilinear interpolation of them at the
        // inverted (u, v, w) is c·x(u, v, w) = c·p exactly: only the Newton
        // tolerance (1e-12 of the cell size) and f32 scalars (rel. 6e-8 of
        // values up to ~12) remain; allow 1e-5.
        let v = value_inside_cell(&g, &m, cell, centre).expect("centre is inside");
        let exact = centre.x + 2.0 * centre.y + 3.0 * centre.z;
        assert!((v - exact).abs() < 1e-5, "{v} vs {exact}");
        assert!(value_inside_cell(&g, &m, cell, centre + DVec3::new(5.0, 0.0, 0.0)).is_none());
    }
}
