//! What a rasteriser does with vertices and edges, measured through the
//! renderer's own passes (`GridPasses`, the ID program, no culling of the
//! CCW triangles drawn): how finely it snaps a vertex (an edge at
//! x = 10.5 + δ px covers the pixel centre 10.5 only while δ snaps to 0),
//! which triangle gets a pixel centre that lies exactly on a shared edge,
//! and whether a shared edge is watertight (no pixel of either triangle
//! lost or drawn twice). Shared by tests/softpipe.rs and
//! tests/gl_context.rs, each on its process's rasteriser; docs/results.md
//! quotes the numbers.
#![allow(dead_code)]

use curvipeel::frame::{DepthFormat, ValueFormat};
use curvipeel::gl::{GlInfo, Rasterizer, NO_TRIANGLE};
use curvipeel::peel::geometry::{TriangleList, Vertex};
use curvipeel::peel::passes::GridPasses;
use curvipeel::peel::PassState;
use glam::Mat4;

/// The target: 32×32 pixels, so that window x = 16·(NDC x + 1) and every
/// edge position below (a multiple of 2⁻¹⁶ px) is exact in f32.
pub const SIDE: usize = 32;

fn ndc(window: f64) -> f32 {
    (window / (SIDE as f64 / 2.0) - 1.0) as f32
}

/// Draws CCW triangles given in window coordinates (each a list of three
/// (x, y)) and returns the ID image (a triangle's ID is its last vertex's
/// index: 3t + 2).
pub fn draw(triangles: &[[(f64, f64); 3]]) -> Vec<u32> {
    let mut vertices = Vec::new();
    let mut list = TriangleList::default();
    for t in triangles {
        for &(x, y) in t {
            list.indices.push(vertices.len() as u32);
            vertices.push(Vertex {
                position: [ndc(x), ndc(y), 0.0],
                value: 0.0,
            });
        }
    }
    let mut p = GridPasses::from_vertices(&vertices, (0.0, 1.0)).unwrap_or_else(|e| panic!("{e}"));
    p.prepare(SIDE, SIDE, DepthFormat::Depth24, ValueFormat::R32F)
        .unwrap();
    p.upload(&list).unwrap();
    p.id_pass(&Mat4::IDENTITY, PassState::OWN_CELL).unwrap();
    p.ids.clone()
}

/// The rectangle [x0, x1] × [y0, y1] as two CCW triangles.
fn rect(x0: f64, x1: f64, y0: f64, y1: f64) -> [[(f64, f64); 3]; 2] {
    [
        [(x0, y0), (x1, y0), (x1, y1)],
        [(x0, y0), (x1, y1), (x0, y1)],
    ]
}

/// The offsets δ = 2⁻ᵏ px (k = 1…16) at which a left edge at x = 10.5 + δ
/// (`vertical`, else a bottom edge at y = 10.5 + δ) still covers the pixel
/// centre at 10.5: those the rasteriser snaps back onto the centre. A
/// rasteriser that snaps vertices to 1/2ⁿ px rounds every δ < 2⁻⁽ⁿ⁺¹⁾ to 0.
pub fn offsets_snapped_away(vertical: bool) -> Vec<u32> {
    (1..=16u32)
        .filter(|&k| {
            let at = 10.5 + 0.5f64.powi(k as i32);
            let tris = match vertical {
                true => rect(at, 20.0, 4.0, 20.0),
                false => rect(4.0, 20.0, at, 20.0),
            };
            let ids = draw(&tris);
            let pixel = match vertical {
                true => 12 * SIDE + 10,
                false => 10 * SIDE + 12,
            };
            ids[pixel] != NO_TRIANGLE
        })
        .collect()
}

/// The finest snapping step 2⁻ⁿ px consistent with `offsets_snapped_away`
/// (n such that δ = 2⁻⁽ⁿ⁺¹⁾ is the largest offset still snapped away; 0
/// where none was: no snapping seen down to 2⁻¹⁶ px).
pub fn snapping_bits(snapped: &[u32]) -> u32 {
    snapped.iter().min().map_or(0, |&k| k - 1)
}

/// Two triangles covering the target, sharing the diagonal from (0, 0) to
/// (32, 32), which passes exactly through the 32 pixel centres
/// (i + 0.5, i + 0.5): how many of those each triangle got (lower right,
/// upper left), and the pixels of the target neither covered.
pub fn diagonal_ties() -> (usize, usize, usize) {
    let s = SIDE as f64;
    let lower_right = [(0.0, 0.0), (s, 0.0), (s, s)];
    let upper_left = [(0.0, 0.0), (s, s), (0.0, s)];
    let ids = draw(&[lower_right, upper_left]);
    let on_diagonal = |id: u32| (0..SIDE).filter(|&i| ids[i * SIDE + i] == id).count();
    let holes = ids.iter().filter(|&&i| i == NO_TRIANGLE).count();
    (on_diagonal(2), on_diagonal(5), holes)
}

/// A fan of 24 triangles around (16.5, 16.5), its spokes through pixel
/// centres at many slopes (0, 1, ∞ and rational ones), each triangle drawn
/// alone and the hits added: returns (holes, double hits): pixel centres
/// strictly inside the fan that no triangle covered, and pixels two
/// triangles covered. Both are 0 on a watertight rasteriser.
pub fn fan_coverage() -> (usize, usize) {
    let c = 16.5;
    // On the boundary of the square [1.5, 31.5]², in angular order: a
    // convex fan whose corners are pixel centres.
    let ring: Vec<(f64, f64)> = (0..24)
        .map(|i| {
            let a = i as f64 / 24.0 * std::f64::consts::TAU;
            let (x, y) = (a.cos(), a.sin());
            let r = 15.0 / x.abs().max(y.abs());
            (
                (c - 0.5 + r * x).round() + 0.5,
                (c - 0.5 + r * y).round() + 0.5,
            )
        })
        .collect();
    let n = ring.len();
    let mut hits = vec![0u32; SIDE * SIDE];
    for i in 0..n {
        let t = [(c, c), ring[i], ring[(i + 1) % n]];
        for (h, id) in hits.iter_mut().zip(draw(&[t])) {
            *h += u32::from(id != NO_TRIANGLE);
        }
    }
    let inside = |x: f64, y: f64| {
        (0..n).all(|i| {
            let (a, b) = (ring[i], ring[(i + 1) % n]);
            (b.0 - a.0) * (y - a.1) - (b.1 - a.1) * (x - a.0) > 0.0
        })
    };
    let holes = (0..SIDE * SIDE)
        .filter(|&p| hits[p] == 0 && inside((p % SIDE) as f64 + 0.5, (p / SIDE) as f64 + 0.5))
        .count();
    let doubles = hits.iter().filter(|&&h| h > 1).count();
    (holes, doubles)
}

/// Measures the three facts on this process's rasteriser, prints them,
/// and asserts what is known of each (the numbers docs/results.md quotes):
/// - every rasteriser: watertight shared edges (the peeling loop counts on
///   every pixel centre inside a cell's projection being covered by
///   exactly one of its faces);
/// - llvmpipe: vertices snap to 1/256 px (GL_SUBPIXEL_BITS 8: offsets up
///   to 2⁻⁹ px are rounded onto the pixel centre), centres exactly on the
///   diagonal go to the lower-right triangle;
/// - softpipe: no snapping down to 2⁻¹⁶ px (its edges are f32; it reports
///   GL_SUBPIXEL_BITS 4 all the same), centres on the diagonal go to the
///   upper-left triangle: the opposite tie rule.
pub fn check_rasteriser_facts(info: &GlInfo) {
    let (vertical, horizontal) = (offsets_snapped_away(true), offsets_snapped_away(false));
    let ties = diagonal_ties();
    let fan = fan_coverage();
    eprintln!(
        "{}: GL_SUBPIXEL_BITS {}; offsets 2^-k px snapped onto the pixel centre: x k in \
         {vertical:?}, y k in {horizontal:?}; diagonal centres: {} to the lower-right \
         triangle, {} to the upper-left, {} holes; fan: {} holes, {} double hits",
        info.renderer, info.subpixel_bits, ties.0, ties.1, ties.2, fan.0, fan.1
    );
    assert_eq!(fan, (0, 0), "{}: shared edges leak", info.renderer);
    assert_eq!((ties.0 + ties.1, ties.2), (SIDE, 0), "{}", info.renderer);
    match info.rasterizer {
        Some(Rasterizer::Llvmpipe) => {
            assert_eq!(snapping_bits(&vertical), 8, "{vertical:?}");
            assert_eq!(snapping_bits(&horizontal), 8, "{horizontal:?}");
            assert_eq!(ties.0, SIDE, "{ties:?}");
        }
        Some(Rasterizer::Softpipe) => {
            assert!(vertical.is_empty() && horizontal.is_empty());
            assert_eq!(ties.1, SIDE, "{ties:?}");
        }
        // Another driver (a GPU): watertightness is what is known.
        None => {}
    }
}
