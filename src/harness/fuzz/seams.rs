//! The face matcher under fuzzing (`curvipeel fuzz --input seams`): the
//! bytes of an input are not a file but the parameters of two blocks that
//! share a face, the way CFD codes write them, with the matcher's hard
//! cases turned up: copies of the shared nodes a few ulps apart (float32
//! or float64), block B's index directions permuted and mirrored (rotated,
//! mirrored, left-handed), coordinates far from the origin, a sliver layer
//! thinner than the round-off, a row of faces collapsed to zero area, a
//! gap between the blocks (near misses). Any 9 bytes or more decode
//! (missing ones read as 0); a finding is a broken invariant,
//! checked against what the construction knows, not against the matcher:
//!
//! 1. every joined corner pair is within the documented tolerance of its
//!    own faces' cells (`preprocess::seams::matcher`), and never beyond an
//!    eighth of the closest distinct nodes of a cell holding either;
//! 2. the weld merges no two nodes of a cell that were at distinct places,
//!    leaves every join exact and loses none;
//! 3. the table is consistent: triangle partners are mutual, every joined
//!    triangle leads into the other block;
//! 4. completeness: a shared face whose copies are within half the
//!    tolerance (and not degenerate) is joined, one beyond twice the
//!    tolerance is not.

use crate::error::{Error, Result};
use crate::grid::multiblock::{self, BlockData};
use crate::grid::{CoordinatePrecision, CurvilinearGrid, GridKind};
use crate::preprocess::seams::{self, SeamTolerance};
use crate::preprocess::PeelingMesh;
use glam::DVec3;

/// Bytes an input needs: A's and B's dims, B's place on A's face, its
/// axis permutation and mirrors (the rest read as 0 when missing).
const MIN_BYTES: usize = 9;

/// Reads parameters from the input, 0 past its end.
struct Params<'a>(&'a [u8], usize);

impl Params<'_> {
    fn byte(&mut self) -> u8 {
        let b = self.0.get(self.1).copied().unwrap_or(0);
        self.1 += 1;
        b
    }
    fn pick(&mut self, n: u8) -> usize {
        (self.byte() % n) as usize
    }
}

/// The decoded scene.
#[derive(Clone, Copy, Debug)]
struct Scene {
    /// Node dims of A (i × j × k) and B; B's j and k fit inside A's face.
    a: [usize; 3],
    b: [usize; 3],
    /// Where B's face starts on A's face (node offsets in j, k).
    at: [usize; 2],
    /// B's stored axes: stored axis s is logical axis `perm[s]`, mirrored.
    perm: [usize; 3],
    mirror: [bool; 3],
    f32: bool,
    /// Largest perturbation of B's shared copies, in ulps.
    ulps: u32,
    offset: f64,
    spacing: f64,
    /// Thickness of A's last layer toward B, as a share of the spacing.
    sliver: f64,
    /// Collapse the first row of shared faces (k = 0 and 1 at one z).
    collapse: bool,
    /// B moved away from A along x, as a share of the spacing.
    gap: f64,
    seed: u64,
}

fn decode(bytes: &[u8]) -> Scene {
    let mut p = Params(bytes, 0);
    let dim = |p: &mut Params<'_>| 2 + p.pick(4);
    let a = [dim(&mut p), dim(&mut p), dim(&mut p)];
    let b = [
        dim(&mut p),
        2 + p.pick(a[1] as u8 - 1),
        2 + p.pick(a[2] as u8 - 1),
    ];
    let at = [
        p.pick((a[1] - b[1] + 1) as u8),
        p.pick((a[2] - b[2] + 1) as u8),
    ];
    const PERMS: [[usize; 3]; 6] = [
        [0, 1, 2],
        [0, 2, 1],
        [1, 0, 2],
        [1, 2, 0],
        [2, 0, 1],
        [2, 1, 0],
    ];
    let perm = PERMS[p.pick(6)];
    let m = p.byte();
    let flags = p.byte();
    Scene {
        a,
        b,
        at,
        perm,
        mirror: [m & 1 != 0, m & 2 != 0, m & 4 != 0],
        f32: flags & 1 == 0,
        ulps: [0, 1, 2, 3, 5, 8, 16, 64][p.pick(8)],
        offset: [0.0, 1.0, 180.0, 1e4, -3e5][p.pick(5)],
        spacing: [1.0, 0.25, 1e-3, 40.0][p.pick(4)],
        sliver: [1.0, 1.0, 1e-2, 1e-5, 1e-8][p.pick(5)],
        collapse: flags & 2 != 0,
        gap: [0.0, 0.0, 0.0, 1e-7, 1e-4, 0.02, 0.3][p.pick(7)],
        seed: u64::from(p.byte()) | u64::from(p.byte()) << 8,
    }
}

/// Moves `v` by `n` ulps of its precision.
fn ulps(v: f64, n: i64, f32: bool) -> f64 {
    if n == 0 {
        return v;
    }
    if f32 {
        let bits = (v as f32).to_bits() as i64;
        f32::from_bits((bits + n).clamp(0, u32::MAX as i64) as u32) as f64
    } else {
        f64::from_bits((v.to_bits() as i128 + n as i128).clamp(0, u64::MAX as i128) as u64)
    }
}

/// The position of logical node (i, j, k) of A or B: A spans x ≤ 0, B
/// x ≥ gap, both sheared alike (curvilinear) and offset.
fn position(s: &Scene, block_b: bool, [i, j, k]: [usize; 3]) -> DVec3 {
    let h = s.spacing;
    let x = if block_b {
        s.gap * h + h * i as f64
    } else {
        let last = s.a[0] - 1;
        // A's last layer (toward B) is `sliver` of a spacing thick.
        let from_face = if i == last {
            0.0
        } else {
            s.sliver + (last - 1 - i) as f64
        };
        -h * from_face
    };
    let (j, k) = if block_b {
        (j + s.at[0], k + s.at[1])
    } else {
        (j, k)
    };
    let z = if s.collapse && k == 1 {
        0.0
    } else {
        h * k as f64
    };
    // A gentle shear keeps it curvilinear (the same map for both blocks).
    let p = DVec3::new(x + 0.1 * h * j as f64, h * j as f64, z) + DVec3::splat(s.offset);
    if s.f32 {
        DVec3::new(p.x as f32 as f64, p.y as f32 as f64, p.z as f32 as f64)
    } else {
        p
    }
}

fn block_a(s: &Scene) -> BlockData {
    let mut positions = Vec::new();
    for k in 0..s.a[2] {
        for j in 0..s.a[1] {
            for i in 0..s.a[0] {
                positions.push(position(s, false, [i, j, k]));
            }
        }
    }
    BlockData {
        node_dims: s.a,
        scalars: vec![0.0; positions.len()],
        positions,
        iblank: None,
    }
}

/// B stored with its axes permuted and mirrored; its shared copies (logical
/// i = 0) moved by up to `ulps`.
fn block_b(s: &Scene) -> BlockData {
    let dims: [usize; 3] = std::array::from_fn(|a| s.b[s.perm[a]]);
    let mut rng = s.seed.wrapping_mul(0x9E37_79B9_7F4A_7C15) | 1;
    let mut next = || {
        rng ^= rng << 13;
        rng ^= rng >> 7;
        rng ^= rng << 17;
        rng
    };
    let mut positions = Vec::new();
    for s2 in 0..dims[2] {
        for s1 in 0..dims[1] {
            for s0 in 0..dims[0] {
                let stored = [s0, s1, s2];
                let mut logical = [0; 3];
                for a in 0..3 {
                    let v = stored[a];
                    logical[s.perm[a]] = if s.mirror[a] { dims[a] - 1 - v } else { v };
                }
                let mut p = position(s, true, logical);
                if logical[0] == 0 && s.ulps > 0 {
                    let mut shake = |v: f64| {
                        let r = next();
                        let n = (r % (2 * s.ulps as u64 + 1)) as i64 - s.ulps as i64;
                        ulps(v, n, s.f32)
                    };
                    p = DVec3::new(shake(p.x), shake(p.y), shake(p.z));
                }
                positions.push(p);
            }
        }
    }
    BlockData {
        node_dims: dims,
        scalars: vec![0.0; positions.len()],
        positions,
        iblank: None,
    }
}

fn finding(what: String) -> Error {
    super::targets::garbage(what)
}

/// Runs one input: builds the scene, joins, welds, checks the invariants.
pub fn run(bytes: &[u8]) -> Result<()> {
    // The dims, B's place and its index map: fewer bytes name no scene.
    if bytes.len() < MIN_BYTES {
        return Err(Error::format(
            std::path::Path::new("fuzz.seams"),
            format!("at least {MIN_BYTES} parameter bytes"),
            format!("{} bytes", bytes.len()),
        ));
    }
    let s = decode(bytes);
    let precision = if s.f32 {
        CoordinatePrecision::Float32
    } else {
        CoordinatePrecision::Float64
    };
    let grid = multiblock::assemble(
        "fuzz",
        GridKind::Curvilinear,
        vec![block_a(&s), block_b(&s)],
        "s",
    )?
    .with_coordinate_precision(precision);
    let mesh = PeelingMesh::with_seams(&grid);
    let tol = SeamTolerance::default();
    check_joins(&grid, &mesh, &tol, &s)?;
    let mut welded = grid.clone();
    seams::weld(&mut welded);
    check_weld(&grid, &welded, &mesh)?;
    let again = PeelingMesh::with_seams(&welded);
    let (r0, r1) = (mesh.seams.report(), again.seams.report());
    if r1.inexact_pairs != 0 {
        return Err(finding(format!(
            "joins still inexact after the weld: {r1:?} ({s:?})"
        )));
    }
    if r1.joined_pairs() < r0.joined_pairs() {
        return Err(finding(format!(
            "welding lost joins: {r0:?} then {r1:?} ({s:?})"
        )));
    }
    Ok(())
}

/// Shortest distance between two distinct-position nodes of `cell`.
fn cell_gap(grid: &CurvilinearGrid, mesh: &PeelingMesh, cell: u32) -> f64 {
    seams::matcher::closest_distinct(&mesh.cell_nodes(cell).map(|n| grid.positions()[n]))
}

fn check_joins(
    grid: &CurvilinearGrid,
    mesh: &PeelingMesh,
    tol: &SeamTolerance,
    s: &Scene,
) -> Result<()> {
    let p = grid.positions();
    // Per node, the closest distinct nodes of the (non-void) cells holding it.
    let mut node_gap = vec![f64::INFINITY; grid.node_count()];
    let mut longest = 0.0f64;
    for cell in (0..mesh.cell_count() as u32).filter(|&c| !mesh.is_void_cell(c)) {
        let g = cell_gap(grid, mesh, cell);
        let nodes = mesh.cell_nodes(cell);
        for &n in &nodes {
            node_gap[n] = node_gap[n].min(g);
            for &m in &nodes {
                longest = longest.max((p[n] - p[m]).length());
            }
        }
    }
    let eps = grid.coordinate_precision().epsilon();
    for [(_, a), (_, b)] in mesh.seams.node_joins() {
        let d = (p[*a] - p[*b]).length();
        // The matcher takes m over all eight corners of the two faces:
        // within one longest edge of either node.
        let m = p[*a].abs().max_element().max(p[*b].abs().max_element()) + longest;
        let roundoff = (tol.ulps * eps * m).max(tol.relative * longest);
        let cap = tol.cell_share * node_gap[*a].min(node_gap[*b]);
        if d > roundoff.min(cap) * (1.0 + 1e-12) {
            return Err(finding(format!(
                "nodes {a} and {b} joined {d:e} apart: round-off {roundoff:e}, cap {cap:e} ({s:?})"
            )));
        }
    }
    // The table: mutual partners, joins between the blocks only.
    let block = |cell: u32| grid.block_of_cell(mesh.lattice.cell_coords(cell));
    for (t, u) in mesh.seams.pairs() {
        if mesh.seams.partner(u) != Some(t) || block(t / 12) == block(u / 12) {
            return Err(finding(format!(
                "triangle pair {t}–{u} is not mutual or within a block"
            )));
        }
    }
    // Completeness on the shared face, where the precision resolves the
    // cells (ε·m below a thousandth of the thinnest gap): every face of
    // B's logical i = 0 side of non-zero area whose copies are well within
    // the tolerance must be joined; none may be when they are far beyond.
    let h = s.spacing;
    let thinnest = h * s.sliver.min(1.0);
    let (m_lo, m_hi) = (
        (s.offset.abs() - 8.0 * h).max(0.0),
        s.offset.abs() + 8.0 * h,
    );
    // A collapsed row leaves B's copies of it a few ulps apart: cells
    // thinner than the round-off, whose joins the cap refuses.
    if eps * m_hi > 1e-3 * thinnest || (s.collapse && s.ulps > 0) {
        return Ok(());
    }
    let report = mesh.seams.report();
    let collapsed_row = if s.collapse && s.at[1] == 0 {
        s.b[1] - 1
    } else {
        0
    };
    let shared = (s.b[1] - 1) * (s.b[2] - 1) - collapsed_row;
    let shake = 3f64.sqrt() * s.ulps as f64 * eps * m_hi;
    let join_lo = (tol.ulps * eps * m_lo)
        .max(tol.relative * h)
        .min(tol.cell_share * thinnest);
    let join_hi = (tol.ulps * eps * m_hi).max(tol.relative * 1.1 * h);
    if s.gap * h + shake <= 0.5 * join_lo && report.joined_pairs() != shared {
        return Err(finding(format!(
            "{shared} shared faces with copies within {:e} (tolerance at least {join_lo:e}) but \
             {} joined: {report:?} ({s:?})",
            s.gap * h + shake,
            report.joined_pairs()
        )));
    }
    if s.gap * h - shake >= 2.0 * join_hi && report.joined_pairs() != 0 {
        return Err(finding(format!(
            "copies at least {:e} apart (tolerance at most {join_hi:e}) joined: {report:?} ({s:?})",
            s.gap * h - shake
        )));
    }
    Ok(())
}

fn check_weld(before: &CurvilinearGrid, after: &CurvilinearGrid, mesh: &PeelingMesh) -> Result<()> {
    let distinct = |g: &CurvilinearGrid, cell: u32| {
        let mut v: Vec<[u64; 3]> = mesh
            .cell_nodes(cell)
            .iter()
            .map(|&n| g.positions()[n].to_array().map(f64::to_bits))
            .collect();
        v.sort_unstable();
        v.dedup();
        v.len()
    };
    for cell in (0..mesh.cell_count() as u32).filter(|&c| !mesh.is_void_cell(c)) {
        let (b, a) = (distinct(before, cell), distinct(after, cell));
        if a < b {
            return Err(finding(format!(
                "the weld merged nodes of cell {cell}: {b} distinct positions before, {a} after"
            )));
        }
    }
    Ok(())
}

/// Valid inputs to mutate: the plain pair, a rotated and mirrored pair in
/// float64 far from the origin, a sliver, a collapsed row, a gap.
pub fn seeds() -> Vec<Vec<u8>> {
    vec![
        vec![2, 2, 2, 2, 3, 3, 0, 0, 0, 0, 0, 3, 1, 0, 0, 0, 0, 1, 0],
        vec![3, 1, 2, 1, 2, 1, 1, 0, 3, 5, 1, 4, 3, 3, 1, 0, 0, 7, 9],
        vec![1, 3, 3, 0, 1, 2, 0, 0, 5, 6, 0, 4, 2, 0, 3, 0, 0, 2, 4],
        vec![2, 2, 2, 2, 3, 3, 0, 0, 2, 0, 2, 2, 1, 0, 0, 0, 0, 3, 3],
        vec![2, 3, 2, 2, 2, 2, 1, 1, 4, 2, 0, 3, 0, 1, 0, 0, 5, 8, 1],
    ]
}
