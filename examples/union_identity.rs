//! The union-transmittance identity on a multi-block file of yours (prints
//! numbers; asserts nothing): with a constant white emission, blocks that
//! touch and do not overlap obey 1 − I(union) = Π (1 − I(block)) per pixel,
//! whatever either renderer does. For each of four views it prints, for
//! the GL loop (every-reentry repair) and the exact reference (every
//! entry), the footprint (pixels where the product exceeds 2/255), the
//! share of it off by more than 4/255 and the worst difference, and the GL
//! frame of the union against the reference's; then the joins report.
//!
//! ```text
//! cargo run --release --example union_identity -- [OPTIONS] --xyz F.xyz [F.q]
//! cargo run --release --example union_identity -- [OPTIONS] --vts A.vts B.vts ...
//! ```
//!
//! Options: `--size N` (image side, 128); `--perturb U`: round every node
//! to float32 and move those of blocks 1, 2, … by up to U float32 ulps, as
//! blocks written separately have them; `--old-tolerance`: join the union
//! as the matcher did before (1e-6 of the edge, no weld) to see what that
//! costs. `UNION_IDENTITY_DEBUG=1` prints each frame's GL counters and the
//! pixels where it is off the reference.
use curvipeel::frame::{FrameConfig, Image};
use curvipeel::grid::multiblock::{self, BlockData};
use curvipeel::grid::plot3d::{self, Plot3dOverrides};
use curvipeel::grid::{vts, CurvilinearGrid, GridKind};
use curvipeel::integrate::IntegrationMethod;
use curvipeel::peel::{PeelingRenderer, RepairKind, RepairSet};
use curvipeel::preprocess::{joins::JoinReport, overlap, seams, PeelingMesh};
use curvipeel::reference::{self, Reentry, ReferenceMode, ReferenceOptions};
use curvipeel::scene::{CameraSpec, TransferFunction};
use std::path::PathBuf;

fn blocks_of(grid: &CurvilinearGrid) -> Vec<BlockData> {
    if grid.blocks().is_empty() {
        return vec![BlockData {
            node_dims: grid.node_dims(),
            positions: grid.positions().to_vec(),
            scalars: grid.scalars().to_vec(),
            iblank: grid.iblank().map(<[i32]>::to_vec),
        }];
    }
    grid.blocks()
        .iter()
        .map(|b| multiblock::block_data(grid, b))
        .collect()
}

fn frames(
    grid: &CurvilinearGrid,
    config: &FrameConfig,
    tf: &TransferFunction,
    old_tolerance: bool,
) -> curvipeel::Result<(Image, Image)> {
    let mut mesh = PeelingMesh::with_seams(grid);
    if old_tolerance {
        let old = seams::SeamTolerance {
            ulps: 0.0,
            relative: 1e-6,
            ..Default::default()
        };
        mesh.seams = seams::SeamTable::detect_with(grid, &mesh, old);
    }
    let options = ReferenceOptions::new(ReferenceMode::Sampled).with_reentry(Reentry::All);
    let truth = reference::render_with(grid, &mesh, tf, config, &options)?;
    let mut r = PeelingRenderer::new(grid, mesh)?;
    r.set_repairs(RepairSet::DEFAULT.with(RepairKind::EveryReentry, true));
    let (gl, stats) = r.render(config, tf)?;
    if std::env::var_os("UNION_IDENTITY_DEBUG").is_some() {
        let e = curvipeel::metrics::compare(&gl, &truth.image)?;
        eprintln!(
            "  {}: max {:.2e}; stuck {} cycled {} off-grid {} cpu-steps {} ties {} reentries {}; reference lost {} nonconvex {}",
            grid.name(), e.rgba.max_abs, stats.peel.stuck_rays, stats.peel.cycled_rays, stats.peel.off_grid_rays,
            stats.peel.cpu_steps, stats.peel.edge_tie_rays, stats.peel.reentries, truth.summary.lost_rays, truth.summary.nonconvex_exits
        );
        for (i, (a, b)) in gl.rgba.iter().zip(&truth.image.rgba).enumerate() {
            if (a[0] - b[0]).abs() > 4.0 / 255.0 {
                eprintln!(
                    "    pixel {} ({}, {}): GL {:?} reference {:?}",
                    i,
                    i % config.width,
                    i / config.width,
                    a,
                    b
                );
            }
        }
    }
    Ok((gl, truth.image))
}

/// (footprint, off, worst) of the identity on the red channel.
fn identity(union: &Image, parts: &[Image]) -> (usize, usize, f32) {
    let (mut footprint, mut off, mut worst) = (0, 0, 0.0f32);
    for (px, u) in union.rgba.iter().enumerate() {
        let product = 1.0 - parts.iter().map(|p| 1.0 - p.rgba[px][0]).product::<f32>();
        let d = (u[0] - product).abs();
        worst = worst.max(d);
        if product > 2.0 / 255.0 {
            footprint += 1;
            off += usize::from(d > 4.0 / 255.0);
        }
    }
    (footprint, off, worst)
}

fn main() -> curvipeel::Result<()> {
    let mut args: Vec<String> = std::env::args().skip(1).collect();
    let mut size = 128;
    if let Some(at) = args.iter().position(|a| a == "--size") {
        size = args[at + 1].parse().expect("--size N");
        args.drain(at..at + 2);
    }
    let mut perturb = 0u32;
    if let Some(at) = args.iter().position(|a| a == "--perturb") {
        perturb = args[at + 1].parse().expect("--perturb ULPS");
        args.drain(at..at + 2);
    }
    let old_tolerance = args.iter().any(|a| a == "--old-tolerance");
    args.retain(|a| a != "--old-tolerance");
    let files: Vec<PathBuf> = args[1..].iter().map(PathBuf::from).collect();
    let raw = match args[0].as_str() {
        "--xyz" => plot3d::read_grid(
            &files[0],
            files.get(1).map(PathBuf::as_path),
            None,
            &Plot3dOverrides::default(),
        )?,
        "--vts" => {
            let mut blocks = Vec::new();
            for f in &files {
                blocks.extend(blocks_of(
                    &vts::read_vts(f, Some("Density")).or_else(|_| vts::read_vts(f, None))?,
                ));
            }
            multiblock::assemble("pieces", GridKind::Curvilinear, blocks, "s")?
        }
        other => panic!("--xyz F [Q] or --vts F...: {other}"),
    };
    let mut blocks = blocks_of(&raw);
    if perturb > 0 {
        let mut state = 0x2545_F491_4F6C_DD1Du64;
        for (b, block) in blocks.iter_mut().enumerate() {
            for p in &mut block.positions {
                let mut shake = |v: f64| {
                    state ^= state << 13;
                    state ^= state >> 7;
                    state ^= state << 17;
                    let n = (state % (2 * perturb as u64 + 1)) as i32 - perturb as i32;
                    let bits = (v as f32).to_bits() as i32;
                    let moved = if b == 0 || v == 0.0 { 0 } else { n };
                    f32::from_bits((bits + moved) as u32) as f64
                };
                *p = glam::DVec3::new(shake(p.x), shake(p.y), shake(p.z));
            }
        }
    }
    let precision = if perturb > 0 {
        curvipeel::grid::CoordinatePrecision::Float32
    } else {
        raw.coordinate_precision()
    };
    let raw = multiblock::assemble(raw.name(), GridKind::Curvilinear, blocks.clone(), "s")?
        .with_coordinate_precision(precision);
    let mut union = raw.clone();
    let welded = if old_tolerance {
        Default::default()
    } else {
        seams::weld(&mut union)
    };
    let parts: Vec<CurvilinearGrid> = blocks
        .into_iter()
        .map(|b| multiblock::assemble("block", GridKind::Curvilinear, vec![b], "s"))
        .collect::<curvipeel::Result<_>>()?;
    let bounds = union.bounds();
    let diagonal = bounds.diagonal();
    // Half the light through a third of the diagonal: transmittances of
    // every size, none near 0.
    let tf = TransferFunction::constant([1.0; 3], 1.0 - 0.5f64.powf(3.0 / diagonal));
    println!(
        "{}: {} blocks, {} cells, {} coordinates; welded {} node copies (up to {:.2e} apart)",
        raw.name(),
        parts.len(),
        union.block_cell_count(),
        union.coordinate_precision().name(),
        welded.nodes,
        welded.max_distance
    );
    let base = CameraSpec::framing(&bounds);
    let views = [(0.0, 0.0), (60.0, 30.0), (150.0, -20.0), (240.0, 60.0)];
    for (azimuth, elevation) in views {
        let mut config = FrameConfig::new(size, size, base.azimuth(azimuth).elevation(elevation));
        config.integration.method = IntegrationMethod::Sampled;
        config.integration.sample_distance = diagonal / 500.0;
        config.integration.termination_opacity = 1.0;
        let (gl, truth) = frames(&union, &config, &tf, old_tolerance)?;
        let mut gl_parts = Vec::new();
        let mut ref_parts = Vec::new();
        for p in &parts {
            let (g, r) = frames(p, &config, &tf, false)?;
            gl_parts.push(g);
            ref_parts.push(r);
        }
        let e = curvipeel::metrics::compare(&gl, &truth)?;
        for (who, u, ps) in [("GL", &gl, &gl_parts), ("reference", &truth, &ref_parts)] {
            let (footprint, off, worst) = identity(u, ps);
            println!(
                "view az {azimuth:>5} el {elevation:>5}  {who:<9}  footprint {footprint:>6} px  \
                 off by > 4/255: {off:>5} ({:.3} %)  worst {worst:.4}",
                100.0 * off as f64 / footprint.max(1) as f64
            );
        }
        println!(
            "view az {azimuth:>5} el {elevation:>5}  GL against the reference: rmse {:.2e}, max {:.2e}",
            e.rgba.rmse, e.rgba.max_abs
        );
    }
    let mesh = PeelingMesh::with_seams(&union);
    let report = JoinReport::new(&union, &mesh, overlap::detect(&union, &mesh));
    print!("{}", report.describe());
    Ok(())
}
