//! Issue 6 item 2: periodic seams and coincident faces are connected.
//!
//! Truth here is independent of the spatial hash: closed-form counts for
//! synthetic grids built with known seams, and a brute-force O(n²) search of
//! coincident boundary faces for the real datasets.

mod stability_support;

use curvipeel::grid::{stiff, synthetic, CurvilinearGrid};
use curvipeel::preprocess::seams::{SeamBlock, SeamTable, SeamTolerance};
use curvipeel::preprocess::PeelingMesh;
use glam::DVec3;
use stability_support::read_plot3d_xyz;

/// Node positions of a triangle, sorted, for "same three positions" checks.
fn sorted_positions(grid: &CurvilinearGrid, mesh: &PeelingMesh, t: u32) -> [[f64; 3]; 3] {
    let mut v = mesh
        .triangle_nodes(t)
        .map(|n| grid.positions()[n].to_array());
    v.sort_by(|a, b| a.partial_cmp(b).unwrap());
    v
}

fn max_distance(a: [[f64; 3]; 3], b: [[f64; 3]; 3]) -> f64 {
    (0..3)
        .map(|i| (DVec3::from(a[i]) - DVec3::from(b[i])).length())
        .fold(0.0, f64::max)
}

/// Every pair in the table joins two triangles with the same three node
/// positions (to 1e-9 of the unit cells used here: positions computed by
/// cos/sin of 2π differ from those at angle 0 by ~1e-16), in cells on opposite
/// sides, and `neighbor_triangle` follows it both ways.
fn check_pairs_are_exact(grid: &CurvilinearGrid, mesh: &PeelingMesh, tol: f64) {
    for (a, b) in mesh.seams.pairs() {
        let d = max_distance(
            sorted_positions(grid, mesh, a),
            sorted_positions(grid, mesh, b),
        );
        assert!(d <= tol, "seam pair {a}–{b}: nodes {d:e} apart");
        assert_eq!(mesh.neighbor_triangle(a), Some(b));
        assert_eq!(mesh.neighbor_triangle(b), Some(a));
        let (na, nb) = (mesh.triangle_normal(grid, a), mesh.triangle_normal(grid, b));
        assert!(
            na.dot(nb) < -0.99,
            "seam pair {a}–{b}: outward normals {na} and {nb} not opposite"
        );
    }
}

#[test]
fn periodic_o_grid_shell_closes_its_seam() {
    // Shell r ∈ [1, 2], 4 radial × 12 around × 3 high cells; plane j = 12
    // repeats j = 0, so the seam has 4 · 3 faces, 2 triangles each.
    let cells = [4, 12, 3];
    let g = stiff::o_grid(cells, 1.0, 2.0, 1.5);
    let m = PeelingMesh::with_seams(&g);
    let r = m.seams.report();
    assert_eq!(r.matched_face_pairs, cells[0] * cells[2]);
    assert_eq!(r.triangle_pairs(), 2 * cells[0] * cells[2]);
    assert_eq!(
        r.mismatched_diagonal_pairs + r.same_side_pairs + r.ambiguous_faces,
        0
    );
    assert_eq!(r.degenerate_faces, 0);
    check_pairs_are_exact(&g, &m, 1e-9);
    // Every pair joins a cell at j = 0 with the cell at j = 11, same i and k.
    for (a, b) in m.seams.pairs() {
        let (ca, cb) = (m.lattice.cell_coords(a / 12), m.lattice.cell_coords(b / 12));
        let (lo, hi) = if ca[1] == 0 { (ca, cb) } else { (cb, ca) };
        assert_eq!((lo[1], hi[1]), (0, cells[1] - 1));
        assert_eq!((lo[0], lo[2]), (hi[0], hi[2]));
    }
    // The hull lost the seam's two sides: 2 triangles × 2 sides × 12 faces.
    let open = PeelingMesh::new(&g).hull_triangles().len();
    assert_eq!(m.hull_triangles().len(), open - 2 * 2 * cells[0] * cells[2]);
}

#[test]
fn collapsed_axis_faces_are_not_paired() {
    // Solid cylinder (r from 0): the 12 · 3 faces at i = 0 collapse onto the
    // axis, to an edge each; they all "coincide" pairwise along the axis but
    // have no area to cross. The seam is still found.
    let cells = [3, 12, 3];
    let g = stiff::o_grid(cells, 0.0, 1.0, 1.0);
    let m = PeelingMesh::with_seams(&g);
    let r = m.seams.report();
    assert_eq!(r.degenerate_faces, cells[1] * cells[2]);
    assert_eq!(r.matched_face_pairs, cells[0] * cells[2]);
    assert_eq!(r.ambiguous_faces, 0);
    check_pairs_are_exact(&g, &m, 1e-9);
}

/// Block B: 2×2×2 unit cells at x ∈ [2, 4], touching block A (x ∈ [0, 2]) at
/// x = 2, with its (j, k) index axes turned by `quarter_turns` × 90° about x
/// (right-handed for every turn).
fn turned_block(quarter_turns: u32) -> CurvilinearGrid {
    synthetic::from_fn(
        "turned",
        curvipeel::grid::GridKind::Curvilinear,
        [2, 2, 2],
        |i, j, k| {
            let (j, k) = (j as f64, k as f64);
            let (y, z) = match quarter_turns % 4 {
                0 => (j, k),
                1 => (2.0 - k, j),
                2 => (2.0 - j, 2.0 - k),
                _ => (k, 2.0 - j),
            };
            DVec3::new(2.0 + i as f64, y, z)
        },
        |p| p.x,
        "x",
    )
}

#[test]
fn multi_block_interfaces_pair_or_report_diagonal_mismatch() {
    let a = synthetic::rectilinear(2, 2, 2);
    let ma = PeelingMesh::new(&a);
    for turns in 0..4 {
        let b = turned_block(turns);
        let mb = PeelingMesh::new(&b);
        let t = SeamTable::detect_blocks(
            &[
                SeamBlock {
                    grid: &a,
                    mesh: &ma,
                    first_cell: 0,
                },
                SeamBlock {
                    grid: &b,
                    mesh: &mb,
                    first_cell: 8,
                },
            ],
            SeamTolerance::default(),
        );
        let r = t.report();
        // The interface has 2×2 faces. A half turn maps each face's q0–q2
        // diagonal onto the other side's q0–q2 diagonal; a quarter turn onto
        // its q1–q3 diagonal, where no triangle pairing exists.
        let quarter = turns % 2 == 1;
        assert_eq!(
            r.matched_face_pairs,
            if quarter { 0 } else { 4 },
            "turns {turns}"
        );
        assert_eq!(
            r.mismatched_diagonal_pairs,
            if quarter { 4 } else { 0 },
            "turns {turns}"
        );
        // Every interface triangle of A (cells with i = 1, rel 6 and 7: +X)
        // leads to a cell of B whose −X face lies at x = 2.
        for cell in [1u32, 3, 5, 7] {
            for rel in [6, 7] {
                let tri = 12 * cell + rel;
                let other = t.partner_cell(tri).expect("interface triangle connected");
                assert!((8..16).contains(&other));
                let local = mb.lattice.cell_coords(other - 8);
                assert_eq!(local[0], 0, "partner cell must touch x = 2");
                match t.partner(tri) {
                    Some(p) => {
                        assert!(!quarter);
                        let pa = sorted_positions(&a, &ma, tri);
                        let pb = sorted_positions(&b, &mb, p - 8 * 12);
                        assert_eq!(max_distance(pa, pb), 0.0);
                    }
                    None => assert!(quarter, "half turn: triangle {tri} must have a partner"),
                }
            }
        }
    }
}

#[test]
fn overlapping_copies_are_not_seams() {
    // A block and an exact copy of it: every boundary face coincides with one
    // of the copy's, with both cells on the same side. Not a seam.
    let a = synthetic::warped(2, 3, 2, 0.1);
    let m = PeelingMesh::new(&a);
    let t = SeamTable::detect_blocks(
        &[
            SeamBlock {
                grid: &a,
                mesh: &m,
                first_cell: 0,
            },
            SeamBlock {
                grid: &a,
                mesh: &m,
                first_cell: 12,
            },
        ],
        SeamTolerance::default(),
    );
    let r = t.report();
    assert_eq!(r.same_side_pairs, 2 * (2 * 3 + 3 * 2 + 2 * 2));
    assert!(t.is_empty());
    // Three copies: every boundary face coincides with two others. Each of
    // the 3 · 32 faces is met first (or as the third) and is ambiguous.
    let blocks: Vec<SeamBlock> = (0..3)
        .map(|b| SeamBlock {
            grid: &a,
            mesh: &m,
            first_cell: 12 * b,
        })
        .collect();
    let t = SeamTable::detect_blocks(&blocks, SeamTolerance::default());
    assert!(t.is_empty());
    assert_eq!(t.report().ambiguous_faces, 3 * 2 * (2 * 3 + 3 * 2 + 2 * 2));
}

/// Independent truth: every pair of boundary faces whose four corners match
/// (each within `rel` × the longer longest edge), found by comparing all
/// pairs. Returns (pairs, degenerate faces skipped).
fn brute_force_coincident_faces(grid: &CurvilinearGrid, rel: f64) -> (Vec<(usize, usize)>, usize) {
    let c = grid.cell_dims();
    let mut faces: Vec<[DVec3; 4]> = Vec::new();
    let mut degenerate = 0;
    let p = |i: usize, j: usize, k: usize| grid.position(i, j, k);
    for axis in 0..3 {
        let (u, v) = ((axis + 1) % 3, (axis + 2) % 3);
        for side in [0, c[axis]] {
            for a in 0..c[u] {
                for b in 0..c[v] {
                    let corner = |du: usize, dv: usize| {
                        let mut ijk = [0; 3];
                        ijk[axis] = side;
                        ijk[u] = a + du;
                        ijk[v] = b + dv;
                        p(ijk[0], ijk[1], ijk[2])
                    };
                    let q = [corner(0, 0), corner(1, 0), corner(1, 1), corner(0, 1)];
                    let area = (q[2] - q[0]).cross(q[3] - q[1]).length() / 2.0;
                    let l = (0..4)
                        .map(|e| (q[(e + 1) % 4] - q[e]).length())
                        .fold(0.0, f64::max);
                    if area <= 1e-12 * l * l {
                        degenerate += 1;
                    } else {
                        faces.push(q);
                    }
                }
            }
        }
    }
    let longest: Vec<f64> = faces
        .iter()
        .map(|q| {
            (0..4)
                .map(|e| (q[(e + 1) % 4] - q[e]).length())
                .fold(0.0, f64::max)
        })
        .collect();
    let mut pairs = Vec::new();
    for x in 0..faces.len() {
        for y in x + 1..faces.len() {
            let tol = rel * longest[x].max(longest[y]);
            if (faces[x][0] - faces[y][0]).length() > 2.0 * longest[x].max(longest[y]) {
                continue; // far apart: cannot coincide (corner 0 within an edge's reach)
            }
            if faces[x]
                .iter()
                .all(|a| faces[y].iter().any(|b| (*a - *b).length() <= tol))
            {
                pairs.push((x, y));
            }
        }
    }
    (pairs, degenerate)
}

#[test]
fn lox_post_seam_is_plane_j75_on_j0() {
    let g = read_plot3d_xyz("postxyz.bin");
    assert_eq!(g.node_dims(), [38, 76, 38]);
    let m = PeelingMesh::with_seams(&g);
    let r = m.seams.report();
    println!("LOX Post seams: {r:?}");
    // Independent count of coincident boundary faces.
    let (pairs, degenerate) = brute_force_coincident_faces(&g, SeamTolerance::default().relative);
    println!(
        "brute force: {} coincident face pairs, {degenerate} degenerate faces",
        pairs.len()
    );
    assert_eq!(r.degenerate_faces, degenerate);
    assert_eq!(
        r.matched_face_pairs + r.mismatched_diagonal_pairs + r.same_side_pairs,
        pairs.len()
    );
    // The seam: 37 (i) × 37 (k) faces, with the same index directions on
    // both sides, so every diagonal agrees: 2 · 37 · 37 = 2738 triangle pairs.
    assert_eq!(r.matched_face_pairs, 37 * 37);
    assert_eq!(r.triangle_pairs(), 2738);
    assert_eq!(
        r.mismatched_diagonal_pairs + r.same_side_pairs + r.ambiguous_faces,
        0
    );
    // The file's j = 75 nodes are bit copies of j = 0: pairs match exactly.
    check_pairs_are_exact(&g, &m, 0.0);
    for (a, b) in m.seams.pairs() {
        let mut js = [
            m.lattice.cell_coords(a / 12)[1],
            m.lattice.cell_coords(b / 12)[1],
        ];
        js.sort();
        assert_eq!(js, [0, 74]);
    }
    // Both sides of the seam leave the hull: 2 · 13,838 − 2 · 2738 = 22,200.
    assert_eq!(r.boundary_faces, 2 * (37 * 75 + 75 * 37 + 37 * 37));
    assert_eq!(m.hull_triangles().len(), 2 * r.boundary_faces - 2 * 2738);
    // The iblank marks j = 0, 74 and 75 with −1 (PROVENANCE.md): planes 0
    // and 75 are the seam's two sides.
    let ib = g.iblank().expect("postxyz.bin has an iblank");
    assert!((0..38).all(|i| ib[g.node_index(i, 0, 0)] == -1 && ib[g.node_index(i, 75, 0)] == -1));
}

#[test]
fn blunt_fin_has_no_coincident_boundary_faces() {
    let g = read_plot3d_xyz("bluntfinxyz.bin");
    let m = PeelingMesh::with_seams(&g);
    let r = m.seams.report();
    println!("Blunt Fin seams: {r:?}");
    let (pairs, degenerate) = brute_force_coincident_faces(&g, SeamTolerance::default().relative);
    println!(
        "brute force: {} coincident face pairs, {degenerate} degenerate faces",
        pairs.len()
    );
    assert_eq!(r.degenerate_faces, degenerate);
    assert_eq!(
        r.matched_face_pairs + r.mismatched_diagonal_pairs + r.same_side_pairs,
        pairs.len()
    );
}
