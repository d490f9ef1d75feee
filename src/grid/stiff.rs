//! Stiff and extreme grids, each built to break one assumption of naive
//! peeling (reference/stability.md). Every generator says what it stresses and which
//! property defines it; tests/stiff_grids.rs checks each property by exact
//! geometry.
//!
//! | generator            | stresses                                              |
//! |----------------------|-------------------------------------------------------|
//! | `graded`             | cell sizes over ≥ 6 orders of magnitude (§4.2 depth resolution) |
//! | `high_aspect`        | aspect ratio ≥ 1e4: grazing faces, depth ties         |
//! | `zero_volume_layer`  | cells of zero volume, faces of zero area              |
//! | `folded`             | an inverted cell (negative Jacobian) overlapping its neighbours |
//! | `o_grid`             | periodic seam; with inner radius 0 a collapsed axis   |
//! | `offset_tiny`        | cells of 1e-3 at 1e6 from the origin (f32 precision)  |
//! | `single_cell`, `long_thin` | 1×1×1 and 1000×2×2 cells                        |
//! | `cyclic_overlap`     | three cells whose visibility order is cyclic          |
//! | `serpentine`         | a ray that leaves and re-enters the grid many times   |
//! | `dented`             | non-convex cells (§3.3, Figure 8), known in advance   |
//!
//! All take *cell* counts and carry the linear field x + 2y + 3z (exactly
//! representable by the linear interpolation of both renderers) unless said
//! otherwise.

use super::synthetic::from_fn;
use super::{CurvilinearGrid, GridKind};
use glam::DVec3;
use std::f64::consts::PI;

fn linear_field(p: DVec3) -> f64 {
    p.x + 2.0 * p.y + 3.0 * p.z
}

/// Geometric grading along i: `cells` × 2 × 2 cells whose widths along x grow
/// by a constant factor from 1/`ratio` to 1 (largest / smallest = `ratio`).
/// Stresses the depth buffer (§4.2: "cells that extremely vary in size"):
/// with 60 cells and `ratio` = 1e6 the grid is 4.8 long and its smallest cell
/// spans 2e-7 of that, about 3 steps of a 24-bit depth buffer spread over the
/// grid's depth range (fewer under perspective; with `ratio` = 1e7, less
/// than one step).
pub fn graded(cells: usize, ratio: f64) -> CurvilinearGrid {
    assert!(
        cells >= 2 && ratio >= 1.0,
        "graded: at least 2 cells, ratio ≥ 1"
    );
    let q = ratio.powf(1.0 / (cells - 1) as f64);
    // x_i = Σ_{m<i} q^m / ratio (widths 1/ratio … 1).
    let x: Vec<f64> = (0..=cells)
        .scan(0.0, |acc, i| {
            let xi = *acc;
            *acc += q.powi(i as i32) / ratio;
            Some(xi)
        })
        .collect();
    from_fn(
        &format!("graded {cells}x2x2 ratio {ratio:e}"),
        GridKind::Curvilinear,
        [cells, 2, 2],
        |i, j, k| DVec3::new(x[i], j as f64, k as f64),
        linear_field,
        "linear",
    )
}

/// 4 × 4 × 4 cells of 1 × 1 × 1/`aspect`: every cell's longest edge is
/// `aspect` times its shortest. Stresses grazing views (faces seen edge-on)
/// and depth ties between the top and bottom face of a cell.
pub fn high_aspect(aspect: f64) -> CurvilinearGrid {
    from_fn(
        &format!("aspect {aspect:e}"),
        GridKind::Curvilinear,
        [4, 4, 4],
        |i, j, k| DVec3::new(i as f64, j as f64, k as f64 / aspect),
        linear_field,
        "linear",
    )
}

/// 3 × 3 × 3 unit cells whose middle layer (k = 1) has zero thickness: node
/// plane k = 2 lies on node plane k = 1 (the grid above is shifted down by
/// one). Its 9 cells have zero volume and their side faces zero area; a ray
/// crosses them in zero length and must still pass from layer 0 to layer 2.
pub fn zero_volume_layer() -> CurvilinearGrid {
    from_fn(
        "zero-volume layer",
        GridKind::Curvilinear,
        [3, 3, 3],
        |i, j, k| DVec3::new(i as f64, j as f64, if k >= 2 { k - 1 } else { k } as f64),
        linear_field,
        "linear",
    )
}

/// 3 × 1 × 1 cells along x with node planes at x = 0, 2, 1, 3: the middle
/// cell runs from x = 2 back to x = 1, so it is inverted (all its corner
/// Jacobians negative) and overlaps both neighbours, a fold as bad CFD grids
/// have them. Stresses handedness detection and overlapping cells.
pub fn folded() -> CurvilinearGrid {
    const PLANES: [f64; 4] = [0.0, 2.0, 1.0, 3.0];
    from_fn(
        "folded",
        GridKind::Curvilinear,
        [3, 1, 1],
        |i, j, k| DVec3::new(PLANES[i], j as f64, k as f64),
        linear_field,
        "linear",
    )
}

/// A cylindrical O-grid: i radial from `inner_radius` to `outer_radius`, j
/// around the z axis over the full circle, k along z from 0 to `height`.
/// Node plane j = `cells[1]` repeats plane j = 0 (computed as cos/sin of 2π,
/// so equal to plane 0 only to within f64 rounding): a periodic seam, as in
/// LOX Post. With `inner_radius` = 0 the faces at i = 0 collapse onto the
/// axis (to an edge each), the degenerate case of reference/stability.md §4.
pub fn o_grid(
    cells: [usize; 3],
    inner_radius: f64,
    outer_radius: f64,
    height: f64,
) -> CurvilinearGrid {
    from_fn(
        &format!(
            "O-grid {}x{}x{} r {inner_radius}..{outer_radius}",
            cells[0], cells[1], cells[2]
        ),
        GridKind::Curvilinear,
        cells,
        |i, j, k| {
            let r = inner_radius + (outer_radius - inner_radius) * i as f64 / cells[0] as f64;
            let theta = 2.0 * PI * j as f64 / cells[1] as f64;
            let z = height * k as f64 / cells[2] as f64;
            DVec3::new(r * theta.cos(), r * theta.sin(), z)
        },
        linear_field,
        "linear",
    )
}

/// `synthetic::warped(4, 4, 4, 0.15)` scaled to cells of `cell_size` and
/// moved by `offset`. With offset 1e6 and cell size 1e-3, every node differs
/// from its neighbours only beyond f32's 24 bits (f32 spacing at 1e6 is
/// 0.0625): the grid survives only if positions are re-centred in f64 before
/// they go to f32 (`CurvilinearGrid::gl_positions`). The field is
/// x + 2y + 3z of the *local* position, so that it is the same at any offset.
pub fn offset_tiny(offset: DVec3, cell_size: f64) -> CurvilinearGrid {
    let base = super::synthetic::warped(4, 4, 4, 0.15);
    let dims = base.node_dims();
    let positions: Vec<DVec3> = base
        .positions()
        .iter()
        .map(|&p| offset + cell_size * p)
        .collect();
    let scalars = base
        .positions()
        .iter()
        .map(|&p| linear_field(p) as f32)
        .collect();
    CurvilinearGrid::new(
        format!("offset {offset} cells {cell_size:e}"),
        GridKind::Curvilinear,
        dims,
        positions,
        scalars,
        "linear (local)",
        None,
    )
    .expect("offset_tiny builds a valid grid")
}

/// One unit cube (2 × 2 × 2 nodes): the smallest grid there is.
pub fn single_cell() -> CurvilinearGrid {
    from_fn(
        "single cell",
        GridKind::Rectilinear,
        [1, 1, 1],
        |i, j, k| DVec3::new(i as f64, j as f64, k as f64),
        linear_field,
        "linear",
    )
}

/// 1000 × 2 × 2 unit cells: a long thin grid (viewed along x, 1000
/// iterations; across, 2 or 3).
pub fn long_thin() -> CurvilinearGrid {
    from_fn(
        "long thin 1000x2x2",
        GridKind::Rectilinear,
        [1000, 2, 2],
        |i, j, k| DVec3::new(i as f64, j as f64, k as f64),
        linear_field,
        "linear",
    )
}

/// A ray given by origin and unit direction.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Ray {
    pub origin: DVec3,
    pub direction: DVec3,
}

/// Three cells A, B, C whose front-to-back order along −z is cyclic: A lies
/// over B along `rays[0]`, B over C along `rays[1]`, C over A along `rays[2]`
/// (the classic three interlocking sticks). No front-to-back order of the
/// cells exists for this view, so a peeling loop that waits for every cell in
/// front of a ray to be free deadlocks once rays sit in all three.
pub struct CyclicOverlap {
    pub grid: CurvilinearGrid,
    /// Cell IDs of A, B, C.
    pub cells: [u32; 3],
    /// Vertical rays (direction −z) through the three crossings.
    pub rays: [Ray; 3],
}

/// The sticks are three straight slab cells (width 0.2, thickness 0.2) on the
/// lines through the corners R → P, P → Q, Q → R of an equilateral triangle
/// (circumradius 1, in the xy plane), each extended by 0.5 past both corners
/// and rising by 1 between its two corners, so that at each corner one stick
/// is at the top of its rise and the other at the bottom of its own: 0.8 of
/// clear space between them (centrelines 1 apart, slabs 0.2 thick). One block
/// joins them: between two sticks a strip of `LOOP_CELLS` cells turns 240°
/// clockwise outside the triangle (a teardrop loop of radius 0.29 whose
/// centreline stays 0.58 from the corner), descending from the end of one
/// stick to the start of the next. Cells along i: A, loop, B, loop, C.
pub fn cyclic_overlap() -> CyclicOverlap {
    const HALF_WIDTH: f64 = 0.1;
    const HALF_THICKNESS: f64 = 0.1;
    const EXTENSION: f64 = 0.5;
    const RISE: f64 = 1.0;
    const LOOP_CELLS: usize = 8;
    let corner = |deg: f64| {
        let a = deg.to_radians();
        DVec3::new(a.cos(), a.sin(), 0.0)
    };
    // Triangle R (330°) → P (90°) → Q (210°), counter-clockwise.
    let (r, p, q) = (corner(330.0), corner(90.0), corner(210.0));
    let side = (p - r).length();
    let slope = RISE / side;
    // A station: centreline point (with height) and horizontal heading.
    let mut stations: Vec<(DVec3, DVec3)> = Vec::new();
    let sticks = [(r, p), (p, q), (q, r)];
    for (s, &(from, to)) in sticks.iter().enumerate() {
        let d = (to - from) / side;
        let start = from - EXTENSION * d + DVec3::Z * (-EXTENSION * slope);
        let end = to + EXTENSION * d + DVec3::Z * (RISE + EXTENSION * slope);
        stations.push((start, d));
        stations.push((end, d));
        if s < 2 {
            // Loop from this stick's end to the next stick's start: a
            // clockwise circular arc of 240° (heading d → next heading).
            let (next_from, next_to) = sticks[s + 1];
            let nd = (next_to - next_from) / side;
            let next_start = next_from - EXTENSION * nd + DVec3::Z * (-EXTENSION * slope);
            let radius = (next_start - end).truncate().length() / (2.0 * (PI / 3.0 * 2.0).sin());
            let right = DVec3::new(d.y, -d.x, 0.0);
            let centre = end.truncate().extend(0.0) + radius * right;
            let a0 = (end - centre).truncate();
            for m in 1..LOOP_CELLS {
                let f = m as f64 / LOOP_CELLS as f64;
                let phi = -f * 4.0 * PI / 3.0; // clockwise
                let (c, s_) = (phi.cos(), phi.sin());
                let rim = DVec3::new(a0.x * c - a0.y * s_, a0.x * s_ + a0.y * c, 0.0);
                let heading = DVec3::new(d.x * c - d.y * s_, d.x * s_ + d.y * c, 0.0);
                let z = end.z + f * (next_start.z - end.z);
                stations.push((centre + rim + DVec3::Z * z, heading));
            }
        }
    }
    // Stations: A start, A end, 7 loop, B start, B end, 7 loop, C start, C end.
    let cells_i = stations.len() - 1;
    let grid = from_fn(
        "cyclic overlap (three interlocking sticks)",
        GridKind::Curvilinear,
        [cells_i, 1, 1],
        |i, j, k| {
            let (c, d) = stations[i];
            let left = DVec3::new(-d.y, d.x, 0.0);
            let sj = if j == 0 { -HALF_WIDTH } else { HALF_WIDTH };
            let sk = if k == 0 {
                -HALF_THICKNESS
            } else {
                HALF_THICKNESS
            };
            c + sj * left + DVec3::Z * sk
        },
        linear_field,
        "linear",
    );
    let a = 0u32;
    let b = LOOP_CELLS as u32 + 1;
    let c = 2 * (LOOP_CELLS as u32 + 1);
    let down = |x: DVec3| Ray {
        origin: x + DVec3::Z * 10.0,
        direction: DVec3::NEG_Z,
    };
    CyclicOverlap {
        grid,
        cells: [a, b, c],
        rays: [down(p), down(q), down(r)],
    }
}

/// A strip folded `layers` times like a meander, one cell thick: a ray along
/// −z through `ray` crosses every layer, so it enters the grid `layers`
/// times (`layers − 1` re-entries, §3.2 handles one). Layers are 1 apart
/// (centreline), 0.2 thick, 2 wide in y (2 cells); straight runs of 5 cells
/// over x ∈ [0, 5] joined by semicircular turns of 6 cells.
pub struct Serpentine {
    pub grid: CurvilinearGrid,
    pub ray: Ray,
    /// Times `ray` enters the grid: one per layer.
    pub entries: usize,
}

pub fn serpentine(layers: usize) -> Serpentine {
    const RUN_CELLS: usize = 5;
    const TURN_CELLS: usize = 6;
    const RUN_LENGTH: f64 = 5.0;
    const HALF_THICKNESS: f64 = 0.1;
    const SPACING: f64 = 1.0;
    assert!(layers >= 1, "serpentine: at least one layer");
    // Stations: centreline point and tangent, all in the xz plane.
    let mut stations: Vec<(DVec3, DVec3)> = Vec::new();
    for layer in 0..layers {
        let z = layer as f64 * SPACING;
        let forward = layer % 2 == 0;
        let t = if forward { DVec3::X } else { DVec3::NEG_X };
        // Station 0 of a run is also where the previous turn ends.
        for s in 0..=RUN_CELLS {
            let f = s as f64 / RUN_CELLS as f64;
            let x = if forward { f } else { 1.0 - f } * RUN_LENGTH;
            stations.push((DVec3::new(x, 0.0, z), t));
        }
        if layer + 1 < layers {
            // Semicircle of radius SPACING/2 around the run's end, upward.
            let cx = if forward { RUN_LENGTH } else { 0.0 };
            let centre = DVec3::new(cx, 0.0, z + SPACING / 2.0);
            for m in 1..TURN_CELLS {
                let phi = PI * m as f64 / TURN_CELLS as f64;
                // From straight down (−z) round the outside to straight up.
                let sx = if forward { 1.0 } else { -1.0 };
                let rim = DVec3::new(sx * phi.sin(), 0.0, -phi.cos()) * (SPACING / 2.0);
                let tangent = DVec3::new(sx * phi.cos(), 0.0, phi.sin());
                stations.push((centre + rim, tangent));
            }
        }
    }
    let cells_i = stations.len() - 1;
    let grid = from_fn(
        &format!("serpentine {layers} layers"),
        GridKind::Curvilinear,
        [cells_i, 2, 1],
        |i, j, k| {
            let (c, t) = stations[i];
            // Thickness direction t × ŷ keeps (t, ŷ, normal) right-handed.
            let normal = t.cross(DVec3::Y);
            let sk = if k == 0 {
                -HALF_THICKNESS
            } else {
                HALF_THICKNESS
            };
            c + DVec3::Y * j as f64 + normal * sk
        },
        linear_field,
        "linear",
    );
    Serpentine {
        grid,
        // Mid-cell in x (stations at whole x), off the top faces' diagonals.
        ray: Ray {
            origin: DVec3::new(2.5, 0.3, layers as f64 * SPACING + 10.0),
            direction: DVec3::NEG_Z,
        },
        entries: layers,
    }
}

/// `cx × cy × 1` unit cells (`cx`, `cy` even) whose top node at every odd
/// (i, j) is pushed down (into the grid) by `dent`. Every cell has exactly
/// one dented top corner; where that corner is on the top face's q0–q2
/// diagonal (cell corner (0,0) or (1,1): cells with i ≡ j mod 2, half of them)
/// the top face folds into a valley along the diagonal and the cell is
/// non-convex, by a relative violation of exactly dent / (1 + dent²) (the
/// opposite top corner lies dent/√(1+dent²) above the tilted triangle's
/// plane; the longest edge is √(1+dent²)). The other half stay convex
/// (a ridge fold). Figure 8's case, with the answer known in advance.
pub fn dented(cx: usize, cy: usize, dent: f64) -> CurvilinearGrid {
    assert!(
        cx.is_multiple_of(2) && cy.is_multiple_of(2),
        "dented: even cell counts keep every dented node interior"
    );
    from_fn(
        &format!("dented {cx}x{cy}x1 by {dent}"),
        GridKind::Curvilinear,
        [cx, cy, 1],
        |i, j, k| {
            let dented = k == 1 && i % 2 == 1 && j % 2 == 1;
            DVec3::new(
                i as f64,
                j as f64,
                k as f64 - if dented { dent } else { 0.0 },
            )
        },
        linear_field,
        "linear",
    )
}

/// The cells of `dented(cx, cy, _)` that are non-convex (i ≡ j mod 2).
pub fn dented_non_convex_cells(cx: usize, cy: usize) -> Vec<u32> {
    let mut v = Vec::new();
    for j in 0..cy {
        for i in 0..cx {
            if i % 2 == j % 2 {
                v.push((i + cx * j) as u32);
            }
        }
    }
    v
}

/// `dented` with a second layer of cells on top: the dented node plane
/// k = 1 is now interior, so the folds lie *between* cells. A layer-0 cell
/// whose top folds into a valley (i ≡ j mod 2, the cells of
/// `dented_non_convex_cells`) is left and re-entered by a grazing ray
/// without leaving the grid: §3.3's "stuck" ray, to which the GL's GL_LESS
/// pass shows its cell's first exit again, in front of it (see
/// reference/stability.md). For the layer-1 cells the same node moves
/// outward, which folds a valley where it is *off* the face's q0–q2
/// diagonal: cells i ≢ j mod 2 of layer 1 are non-convex too (16 of 32 in
/// all; tests/stress_suite.rs checks it). The top plane k = 2 is flat.
pub fn dented_interior(cx: usize, cy: usize, dent: f64) -> CurvilinearGrid {
    assert!(
        cx.is_multiple_of(2) && cy.is_multiple_of(2),
        "dented_interior: even cell counts keep every dented node interior"
    );
    from_fn(
        &format!("dented interior {cx}x{cy}x2 by {dent}"),
        GridKind::Curvilinear,
        [cx, cy, 2],
        |i, j, k| {
            let dented = k == 1 && i % 2 == 1 && j % 2 == 1;
            DVec3::new(
                i as f64,
                j as f64,
                k as f64 - if dented { dent } else { 0.0 },
            )
        },
        linear_field,
        "linear",
    )
}
