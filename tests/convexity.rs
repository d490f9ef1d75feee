//! Issue 6 item 1 (§3.3, Figure 8): non-convex cells are found, and split
//! into tetrahedra that keep the cell's 12 face triangles exactly.
//!
//! Truth: grids whose non-convex cells and violations are known in closed
//! form (`stiff::dented`), exact volumes of affine cells, and face-set
//! bookkeeping checked against `PeelingMesh::triangle_nodes`.

mod stability_support;

use curvipeel::grid::{stiff, synthetic, CurvilinearGrid};
use curvipeel::preprocess::convexity::{self, ConvexityTolerance};
use curvipeel::preprocess::tetra::{self, CellTets, SplitLayout, TetFace, TetVertex};
use curvipeel::preprocess::PeelingMesh;
use glam::DVec3;
use stability_support::read_plot3d_xyz;
use std::collections::HashMap;

#[test]
fn rectilinear_and_mildly_warped_grids_are_convex() {
    // Rectilinear: every node lies on or inside every face plane exactly.
    let g = synthetic::rectilinear(4, 3, 5);
    let m = PeelingMesh::new(&g);
    let r = convexity::classify(&g, &m, ConvexityTolerance::relative(0.0));
    assert!(r.non_convex.is_empty());
    assert!(r.worst() <= 0.0, "worst {}", r.worst());
    // warped(8,8,8, 0.05) bends faces by up to ~amp·(π/n)² = 7.7e-3 of a
    // cell: its valley folds stay below the default 1e-2 (printed: 7.3e-3),
    // and at 1e-3 most of its cells would count (asserted: the tolerance is
    // what decides, not the grid being flat).
    let g = synthetic::warped(8, 8, 8, 0.05);
    let m = PeelingMesh::new(&g);
    let r = convexity::classify(
        &g,
        &m,
        ConvexityTolerance::relative(ConvexityTolerance::DEFAULT_RELATIVE),
    );
    println!(
        "warped 8³ amp 0.05: worst relative violation {:e}",
        r.worst()
    );
    assert!(r.non_convex.is_empty(), "{} cells", r.non_convex.len());
    assert!(r.count_above(1e-3) > 256, "{}", r.count_above(1e-3));
}

#[test]
fn dented_cells_are_exactly_the_predicted_ones() {
    let (cx, cy) = (6, 4);
    for dent in [0.01, 0.1, 0.3] {
        let g = stiff::dented(cx, cy, dent);
        let m = PeelingMesh::new(&g);
        let r = convexity::classify(&g, &m, ConvexityTolerance::relative(1e-3));
        let expected = stiff::dented_non_convex_cells(cx, cy);
        assert_eq!(r.non_convex, expected, "dent {dent}");
        assert_eq!(expected.len(), cx * cy / 2);
        // Violation in closed form: dent / (1 + dent²) of the longest edge
        // (stiff::dented's derivation); f32 storage of the report: 1e-6.
        let exact = dent / (1.0 + dent * dent);
        for &c in &expected {
            let v = r.max_violation[c as usize] as f64;
            assert!(
                (v - exact).abs() <= 1e-6 * exact,
                "cell {c}: {v} vs {exact}"
            );
        }
        // The ridge-folded half is convex: its nodes lie on or inside.
        for c in 0..(cx * cy) as u32 {
            if !expected.contains(&c) {
                assert!(r.max_violation[c as usize] <= 0.0);
            }
        }
    }
}

#[test]
fn tolerance_decides_and_can_fail() {
    // dent 0.01 gives a violation of 0.0099990001: convex at tolerance 0.01,
    // non-convex at 0.0099.
    let g = stiff::dented(2, 2, 0.01);
    let m = PeelingMesh::new(&g);
    assert!(
        convexity::classify(&g, &m, ConvexityTolerance::relative(0.01))
            .non_convex
            .is_empty()
    );
    assert_eq!(
        convexity::classify(&g, &m, ConvexityTolerance::relative(0.0099))
            .non_convex
            .len(),
        2
    );
}

/// Every check the issue asks of a split, against the mesh's own triangles.
fn check_split(grid: &CurvilinearGrid, mesh: &PeelingMesh, s: &CellTets) {
    let cell = s.cell;
    let key = |t: usize, f: usize| {
        let mut v: Vec<TetVertex> = (0..4)
            .filter(|&x| x != f)
            .map(|x| s.tets[t].vertices[x])
            .collect();
        v.sort_by_key(|v| match v {
            TetVertex::Node(n) => *n as i64,
            TetVertex::Apex => -1,
        });
        v
    };
    let mut seen: HashMap<Vec<TetVertex>, Vec<(usize, usize)>> = HashMap::new();
    let p = grid.positions();
    let zero_area = |tri: u32| {
        let [a, b, c] = mesh.triangle_nodes(tri).map(|n| p[n]);
        (b - a).cross(c - a).length() == 0.0
    };
    for t in 0..s.tets.len() {
        // Positive orientation; flat (volume 0) only on a hull triangle of
        // zero area (a collapsed face), which no ray can cross.
        let v = s.signed_volume(grid, t);
        let on_collapsed = s.tets[t]
            .faces
            .iter()
            .any(|f| matches!(f, TetFace::Hull(tri) if zero_area(*tri)));
        if on_collapsed {
            assert!(
                v.abs() <= 1e-15,
                "cell {cell} tet {t} on a collapsed face: volume {v}"
            );
        } else {
            assert!(v > 0.0, "cell {cell} tet {t}: volume {v}");
        }
        for f in 0..4 {
            seen.entry(key(t, f)).or_default().push((t, f));
        }
    }
    // The cell's 12 triangles, as node sets.
    let hull: Vec<Vec<TetVertex>> = (0..12)
        .map(|rel| {
            let mut v: Vec<TetVertex> = mesh
                .triangle_nodes(cell * 12 + rel)
                .iter()
                .map(|&n| TetVertex::Node(n))
                .collect();
            v.sort_by_key(|v| match v {
                TetVertex::Node(n) => *n as i64,
                TetVertex::Apex => -1,
            });
            v
        })
        .collect();
    let mut hull_hits = [0usize; 12];
    for (face, owners) in &seen {
        match hull.iter().position(|h| h == face) {
            Some(rel) => {
                // A hull triangle is the face of exactly one tetrahedron …
                assert_eq!(
                    owners.len(),
                    1,
                    "cell {cell}: hull triangle {rel} on {owners:?}"
                );
                hull_hits[rel] += 1;
                let (t, f) = owners[0];
                assert_eq!(s.tets[t].faces[f], TetFace::Hull(cell * 12 + rel as u32));
                assert_eq!(s.tet_behind(cell * 12 + rel as u32), Some((t, f)));
            }
            None => {
                // … and every other face is shared by exactly two, each
                // naming the other as its neighbour.
                assert_eq!(owners.len(), 2, "cell {cell}: inner face on {owners:?}");
                let [(t, f), (u, g)] = [owners[0], owners[1]];
                assert_eq!(
                    s.tets[t].faces[f],
                    TetFace::Inner {
                        tet: u as u8,
                        face: g as u8
                    }
                );
                assert_eq!(
                    s.tets[u].faces[g],
                    TetFace::Inner {
                        tet: t as u8,
                        face: f as u8
                    }
                );
            }
        }
    }
    assert_eq!(
        hull_hits, [1; 12],
        "cell {cell}: every hull triangle covered once"
    );
    // Volumes sum to the volume the 12 triangles enclose (computed from the
    // cell's first node, a different apex).
    let total: f64 = (0..s.tets.len()).map(|t| s.signed_volume(grid, t)).sum();
    let enclosed = convexity::cell_volume(grid, mesh, cell);
    assert!(
        (total - enclosed).abs() <= 1e-12 * enclosed.abs(),
        "cell {cell}: tets {total} vs cell {enclosed}"
    );
}

#[test]
fn splits_of_affine_cells_sum_to_the_parallelepiped_volume() {
    // An affine (sheared, scaled, left- or right-handed) grid: each cell is a
    // parallelepiped of volume |det A| exactly.
    let a = [
        DVec3::new(1.0, 0.2, 0.1),
        DVec3::new(-0.3, 0.8, 0.0),
        DVec3::new(0.1, 0.4, 1.5),
    ];
    for mirror in [false, true] {
        let mut g = synthetic::from_fn(
            "affine",
            curvipeel::grid::GridKind::Curvilinear,
            [2, 2, 2],
            |i, j, k| a[0] * i as f64 + a[1] * j as f64 + a[2] * k as f64,
            |p| p.x,
            "x",
        );
        if mirror {
            g = synthetic::mirrored_x(&g);
        }
        let det = a[0].dot(a[1].cross(a[2])).abs();
        let m = PeelingMesh::new(&g);
        for c in 0..8 {
            for s in [
                tetra::split_kuhn6(&g, &m, c).expect("affine cells split"),
                tetra::split_apex12(&g, &m, c).expect("affine cells split"),
            ] {
                check_split(&g, &m, &s);
                let total: f64 = (0..s.tets.len()).map(|t| s.signed_volume(&g, t)).sum();
                assert!((total - det).abs() < 1e-13, "{total} vs {det}");
            }
        }
    }
}

#[test]
fn non_convex_cells_split_and_keep_their_faces() {
    for dent in [0.1, 0.3, 0.6] {
        let g = stiff::dented(4, 4, dent);
        let m = PeelingMesh::new(&g);
        for c in stiff::dented_non_convex_cells(4, 4) {
            let s = tetra::split_cell(&g, &m, c).expect("dented cells are star-shaped");
            check_split(&g, &m, &s);
            let apex = tetra::split_apex12(&g, &m, c).expect("dented cells are star-shaped");
            check_split(&g, &m, &apex);
        }
    }
    // Warped cells (non-planar faces in every direction).
    let g = synthetic::warped(3, 3, 3, 0.2);
    let m = PeelingMesh::new(&g);
    for c in 0..27 {
        check_split(&g, &m, &tetra::split_cell(&g, &m, c).unwrap());
        check_split(&g, &m, &tetra::split_apex12(&g, &m, c).unwrap());
    }
}

/// One unit cube with node (1,1,1) moved to `corner`.
fn moved_corner(corner: DVec3) -> CurvilinearGrid {
    synthetic::from_fn(
        "moved corner",
        curvipeel::grid::GridKind::Curvilinear,
        [1, 1, 1],
        |i, j, k| {
            if (i, j, k) == (1, 1, 1) {
                corner
            } else {
                DVec3::new(i as f64, j as f64, k as f64)
            }
        },
        |p| p.x,
        "x",
    )
}

#[test]
fn apex_moves_into_the_kernel_when_the_centroid_does_not_see_every_face() {
    // Corner (1,1,1) pulled in to (0.4, 0.4, 0.4): three deep valley folds
    // meet there; the centroid (0.425, 0.425, 0.425) lies beyond the folded
    // triangles' planes, but points near node 000 see all 12 from inside.
    let g = moved_corner(DVec3::splat(0.4));
    let m = PeelingMesh::new(&g);
    let s = tetra::split_apex12(&g, &m, 0).expect("star-shaped");
    let SplitLayout::Apex12 { apex, .. } = s.layout else {
        panic!("apex layout expected")
    };
    let centroid = m
        .cell_nodes(0)
        .iter()
        .map(|&n| g.positions()[n])
        .sum::<DVec3>()
        / 8.0;
    assert!(
        (apex - centroid).length() > 1e-3,
        "apex stayed at the centroid"
    );
    check_split(&g, &m, &s);
}

#[test]
fn split_cell_falls_back_to_the_apex_when_a_kuhn_tet_is_flat() {
    // Corner (1,1,1) lowered to the floor z = 0: the Kuhn tetrahedron
    // 000–100–110–111 becomes flat (all four in z = 0), the apex split works.
    // The +X and +Y faces then each have a zero-area triangle (corners
    // 110 and 111 coincide), whose apex tetrahedron is flat too.
    let g = moved_corner(DVec3::new(1.0, 1.0, 0.0));
    let m = PeelingMesh::new(&g);
    assert!(tetra::split_kuhn6(&g, &m, 0).is_none());
    let s = tetra::split_cell(&g, &m, 0).expect("star-shaped");
    assert!(matches!(s.layout, SplitLayout::Apex12 { .. }));
    check_split(&g, &m, &s);
}

#[test]
fn a_cell_folded_through_itself_is_reported_not_split() {
    // Corner (1,1,1) pushed through the floor to z = −0.5: no point sees all
    // 12 triangles from inside (the inscribed-ball LP has negative radius).
    let g = moved_corner(DVec3::new(1.0, 1.0, -0.5));
    let m = PeelingMesh::new(&g);
    let e = tetra::split_cell(&g, &m, 0).unwrap_err();
    assert!(e.to_string().contains("not star-shaped"), "{e}");
}

/// Independent classifier: the largest violation over the hull's 18 edges
/// of the *local* dihedral test (the far vertex of one triangle beyond the
/// plane of the other triangle at the same edge), relative to the cell's
/// longest edge. A closed embedded surface is convex iff it is locally convex
/// at every edge, so this finds the same cells at tolerance 0; its values are
/// a subset of the global test's node–plane distances, so never larger.
fn local_violation(g: &CurvilinearGrid, m: &PeelingMesh, cell: u32) -> f64 {
    let p = g.positions();
    let tris: Vec<[usize; 3]> = (0..12).map(|r| m.triangle_nodes(cell * 12 + r)).collect();
    let nodes = m.cell_nodes(cell).map(|n| p[n]);
    let h = convexity::cell_longest_edge(&nodes);
    let mut worst = f64::NEG_INFINITY;
    for (x, a) in tris.iter().enumerate() {
        for (y, b) in tris.iter().enumerate() {
            let shared = a.iter().filter(|n| b.contains(n)).count();
            if x == y || shared != 2 {
                continue;
            }
            let far = *b.iter().find(|n| !a.contains(n)).unwrap();
            let n = (p[a[1]] - p[a[0]]).cross(p[a[2]] - p[a[0]]);
            if n.length() == 0.0 {
                continue;
            }
            worst = worst.max((p[far] - p[a[0]]).dot(n.normalize()) / h);
        }
    }
    worst
}

/// Counts of non-convex cells against the tolerance, checked against the
/// local classifier at every threshold where both must agree.
fn report_dataset(name: &str, g: &CurvilinearGrid) -> convexity::ConvexityReport {
    let m = PeelingMesh::new(g);
    let tol = ConvexityTolerance::for_grid(g, ConvexityTolerance::DEFAULT_RELATIVE);
    let r = convexity::classify(g, &m, tol);
    let local: Vec<f64> = (0..g.cell_count() as u32)
        .map(|c| local_violation(g, &m, c))
        .collect();
    print!(
        "{name}: {} cells, worst {:.3e}; cells above",
        g.cell_count(),
        r.worst()
    );
    for t in [1e-6, 1e-4, 1e-3, 1e-2, 1e-1] {
        let local_count = local.iter().filter(|&&v| v > t).count();
        print!(" {t:e}: {} (local {local_count})", r.count_above(t));
        assert!(
            local_count <= r.count_above(t),
            "{name}: local test finds more at {t}"
        );
    }
    for (c, &l) in local.iter().enumerate() {
        assert!(
            l <= r.max_violation[c] as f64 * (1.0 + 1e-6) + 1e-12,
            "{name} cell {c}"
        );
    }
    println!(
        "; non-convex at the default (relative {:e}, absolute floor {:e}): {}",
        tol.relative,
        tol.absolute,
        r.non_convex.len()
    );
    r
}

#[test]
fn lox_post_is_convex_because_its_cells_are_prisms() {
    // Independent truth: in postxyz.bin z depends on k only and (x, y) on
    // (i, j) only, so every cell is a prism over a planar quadrilateral of
    // the (i, j) plane, and it is convex iff that quadrilateral is: four
    // turns of the same sign in 2D (closed form, no planes).
    let g = read_plot3d_xyz("postxyz.bin");
    let [ni, nj, nk] = g.node_dims();
    for k in 0..nk {
        for j in 0..nj {
            for i in 0..ni {
                let (p, base) = (g.position(i, j, k), g.position(i, j, 0));
                assert_eq!(p.z, g.position(0, 0, k).z, "z varies within plane k={k}");
                assert_eq!(
                    (p.x, p.y),
                    (base.x, base.y),
                    "(x,y) varies along k at {i},{j}"
                );
            }
        }
    }
    let mut non_convex_quads = 0;
    for j in 0..nj - 1 {
        for i in 0..ni - 1 {
            let q =
                [(i, j), (i + 1, j), (i + 1, j + 1), (i, j + 1)].map(|(a, b)| g.position(a, b, 0));
            let turns: Vec<f64> = (0..4)
                .map(|c| {
                    let (a, b, d) = (q[c], q[(c + 1) % 4], q[(c + 2) % 4]);
                    (b - a).truncate().perp_dot((d - b).truncate())
                })
                .collect();
            if !(turns.iter().all(|&t| t > 0.0) || turns.iter().all(|&t| t < 0.0)) {
                non_convex_quads += 1;
            }
        }
    }
    let r = report_dataset("LOX Post", &g);
    assert_eq!(non_convex_quads, 0);
    assert_eq!(r.non_convex.len(), non_convex_quads * (nk - 1));
    // What is left is f64 rounding of planes through f32 nodes.
    assert!(r.worst() < 1e-12, "{}", r.worst());
}

#[test]
fn blunt_fin_and_neghip_non_convex_counts() {
    let fin = read_plot3d_xyz("bluntfinxyz.bin");
    let r = report_dataset("Blunt Fin", &fin);
    let m = PeelingMesh::new(&fin);
    for &c in r.non_convex.iter().chain(
        (0..fin.cell_count() as u32)
            .filter(|&c| r.max_violation[c as usize] > 1e-4)
            .collect::<Vec<_>>()
            .iter(),
    ) {
        println!(
            "  Blunt Fin cell {c} {:?}: violation {:e}",
            m.lattice.cell_coords(c),
            r.max_violation[c as usize]
        );
    }
    // Every cell that folds at all (above 1e-6) splits, faces kept.
    for c in (0..fin.cell_count() as u32).filter(|&c| r.max_violation[c as usize] > 1e-6) {
        let s = tetra::split_cell(&fin, &m, c).expect("Blunt Fin's folded cells are star-shaped");
        check_split(&fin, &m, &s);
    }
    // Neghip's grid is implicit and rectilinear (63³ unit cells): exactly
    // convex by construction, every node on or inside every face plane.
    let neghip = synthetic::rectilinear(63, 63, 63);
    let r = report_dataset("Neghip", &neghip);
    assert_eq!(r.non_convex.len(), 0);
    assert!(r.worst() <= 0.0);
}
