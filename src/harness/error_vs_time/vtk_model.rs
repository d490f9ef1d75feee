//! A brute-force reference of VTK's own model, for the second panel:
//! what VTK's unstructured-grid mappers integrate, computed without their
//! shortcuts.
//!
//! **VTK's model.** `vtkDataSetTriangleFilter` splits each hexahedron of a
//! structured grid into 5 tetrahedra, and the mappers interpolate the
//! scalar linearly inside each. The split alternates with the cell: the
//! central tetrahedron is spanned by the cell's 4 nodes whose grid index
//! i + j + k is even, and each of the other 4 nodes makes a corner
//! tetrahedron with its 3 edge neighbours (read off VTK 9.7's filter on a
//! 3×3×3 grid; checked on every run against VTK's own `vtkProbeFilter` at
//! points along a handful of rays, [`probe_points`] / [`check_probe`]).
//! The transfer function is VTK's: extinction τ(s) per world unit, linear
//! in s between its points ([`VtkTransfer`]), colour linear in s, emission
//! C·τ, front to back over black.
//!
//! **Why here, in Rust.** The project's own tetrahedral split
//! (`preprocess::tetra`, Kuhn's 6 tetrahedra around the 000–111 diagonal,
//! chosen to match §3.1's face diagonals) is not VTK's 5, so it cannot
//! stand in. A probe of VTK's interpolant at 256² × 4,000 points
//! (`vtkProbeFilter`, 262 M points) would take many minutes per dataset on
//! two cores; here each sample is located by the exact reference's cell
//! walk (no point location), so a frame takes seconds.
//!
//! **Sampling.** Each pixel's ray (through the pixel centre) is sampled at
//! [`STEPS`] midpoints spread evenly from where it first enters the grid to
//! where it last leaves it; samples in gaps between entries add nothing.
//! A sample is interpolated in the tetrahedron of its cell that holds it;
//! where VTK splits a non-planar face along the other diagonal than the
//! cell walk's faces, a sample in the sliver between the two is
//! extrapolated from the nearest tetrahedron of its cell (a difference of
//! second order in the cell size).

use crate::frame::Image;
use crate::grid::CurvilinearGrid;
use crate::preprocess::PeelingMesh;
use crate::reference::ReferenceFrame;
use crate::scene::TransferFunction;
use glam::{DMat3, DVec3};
use rayon::prelude::*;

/// Samples per ray.
pub const STEPS: usize = 4000;

/// VTK's transfer function: extinction per world unit and colour, both
/// linear in the scalar between their points.
#[derive(Clone, Debug, PartialEq)]
pub struct VtkTransfer {
    pub opacity_points: Vec<(f64, f64)>,
    pub color_points: Vec<(f64, [f64; 3])>,
}

/// Points inserted into each piece of curvipeel's opacity table where the
/// opacity varies: curvipeel's extinction κ = −ln(1 − a)/ℓ is not linear in
/// s where a is, VTK's is; 16 sub-pieces keep the two within a few 1e-3 of
/// κ except next to a = 1.
pub const SUBPIECES: usize = 16;

/// The highest opacity mapped: a = 1 has infinite extinction, which VTK
/// cannot hold; a is capped at 1 − 1e-4 (κ = 9.2/ℓ).
pub const MAX_OPACITY: f64 = 1.0 - 1e-4;

impl VtkTransfer {
    /// VTK's transfer function for curvipeel's `tf` (VTK's
    /// ScalarOpacityUnitDistance is 1: τ is per world unit).
    pub fn from_curvipeel(tf: &TransferFunction) -> VtkTransfer {
        let kappa = |s: f64| -(1.0 - tf.opacity(s).min(MAX_OPACITY)).ln() / tf.unit_length;
        let mut opacity_points = Vec::new();
        for w in tf.opacity_points.windows(2) {
            let ((s0, a0), (s1, a1)) = (w[0], w[1]);
            let n = if a0 == a1 || s1 <= s0 { 1 } else { SUBPIECES };
            for k in 0..n {
                let s = s0 + (s1 - s0) * k as f64 / n as f64;
                opacity_points.push((s, kappa(s)));
            }
        }
        let last = tf.opacity_points[tf.opacity_points.len() - 1].0;
        opacity_points.push((last, kappa(last)));
        VtkTransfer {
            opacity_points,
            color_points: tf.rgb_points.clone(),
        }
    }

    pub fn tau(&self, s: f64) -> f64 {
        lerp(&self.opacity_points, s, |a, b, t| a + t * (b - a))
    }

    pub fn color(&self, s: f64) -> [f64; 3] {
        lerp(&self.color_points, s, |a, b, t| {
            std::array::from_fn(|c| a[c] + t * (b[c] - a[c]))
        })
    }
}

fn lerp<T: Copy>(points: &[(f64, T)], x: f64, mix: impl Fn(T, T, f64) -> T) -> T {
    let i = points.partition_point(|p| p.0 <= x);
    if i == 0 {
        return points[0].1;
    }
    if i == points.len() {
        return points[points.len() - 1].1;
    }
    let ((x0, y0), (x1, y1)) = (points[i - 1], points[i]);
    mix(y0, y1, if x1 > x0 { (x - x0) / (x1 - x0) } else { 1.0 })
}

/// The 5 tetrahedra of a cell as indices into its 8 nodes in binary order
/// (n = di + 2·dj + 4·dk), for a cell whose node 0 has grid index
/// i + j + k of parity `parity`: first the central one (the nodes of even
/// i + j + k), then one per node of odd i + j + k with its edge neighbours.
pub fn vtk_tets(parity: usize) -> [[usize; 4]; 5] {
    let even: Vec<usize> = (0..8usize)
        .filter(|&n| (n.count_ones() as usize + parity).is_multiple_of(2))
        .collect();
    let odd: Vec<usize> = (0..8usize)
        .filter(|&n| (n.count_ones() as usize + parity) % 2 == 1)
        .collect();
    let corner = |n: usize| [n, n ^ 1, n ^ 2, n ^ 4];
    [
        [even[0], even[1], even[2], even[3]],
        corner(odd[0]),
        corner(odd[1]),
        corner(odd[2]),
        corner(odd[3]),
    ]
}

/// One cell, ready to interpolate: per tetrahedron its first vertex, the
/// inverse of its edge matrix (None when flat) and its 4 scalars.
struct CellTets {
    tets: [(DVec3, Option<DMat3>, [f64; 4]); 5],
}

impl CellTets {
    /// `flip`: the other parity's split (the check's contrast).
    fn new(
        grid: &CurvilinearGrid,
        mesh: &PeelingMesh,
        cell: u32,
        origin: DVec3,
        flip: bool,
    ) -> CellTets {
        let nodes = mesh.cell_nodes(cell);
        let [i, j, k] = mesh.lattice.cell_coords(cell);
        let pos = grid.positions();
        let scalars = grid.scalars();
        let tets = vtk_tets((i + j + k + flip as usize) % 2).map(|t| {
            let v = t.map(|n| pos[nodes[n]] - origin);
            let m = DMat3::from_cols(v[1] - v[0], v[2] - v[0], v[3] - v[0]);
            let det = m.determinant();
            let scale = (v[1] - v[0]).length() * (v[2] - v[0]).length() * (v[3] - v[0]).length();
            let inverse = (det.abs() > 1e-12 * scale && scale > 0.0).then(|| m.inverse());
            (v[0], inverse, t.map(|n| scalars[nodes[n]] as f64))
        });
        CellTets { tets }
    }

    /// The scalar at `p` (relative to the frame's origin).
    fn value(&self, p: DVec3) -> f64 {
        let mut best = (f64::NEG_INFINITY, 0.0);
        for (v0, inverse, s) in &self.tets {
            let Some(inv) = inverse else { continue };
            let l = *inv * (p - *v0);
            let bary = [1.0 - l.x - l.y - l.z, l.x, l.y, l.z];
            let inside = bary.iter().copied().fold(f64::INFINITY, f64::min);
            if inside > best.0 {
                let value = bary.iter().zip(s).map(|(b, s)| b * s).sum();
                best = (inside, value);
                if inside >= 0.0 {
                    break;
                }
            }
        }
        best.1
    }
}

/// A probe point: its position (world), the scalar of VTK's interpolant
/// there, and the scalar with the opposite parity's split (the contrast).
pub type ProbePoint = (DVec3, f64, f64);

/// The probe point at distance `t` along pixel `pixel`'s ray of `frame`, or
/// `None` outside the grid (by the cell walk).
fn sample_value(
    grid: &CurvilinearGrid,
    mesh: &PeelingMesh,
    frame: &ReferenceFrame,
    pixel: usize,
    t: f64,
) -> Option<ProbePoint> {
    let path = frame.paths[pixel].as_ref()?;
    let c = path
        .crossings
        .iter()
        .find(|c| c.t_in <= t && t <= c.t_out)?;
    let (o, d) = frame
        .camera
        .pixel_ray(pixel % frame.image.width, pixel / frame.image.width);
    let p = o + d * t;
    let value = |flip| CellTets::new(grid, mesh, c.cell, frame.camera.origin, flip).value(p);
    Some((p + frame.camera.origin, value(false), value(true)))
}

/// The image of VTK's model for the pixels and paths of `frame` (the exact
/// reference with every entry and its paths kept).
pub fn render(
    grid: &CurvilinearGrid,
    mesh: &PeelingMesh,
    frame: &ReferenceFrame,
    tf: &VtkTransfer,
) -> Image {
    let (w, h) = (frame.image.width, frame.image.height);
    let rgba: Vec<[f32; 4]> = (0..w * h)
        .into_par_iter()
        .map(|pixel| {
            let Some(path) = frame.paths[pixel]
                .as_ref()
                .filter(|p| !p.crossings.is_empty())
            else {
                return [0.0; 4];
            };
            let t0 = path
                .crossings
                .iter()
                .map(|c| c.t_in)
                .fold(f64::INFINITY, f64::min);
            let t1 = path
                .crossings
                .iter()
                .map(|c| c.t_out)
                .fold(f64::NEG_INFINITY, f64::max);
            let step = (t1 - t0) / STEPS as f64;
            let (o, d) = frame.camera.pixel_ray(pixel % w, pixel / w);
            let mut crossings: Vec<_> = path.crossings.clone();
            crossings.sort_by(|a, b| a.t_in.total_cmp(&b.t_in));
            let (mut color, mut transparency) = ([0.0f64; 3], 1.0f64);
            let mut c = 0;
            let mut cell: Option<(u32, CellTets)> = None;
            for k in 0..STEPS {
                let t = t0 + (k as f64 + 0.5) * step;
                while c < crossings.len() && crossings[c].t_out < t {
                    c += 1;
                }
                if c == crossings.len() {
                    break;
                }
                if crossings[c].t_in > t {
                    continue; // a gap between two entries
                }
                let id = crossings[c].cell;
                if cell.as_ref().is_none_or(|(cid, _)| *cid != id) {
                    cell = Some((
                        id,
                        CellTets::new(grid, mesh, id, frame.camera.origin, false),
                    ));
                }
                let s = cell.as_ref().expect("set above").1.value(o + d * t);
                let alpha = 1.0 - (-tf.tau(s) * step).exp();
                let rgb = tf.color(s);
                for (acc, c) in color.iter_mut().zip(rgb) {
                    *acc += transparency * alpha * c;
                }
                transparency *= 1.0 - alpha;
            }
            [
                color[0] as f32,
                color[1] as f32,
                color[2] as f32,
                (1.0 - transparency) as f32,
            ]
        })
        .collect();
    Image {
        width: w,
        height: h,
        rgba,
    }
}

/// Points for the check against VTK's probe: `per_ray` points spread along
/// each of the rays of an `n`×`n` lattice of pixels that hit the grid, with
/// this module's interpolated value at each.
pub fn probe_points(
    grid: &CurvilinearGrid,
    mesh: &PeelingMesh,
    frame: &ReferenceFrame,
    n: usize,
    per_ray: usize,
) -> Vec<ProbePoint> {
    let (w, h) = (frame.image.width, frame.image.height);
    let mut out = Vec::new();
    for a in 0..n {
        for b in 0..n {
            let pixel = ((2 * b + 1) * h / (2 * n)) * w + (2 * a + 1) * w / (2 * n);
            let Some(path) = frame.paths[pixel]
                .as_ref()
                .filter(|p| !p.crossings.is_empty())
            else {
                continue;
            };
            let t0 = path
                .crossings
                .iter()
                .map(|c| c.t_in)
                .fold(f64::INFINITY, f64::min);
            let t1 = path
                .crossings
                .iter()
                .map(|c| c.t_out)
                .fold(f64::NEG_INFINITY, f64::max);
            for k in 0..per_ray {
                let t = t0 + (t1 - t0) * (k as f64 + 0.5) / per_ray as f64;
                out.extend(sample_value(grid, mesh, frame, pixel, t));
            }
        }
    }
    out
}

/// How this module's interpolant agrees with VTK's probe at the points of
/// [`probe_points`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ProbeCheck {
    /// Points VTK found inside the grid.
    pub inside: usize,
    /// Share of them within the tolerance of VTK's value: with VTK's split,
    /// and with the opposite parity's (what a wrong split would give).
    pub share: f64,
    pub share_flipped: f64,
    /// The largest difference with VTK's split.
    pub max: f64,
}

pub fn check_probe(ours: &[ProbePoint], vtk: &[(f64, bool)], tolerance: f64) -> ProbeCheck {
    let inside: Vec<(&ProbePoint, f64)> = ours
        .iter()
        .zip(vtk)
        .filter(|(_, v)| v.1)
        .map(|(p, v)| (p, v.0))
        .collect();
    let share = |pick: &dyn Fn(&ProbePoint) -> f64| {
        let within = inside
            .iter()
            .filter(|(p, v)| (pick(p) - v).abs() <= tolerance)
            .count();
        if inside.is_empty() {
            0.0
        } else {
            within as f64 / inside.len() as f64
        }
    };
    ProbeCheck {
        inside: inside.len(),
        share: share(&|p| p.1),
        share_flipped: share(&|p| p.2),
        max: inside
            .iter()
            .map(|(p, v)| (p.1 - v).abs())
            .fold(0.0, f64::max),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_five_tets_fill_the_cell_and_alternate() {
        for parity in 0..2 {
            let tets = vtk_tets(parity);
            // Unit cube volumes: the central tet 1/3, each corner 1/6.
            let corner =
                |n: usize| DVec3::new((n & 1) as f64, ((n >> 1) & 1) as f64, (n >> 2) as f64);
            let vol: f64 = tets
                .iter()
                .map(|t| {
                    let v = t.map(corner);
                    ((v[1] - v[0]).dot((v[2] - v[0]).cross(v[3] - v[0])) / 6.0).abs()
                })
                .sum();
            assert!((vol - 1.0).abs() < 1e-12, "parity {parity}: volume {vol}");
        }
        // VTK 9.7 on a 3×3×3 grid: cell (0,0,0)'s central tet holds node
        // 000, cell (1,0,0)'s does not (its node 0 has odd i + j + k).
        assert!(vtk_tets(0)[0].contains(&0));
        assert!(!vtk_tets(1)[0].contains(&0));
    }

    #[test]
    fn curvipeels_extinction_is_mapped_where_it_varies() {
        let tf = TransferFunction {
            rgb_points: vec![(0.0, [1.0, 0.0, 0.0]), (1.0, [0.0, 0.0, 1.0])],
            opacity_points: vec![(0.0, 0.0), (1.0, 0.5)],
            unit_length: 2.0,
        };
        let v = VtkTransfer::from_curvipeel(&tf);
        assert_eq!(v.opacity_points.len(), SUBPIECES + 1);
        // At the points, τ = −ln(1 − a)/ℓ exactly; between them within 1e-3.
        assert!((v.tau(1.0) - 2f64.ln() / 2.0).abs() < 1e-15);
        let kappa = |s: f64| -(1.0 - 0.5 * s).ln() / 2.0;
        for k in 0..100 {
            let s = k as f64 / 99.0;
            assert!((v.tau(s) - kappa(s)).abs() < 1e-3 * kappa(1.0), "{s}");
        }
    }
}
