//! Traversal against an independent voxel walk: on a rectilinear grid the
//! cells a ray crosses follow from the plane crossings alone.

use curvipeel::frame::FrameConfig;
use curvipeel::grid::synthetic;
use curvipeel::preprocess::PeelingMesh;
use curvipeel::reference::{self, ReferenceMode};
use curvipeel::scene::{CameraSpec, TransferFunction};
use glam::DVec3;

/// The cells of an n×m×k grid of unit cells at the origin that the ray
/// o + t·d crosses, front to back: sort every crossing with a plane x = i,
/// y = j, z = k inside the box, and take the cell at the midpoint of each
/// interval between consecutive crossings (None when the ray misses).
fn voxel_walk(o: DVec3, d: DVec3, dims: [usize; 3]) -> Option<Vec<[usize; 3]>> {
    let (mut t0, mut t1) = (0.0f64, f64::INFINITY);
    for a in 0..3 {
        if d[a] == 0.0 {
            if o[a] <= 0.0 || o[a] >= dims[a] as f64 {
                return None;
            }
            continue;
        }
        let (p, q) = (-o[a] / d[a], (dims[a] as f64 - o[a]) / d[a]);
        t0 = t0.max(p.min(q));
        t1 = t1.min(p.max(q));
    }
    if t1 <= t0 {
        return None;
    }
    let mut ts = vec![t0, t1];
    for a in 0..3 {
        if d[a] != 0.0 {
            for plane in 1..dims[a] {
                let t = (plane as f64 - o[a]) / d[a];
                if t > t0 && t < t1 {
                    ts.push(t);
                }
            }
        }
    }
    ts.sort_by(f64::total_cmp);
    Some(
        ts.windows(2)
            .map(|w| {
                let p = o + 0.5 * (w[0] + w[1]) * d;
                [0, 1, 2].map(|a| (p[a].floor() as usize).min(dims[a] - 1))
            })
            .collect(),
    )
}

/// A 5×4×3 grid viewed along each axis (both directions), orthographic and
/// perspective, and at two oblique angles: every pixel's path is exactly the
/// voxel walk's cell sequence. The focal point is moved off the grid's
/// symmetry planes by an odd amount so that no pixel centre lies within
/// rounding of a grid plane or edge (there the tie-break, tested in
/// reference_watertight, picks one of two equally valid sequences).
#[test]
fn every_ray_visits_exactly_the_cells_it_crosses() {
    let dims = [5, 4, 3];
    let grid = synthetic::rectilinear(dims[0], dims[1], dims[2]);
    let mesh = PeelingMesh::new(&grid);
    let b = grid.bounds();
    let base = CameraSpec {
        focal_point: (b.center() + DVec3::new(0.0123, -0.0171, 0.0093)).to_array(),
        ..CameraSpec::framing(&b)
    };
    let mut specs = Vec::new();
    for (az, el) in [
        (0.0, 0.0),
        (180.0, 0.0),
        (90.0, 0.0),
        (-90.0, 0.0),
        (0.0, 89.0),
        (0.0, -89.0),
        (33.0, 21.0),
        (-141.0, -37.0),
    ] {
        let s = base.azimuth(az).elevation(el);
        specs.push(s);
        specs.push(CameraSpec {
            parallel_projection: true,
            ..s
        });
    }
    let tf = TransferFunction::constant([1.0; 3], 0.0);
    let mut rays = 0;
    for spec in specs {
        let config = FrameConfig::new(37, 29, spec);
        let f = reference::render(&grid, &mesh, &tf, &config, ReferenceMode::Sampled).unwrap();
        let origin = f.camera.origin;
        for py in 0..29 {
            for px in 0..37 {
                let (o, d) = f.camera.pixel_ray(px, py);
                let expected = voxel_walk(o + origin - b.min, d, dims);
                let got: Option<Vec<[usize; 3]>> = f.paths[py * 37 + px].as_ref().map(|p| {
                    p.crossings
                        .iter()
                        .map(|c| mesh.lattice.cell_coords(c.cell))
                        .collect()
                });
                assert_eq!(got, expected, "{spec:?} pixel ({px},{py})");
                rays += usize::from(expected.is_some());
            }
        }
        assert_eq!(f.summary.lost_rays, 0);
    }
    assert!(rays > 5000, "the views must show the grid ({rays} rays)");
}
