//! Issue 6: each stiff/extreme generator has the property it is built for,
//! checked by exact geometry (closed forms, f64 ray–triangle intersection),
//! never by a renderer.

mod stability_support;

use curvipeel::grid::stiff::{self, Ray};
use curvipeel::grid::CurvilinearGrid;
use curvipeel::preprocess::convexity::{self, cell_longest_edge};
use curvipeel::preprocess::PeelingMesh;
use glam::DVec3;
use stability_support::{ray_crossing, ray_triangle, Crossing};

/// Barycentric margin for ray–triangle hits: the test rays are placed at
/// least ~0.05 (in barycentric terms) from every edge, so anything within
/// 1e-9 is a set-up error and `ray_triangle` panics.
const EDGE_MARGIN: f64 = 1e-9;

fn cell_positions(g: &CurvilinearGrid, m: &PeelingMesh, c: u32) -> [DVec3; 8] {
    m.cell_nodes(c).map(|n| g.positions()[n])
}

/// Every (ray parameter, triangle) where `ray` crosses a hull triangle.
fn hull_hits(g: &CurvilinearGrid, m: &PeelingMesh, ray: Ray) -> Vec<(f64, u32)> {
    let mut hits: Vec<(f64, u32)> = m
        .hull_triangles()
        .into_iter()
        .filter_map(|t| {
            let tri = m.triangle_nodes(t).map(|n| g.positions()[n]);
            ray_triangle(ray.origin, ray.direction, tri, EDGE_MARGIN).map(|s| (s, t))
        })
        .collect();
    hits.sort_by(|a, b| a.0.partial_cmp(&b.0).unwrap());
    hits
}

/// The ray-parameter interval in which `ray` is inside cell `c` (its first
/// and last crossing of the cell's 12 triangles), if it meets the cell.
fn cell_interval(g: &CurvilinearGrid, m: &PeelingMesh, c: u32, ray: Ray) -> Option<(f64, f64)> {
    let ts: Vec<f64> = (0..12)
        .filter_map(|r| {
            let tri = m.triangle_nodes(c * 12 + r).map(|n| g.positions()[n]);
            ray_triangle(ray.origin, ray.direction, tri, EDGE_MARGIN)
        })
        .collect();
    if ts.is_empty() {
        return None;
    }
    assert_eq!(ts.len(), 2, "a convex cell is crossed exactly twice");
    Some((ts[0].min(ts[1]), ts[0].max(ts[1])))
}

#[test]
fn graded_grid_spans_six_orders_of_cell_size() {
    let g = stiff::graded(60, 1e6);
    let widths: Vec<f64> = (0..60)
        .map(|i| g.position(i + 1, 0, 0).x - g.position(i, 0, 0).x)
        .collect();
    let (min, max) = widths
        .iter()
        .fold((f64::INFINITY, 0.0f64), |(a, b), &w| (a.min(w), b.max(w)));
    // Ratio 1e6 by construction, up to the rounding of 59 products (1e-12).
    assert!(max / min >= 1e6 * (1.0 - 1e-12), "ratio {}", max / min);
    let length = g.position(60, 0, 0).x;
    println!(
        "graded: smallest/largest {:e}, smallest/length {:e} (a 24-bit depth step is {:e})",
        min / max,
        min / length,
        2f64.powi(-24)
    );
    // The stress is real: the smallest cell is below 4 depth steps of the
    // grid's own length (24-bit depth over exactly the grid's depth range).
    assert!(min / length < 4.0 * 2f64.powi(-24));
}

#[test]
fn high_aspect_cells_have_aspect_1e4() {
    let g = stiff::high_aspect(1e4);
    let m = PeelingMesh::new(&g);
    for c in 0..m.cell_count() as u32 {
        let p = cell_positions(&g, &m, c);
        let mut edges = Vec::new();
        for n in 0..8 {
            for bit in [1, 2, 4] {
                if n & bit == 0 {
                    edges.push((p[n | bit] - p[n]).length());
                }
            }
        }
        let shortest = edges.iter().cloned().fold(f64::INFINITY, f64::min);
        let aspect = cell_longest_edge(&p) / shortest;
        // 1 / (k/1e4 − (k−1)/1e4): exact up to one rounding of k/1e4.
        assert!(aspect >= 1e4 * (1.0 - 1e-9), "cell {c}: aspect {aspect}");
    }
}

#[test]
fn zero_volume_layer_has_zero_jacobians_and_volume() {
    let g = stiff::zero_volume_layer();
    let m = PeelingMesh::new(&g);
    for c in 0..27u32 {
        let k = m.lattice.cell_coords(c)[2];
        let jac = convexity::corner_jacobians(&g, &m, c);
        let vol = convexity::cell_volume(&g, &m, c);
        if k == 1 {
            // The k edges have length 0 exactly: every Jacobian is 0.
            assert_eq!(jac, [0.0; 8], "cell {c}");
            assert_eq!(vol, 0.0, "cell {c}");
        } else {
            assert_eq!(jac, [1.0; 8], "cell {c}");
            assert!((vol - 1.0).abs() < 1e-15);
        }
    }
}

#[test]
fn folded_grid_has_one_inverted_cell_overlapping_both_neighbours() {
    let g = stiff::folded();
    let m = PeelingMesh::new(&g);
    // Widths 2, −1, 2 along x; unit in y and z: Jacobians exactly so.
    assert_eq!(convexity::corner_jacobians(&g, &m, 0), [2.0; 8]);
    assert_eq!(convexity::corner_jacobians(&g, &m, 1), [-1.0; 8]);
    assert_eq!(convexity::corner_jacobians(&g, &m, 2), [2.0; 8]);
    // Handedness is detected per cell (not assumed), so the inverted cell's
    // triangles still wind outward: its enclosed volume is +1.
    assert_eq!(m.cell_orientation, vec![1, -1, 1]);
    assert!((convexity::cell_volume(&g, &m, 1) - 1.0).abs() < 1e-15);
    // A ray along +x at x-interval [1, 2] is inside all three cells.
    let ray = Ray {
        origin: DVec3::new(-1.0, 0.3, 0.6),
        direction: DVec3::X,
    };
    let spans: Vec<(f64, f64)> = (0..3)
        .map(|c| cell_interval(&g, &m, c, ray).expect("ray crosses every cell"))
        .collect();
    assert_eq!(spans, vec![(1.0, 3.0), (2.0, 3.0), (2.0, 4.0)]);
}

#[test]
fn o_grid_axis_collapses_and_seam_is_only_nearly_bitwise() {
    let cells = [3, 12, 2];
    let solid = stiff::o_grid(cells, 0.0, 1.0, 1.0);
    let m = PeelingMesh::new(&solid);
    for k in 0..=cells[2] {
        for j in 0..=cells[1] {
            let p = solid.position(0, j, k);
            assert_eq!(
                (p.x.abs(), p.y.abs()),
                (0.0, 0.0),
                "axis node ({j},{k}) off the axis"
            );
        }
    }
    // Cells at the axis: the 4 corners on the axis have a zero j-edge, so a
    // zero Jacobian; the other 4 are positive (right-handed r, θ, z).
    for j in 0..cells[1] {
        let c = m.lattice.cell_id(0, j, 0);
        let jac = convexity::corner_jacobians(&solid, &m, c);
        for (n, &v) in jac.iter().enumerate() {
            if n & 1 == 0 {
                assert_eq!(v, 0.0, "cell {c} corner {n}");
            } else {
                assert!(v > 0.0, "cell {c} corner {n}: {v}");
            }
        }
    }
    // The seam: plane j = 12 equals plane j = 0 only to rounding (sin 2π ≠ 0),
    // so seam matching needs its tolerance.
    let shell = stiff::o_grid(cells, 1.0, 2.0, 1.0);
    let mut max_gap = 0.0f64;
    for k in 0..=cells[2] {
        for i in 0..=cells[0] {
            max_gap =
                max_gap.max((shell.position(i, 0, k) - shell.position(i, cells[1], k)).length());
        }
    }
    assert!(max_gap > 0.0 && max_gap < 1e-14, "gap {max_gap:e}");
}

#[test]
fn offset_grid_needs_f64_recentring_and_then_matches_the_origin() {
    let far = stiff::offset_tiny(DVec3::splat(1e6), 1e-3);
    let near = stiff::offset_tiny(DVec3::ZERO, 1e-3);
    // Naive f32 at 1e6 (spacing 0.0625) merges the grid's 5 node columns
    // (spread over 4e-3) into at most 2 distinct values per axis.
    let mut naive: Vec<f32> = far.positions().iter().map(|p| p.x as f32).collect();
    naive.sort_by(f32::total_cmp);
    naive.dedup();
    assert!(naive.len() <= 2, "{} distinct f32 x values", naive.len());
    // Re-centred in f64 first, every node keeps its position to 1e-6 of a
    // cell (f32 spacing at 2e-3 is 2.3e-10, 2.3e-7 of a cell).
    let (origin_far, local_far) = far.gl_positions();
    let (origin_near, local_near) = near.gl_positions();
    for n in 0..far.node_count() {
        let exact = far.positions()[n] - origin_far;
        let got = DVec3::new(
            local_far[n][0] as f64,
            local_far[n][1] as f64,
            local_far[n][2] as f64,
        );
        assert!((got - exact).length() <= 1e-6 * 1e-3, "node {n}");
        // The same grid at the origin gives the same local positions, to the
        // f64 rounding of adding and removing 1e6 (1.2e-10 = 1.2e-7 cells).
        let other = DVec3::new(
            local_near[n][0] as f64,
            local_near[n][1] as f64,
            local_near[n][2] as f64,
        );
        assert!((got - other).length() <= 1e-6 * 1e-3, "node {n}");
    }
    assert!((origin_far - origin_near - DVec3::splat(1e6)).length() < 1e-9);
    assert_eq!(far.scalars(), near.scalars());
}

#[test]
fn smallest_and_longest_grids() {
    let one = stiff::single_cell();
    let m = PeelingMesh::new(&one);
    assert_eq!((one.node_count(), one.cell_count()), (8, 1));
    assert_eq!(m.hull_triangles().len(), 12);
    let long = stiff::long_thin();
    assert_eq!(long.cell_dims(), [1000, 2, 2]);
    let m = PeelingMesh::new(&long);
    // A ray along +x crosses all 1000 cells of its row: 2 hull crossings, and
    // every cell of row (j, k) = (0, 1) has an interval, in index order.
    let ray = Ray {
        origin: DVec3::new(-1.0, 0.3, 1.6),
        direction: DVec3::X,
    };
    assert_eq!(hull_hits(&long, &m, ray).len(), 2);
    let mut last = f64::NEG_INFINITY;
    for i in 0..1000 {
        let (a, b) = cell_interval(&long, &m, m.lattice.cell_id(i, 0, 1), ray).unwrap();
        assert_eq!((a, b), (i as f64 + 1.0, i as f64 + 2.0));
        assert!(a >= last);
        last = b;
    }
}

#[test]
fn cyclic_overlap_has_no_front_to_back_order() {
    let cyc = stiff::cyclic_overlap();
    let g = &cyc.grid;
    let m = PeelingMesh::new(g);
    // A valid grid: every corner Jacobian positive (no fold makes the cycle).
    for c in 0..m.cell_count() as u32 {
        let jac = convexity::corner_jacobians(g, &m, c);
        assert!(jac.iter().all(|&v| v > 0.0), "cell {c}: {jac:?}");
    }
    let [a, b, c] = cyc.cells;
    // Along ray k, exactly two cells are met: the k-th over the next.
    for (k, (over, under)) in [(a, b), (b, c), (c, a)].into_iter().enumerate() {
        let ray = cyc.rays[k];
        let met: Vec<(u32, (f64, f64))> = (0..m.cell_count() as u32)
            .filter_map(|cell| cell_interval(g, &m, cell, ray).map(|s| (cell, s)))
            .collect();
        assert_eq!(met.len(), 2, "ray {k} meets {met:?}");
        let span = |x: u32| met.iter().find(|(c, _)| *c == x).map(|&(_, s)| s);
        let (so, su) = (
            span(over).expect("over cell met"),
            span(under).expect("under cell met"),
        );
        // Looking down −z, the smaller ray parameter is nearer the viewer.
        // At a crossing the centrelines are 1 apart (one stick at the top of
        // its rise, the other at the bottom of its own), the slabs 0.2 thick,
        // and their faces planar: a clear gap of exactly 0.8 (to rounding).
        println!("ray {k}: cell {over} {so:?} over cell {under} {su:?}");
        assert!(
            (su.0 - so.1 - 0.8).abs() < 1e-12,
            "ray {k}: {over} {so:?}, {under} {su:?}"
        );
        // Each ray enters the grid twice (a re-entry at the lower stick).
        assert_eq!(hull_hits(g, &m, ray).len(), 4);
    }
}

#[test]
fn serpentine_ray_enters_once_per_layer() {
    for layers in [1, 2, 5] {
        let s = stiff::serpentine(layers);
        let m = PeelingMesh::new(&s.grid);
        let hits = hull_hits(&s.grid, &m, s.ray);
        assert_eq!(hits.len(), 2 * layers, "layers {layers}");
        // Entries are crossings into the grid: the outward normal faces the
        // ray. They alternate with exits, starting with an entry.
        let entries = hits
            .iter()
            .enumerate()
            .map(|(n, &(_, t))| {
                let into = m.triangle_normal(&s.grid, t).dot(s.ray.direction) < 0.0;
                assert_eq!(into, n % 2 == 0, "hit {n} of {layers} layers");
                into
            })
            .filter(|&e| e)
            .count();
        assert_eq!(entries, s.entries);
        assert_eq!(entries, layers);
        // One cell per layer, all distinct.
        let mut cells: Vec<u32> = hits.iter().map(|&(_, t)| t / 12).collect();
        cells.dedup();
        assert_eq!(cells.len(), layers);
    }
}

/// Cells of a valid grid have disjoint interiors: along vertical lines on a
/// 60 × 60 lattice over the grid's bounds, the intervals of different cells
/// never overlap (beyond 1e-9). Returns the number of lines along which
/// two cells overlap. Lines that pass near an edge are skipped (counted); at
/// least 90 % must be decisive for the check to mean anything.
fn overlapping_vertical_lines(g: &CurvilinearGrid) -> usize {
    let m = PeelingMesh::new(g);
    let b = g.bounds();
    let (mut decisive, mut skipped, mut overlapping) = (0, 0, 0);
    for a in 0..60 {
        for c in 0..60 {
            // Irrational-looking offsets keep lines off the node lattice.
            let x = b.min.x + (b.max.x - b.min.x) * (a as f64 + 0.5123) / 60.0;
            let y = b.min.y + (b.max.y - b.min.y) * (c as f64 + 0.4871) / 60.0;
            let origin = DVec3::new(x, y, b.max.z + 1.0);
            let mut spans = Vec::new();
            let mut near_edge = false;
            for cell in 0..m.cell_count() as u32 {
                let mut ts = Vec::new();
                for r in 0..12 {
                    let tri = m.triangle_nodes(cell * 12 + r).map(|n| g.positions()[n]);
                    match ray_crossing(origin, DVec3::NEG_Z, tri, 1e-7) {
                        Crossing::Hit(t) => ts.push(t),
                        Crossing::NearEdge => near_edge = true,
                        Crossing::Miss => {}
                    }
                }
                if ts.len() == 2 {
                    spans.push((ts[0].min(ts[1]), ts[0].max(ts[1])));
                } else if !ts.is_empty() {
                    near_edge = true;
                }
            }
            if near_edge {
                skipped += 1;
                continue;
            }
            decisive += 1;
            spans.sort_by(|p, q| p.0.partial_cmp(&q.0).unwrap());
            if spans.windows(2).any(|w| w[1].0 < w[0].1 - 1e-9) {
                overlapping += 1;
            }
        }
    }
    assert!(
        decisive * 10 >= (decisive + skipped) * 9,
        "{decisive} decisive, {skipped} skipped"
    );
    overlapping
}

#[test]
fn interlocked_and_meandering_grids_do_not_intersect_themselves() {
    assert_eq!(overlapping_vertical_lines(&stiff::cyclic_overlap().grid), 0);
    assert_eq!(overlapping_vertical_lines(&stiff::serpentine(4).grid), 0);
    // The check sees overlaps: the folded grid's three cells share x ∈ [1, 2]
    // (a third of its lines; 1/3 of 3600 less the lines skipped near edges).
    assert!(overlapping_vertical_lines(&stiff::folded()) > 1000);
}
