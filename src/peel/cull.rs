//! The CPU cull of faces that cannot be any ray's exit (§3.3, before
//! Figure 6 rows 7 and 18 hand a pass's list to the GL). Front-face
//! culling throws away about half of every active cell's triangles after
//! the GL has transformed and set them up. The culler removes beforehand,
//! on the CPU, the triangles that are front-facing by a margin no vertex
//! snapping can overturn, and those that cover no pixel centre however the
//! rasteriser snaps them, so the GL still decides every near-edge-on
//! triangle and every pixel it would have drawn.

use super::geometry::{StaticGeometry, ALL_TRIANGLES};
use glam::{DMat4, DVec4, Mat4};
use rayon::prelude::*;

/// The CPU cull of faces that cannot be any ray's exit (see module docs).
/// It removes two kinds of triangles, each one the GL would draw nothing
/// of: surely front-facing ones, and those that cover no pixel centre
/// ([`covers_no_pixel_centre`]: none in the bounding box, none inside
/// the target, or each centre of a small box outside an edge). (Triangles
/// whose pixels hold no live
/// ray could go too, since a ray reads only its own pixel; measured, they
/// are 0.3 % of the rest on the VTK views, not worth a per-iteration table.)
///
/// The GL culls a triangle of an exit pass when its window-space winding is
/// counter-clockwise (front face). The culler projects the cell's corners
/// exactly as the GL does (same f32 positions, same view-projection, in
/// f64) and removes a triangle only when twice its signed window area
/// exceeds `perimeter / 64` px². The rasteriser snaps each vertex to 1/256
/// px (at most 1/512 px per coordinate), which changes twice the area by at
/// most about `perimeter · √2/512 + 3·2/512²` px², so a removed triangle is
/// one the GL would have culled whatever the snapping, with a factor of
/// more than 2 to spare (f32 transformation errors, ~1e-7 · 256 px, are
/// far below). A cell with a corner at or behind the eye plane keeps all
/// its triangles. The mask of a cell is computed the first time it is
/// active in a frame and then reused.
#[derive(Default, Debug)]
pub struct ExitFaceCuller {
    window: DMat4,
    width: f64,
    height: f64,
    /// Per cell: the frame stamp its mask was computed for.
    stamp: Vec<u32>,
    masks: Vec<u16>,
    /// Per cell: the window y range of its corners (−∞..∞ for a cell with
    /// a corner at or behind the eye plane), which bands of rows it may
    /// touch.
    rows: Vec<[f32; 2]>,
    /// Per cell: the window area (px²) of its kept back faces, the cost
    /// model's estimate of the fragments it gives a pass.
    areas: Vec<f32>,
    epoch: u32,
    scratch: Vec<u32>,
}

/// How far beyond a triangle's window bounding box a pixel centre must lie
/// for the triangle to surely miss it: 1/64 px, eight times the most that
/// snapping to 1/256 px moves a vertex (1/512 px per coordinate), with f32
/// transformation errors (~1e-7 · 256 px) far below.
pub const PIXEL_CENTRE_MARGIN: f64 = 1.0 / 64.0;

/// Whether the triangle's window bounding box, grown by
/// [`PIXEL_CENTRE_MARGIN`], holds no pixel centre (k + ½) along x or along
/// y: then it covers no pixel whatever the fill rule, writes nothing, and
/// no ray can see it (slivers of thin boundary-layer cells, faces seen
/// edge-on, cells smaller than a pixel).
#[cfg(test)]
fn misses_every_pixel_centre(a: [f64; 2], b: [f64; 2], c: [f64; 2]) -> bool {
    (0..2).any(|axis| {
        let lo = a[axis].min(b[axis]).min(c[axis]) - PIXEL_CENTRE_MARGIN;
        let hi = a[axis].max(b[axis]).max(c[axis]) + PIXEL_CENTRE_MARGIN;
        floor(hi - 0.5) < ceil(lo - 0.5)
    })
}

/// The most pixel centres [`covers_no_pixel_centre`] tests one by one; a
/// triangle whose bounding box holds more is kept (it is larger than a few
/// pixels, and the triangles that cover none are the tiny ones).
const MAX_TESTED_CENTRES: i64 = 8;

/// How far a window vertex may be from where the rasteriser puts it, per
/// coordinate: four times the 1/512 px of snapping to 1/256 px, which also
/// covers the f32 transformation (~1e-7 · 512 px).
const VERTEX_SLACK: f64 = 1.0 / 128.0;

/// Whether the triangle a, b, c (window coordinates, `twice_area` its
/// signed doubled area) surely covers no pixel centre of the `width` ×
/// `height` target: every centre (k + ½, l + ½) of its bounding box inside
/// the target lies outside one of its edges by more than any snapping of
/// the vertices can move that edge. With A, B moved by at most s per
/// coordinate, the edge function (B − A) × (P − A) moves by at most
/// s·(|B − A|₁ + 2·|P − A|₁) + 4s² (|P − A|₁ bounded by the box's width
/// plus height), and the orientation itself only when
/// |twice_area| is within that of zero (such a sliver is kept). Where
/// this holds the GL would rasterise nothing of the triangle: leaving it
/// out changes no pixel. Tested one by one only for bounding boxes of at
/// most [`MAX_TESTED_CENTRES`] centres; a box with no centre at all (a
/// sliver between two rows or columns of centres) is decided first.
fn covers_no_pixel_centre(
    a: [f64; 2],
    b: [f64; 2],
    c: [f64; 2],
    twice_area: f64,
    width: f64,
    height: f64,
) -> bool {
    let s = VERTEX_SLACK;
    let mut range = [(0i64, 0i64); 2];
    let mut extent = 0.0;
    let mut small = true;
    for (axis, size) in [width, height].into_iter().enumerate() {
        let lo = a[axis].min(b[axis]).min(c[axis]) - PIXEL_CENTRE_MARGIN;
        let hi = a[axis].max(b[axis]).max(c[axis]) + PIXEL_CENTRE_MARGIN;
        if !(lo.is_finite() && hi.is_finite()) {
            return false;
        }
        // Centres k + ½ with lo ≤ k + ½ ≤ hi: none (`misses_every_pixel_centre`).
        let (first, last) = (ceil(lo - 0.5), floor(hi - 0.5));
        if last < first {
            return true;
        }
        small &= hi - lo <= MAX_TESTED_CENTRES as f64;
        // Inside the target.
        range[axis] = (first.max(0.0) as i64, last.min(size - 1.0) as i64);
        extent += hi - lo;
    }
    if range.iter().any(|&(first, last)| last < first) {
        return true;
    }
    if !small {
        return false;
    }
    let [(x0, x1), (y0, y1)] = range;
    if (x1 - x0 + 1) * (y1 - y0 + 1) > MAX_TESTED_CENTRES {
        return false;
    }
    let l1 = |p: [f64; 2], q: [f64; 2]| (q[0] - p[0]).abs() + (q[1] - p[1]).abs();
    if twice_area.abs() <= s * (l1(a, b) + 2.0 * l1(a, c)) + 4.0 * s * s {
        return false;
    }
    // Every centre P of the box lies within `extent` (in the 1-norm) of
    // every vertex, so each edge's slack is one number.
    let sign = twice_area.signum();
    let edges = [(a, b), (b, c), (c, a)].map(|(e0, e1)| {
        let slack = s * (l1(e0, e1) + 2.0 * extent) + 4.0 * s * s;
        (e0, [e1[0] - e0[0], e1[1] - e0[1]], slack)
    });
    for y in y0..=y1 {
        let py = y as f64 + 0.5;
        for x in x0..=x1 {
            let px = x as f64 + 0.5;
            let outside = edges
                .iter()
                .any(|&(e0, d, slack)| sign * (d[0] * (py - e0[1]) - d[1] * (px - e0[0])) < -slack);
            if !outside {
                return false;
            }
        }
    }
    true
}

/// Below this magnitude every f64 converts to i64 and back exactly
/// (2^52: from there on every f64 is an integer).
const EXACT_INTEGER_RANGE: f64 = 4_503_599_627_370_496.0;

/// `x.floor()` without a libm call where |x| < 2^52 (the baseline x86-64
/// target has no rounding instruction, and the cull takes up to 48 floors
/// and ceilings per cell); the same value but for the sign of a zero,
/// which comparisons ignore.
#[inline]
fn floor(x: f64) -> f64 {
    if x.abs() < EXACT_INTEGER_RANGE {
        let truncated = x as i64 as f64;
        if truncated > x {
            truncated - 1.0
        } else {
            truncated
        }
    } else {
        x.floor()
    }
}

/// `x.ceil()` as [`floor`] is `x.floor()`.
#[inline]
fn ceil(x: f64) -> f64 {
    if x.abs() < EXACT_INTEGER_RANGE {
        let truncated = x as i64 as f64;
        if truncated < x {
            truncated + 1.0
        } else {
            truncated
        }
    } else {
        x.ceil()
    }
}

/// Twice the signed window area above which a triangle counts as surely
/// front-facing, per pixel of its perimeter (see [`ExitFaceCuller`]).
pub const CULL_MARGIN_PER_PERIMETER: f64 = 1.0 / 64.0;

/// Whether `twice_area > CULL_MARGIN_PER_PERIMETER · perimeter` of the
/// window triangle a, b, c, the perimeter summed from three `hypot`s:
/// decided without them where the sides' cheap bounds settle it. Each
/// side's length lies between max(|dx|, |dy|) and |dx| + |dy|, and the
/// computed sums are within 1e-15 of the exact ones (a few roundings), so
/// with a relative slack of 1e-9 a decision from the bounds is the one the
/// hypot sum gives, bit for bit; only a triangle whose area lies between
/// the two bounds' margins takes the three hypot calls (they were most of
/// a cell mask's cost).
fn exceeds_cull_margin(twice_area: f64, a: [f64; 2], b: [f64; 2], c: [f64; 2]) -> bool {
    const SLACK: f64 = 1e-9;
    let sides = [
        [b[0] - a[0], b[1] - a[1]],
        [c[0] - b[0], c[1] - b[1]],
        [a[0] - c[0], a[1] - c[1]],
    ];
    let (mut longest_sum, mut taxicab_sum) = (0.0, 0.0);
    for [dx, dy] in sides {
        longest_sum += dx.abs().max(dy.abs());
        taxicab_sum += dx.abs() + dy.abs();
    }
    if twice_area > CULL_MARGIN_PER_PERIMETER * taxicab_sum * (1.0 + SLACK) {
        return true;
    }
    if twice_area <= CULL_MARGIN_PER_PERIMETER * longest_sum * (1.0 - SLACK) {
        return false;
    }
    let perimeter = sides[0][0].hypot(sides[0][1])
        + sides[1][0].hypot(sides[1][1])
        + sides[2][0].hypot(sides[2][1]);
    twice_area > CULL_MARGIN_PER_PERIMETER * perimeter
}

impl ExitFaceCuller {
    /// Starts a frame: the view-projection the GL uses and the target size.
    pub fn begin_frame(
        &mut self,
        view_projection: &Mat4,
        width: usize,
        height: usize,
        cells: usize,
    ) {
        self.window = view_projection.as_dmat4();
        self.width = width as f64;
        self.height = height as f64;
        if self.stamp.len() != cells {
            self.stamp = vec![0; cells];
            self.masks = vec![ALL_TRIANGLES; cells];
            self.rows = vec![[f32::NEG_INFINITY, f32::INFINITY]; cells];
            self.areas = vec![0.0; cells];
            self.epoch = 0;
        }
        if self.epoch == u32::MAX {
            self.stamp.iter_mut().for_each(|s| *s = 0);
            self.epoch = 0;
        }
        self.epoch += 1;
    }

    /// Computes the masks of the `cells` not yet seen this frame (in
    /// parallel; each mask depends on its cell only, so the result is the
    /// same on any number of threads).
    pub fn prepare(&mut self, geometry: &StaticGeometry, cells: &[u32]) {
        let epoch = self.epoch;
        self.scratch.clear();
        self.scratch.extend(
            cells
                .iter()
                .copied()
                .filter(|&c| self.stamp[c as usize] != epoch),
        );
        let fresh: Vec<(u16, [f32; 2], f32)> = self
            .scratch
            .par_iter()
            .map(|&c| self.exit_mask(geometry, c))
            .collect();
        for (&c, (m, rows, area)) in self.scratch.iter().zip(fresh) {
            self.stamp[c as usize] = epoch;
            self.masks[c as usize] = m;
            self.rows[c as usize] = rows;
            self.areas[c as usize] = area;
        }
    }

    /// The mask of `cell` (after `prepare`).
    #[inline]
    pub fn mask(&self, cell: u32) -> u16 {
        debug_assert_eq!(self.stamp[cell as usize], self.epoch);
        self.masks[cell as usize]
    }

    /// The window area in px² of `cell`'s kept back faces (after
    /// `prepare`; 0 for a cell with a corner behind the eye).
    #[inline]
    pub fn area(&self, cell: u32) -> f32 {
        self.areas[cell as usize]
    }

    /// Whether `cell` (after `prepare`) may cover a pixel centre of the
    /// rows `first..end`: its corners' window y range, grown by
    /// [`PIXEL_CENTRE_MARGIN`], reaches a centre y + ½ of one of them. A
    /// cell that does not covers none of their pixels, whatever the
    /// snapping, so a band of those rows can be drawn without it.
    #[inline]
    pub fn touches_rows(&self, cell: u32, first: usize, end: usize) -> bool {
        debug_assert_eq!(self.stamp[cell as usize], self.epoch);
        let [lo, hi] = self.rows[cell as usize];
        let margin = PIXEL_CENTRE_MARGIN as f32;
        lo - margin <= end as f32 - 0.5 && hi + margin >= first as f32 + 0.5
    }

    /// Bit r set: triangle r of `cell` may be an exit face (kept); the
    /// window y range of its corners; the window area of its back faces.
    fn exit_mask(&self, geometry: &StaticGeometry, cell: u32) -> (u16, [f32; 2], f32) {
        let hand = geometry.handedness[cell as usize] as usize;
        let mut window = [[0.0f64; 2]; 8];
        let everywhere = (ALL_TRIANGLES, [f32::NEG_INFINITY, f32::INFINITY], 0.0);
        for (corner, w) in window.iter_mut().enumerate() {
            let n = geometry.nodes[geometry.corner_node(cell, corner as u8)];
            let clip = self.window * DVec4::new(n[0] as f64, n[1] as f64, n[2] as f64, 1.0);
            if clip.w <= 0.0 || !clip.w.is_finite() {
                return everywhere;
            }
            *w = [
                (clip.x / clip.w + 1.0) * 0.5 * self.width,
                (clip.y / clip.w + 1.0) * 0.5 * self.height,
            ];
        }
        let (lo, hi) = window
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), w| {
                (lo.min(w[1]), hi.max(w[1]))
            });
        if !(lo.is_finite() && hi.is_finite()) {
            return everywhere;
        }
        // To f32, widened by 1/1000 px: far more than the rounding
        // (≤ 3e-5 px at 512 rows).
        let rows = [lo as f32 - 1e-3, hi as f32 + 1e-3];
        let mut mask = ALL_TRIANGLES;
        let mut back_area = 0.0;
        for (rel, tri) in geometry.corners[hand].iter().enumerate() {
            let [a, b, c] = tri.map(|k| window[k as usize]);
            let twice_area = (b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0]);
            let surely_front = twice_area > 0.0 && exceeds_cull_margin(twice_area, a, b, c);
            if surely_front || covers_no_pixel_centre(a, b, c, twice_area, self.width, self.height)
            {
                mask &= !(1 << rel);
            } else if twice_area < 0.0 {
                back_area -= 0.5 * twice_area;
            }
        }
        (mask, rows, back_area as f32)
    }

    pub fn bytes(&self) -> usize {
        4 * self.stamp.capacity()
            + 2 * self.masks.capacity()
            + 8 * self.rows.capacity()
            + 4 * self.areas.capacity()
            + 4 * self.scratch.capacity()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::grid::synthetic;
    use crate::preprocess::PeelingMesh;

    /// A sliver between two pixel-centre columns covers none of them, and
    /// one that reaches within the margin of a centre is kept.
    #[test]
    fn slivers_between_pixel_centres_are_found() {
        // x from 3.55 to 4.45: no centre (3.5 or 4.5) within 1/64 px.
        assert!(misses_every_pixel_centre(
            [3.55, 0.0],
            [4.45, 0.0],
            [4.0, 9.0]
        ));
        // x up to 4.49: 4.5 is within the margin, kept.
        assert!(!misses_every_pixel_centre(
            [3.55, 0.0],
            [4.49, 0.0],
            [4.0, 9.0]
        ));
        // Wide in x but between rows 7.5 and 8.5 in y.
        assert!(misses_every_pixel_centre(
            [0.0, 7.6],
            [20.0, 7.7],
            [10.0, 8.4]
        ));
        // A big triangle covers centres.
        assert!(!misses_every_pixel_centre(
            [0.0, 0.0],
            [10.0, 0.0],
            [0.0, 10.0]
        ));
    }

    /// A triangle said to cover no pixel centre covers none however its
    /// vertices are snapped: 20,000 random triangles of 0.05–4 px, each
    /// vertex moved by up to 1/512 px per coordinate (the rasteriser's
    /// rounding to 1/256 px) 16 times and rounded to 1/256 px, counted
    /// with every centre on an edge as covered (stricter than any fill
    /// rule). Some must be found (the test can fail both ways).
    #[test]
    fn triangles_said_to_cover_no_centre_cover_none_when_snapped() {
        let mut seed = 0x2545_F491_4F6C_DD1Du64;
        let mut next = || {
            seed ^= seed << 13;
            seed ^= seed >> 7;
            seed ^= seed << 17;
            (seed >> 11) as f64 / (1u64 << 53) as f64
        };
        let covers = |t: [[f64; 2]; 3]| {
            let area = (t[1][0] - t[0][0]) * (t[2][1] - t[0][1])
                - (t[1][1] - t[0][1]) * (t[2][0] - t[0][0]);
            if area == 0.0 {
                return false;
            }
            (0..12).any(|y| {
                (0..12).any(|x| {
                    let p = [x as f64 + 0.5, y as f64 + 0.5];
                    (0..3).all(|i| {
                        let (e0, e1) = (t[i], t[(i + 1) % 3]);
                        let e = (e1[0] - e0[0]) * (p[1] - e0[1]) - (e1[1] - e0[1]) * (p[0] - e0[0]);
                        e * area.signum() >= 0.0
                    })
                })
            })
        };
        let mut dropped = 0;
        for _ in 0..20_000 {
            let size = 0.05 + 3.95 * next();
            let centre = [4.0 + 4.0 * next(), 4.0 + 4.0 * next()];
            let t = [0, 1, 2].map(|_| {
                [
                    centre[0] + size * (next() - 0.5),
                    centre[1] + size * (next() - 0.5),
                ]
            });
            let twice_area = (t[1][0] - t[0][0]) * (t[2][1] - t[0][1])
                - (t[1][1] - t[0][1]) * (t[2][0] - t[0][0]);
            let none = covers_no_pixel_centre(t[0], t[1], t[2], twice_area, 12.0, 12.0);
            // A box with no centre is always found.
            assert!(
                none || !misses_every_pixel_centre(t[0], t[1], t[2]),
                "{t:?}"
            );
            if !none {
                continue;
            }
            dropped += 1;
            for _ in 0..16 {
                let snapped =
                    t.map(|v| v.map(|x| ((x + (next() - 0.5) / 256.0) * 256.0).round() / 256.0));
                assert!(
                    !covers(snapped),
                    "{t:?} snapped to {snapped:?} covers a centre"
                );
            }
        }
        assert!(dropped > 1_000, "only {dropped} of 20,000 found");
    }

    /// The cull keeps every triangle that faces away from the eye (an exit
    /// face) and removes only faces turned toward it or covering no pixel
    /// centre: seen straight down the z axis from +z (orthographic), a
    /// rectilinear cell's +Z face (toward the eye) goes, its −Z face (the
    /// exit) stays; the four side faces are edge-on, lines on pixel edges
    /// that cover no centre, and go too. Turned by 10° about y (+x toward
    /// −z, away from the eye), +X becomes an exit (kept) and −X faces the eye.
    #[test]
    fn cull_removes_only_faces_no_ray_can_exit_through() {
        let g = synthetic::rectilinear(1, 1, 1);
        let m = PeelingMesh::new(&g);
        let geometry = StaticGeometry::new(&g, &m);
        let ortho = Mat4::orthographic_rh_gl(-1.0, 1.0, -1.0, 1.0, -10.0, 10.0);
        let mask_of = |vp: Mat4| {
            let mut culler = ExitFaceCuller::default();
            culler.begin_frame(&vp, 64, 64, 1);
            culler.prepare(&geometry, &[0]);
            let mask = culler.mask(0);
            (mask, (ALL_TRIANGLES & !mask).count_ones())
        };
        // Paper order: −X, −Y, −Z, +X, +Y, +Z faces, two triangles each.
        let (mask, removed) = mask_of(ortho);
        assert_eq!(
            mask, 0b000000_110000,
            "only −Z, the exit, is kept: {mask:012b}"
        );
        assert_eq!(removed, 10);
        let turned = ortho * Mat4::from_rotation_y(10f32.to_radians());
        let (mask, _) = mask_of(turned);
        assert_eq!(mask & 0b110000, 0b110000, "−Z still the exit: {mask:012b}");
        assert_eq!(
            mask & 0b000011_000000,
            0b11_000000,
            "+X seen from behind: kept ({mask:012b})"
        );
        assert_eq!(
            mask & 0b000011,
            0,
            "−X faces the eye: removed ({mask:012b})"
        );
    }

    /// The bounds' shortcut decides every triangle as the three hypot
    /// calls do: random triangles of 1e-3 to 1e3 px, and slivers built to
    /// lie at the margin itself (twice their area within 1e-6 of
    /// `CULL_MARGIN_PER_PERIMETER` · perimeter, where the shortcut must
    /// fall back to hypot). Threshold: exact agreement, since any
    /// difference would change which triangles the GL gets.
    #[test]
    fn cull_margin_shortcut_agrees_with_the_hypot_sum() {
        let direct = |a: [f64; 2], b: [f64; 2], c: [f64; 2]| {
            let twice_area = (b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0]);
            let perimeter = (b[0] - a[0]).hypot(b[1] - a[1])
                + (c[0] - b[0]).hypot(c[1] - b[1])
                + (a[0] - c[0]).hypot(a[1] - c[1]);
            (
                twice_area,
                twice_area > CULL_MARGIN_PER_PERIMETER * perimeter,
            )
        };
        let mut state = 0x2545_f491_4f6c_dd1du64;
        let mut uniform = move || {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            (state >> 11) as f64 / (1u64 << 53) as f64
        };
        let (mut near, mut fallbacks) = (0, 0);
        for k in 0..200_000 {
            let scale = 10f64.powf(6.0 * uniform() - 3.0);
            let mut point = || [100.0 + scale * uniform(), 100.0 + scale * uniform()];
            let (a, b, mut c) = (point(), point(), point());
            if k % 2 == 1 {
                // c above the midpoint of ab at the height that puts twice
                // the area at the margin, times 1 ± 1e-6.
                let ab = (b[0] - a[0]).hypot(b[1] - a[1]);
                if ab == 0.0 {
                    continue;
                }
                let normal = [-(b[1] - a[1]) / ab, (b[0] - a[0]) / ab];
                // twice area = ab·h, perimeter ≈ 2·ab for a low sliver.
                let h = CULL_MARGIN_PER_PERIMETER * 2.0 * ab / ab
                    * (1.0 + 1e-6 * (2.0 * uniform() - 1.0));
                let mid = [0.5 * (a[0] + b[0]), 0.5 * (a[1] + b[1])];
                c = [mid[0] + h * normal[0], mid[1] + h * normal[1]];
                near += 1;
            }
            let (twice_area, expected) = direct(a, b, c);
            if twice_area <= 0.0 {
                continue;
            }
            let longest: f64 = [[a, b], [b, c], [c, a]]
                .iter()
                .map(|[p, q]| (q[0] - p[0]).abs().max((q[1] - p[1]).abs()))
                .sum();
            if twice_area > CULL_MARGIN_PER_PERIMETER * longest * (1.0 - 1e-9) {
                fallbacks += 1;
            }
            assert_eq!(
                exceeds_cull_margin(twice_area, a, b, c),
                expected,
                "{a:?} {b:?} {c:?}"
            );
        }
        assert!(near > 90_000 && fallbacks > 1000, "{near} {fallbacks}");
    }

    /// The cull's floor and ceiling are libm's (compared with `==`, for
    /// which −0 = 0): integers, halves, values a rounding step from an
    /// integer, both signs, the edges of the exact range and past it,
    /// infinities and NaN.
    #[test]
    fn floor_and_ceil_are_libms() {
        let mut values = vec![0.0, -0.0, 0.5, -0.5, 1.0, -1.0, 2.5, -2.5, 1e300, -1e300];
        values.extend([f64::INFINITY, f64::NEG_INFINITY, f64::MIN_POSITIVE]);
        for e in [EXACT_INTEGER_RANGE, 2.0 * EXACT_INTEGER_RANGE] {
            for v in [e, e - 0.5, e - 1.0, e + 1.0] {
                values.extend([v, -v]);
            }
        }
        for k in -600..600 {
            let x = k as f64 * 0.37;
            values.extend([x, x.floor(), x.next_up(), x.floor().next_down()]);
        }
        for x in values {
            assert!(floor(x) == x.floor(), "floor {x}: {}", floor(x));
            assert!(ceil(x) == x.ceil(), "ceil {x}: {}", ceil(x));
        }
        assert!(floor(f64::NAN).is_nan() && ceil(f64::NAN).is_nan());
    }
}
