//! Multi-block grids as one scene (issue 14, item 3; `grid::multiblock`).
//! The real datasets are split into 2–4 blocks at index planes, each shared
//! plane stored in both blocks as multi-block files store it; rendered as
//! one scene, the seam table connects the shared faces, so the frame must
//! be the single-block frame: the same iteration count and the same image
//! within the bound stated below. Blocks that do not touch render as
//! separate bodies. Needs EGL + Mesa and the data: fails loudly when either
//! is missing.

mod common;

use curvipeel::frame::{FrameConfig, FrameStats, Image};
use curvipeel::grid::datasets::{self, Dataset};
use curvipeel::grid::multiblock::{self, BlockData};
use curvipeel::grid::plot3d::write::{encode_q, encode_xyz, QBlockData, XyzBlockData};
use curvipeel::grid::plot3d::{self, Endian, Plot3dLayout, Plot3dOverrides, Precision};
use curvipeel::grid::CurvilinearGrid;
use curvipeel::peel::PeelingRenderer;
use curvipeel::preprocess::PeelingMesh;
use curvipeel::reference::{self, Reentry, ReferenceMode, ReferenceOptions};
use curvipeel::scene::presets::{preset, PresetKind, ScenePreset};
use curvipeel::scene::TransferFunction;
use glam::DVec3;

/// Smaller than Table 1's 256² to keep the suite fast; every ray of the
/// split planes still crosses them (the planes span the whole grid).
const SIZE: usize = 128;

fn load(dataset: Dataset) -> CurvilinearGrid {
    datasets::load(dataset, &common::data()).unwrap_or_else(|e| panic!("{e}"))
}

fn config_of(p: &ScenePreset) -> FrameConfig {
    let mut c = FrameConfig::new(SIZE, SIZE, p.camera);
    c.integration.sample_distance = p.sample_distance;
    c
}

fn render(
    grid: &CurvilinearGrid,
    config: &FrameConfig,
    tf: &TransferFunction,
) -> (Image, FrameStats) {
    let mesh = PeelingMesh::with_seams(grid);
    let mut r = PeelingRenderer::new(grid, mesh).unwrap_or_else(|e| panic!("{e}"));
    r.render(config, tf).unwrap_or_else(|e| panic!("{e}"))
}

fn split(grid: &CurvilinearGrid, axis: usize, cuts: &[usize]) -> CurvilinearGrid {
    let blocks = multiblock::split_at_planes(grid, axis, cuts).unwrap();
    multiblock::assemble(grid.name(), grid.kind(), blocks, grid.scalar_name()).unwrap()
}

/// Faces on the cut planes: each interior plane along `axis` is a full
/// (cells of the two other axes) sheet of quadrilaterals.
fn cut_faces(grid: &CurvilinearGrid, axis: usize, cuts: usize) -> usize {
    let c = grid.cell_dims();
    cuts * c[(axis + 1) % 3] * c[(axis + 2) % 3]
}

/// The split scene against the single-block one, with the dataset's preset.
fn split_renders_as_one(dataset: Dataset, axis: usize, cuts: &[usize]) {
    let whole = load(dataset);
    let p = preset(PresetKind::from_dataset_name(dataset.key()), &whole);
    let config = config_of(&p);
    let parts = split(&whole, axis, cuts);
    assert_eq!(parts.blocks().len(), cuts.len() + 1);
    assert_eq!(parts.bounds(), whole.bounds(), "same framing");
    let single_seams = PeelingMesh::with_seams(&whole).seams.report();
    let report = PeelingMesh::with_seams(&parts).seams.report();
    // Every face of every cut plane is connected, with the same diagonal on
    // both sides (the blocks keep the index directions of the whole), except
    // faces of zero area (Blunt Fin has cells collapsed to an edge), which
    // seam detection skips on both sides: no ray can cross them.
    let added = report.matched_face_pairs - single_seams.matched_face_pairs;
    let degenerate = report.degenerate_faces - single_seams.degenerate_faces;
    assert_eq!(
        (added + degenerate / 2, degenerate % 2),
        (cut_faces(&whole, axis, cuts.len()), 0),
        "{dataset} split along {axis} at {cuts:?}: {report:?}"
    );
    assert_eq!(
        report.mismatched_diagonal_pairs,
        single_seams.mismatched_diagonal_pairs
    );
    let (a, sa) = render(&whole, &config, &p.transfer);
    let (b, sb) = render(&parts, &config, &p.transfer);
    let e = curvipeel::metrics::compare(&a, &b).unwrap();
    eprintln!(
        "{dataset} along {axis} at {cuts:?}: iterations {} / {}, cells {} / {}, rays {} / {}, \
         image max {:.2e} rmse {:.2e}",
        sa.peel.iterations,
        sb.peel.iterations,
        sa.peel.rendered_cells,
        sb.peel.rendered_cells,
        sa.rays,
        sb.rays,
        e.rgba.max_abs,
        e.rgba.rmse
    );
    assert_eq!(
        sb.peel.iterations, sa.peel.iterations,
        "{dataset}: iterations"
    );
    assert_eq!(
        sb.peel.rendered_cells, sa.peel.rendered_cells,
        "{dataset}: rendered cells"
    );
    assert_eq!(
        (sb.rays, sb.rays_with_reentry),
        (sa.rays, sa.rays_with_reentry)
    );
    assert_eq!(sb.peel.stuck_rays, 0);
    // The same triangles at the same f32 positions, drawn in a different
    // ID order: the GL gives the same fragments, so the same image bit for
    // bit (max 0). A ray ended or re-entered at a cut plane would change
    // its pixel by far more than an 8-bit level.
    assert_eq!(e.rgba.max_abs, 0.0, "{dataset}: {:?}", e.rgba);
}

#[test]
fn blunt_fin_in_three_blocks_along_i_is_the_single_block_frame() {
    split_renders_as_one(Dataset::BluntFin, 0, &[13, 27]);
}

#[test]
fn blunt_fin_in_four_blocks_along_j_is_the_single_block_frame() {
    split_renders_as_one(Dataset::BluntFin, 1, &[8, 16, 24]);
}

#[test]
fn lox_post_in_two_blocks_along_k_keeps_its_periodic_seam() {
    split_renders_as_one(Dataset::Post, 2, &[19]);
}

/// Moves every node of block `b` by `offset`.
fn moved(mut blocks: Vec<BlockData>, b: usize, offset: DVec3) -> Vec<BlockData> {
    for p in &mut blocks[b].positions {
        *p += offset;
    }
    blocks
}

/// Blunt Fin cut in two at i = 20, block 1 moved by `offset`: two bodies
/// that do not touch. Returns (pixels lit by one body, by both, rays that
/// re-entered).
fn apart(offset: DVec3) -> (usize, usize, usize) {
    let whole = load(Dataset::BluntFin);
    let halves = multiblock::split_at_planes(&whole, 0, &[20]).unwrap();
    let halves = moved(halves, 1, offset);
    let scene = multiblock::assemble("apart", whole.kind(), halves.clone(), "density").unwrap();
    let report = PeelingMesh::with_seams(&scene).seams.report();
    assert_eq!(report.matched_face_pairs, 0, "{report:?}");
    // One camera for all three frames: the preset's, framing the pair.
    let p = preset(PresetKind::Generic, &scene);
    let config = config_of(&p);
    let one = |b: usize| {
        multiblock::assemble("one", whole.kind(), vec![halves[b].clone()], "density").unwrap()
    };
    let (both, stats) = render(&scene, &config, &p.transfer);
    let (first, _) = render(&one(0), &config, &p.transfer);
    let (second, _) = render(&one(1), &config, &p.transfer);
    // The exact CPU reference handles the same scene.
    let options = ReferenceOptions::new(ReferenceMode::Sampled).with_reentry(Reentry::GlSingle);
    let mesh = PeelingMesh::with_seams(&scene);
    let truth = reference::render_with(&scene, &mesh, &p.transfer, &config, &options).unwrap();
    let e = curvipeel::metrics::compare(&both, &truth.image).unwrap();
    // As tests/render_datasets.rs: within one 8-bit level of the reference.
    assert!(
        e.rgba.max_abs < 1.0 / 255.0,
        "against the reference: {:?}",
        e.rgba
    );
    // Where only one body covers a pixel, the pair's frame is that body's
    // frame; where both do, a ray leaves one body and re-enters the other.
    let lit = |img: &Image, i: usize| img.rgba[i][3] > 0.0;
    let (mut only, mut overlap, mut worst) = (0, 0, 0.0f32);
    for i in 0..both.rgba.len() {
        match (lit(&first, i), lit(&second, i)) {
            (true, false) | (false, true) => {
                let alone = if lit(&first, i) { &first } else { &second };
                // Not bit for bit: each frame's depth range and f32
                // re-centring follow its own grid's bounds, so segment ends
                // move by ~1e-6 of the depth range (tests/render_datasets.rs);
                // one 8-bit level (1/255) is the project's bound for that,
                // and a missing or extra body changes a pixel by far more.
                let d = (0..4)
                    .map(|c| (both.rgba[i][c] - alone.rgba[i][c]).abs())
                    .fold(0.0, f32::max);
                assert!(
                    d < 1.0 / 255.0,
                    "pixel {i}: {:?} vs {:?}",
                    both.rgba[i],
                    alone.rgba[i]
                );
                worst = worst.max(d);
                only += 1;
            }
            (true, true) => overlap += 1,
            (false, false) => assert_eq!(both.rgba[i][3], 0.0, "pixel {i} lit by neither"),
        }
    }
    eprintln!(
        "apart by {offset}: {only} pixels of one body (max difference {worst:.2e}), {overlap} of both, \
         {} rays with re-entry, against the reference max {:.2e}",
        stats.rays_with_reentry, e.rgba.max_abs
    );
    assert!(only > 0, "neither body is in view");
    (only, overlap, stats.rays_with_reentry)
}

#[test]
fn blocks_side_by_side_render_as_separate_bodies() {
    let whole = load(Dataset::BluntFin);
    // Block 1 moved along +y by 1.5 times the grid's height.
    let (only, _, _) = apart(DVec3::new(
        0.0,
        1.5 * (whole.bounds().max.y - whole.bounds().min.y),
        0.0,
    ));
    assert!(only > 0);
}

#[test]
fn a_block_behind_another_is_reentered() {
    let whole = load(Dataset::BluntFin);
    // Block 1 moved away from the eye along the view direction of the
    // generic preset by the grid's diagonal: seen through block 0.
    let cam = preset(PresetKind::Generic, &whole).camera;
    let view = (DVec3::from(cam.focal_point) - DVec3::from(cam.position)).normalize();
    let (_, overlap, reentered) = apart(view * whole.bounds().diagonal());
    assert!(overlap > 0, "the bodies do not overlap on screen");
    // A ray leaving block 0 enters block 1 again (§3.2's re-entry); the
    // image check against the reference covers those pixels.
    assert!(reentered > 0, "no ray re-entered");
}

#[test]
fn render_reads_a_multi_block_plot3d_file_as_one_scene() {
    let whole = load(Dataset::BluntFin);
    let blocks = multiblock::split_at_planes(&whole, 2, &[10]).unwrap();
    let layout = Plot3dLayout {
        endian: Endian::Big,
        precision: Precision::F32,
        record_markers: false,
        multi_block: true,
        iblank: false,
    };
    // The Q file: density is Q1, and the other four arrays only need to be
    // finite for function 100.
    let q: Vec<[Vec<f64>; 5]> = blocks
        .iter()
        .map(|b| {
            let rho: Vec<f64> = b.scalars.iter().map(|&s| s as f64).collect();
            let one = vec![1.0; rho.len()];
            [rho, one.clone(), one.clone(), one.clone(), one]
        })
        .collect();
    let xyz_blocks: Vec<_> = blocks
        .iter()
        .map(|b| XyzBlockData {
            dims: b.node_dims,
            positions: &b.positions,
            iblank: None,
        })
        .collect();
    let q_blocks: Vec<_> = blocks
        .iter()
        .zip(&q)
        .map(|(b, q)| QBlockData {
            dims: b.node_dims,
            header: [2.95, 0.0, 2.1e6, 1.3911],
            q: [&q[0], &q[1], &q[2], &q[3], &q[4]],
        })
        .collect();
    let dir = common::scratch_dir("multiblock_file");
    let (xyz, qf) = (dir.join("fin.xyz"), dir.join("fin.q"));
    std::fs::write(&xyz, encode_xyz(layout, &xyz_blocks)).unwrap();
    std::fs::write(&qf, encode_q(layout, &q_blocks)).unwrap();
    let read = plot3d::read_grid(&xyz, Some(&qf), None, &Plot3dOverrides::default()).unwrap();
    assert!(read.name().ends_with("(2 blocks)"), "{}", read.name());
    assert_eq!(read.blocks().len(), 2);
    assert_eq!(read.block_cell_count(), whole.cell_count());
    // The CLI renders it; the stats are the single-block frame's (same
    // generic view: the bounds are the same).
    let bin = env!("CARGO_BIN_EXE_curvipeel");
    let run = |args: &[&str]| {
        let out = std::process::Command::new(bin).args(args).output().unwrap();
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        let stats = dir.join("s.json");
        serde_json::from_str::<serde_json::Value>(&std::fs::read_to_string(stats).unwrap()).unwrap()
    };
    let stats = dir.join("s.json");
    let s = stats.to_str().unwrap();
    let multi = run(&[
        "render",
        "--xyz",
        xyz.to_str().unwrap(),
        "--q",
        qf.to_str().unwrap(),
        "--size",
        "64",
        "--out",
        dir.join("m.png").to_str().unwrap(),
        "--stats",
        s,
    ]);
    let fin = common::data_file(Dataset::BluntFin, "bluntfinxyz.bin");
    let finq = common::data_file(Dataset::BluntFin, "bluntfinq.bin");
    let single = run(&[
        "render",
        "--xyz",
        fin.to_str().unwrap(),
        "--q",
        finq.to_str().unwrap(),
        "--size",
        "64",
        "--out",
        dir.join("s.png").to_str().unwrap(),
        "--stats",
        s,
    ]);
    for key in ["iterations", "rendered_cells", "rays"] {
        assert_eq!(multi[key], single[key], "{key}");
    }
    // An eye inside the bounds is refused for a multi-block grid (the
    // entry pass for it would draw the void cells too), naming the flags.
    let c = whole.bounds().center();
    let camera = dir.join("inside.json");
    std::fs::write(
        &camera,
        format!(
            "{{\"position\": [{}, {}, {}], \"focal_point\": [0, 0, 0], \"view_up\": [0, 0, 1]}}",
            c.x, c.y, c.z
        ),
    )
    .unwrap();
    let out = std::process::Command::new(bin)
        .args([
            "render",
            "--xyz",
            xyz.to_str().unwrap(),
            "--size",
            "16",
            "--camera",
        ])
        .arg(&camera)
        .args(["--out", dir.join("x.png").to_str().unwrap()])
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(!out.status.success());
    assert!(
        err.contains("--camera") && err.contains("an eye outside the bounding box"),
        "{err}"
    );
    let e = curvipeel::metrics::compare_files(&dir.join("m.png"), &dir.join("s.png"), &[])
        .unwrap()
        .0;
    assert_eq!(e.rgba.max_abs, 0.0, "{:?}", e.rgba);
}

#[test]
fn a_q_file_with_other_blocks_is_refused_naming_it() {
    let whole = load(Dataset::BluntFin);
    let blocks = multiblock::split_at_planes(&whole, 2, &[10]).unwrap();
    let layout = Plot3dLayout {
        endian: Endian::Big,
        precision: Precision::F32,
        record_markers: false,
        multi_block: true,
        iblank: false,
    };
    let xyz_blocks: Vec<_> = blocks
        .iter()
        .map(|b| XyzBlockData {
            dims: b.node_dims,
            positions: &b.positions,
            iblank: None,
        })
        .collect();
    let zero = vec![1.0; blocks[0].scalars.len()];
    let one_q = [QBlockData {
        dims: blocks[0].node_dims,
        header: [0.0; 4],
        q: [&zero, &zero, &zero, &zero, &zero],
    }];
    let dir = common::scratch_dir("multiblock_bad_q");
    let (xyz, qf) = (dir.join("fin.xyz"), dir.join("one.q"));
    std::fs::write(&xyz, encode_xyz(layout, &xyz_blocks)).unwrap();
    std::fs::write(&qf, encode_q(layout, &one_q)).unwrap();
    let e = plot3d::read_grid(&xyz, Some(&qf), None, &Plot3dOverrides::default())
        .unwrap_err()
        .to_string();
    for part in ["one.q", "expected 2 blocks", "found 1 blocks"] {
        assert!(e.contains(part), "{part:?} missing from: {e}");
    }
}
