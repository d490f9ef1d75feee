//! Multi-block grids as CFD codes write them: blocks whose shared nodes
//! agree only to a few float32 ulps, joined by `preprocess::seams` and
//! welded at load. Truth is the union-transmittance identity
//! (`joins_support`): for blocks that touch and do not overlap, with a
//! constant white emission, 1 − I(union) = Π (1 − I(block)) per pixel,
//! checked on the GL frames and on the exact reference's alike, beside the
//! GL frame against the reference. Each scene is small (a few thousand
//! cells at 72²). Needs EGL + Mesa: fails loudly when missing.

mod common;
mod joins_support;

use curvipeel::grid::iblank;
use curvipeel::grid::CurvilinearGrid;
use curvipeel::preprocess::seams::{SeamReport, SeamTable, SeamTolerance};
use curvipeel::preprocess::{joins::JoinReport, overlap, PeelingMesh};
use glam::DVec3;
use joins_support::{check_case, look, scene, unwelded, warp, Block};

/// The matcher's face counts on the welded union.
fn report(grid: &CurvilinearGrid) -> SeamReport {
    PeelingMesh::with_seams(grid).seams.report()
}

/// Block A of the partial-face cases: 8×8×4 cells over [0, 2]×[0, 2]×[0, 1].
fn slab() -> Block {
    Block::from_fn([9, 9, 5], |i, j, k| {
        warp(DVec3::new(
            0.25 * i as f64,
            0.25 * j as f64,
            0.25 * k as f64,
        ))
    })
}

/// Block B on the middle of A's face x = 2 (y ∈ [0.5, 1.5], the whole z
/// range: 4×4 of A's 8×4 faces), 4×4×4 cells, its index directions as the
/// variant says; its copies of the shared nodes 1–5 ulps off.
fn on_part_of_the_face(variant: &str) -> (Block, Block) {
    let a = slab();
    type Place = Box<dyn Fn(f64, f64, f64) -> DVec3>;
    let (f, interface): (Place, usize) = match variant {
        "plain" => (
            Box::new(|i, j, k| DVec3::new(2.0 + 0.25 * i, 0.5 + 0.25 * j, 0.25 * k)),
            0,
        ),
        // i and j reversed (still right-handed): B's face i = 4 on A's
        // face, its j running against A's.
        "mirrored" => (
            Box::new(|i, j, k| DVec3::new(3.0 - 0.25 * i, 1.5 - 0.25 * j, 0.25 * k)),
            4,
        ),
        // (j, k) turned a quarter about x.
        "rotated" => (
            Box::new(|i, j, k| DVec3::new(2.0 + 0.25 * i, 0.5 + 0.25 * k, 1.0 - 0.25 * j)),
            0,
        ),
        other => unreachable!("{other}"),
    };
    let mut b = Block::from_fn([5, 5, 5], |i, j, k| warp(f(i as f64, j as f64, k as f64)));
    let moved = b.perturb(7, 5, |i, _, _| i == interface);
    assert_eq!(moved, 25);
    (a, b)
}

fn partial_face(variant: &str) {
    let (a, b) = on_part_of_the_face(variant);
    let union = scene(&format!("partial {variant}"), &[a.clone(), b.clone()]);
    let r = report(&union);
    // 4 × 4 faces shared. Plain keeps the index directions: triangles pair.
    // Mirrored (j against A's) and rotated (a quarter turn) split the
    // shared quads along the other diagonal: joined per face only.
    let per_face = if variant == "plain" { 0 } else { 16 };
    assert_eq!(
        (
            r.joined_pairs(),
            r.mismatched_diagonal_pairs,
            r.near_miss_pairs
        ),
        (16, per_face, 0),
        "{variant}: {r:?}"
    );
    assert!(
        union.welded().nodes > 0,
        "the copies were apart before the weld"
    );
    let camera = look(&union.bounds(), DVec3::new(1.0, 0.6, 0.8), DVec3::Z);
    check_case(
        &format!("partial_{variant}"),
        &union,
        &[scene("A", &[a]), scene("B", &[b])],
        camera,
    );
}

#[test]
fn a_block_on_part_of_another_face() {
    partial_face("plain");
}

#[test]
fn a_block_on_part_of_another_face_mirrored() {
    partial_face("mirrored");
}

#[test]
fn a_block_on_part_of_another_face_rotated() {
    partial_face("rotated");
}

/// The oracle has teeth: the same plain pair with the old matcher's
/// tolerance (1e-6 of the edge, below one float32 ulp of these
/// coordinates) and no weld joins nothing, and the reference misses light
/// where the blocks meet.
#[test]
fn the_identity_catches_faces_left_apart() {
    let (a, b) = on_part_of_the_face("plain");
    let union = unwelded("apart", &[a.clone(), b.clone()]);
    let mut mesh = PeelingMesh::new(&union);
    let tight = SeamTolerance {
        ulps: 0.0,
        relative: 1e-6,
        ..SeamTolerance::default()
    };
    mesh.seams = SeamTable::detect_with(&union, &mesh, tight);
    assert_eq!(mesh.seams.report().joined_pairs(), 0);
    let tf = joins_support::white(0.35);
    let config = joins_support::config(look(&union.bounds(), DVec3::new(1.0, 0.6, 0.8), DVec3::Z));
    let options =
        curvipeel::reference::ReferenceOptions::new(curvipeel::reference::ReferenceMode::Sampled)
            .with_reentry(curvipeel::reference::Reentry::All);
    let render = |g: &CurvilinearGrid, m: &PeelingMesh| {
        curvipeel::reference::render_with(g, m, &tf, &config, &options)
            .unwrap()
            .image
    };
    let whole = render(&union, &mesh);
    let (ga, gb) = (scene("A", &[a]), scene("B", &[b]));
    let parts = [
        render(&ga, &PeelingMesh::with_seams(&ga)),
        render(&gb, &PeelingMesh::with_seams(&gb)),
    ];
    let id = joins_support::identity(&whole, &[&parts[0], &parts[1]]);
    eprintln!("left apart: {id:?}, {:.2} % off", 100.0 * id.share_off());
    assert!(id.share_off() > 0.002, "{id:?}");
}

/// NACA 0012 half thickness (closed trailing edge).
fn naca0012(x: f64) -> f64 {
    0.6 * (0.2969 * x.sqrt() - 0.1260 * x - 0.3516 * x * x + 0.2843 * x.powi(3)
        - 0.1036 * x.powi(4))
}

/// A C-grid around a NACA 0012 section, extruded in z: i runs from the
/// wake's downstream end below the cut, round the airfoil, to the same end
/// above it (2·(6 + 10) cells); j outward (8), k along the span (3). Plane
/// j = 0 of the wake (i ≤ 6 and i ≥ 26) is the cut: the face folds onto
/// itself with i mirrored. The upper copies of the cut's nodes are 1–5
/// ulps off.
fn c_grid() -> (Block, usize) {
    let (nw, na, nj, nk) = (6usize, 10usize, 8usize, 3usize);
    let n = 2 * (nw + na);
    let (x_out, radius) = (3.0, 2.0);
    let wake_x = |m: usize| 1.0 + (x_out - 1.0) * ((nw - m) as f64 / nw as f64).powf(1.3);
    let inner = |i: usize| -> (f64, f64) {
        let pi = std::f64::consts::PI;
        if i <= nw {
            (wake_x(i), 0.0)
        } else if i >= n - nw {
            (wake_x(n - i), 0.0)
        } else if i <= nw + na {
            let x = 0.5 * (1.0 + (pi * (i - nw) as f64 / na as f64).cos());
            (x, -naca0012(x))
        } else {
            let x = 0.5 * (1.0 - (pi * (i - nw - na) as f64 / na as f64).cos());
            (x, naca0012(x))
        }
    };
    let outer = |i: usize| -> (f64, f64) {
        if i <= nw {
            (wake_x(i), -radius)
        } else if i >= n - nw {
            (wake_x(n - i), radius)
        } else {
            let t = std::f64::consts::PI * (i - nw) as f64 / (2 * na) as f64;
            (1.0 - radius * t.sin(), -radius * t.cos())
        }
    };
    let mut b = Block::from_fn([n + 1, nj + 1, nk + 1], |i, j, k| {
        let (a, o) = (inner(i), outer(i));
        let s = (j as f64 / nj as f64).powf(1.6);
        DVec3::new(
            a.0 + s * (o.0 - a.0),
            a.1 + s * (o.1 - a.1),
            0.25 * k as f64,
        )
    });
    // The cut's two copies are bit-equal as computed; the upper one moves.
    let moved = b.perturb(11, 5, |i, j, _| j == 0 && i >= n - nw);
    assert_eq!(moved, (nw + 1) * (nk + 1));
    (b, nw * nk)
}

/// The wake cut joins the face j = 0 to itself with i mirrored, so the two
/// sides are split along different diagonals: joined per face only. The
/// exact reference used to end its rays there (a dark wedge behind the
/// cut); the halves i ≤ N/2 and i ≥ N/2 are the identity's blocks.
#[test]
fn a_c_grid_round_an_airfoil_across_its_wake_cut() {
    let (grid, cut_faces) = c_grid();
    let union = scene("C-grid", std::slice::from_ref(&grid));
    let r = report(&union);
    assert_eq!(
        (
            r.matched_face_pairs,
            r.mismatched_diagonal_pairs,
            r.near_miss_pairs
        ),
        (0, cut_faces, 0),
        "{r:?}"
    );
    let half = grid.dims[0] / 2;
    let lower = grid.slice(0, 0, half);
    let upper = grid.slice(0, half, grid.dims[0] - 1);
    let camera = look(&union.bounds(), DVec3::new(0.35, 0.5, 1.0), DVec3::Y);
    check_case(
        "c_grid",
        &union,
        &[scene("lower", &[lower]), scene("upper", &[upper])],
        camera,
    );
}

/// A triangle split into three quadrilaterals at its centroid, extruded:
/// three blocks meeting along the edge through the centroid, each pair
/// sharing a face (block q's face i = 5 on block q+1's face j = 5). Blocks
/// 1 and 2 hold their shared nodes 1–5 ulps off, so the three copies of
/// the common edge all differ.
#[test]
fn three_blocks_meeting_along_an_edge() {
    let p = [
        DVec3::new(0.0, 0.0, 0.0),
        DVec3::new(2.0, 0.0, 0.0),
        DVec3::new(1.0, 1.7, 0.0),
    ];
    let c = (p[0] + p[1] + p[2]) / 3.0;
    let mid = |a: usize, b: usize| 0.5 * (p[a] + p[b]);
    let (n, nk) = (5usize, 3usize);
    let blocks: Vec<Block> = (0..3)
        .map(|q| {
            let (a, b, d) = (p[q], mid(q, (q + 1) % 3), mid(q, (q + 2) % 3));
            let mut block = Block::from_fn([n + 1, n + 1, nk + 1], |i, j, k| {
                let (u, v) = (i as f64 / n as f64, j as f64 / n as f64);
                let xy =
                    (1.0 - u) * (1.0 - v) * a + u * (1.0 - v) * b + u * v * c + (1.0 - u) * v * d;
                warp(xy + DVec3::new(0.0, 0.0, 0.3 * k as f64))
            });
            if q > 0 {
                block.perturb(q as u64, 5, |i, j, _| i == n || j == n);
            }
            block
        })
        .collect();
    let union = scene("three", &blocks);
    let r = report(&union);
    assert_eq!(
        (r.joined_pairs(), r.near_miss_pairs),
        (3 * n * nk, 0),
        "{r:?}"
    );
    let camera = look(&union.bounds(), DVec3::new(0.5, -0.8, 1.0), DVec3::Z);
    let parts: Vec<CurvilinearGrid> = blocks
        .iter()
        .enumerate()
        .map(|(q, b)| scene(&format!("block {q}"), std::slice::from_ref(b)))
        .collect();
    check_case("three_along_an_edge", &union, &parts, camera);
}

/// An O-grid ring (r ∈ [1, 2], 24 cells round, 3 high) closed by its
/// periodic seam j = 24 on j = 0, whose copies are 1–5 ulps off; the
/// halves are the identity's blocks.
#[test]
fn an_o_grid_closed_by_its_seam() {
    let (nr, nt, nk) = (4usize, 24usize, 3usize);
    let mut ring = Block::from_fn([nr + 1, nt + 1, nk + 1], |i, j, k| {
        let r = 1.0 + i as f64 / nr as f64;
        let t = 2.0 * std::f64::consts::PI * j as f64 / nt as f64;
        warp(DVec3::new(r * t.cos(), r * t.sin(), 0.3 * k as f64))
    });
    ring.perturb(5, 5, |_, j, _| j == nt);
    let union = scene("O-grid", &[ring.clone()]);
    let r = report(&union);
    assert_eq!(
        (
            r.matched_face_pairs,
            r.mismatched_diagonal_pairs,
            r.near_miss_pairs
        ),
        (nr * nk, 0, 0),
        "{r:?}"
    );
    let camera = look(&union.bounds(), DVec3::new(0.4, 0.3, 1.0), DVec3::Y);
    check_case(
        "o_grid",
        &union,
        &[
            scene("half 0", &[ring.slice(1, 0, nt / 2)]),
            scene("half 1", &[ring.slice(1, nt / 2, nt)]),
        ],
        camera,
    );
}

/// A right-handed block beside a left-handed one (its i runs against x):
/// face i = 4 of each on the other's, the left-handed block's copies 1–5
/// ulps off.
#[test]
fn a_left_handed_block_beside_a_right_handed_one() {
    let cube = |x0: f64, dx: f64| {
        Block::from_fn([5, 5, 5], move |i, j, k| {
            warp(DVec3::new(
                x0 + dx * i as f64,
                0.25 * j as f64,
                0.25 * k as f64,
            ))
        })
    };
    let right = cube(0.0, 0.25);
    let mut left = cube(2.0, -0.25);
    left.perturb(3, 5, |i, _, _| i == 4);
    let union = scene("left and right", &[right.clone(), left.clone()]);
    let mesh = PeelingMesh::with_seams(&union);
    let left_handed = (0..mesh.cell_count() as u32)
        .filter(|&c| !mesh.is_void_cell(c) && mesh.cell_orientation[c as usize] < 0)
        .count();
    assert_eq!(left_handed, 64);
    let r = mesh.seams.report();
    assert_eq!((r.matched_face_pairs, r.near_miss_pairs), (16, 0), "{r:?}");
    let camera = look(&union.bounds(), DVec3::new(1.0, 0.5, 0.8), DVec3::Z);
    check_case(
        "left_beside_right",
        &union,
        &[scene("right", &[right]), scene("left", &[left])],
        camera,
    );
}

/// Overset: block B (4×2×2 cells) inside block A (12×4×4 over [0, 3]×[0, 1]²),
/// on A's grid lines. A's iblank cuts the hole B fills (OVERFLOW: 0), marks
/// its fringe round the hole (−2: interpolated from block 2) and one orphan
/// (101); B's own boundary is fringe (−1). Returns (A, B).
fn overset_pair(with_iblank: bool) -> (Block, Block) {
    let mut a = Block::from_fn([13, 5, 5], |i, j, k| {
        warp(DVec3::new(
            0.25 * i as f64,
            0.25 * j as f64,
            0.25 * k as f64,
        ))
    });
    let mut b = Block::from_fn([5, 3, 3], |i, j, k| {
        warp(DVec3::new(
            1.0 + 0.25 * i as f64,
            0.25 + 0.25 * j as f64,
            0.25 + 0.25 * k as f64,
        ))
    });
    b.perturb(13, 5, |_, _, _| true);
    if with_iblank {
        let mut ib = vec![1; a.positions.len()];
        for k in 0..5 {
            for j in 0..5 {
                for i in 0..13 {
                    let inside = (5..=7).contains(&i) && j == 2 && k == 2;
                    let round =
                        (4..=8).contains(&i) && (1..=3).contains(&j) && (1..=3).contains(&k);
                    ib[a.index(i, j, k)] = if inside {
                        0
                    } else if round {
                        -2
                    } else {
                        1
                    };
                }
            }
        }
        ib[a.index(0, 0, 0)] = iblank::ORPHAN;
        a.iblank = Some(ib);
        let mut ib = vec![1; b.positions.len()];
        for k in 0..3 {
            for j in 0..3 {
                for i in 0..5 {
                    if i == 0 || i == 4 || j != 1 || k != 1 {
                        ib[b.index(i, j, k)] = -1;
                    }
                }
            }
        }
        b.iblank = Some(ib);
    }
    (a, b)
}

/// Where the iblank removes the overlap, the rest of A and B touch: the
/// hole's 40 faces are joined to B's boundary and the identity holds with
/// A (blanked) and B as the blocks.
#[test]
fn overset_blocks_whose_iblank_removes_the_overlap() {
    let (a, b) = overset_pair(true);
    let union = scene("overset, blanked", &[a.clone(), b.clone()]);
    let mesh = PeelingMesh::with_seams(&union);
    let r = mesh.seams.report();
    assert_eq!((r.matched_face_pairs, r.near_miss_pairs), (40, 0), "{r:?}");
    let joins = JoinReport::new(&union, &mesh, overlap::detect(&union, &mesh));
    assert_eq!(joins.overlap.cells, 0, "{joins:?}");
    assert_eq!(joins.blanked_cells, 16);
    let counts = joins.iblank.unwrap();
    assert_eq!((counts.holes, counts.orphans), (3, 1), "{counts:?}");
    let camera = look(&union.bounds(), DVec3::new(0.6, 0.7, 1.0), DVec3::Z);
    check_case(
        "overset_blanked",
        &union,
        &[scene("A blanked", &[a]), scene("B", &[b])],
        camera,
    );
}

/// Without the iblank nothing removes the overlap: it is reported, cell by
/// cell (B's 16 cells in A, and A's 16 cells round them in B), with a
/// warning, and nothing is joined.
#[test]
fn overset_blocks_without_iblank_are_reported() {
    let (a, b) = overset_pair(false);
    let union = scene("overset", &[a, b]);
    let mesh = PeelingMesh::with_seams(&union);
    let joins = JoinReport::new(&union, &mesh, overlap::detect(&union, &mesh));
    assert_eq!(joins.faces.joined_pairs(), 0);
    assert_eq!(joins.overlap.cells, 32, "{joins:?}");
    assert_eq!(joins.overlap.between.len(), 1);
    assert_eq!(joins.overlap.between[0].blocks, [0, 1]);
    let warnings = joins.warnings();
    assert!(
        warnings
            .iter()
            .any(|w| w.contains("overlap") && w.contains("32 cells")),
        "{warnings:?}"
    );
    assert!(
        joins.describe().contains("blocks 0–1: 32"),
        "{}",
        joins.describe()
    );
}

/// Writes `blocks` as a multi-block PLOT3D XYZ file (big-endian float32,
/// no record markers, iblank when every block has one), as CFD codes do.
fn write_plot3d(name: &str, blocks: &[Block]) -> std::path::PathBuf {
    use curvipeel::grid::plot3d::write::{encode_xyz, XyzBlockData};
    use curvipeel::grid::plot3d::{Endian, Plot3dLayout, Precision};
    let iblank = blocks.iter().all(|b| b.iblank.is_some());
    let layout = Plot3dLayout {
        endian: Endian::Big,
        precision: Precision::F32,
        record_markers: false,
        multi_block: true,
        iblank,
    };
    let data: Vec<XyzBlockData> = blocks
        .iter()
        .map(|b| XyzBlockData {
            dims: b.dims,
            positions: &b.positions,
            iblank: b.iblank.as_deref().filter(|_| iblank),
        })
        .collect();
    let path = common::scratch_dir("multiblock_joins").join(name);
    std::fs::write(&path, encode_xyz(layout, &data)).unwrap();
    path
}

/// `curvipeel render` on the file: (stdout, stderr, the `joins` of --stats).
fn render_cli(xyz: &std::path::Path) -> (String, String, serde_json::Value) {
    let dir = xyz.parent().unwrap();
    let stem = xyz.file_stem().unwrap().to_string_lossy().to_string();
    let stats = dir.join(format!("{stem}.json"));
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_curvipeel"))
        .args(["render", "--size", "24", "--xyz"])
        .arg(xyz)
        .arg("--out")
        .arg(dir.join(format!("{stem}.png")))
        .arg("--stats")
        .arg(&stats)
        .output()
        .unwrap();
    let (stdout, stderr) = (
        String::from_utf8_lossy(&out.stdout).to_string(),
        String::from_utf8_lossy(&out.stderr).to_string(),
    );
    assert!(out.status.success(), "{stderr}");
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&stats).unwrap()).unwrap();
    (stdout, stderr, json["joins"].clone())
}

/// What `render` says, read from a file as a user has it: joins (and the
/// weld) in the summary and under `joins` in --stats, silently; a gap
/// between blocks and an overlap with warnings on stderr naming the blocks;
/// the iblank's holes, fringes and orphans counted.
#[test]
fn render_reports_joins_near_misses_and_overlap() {
    // Joined: B's copies a few ulps off A's, welded at load.
    let (a, b) = on_part_of_the_face("plain");
    let (out, err, joins) = render_cli(&write_plot3d("joined.xyz", &[a.clone(), b.clone()]));
    assert_eq!(joins["faces"]["matched_face_pairs"], 16, "{joins}");
    assert_eq!(joins["coordinate_precision"], "float32");
    assert!(joins["welded_nodes"].as_u64().unwrap() > 0, "{joins}");
    assert!(
        out.contains("joins            2 block(s), float32 coordinates: 16 face pairs joined"),
        "{out}"
    );
    assert!(!err.contains("warning"), "{err}");
    // A gap of 0.01 (4 % of the 0.25 edge): 16 near misses between blocks
    // 0 and 1, none joined, and a warning.
    let mut apart = b.clone();
    for p in &mut apart.positions {
        p.x += 0.01;
    }
    let (out, err, joins) = render_cli(&write_plot3d("gap.xyz", &[a, apart]));
    assert_eq!(joins["faces"]["joined_pairs"], serde_json::Value::Null);
    assert_eq!(joins["faces"]["matched_face_pairs"], 0, "{joins}");
    assert_eq!(
        joins["near_misses"][0]["blocks"],
        serde_json::json!([0, 1]),
        "{joins}"
    );
    assert_eq!(joins["near_misses"][0]["face_pairs"], 16, "{joins}");
    let d = joins["near_misses"][0]["max_distance"].as_f64().unwrap();
    assert!((0.009..0.012).contains(&d), "{joins}");
    assert!(err.contains("warning: near misses: 16 face pairs"), "{err}");
    assert!(out.contains("blocks 0–1: 16"), "{out}");
    // Overset without iblank: the overlap, with a warning.
    let (a, b) = overset_pair(false);
    let (_, err, joins) = render_cli(&write_plot3d("overset.xyz", &[a, b]));
    assert_eq!(joins["overlap"]["cells"], 32, "{joins}");
    assert!(err.contains("warning: overlap: 32 cells"), "{err}");
    // With the iblank: holes cut, joined to B, no overlap left.
    let (a, b) = overset_pair(true);
    let (out, err, joins) = render_cli(&write_plot3d("overset_blanked.xyz", &[a, b]));
    assert_eq!(joins["overlap"]["cells"], 0, "{joins}");
    assert_eq!(joins["faces"]["matched_face_pairs"], 40, "{joins}");
    assert_eq!(joins["iblank"]["holes"], 3, "{joins}");
    assert_eq!(joins["iblank"]["orphans"], 1, "{joins}");
    assert_eq!(joins["blanked_cells"], 16, "{joins}");
    assert!(
        out.contains("iblank: 3 hole nodes (16 cells left out)"),
        "{out}"
    );
    assert!(!err.contains("warning"), "{err}");
}
