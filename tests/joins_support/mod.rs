//! Grids whose blocks meet as CFD codes write them, and the oracle that
//! checks them without either renderer's model (tests/multiblock_joins.rs).
//!
//! **Grids.** Every block is built in f64 from one smooth map shared by all
//! blocks (so a node two blocks share is computed the same way on both
//! sides), rounded to float32 as a float32 file stores it, and then the
//! copies of shared nodes in one block are moved by a few float32 ulps, as
//! blocks written separately have them (the passage mesh that asked for
//! this: up to 7 ulps, bit-equal for only 16 % of its nodes).
//!
//! **Oracle.** With a constant white emission the colour of a pixel is
//! 1 − T, T the transmittance along its ray. For blocks that touch but do
//! not overlap, the union's transmittance is the product of the blocks'
//! own: 1 − I(union) = Π (1 − I(block)), pixel by pixel, for any camera and
//! whatever the blocks' shapes. Nothing of either renderer's model enters
//! it: a ray that misses light at a join (a gap), or counts a cell twice,
//! breaks it.

#![allow(dead_code)]

use curvipeel::frame::{FrameConfig, Image};
use curvipeel::grid::multiblock::{self, BlockData};
use curvipeel::grid::{Bounds, CurvilinearGrid, GridKind};
use curvipeel::integrate::IntegrationMethod;
use curvipeel::metrics;
use curvipeel::peel::{PeelingRenderer, RepairKind, RepairSet};
use curvipeel::preprocess::{seams, PeelingMesh};
use curvipeel::reference::{self, Reentry, ReferenceMode, ReferenceOptions};
use curvipeel::scene::{CameraSpec, TransferFunction};
use glam::DVec3;
use std::path::PathBuf;

/// One block: node dims, positions (i fastest) and an optional iblank.
#[derive(Clone, Debug)]
pub struct Block {
    pub dims: [usize; 3],
    pub positions: Vec<DVec3>,
    pub iblank: Option<Vec<i32>>,
}

/// `v` rounded to float32, as a float32 file stores it.
pub fn f32_exact(p: DVec3) -> DVec3 {
    DVec3::new(p.x as f32 as f64, p.y as f32 as f64, p.z as f32 as f64)
}

/// A smooth, gentle bend of space shared by every block of a scene: the
/// blocks are curvilinear, and a node two blocks share is the same f64
/// computation on both sides.
pub fn warp(p: DVec3) -> DVec3 {
    DVec3::new(
        p.x + 0.06 * (1.3 * p.y + 0.7 * p.z).sin(),
        p.y + 0.05 * (0.9 * p.x + 1.1 * p.z).sin(),
        p.z + 0.04 * (1.7 * p.x + 0.5 * p.y).sin(),
    )
}

impl Block {
    /// Node (i, j, k) at `f(i, j, k)`, rounded to float32.
    pub fn from_fn(dims: [usize; 3], f: impl Fn(usize, usize, usize) -> DVec3) -> Block {
        let mut positions = Vec::with_capacity(dims.iter().product());
        for k in 0..dims[2] {
            for j in 0..dims[1] {
                for i in 0..dims[0] {
                    positions.push(f32_exact(f(i, j, k)));
                }
            }
        }
        Block {
            dims,
            positions,
            iblank: None,
        }
    }

    pub fn index(&self, i: usize, j: usize, k: usize) -> usize {
        i + self.dims[0] * (j + self.dims[1] * k)
    }

    /// Moves every coordinate of the nodes `pick` selects by 1 to
    /// `max_ulps` float32 ulps up or down (a seeded generator: the same
    /// nodes move the same way every run). Returns how many nodes moved.
    pub fn perturb(
        &mut self,
        seed: u64,
        max_ulps: u32,
        pick: impl Fn(usize, usize, usize) -> bool,
    ) -> usize {
        let mut state = seed
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        let mut next = || {
            state = state
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (state >> 33) as u32
        };
        let mut ulps = |v: f64| {
            let r = next();
            let n = 1 + (r % max_ulps) as i32;
            let n = if r & (1 << 20) != 0 { n } else { -n };
            let bits = (v as f32).to_bits() as i32;
            // Stepping the bits moves by n ulps away from or towards 0; at
            // 0 itself move to ±n subnormal steps' neighbour instead.
            if v == 0.0 {
                return f32::from_bits(n.unsigned_abs()) as f64 * n.signum() as f64;
            }
            f32::from_bits((bits + n) as u32) as f64
        };
        let mut moved = 0;
        for k in 0..self.dims[2] {
            for j in 0..self.dims[1] {
                for i in 0..self.dims[0] {
                    if pick(i, j, k) {
                        let n = self.index(i, j, k);
                        let p = self.positions[n];
                        self.positions[n] = DVec3::new(ulps(p.x), ulps(p.y), ulps(p.z));
                        moved += 1;
                    }
                }
            }
        }
        moved
    }

    /// The node planes `lo..=hi` along `axis`: a block of its own, its
    /// nodes copied (the shared plane of two such slices is bit-equal).
    pub fn slice(&self, axis: usize, lo: usize, hi: usize) -> Block {
        let mut dims = self.dims;
        dims[axis] = hi - lo + 1;
        let mut positions = Vec::new();
        let mut iblank = self.iblank.as_ref().map(|_| Vec::new());
        for k in 0..dims[2] {
            for j in 0..dims[1] {
                for i in 0..dims[0] {
                    let mut ijk = [i, j, k];
                    ijk[axis] += lo;
                    let n = self.index(ijk[0], ijk[1], ijk[2]);
                    positions.push(self.positions[n]);
                    if let (Some(out), Some(ib)) = (&mut iblank, &self.iblank) {
                        out.push(ib[n]);
                    }
                }
            }
        }
        Block {
            dims,
            positions,
            iblank,
        }
    }

    fn data(&self) -> BlockData {
        BlockData {
            node_dims: self.dims,
            positions: self.positions.clone(),
            scalars: vec![1.0; self.positions.len()],
            iblank: self.iblank.clone(),
        }
    }
}

/// The blocks as one scene, as `render` reads a multi-block file: one
/// lattice, the joined copies welded (`preprocess::seams::weld`).
pub fn scene(name: &str, blocks: &[Block]) -> CurvilinearGrid {
    let mut g = unwelded(name, blocks);
    seams::weld(&mut g);
    g
}

/// [`scene`] without the weld.
pub fn unwelded(name: &str, blocks: &[Block]) -> CurvilinearGrid {
    let data = blocks.iter().map(Block::data).collect();
    multiblock::assemble(name, GridKind::Curvilinear, data, "one").unwrap_or_else(|e| panic!("{e}"))
}

/// A constant white medium: 1 − I is the transmittance.
pub fn white(opacity: f64) -> TransferFunction {
    TransferFunction::constant([1.0, 1.0, 1.0], opacity)
}

/// A camera on `focal` from direction `from`, far enough for `bounds`.
pub fn look(bounds: &Bounds, from: DVec3, up: DVec3) -> CameraSpec {
    let framing = CameraSpec::framing(bounds);
    let centre = bounds.center();
    let distance = (DVec3::from(framing.position) - centre).length();
    CameraSpec {
        position: (centre + distance * from.normalize()).to_array(),
        focal_point: centre.to_array(),
        view_up: up.to_array(),
        ..framing
    }
}

/// Image side: small (the identity holds per pixel, and the suite's time
/// matters), large enough that each join is crossed by hundreds of rays.
pub const SIZE: usize = 72;

/// The frame of every case: constant medium sampled as the paper samples
/// (opacity corrected, so exact for a constant medium), no early
/// termination (it would cut the product short), every entry.
pub fn config(camera: CameraSpec) -> FrameConfig {
    let mut c = FrameConfig::new(SIZE, SIZE, camera);
    c.integration.method = IntegrationMethod::Sampled;
    c.integration.sample_distance = 0.05;
    c.integration.termination_opacity = 1.0;
    c
}

/// One grid's frames: the GL loop with the every-reentry repair and the
/// exact reference integrating every entry (the same rule, so the two are
/// comparable; and every entry, so each obeys the identity).
pub struct Frames {
    pub gl: Image,
    pub reference: Image,
}

pub fn render(grid: &CurvilinearGrid, config: &FrameConfig, tf: &TransferFunction) -> Frames {
    let mesh = PeelingMesh::with_seams(grid);
    let options = ReferenceOptions::new(ReferenceMode::Sampled).with_reentry(Reentry::All);
    let truth = reference::render_with(grid, &mesh, tf, config, &options)
        .unwrap_or_else(|e| panic!("{}: {e}", grid.name()));
    assert_eq!(
        truth.summary.lost_rays,
        0,
        "{}: {:?}",
        grid.name(),
        truth.summary
    );
    let mut r = PeelingRenderer::new(grid, mesh).unwrap_or_else(|e| panic!("{e}"));
    r.set_repairs(RepairSet::DEFAULT.with(RepairKind::EveryReentry, true));
    let (gl, stats) = r.render(config, tf).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(stats.peel.stuck_rays, 0, "{}", grid.name());
    Frames {
        gl,
        reference: truth.image,
    }
}

/// The identity's verdict on one renderer's frames.
#[derive(Clone, Copy, Debug)]
pub struct Identity {
    /// Pixels where the product's value 1 − Π(1 − I(block)) exceeds 2/255.
    pub footprint: usize,
    /// Footprint pixels where the union is off that value by more than 4/255.
    pub off: usize,
    /// The largest difference anywhere.
    pub worst: f32,
}

impl Identity {
    pub fn share_off(&self) -> f64 {
        self.off as f64 / self.footprint.max(1) as f64
    }
}

/// Checks 1 − I(union) = Π (1 − I(part)) on the red channel (white
/// emission: all three agree).
pub fn identity(union: &Image, parts: &[&Image]) -> Identity {
    let mut id = Identity {
        footprint: 0,
        off: 0,
        worst: 0.0,
    };
    for (px, u) in union.rgba.iter().enumerate() {
        let product = 1.0 - parts.iter().map(|p| 1.0 - p.rgba[px][0]).product::<f32>();
        let d = (u[0] - product).abs();
        id.worst = id.worst.max(d);
        if product > 2.0 / 255.0 {
            id.footprint += 1;
            if d > 4.0 / 255.0 {
                id.off += 1;
            }
        }
    }
    id
}

/// Where the images of a failing case go.
fn out_dir(case: &str) -> PathBuf {
    let d = std::env::temp_dir()
        .join("curvipeel-tests")
        .join("multiblock_joins")
        .join(case);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// The bar, on each of both renderers: the identity within 4/255
/// on at least 99.8 % of the footprint (a join that drops light streaks
/// several percent of it: 5 to 6 % on the passage mesh), and the GL frame
/// of every grid within one 8-bit level of the reference's (the bound of
/// tests/render_datasets.rs: segment ends from a 24-bit depth buffer move
/// a pixel by ~1e-4 at most; a wrong path moves it by far more).
pub fn check_case(
    case: &str,
    union: &CurvilinearGrid,
    parts: &[CurvilinearGrid],
    camera: CameraSpec,
) {
    let tf = white(0.35);
    let config = config(camera);
    let whole = render(union, &config, &tf);
    let pieces: Vec<Frames> = parts.iter().map(|g| render(g, &config, &tf)).collect();
    let mut failures = Vec::new();
    for (what, frames) in
        std::iter::once(("union", &whole)).chain(pieces.iter().map(|f| ("part", f)))
    {
        let e = metrics::compare(&frames.gl, &frames.reference).unwrap();
        eprintln!(
            "{case} {what}: GL against the reference max {:.2e}, rmse {:.2e}",
            e.rgba.max_abs, e.rgba.rmse
        );
        if e.rgba.max_abs >= 1.0 / 255.0 {
            failures.push(format!("{what}: GL against the reference {:?}", e.rgba));
        }
    }
    for (renderer, pick) in [("GL", 0), ("reference", 1)] {
        let get = |f: &Frames| {
            if pick == 0 {
                f.gl.clone()
            } else {
                f.reference.clone()
            }
        };
        let parts: Vec<Image> = pieces.iter().map(get).collect();
        let refs: Vec<&Image> = parts.iter().collect();
        let id = identity(&get(&whole), &refs);
        eprintln!(
            "{case} identity ({renderer}): footprint {} px, {} off by more than 4/255 ({:.3} %), worst {:.3}",
            id.footprint,
            id.off,
            100.0 * id.share_off(),
            id.worst
        );
        // Most of the image is the scene: an identity on a few pixels
        // would prove nothing.
        if id.footprint * 5 < SIZE * SIZE {
            failures.push(format!("{renderer}: footprint only {} px", id.footprint));
        }
        if id.share_off() > 0.002 {
            failures.push(format!("{renderer}: identity {id:?}"));
        }
    }
    if !failures.is_empty() {
        let dir = out_dir(case);
        whole.gl.save_png(&dir.join("union_gl.png")).unwrap();
        whole
            .reference
            .save_png(&dir.join("union_reference.png"))
            .unwrap();
        for (b, p) in pieces.iter().enumerate() {
            p.gl.save_png(&dir.join(format!("block{b}_gl.png")))
                .unwrap();
        }
        panic!("{case}: {failures:#?} (images in {})", dir.display());
    }
}
