//! Watertightness of the reference: rays exactly through shared faces,
//! edges and vertices are never lost and cross exactly the cells they must.

use curvipeel::frame::FrameConfig;
use curvipeel::grid::{synthetic, CurvilinearGrid};
use curvipeel::preprocess::PeelingMesh;
use curvipeel::reference::traverse::{Flow, Reentry, Segment, Tracer};
use curvipeel::reference::{self, ReferenceMode};
use curvipeel::scene::{CameraSpec, TransferFunction};
use glam::DVec3;

/// Walks one ray (world coordinates) and returns its segments and whether it
/// was lost.
fn walk(grid: &CurvilinearGrid, mesh: &PeelingMesh, o: DVec3, d: DVec3) -> (Vec<Segment>, bool) {
    let origin = grid.bounds().center();
    let tracer = Tracer::new(grid, mesh, origin).unwrap();
    let mut segs = Vec::new();
    let s = tracer.walk(o - origin, d, Reentry::All, None, &mut Vec::new(), |s| {
        segs.push(*s);
        Flow::Continue
    });
    (segs, s.lost)
}

/// Consecutive cells of a rectilinear path differ by one unit step along one
/// axis (they share a face), and distances never go back.
fn assert_face_connected(grid: &CurvilinearGrid, mesh: &PeelingMesh, segs: &[Segment], what: &str) {
    let _ = grid;
    for w in segs.windows(2) {
        let (a, b) = (
            mesh.lattice.cell_coords(w[0].cell),
            mesh.lattice.cell_coords(w[1].cell),
        );
        let steps: usize = (0..3).map(|k| a[k].abs_diff(b[k])).sum();
        assert_eq!(steps, 1, "{what}: cells {a:?} → {b:?} do not share a face");
        assert_eq!(w[0].t_out, w[1].t_in, "{what}: gap or overlap");
    }
    for s in segs {
        assert!(s.t_out >= s.t_in, "{what}: segment backwards");
    }
}

/// Axis-aligned orthographic view of a 3×3×3 grid whose pixel centres sit
/// exactly on the grid planes x, y ∈ {0,1,2,3} (so rays run along shared
/// faces, and along edges where four cells meet): every ray strictly inside
/// the grid's footprint crosses exactly the 3 cells of one column, front to
/// back, with total length exactly 3; a ray on the footprint's border
/// crosses 3 cells or none — never a part.
#[test]
fn rays_along_shared_faces_and_edges_are_never_lost() {
    let grid = synthetic::rectilinear(3, 3, 3);
    let mesh = PeelingMesh::new(&grid);
    let b = grid.bounds();
    let centre = b.center();
    // Orthographic, half-height 4 over 8 pixels: pixel size 1, centres at
    // the centre ± 0.5, ± 1.5, …, i.e. on the integers −2..5. The cameras are
    // written out (not rotated) so that every coordinate is exact.
    let ortho = |eye: [f64; 3], up: [f64; 3]| CameraSpec {
        position: (centre + DVec3::from(eye)).to_array(),
        focal_point: centre.to_array(),
        view_up: up,
        view_angle: 30.0,
        parallel_projection: true,
        parallel_scale: 4.0,
    };
    for (name, spec) in [
        ("down -z", ortho([0.0, 0.0, 10.0], [0.0, 1.0, 0.0])),
        ("down +z", ortho([0.0, 0.0, -10.0], [1.0, 0.0, 0.0])),
        ("down -x", ortho([10.0, 0.0, 0.0], [0.0, 0.0, 1.0])),
        ("down +y", ortho([0.0, -10.0, 0.0], [0.0, 0.0, 1.0])),
    ] {
        let config = FrameConfig::new(8, 8, spec);
        let tf = TransferFunction::constant([1.0; 3], 0.5);
        let f = reference::render(&grid, &mesh, &tf, &config, ReferenceMode::Sampled).unwrap();
        let mut interior = 0;
        for py in 0..8 {
            for px in 0..8 {
                let (o, d) = f.camera.pixel_ray(px, py);
                let p = o + centre;
                // The two coordinates across the view direction.
                let axis = (0..3)
                    .max_by(|&i, &j| d[i].abs().total_cmp(&d[j].abs()))
                    .unwrap();
                let across: Vec<usize> = (0..3).filter(|&k| k != axis).collect();
                for &k in &across {
                    assert_eq!(
                        p[k],
                        p[k].round(),
                        "{name}: pixel centre not on a grid plane: {p}"
                    );
                }
                let inside = across.iter().all(|&k| p[k] > 0.0 && p[k] < 3.0);
                let border = across.iter().all(|&k| p[k] >= 0.0 && p[k] <= 3.0) && !inside;
                let what = format!("{name} pixel ({px},{py}) at {p}");
                let path = f.paths[py * 8 + px].as_ref();
                let n = path.map_or(0, |p| p.crossings.len());
                if inside {
                    interior += 1;
                    assert_eq!(n, 3, "{what}: crosses {n} cells");
                    let path = path.unwrap();
                    let len: f64 = path.crossings.iter().map(|c| c.t_out - c.t_in).sum();
                    assert_eq!(len, 3.0, "{what}");
                    let cols: Vec<[usize; 3]> = path
                        .crossings
                        .iter()
                        .map(|c| mesh.lattice.cell_coords(c.cell))
                        .collect();
                    for c in &cols {
                        for &k in &across {
                            // On a plane p[k] = m the column is m − 1 or m.
                            assert!(
                                c[k] as f64 <= p[k] && p[k] <= c[k] as f64 + 1.0,
                                "{what}: {cols:?}"
                            );
                            assert_eq!(c[k], cols[0][k], "{what}: leaves its column: {cols:?}");
                        }
                    }
                    // Opacity of a constant medium over length 3: 1 − 0.5³.
                    assert!(
                        (f.image.rgba[py * 8 + px][3] as f64 - 0.875).abs() < 1e-6,
                        "{what}"
                    );
                } else if border {
                    assert!(n == 0 || n == 3, "{what}: crosses {n} cells");
                } else {
                    assert_eq!(n, 0, "{what}");
                }
            }
        }
        assert_eq!(interior, 4, "{name}: the 2×2 interior pixel centres");
        assert_eq!(f.summary.lost_rays, 0);
    }
}

/// Rays exactly through vertices where eight cells meet: along the main
/// diagonal of a 3×3×3 grid, and along face diagonals in a grid plane. The
/// path is face-connected, covers the chord with no gap, and crosses
/// 1 + (planes crossed) cells — the zero-length cells at each vertex
/// included, exactly as a ray displaced by an infinitesimal would.
#[test]
fn rays_through_vertices_take_a_face_connected_path() {
    let grid = synthetic::rectilinear(3, 3, 3);
    let mesh = PeelingMesh::new(&grid);
    let cases = [
        // (origin, direction, planes crossed, chord length)
        (DVec3::splat(-1.0), DVec3::splat(1.0), 6, 3.0 * 3f64.sqrt()),
        (
            DVec3::new(4.0, 4.0, 4.0),
            DVec3::splat(-1.0),
            6,
            3.0 * 3f64.sqrt(),
        ),
        (
            DVec3::new(-1.0, -1.0, 1.0),
            DVec3::new(1.0, 1.0, 0.0),
            4,
            3.0 * 2f64.sqrt(),
        ),
        (
            DVec3::new(-1.0, 2.0, -1.0),
            DVec3::new(1.0, 0.0, 1.0),
            4,
            3.0 * 2f64.sqrt(),
        ),
        (
            DVec3::new(1.0, -1.0, 4.0),
            DVec3::new(0.0, 1.0, -1.0),
            4,
            3.0 * 2f64.sqrt(),
        ),
        // Enters at vertex (0,1,0), meets vertex (1,2,2), leaves at z = 3:
        // crosses x = 1, y = 2, z = 1, z = 2.
        (
            DVec3::new(-1.0, 0.0, -2.0),
            DVec3::new(1.0, 1.0, 2.0),
            4,
            1.5 * 6f64.sqrt(),
        ),
    ];
    for (o, d, planes, length) in cases {
        let d = d.normalize();
        let (segs, lost) = walk(&grid, &mesh, o, d);
        let what = format!("ray {o} + t·{d}");
        assert!(!lost, "{what}: lost");
        assert_eq!(segs.len(), 1 + planes, "{what}: {} cells", segs.len());
        assert_face_connected(&grid, &mesh, &segs, &what);
        let len = segs.last().unwrap().t_out - segs[0].t_in;
        assert!(
            (len - length).abs() < 1e-12,
            "{what}: length {len} vs {length}"
        );
    }
}

/// A curvilinear grid (and its left-handed mirror): rays aimed exactly at
/// every node and at the midpoint of every edge of the cells, from several
/// directions. None is lost, every run is connected through the neighbour
/// table without gap and ends on the hull; a later run (the warped hull is
/// not convex, so rays along it may leave and re-enter) starts at or beyond
/// the previous run's exit.
#[test]
fn rays_at_every_node_and_edge_of_a_warped_grid_are_never_lost() {
    for grid in [
        synthetic::warped(4, 3, 3, 0.15),
        synthetic::mirrored_x(&synthetic::warped(4, 3, 3, 0.15)),
    ] {
        let mesh = PeelingMesh::new(&grid);
        let origin = grid.bounds().center();
        let tracer = Tracer::new(&grid, &mesh, origin).unwrap();
        let p = grid.positions();
        let nd = grid.node_dims();
        let mut targets: Vec<DVec3> = p.to_vec();
        for k in 0..nd[2] {
            for j in 0..nd[1] {
                for i in 0..nd[0] - 1 {
                    targets.push(0.5 * (grid.position(i, j, k) + grid.position(i + 1, j, k)));
                }
            }
        }
        let mut entered = 0;
        for dir in [
            DVec3::new(0.3, 0.5, 1.0),
            DVec3::new(-1.0, 0.2, 0.1),
            DVec3::new(0.0, -1.0, 0.0),
        ] {
            let d = dir.normalize();
            for t in &targets {
                let o = *t - origin - 10.0 * d;
                let mut segs = Vec::new();
                let s = tracer.walk(o, d, Reentry::All, None, &mut Vec::new(), |s| {
                    segs.push(*s);
                    Flow::Continue
                });
                let what = format!("{}: ray at {t} along {d}", grid.name());
                assert!(!s.lost && !s.truncated, "{what}: lost");
                if let Some(last) = segs.last() {
                    entered += 1;
                    assert!(
                        mesh.neighbor_triangle(last.exit_triangle).is_none(),
                        "{what}: ends inside"
                    );
                    for w in segs.windows(2) {
                        let next = mesh.neighbor_triangle(w[0].exit_triangle);
                        if w[0].entry == w[1].entry {
                            assert_eq!(w[0].t_out, w[1].t_in, "{what}");
                            assert_eq!(next.map(|t| t / 12), Some(w[1].cell), "{what}");
                        } else {
                            assert!(
                                next.is_none() && w[1].t_in >= w[0].t_out,
                                "{what}: run order"
                            );
                        }
                    }
                }
            }
        }
        // Rays aimed at interior nodes must enter; most targets are interior.
        assert!(
            entered > targets.len(),
            "{}: only {entered} rays entered",
            grid.name()
        );
    }
}
