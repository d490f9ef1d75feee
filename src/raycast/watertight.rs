//! Watertight ray–triangle intersection (Woop, Benthin, Wald, "Watertight
//! Ray/Triangle Intersection", JCGT 2013), in f64 with exact edge signs.
//!
//! The ray is moved to the origin and sheared so that it runs along +z′
//! (§3 of the paper: the dominant axis becomes z′, the two others are swapped
//! when the ray points down that axis so that the winding is preserved).
//! Every vertex is transformed once, by the same arithmetic whichever
//! triangle it belongs to; the hit test then only asks on which side of each
//! projected edge the origin lies. Two triangles sharing an edge see the
//! *same* projected endpoints, so their edge functions are exact negatives of
//! each other — that is what makes the test watertight.
//!
//! Two departures from the paper, both for exactness:
//!
//! - The paper computes the edge functions in float and falls back to double
//!   when one is 0. Here everything is f64 already, and the *sign* of each edge
//!   function comes from Shewchuk's adaptive exact `orient2d` (crate `robust`),
//!   so it is the exact sign for the rounded projected vertices.
//! - The paper counts a ray exactly on an edge as a hit of both triangles.
//!   Here ties are broken by simulation of simplicity: an edge function that
//!   is exactly 0 takes the sign it would have for the origin displaced by an
//!   infinitesimal ε·(1, δ), 0 < δ ≪ 1, in ray space. That displaced point lies
//!   on no edge, so a ray through a shared edge or vertex hits exactly one of
//!   the triangles around it in every consistently triangulated region — front
//!   faces of a cell, back faces of a cell, and the two sides of a shared face
//!   all agree. A convex cell therefore always has as many back-facing hits as
//!   front-facing ones (0 or 1), and the exit of one cell is the entry of the
//!   next.

use glam::DVec3;
use robust::{orient2d, Coord};

/// A ray re-expressed so that it starts at the origin and runs along +z′.
#[derive(Clone, Copy, Debug)]
pub struct RaySpace {
    origin: DVec3,
    kx: usize,
    ky: usize,
    kz: usize,
    shear_x: f64,
    shear_y: f64,
    scale_z: f64,
}

/// A vertex in ray space: (x, y) across the ray, z the distance along it
/// (in units of the ray's direction vector, which is unit length here).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RayVertex {
    pub x: f64,
    pub y: f64,
    pub z: f64,
}

/// Which side of a triangle the ray meets. Triangles are wound CCW seen from
/// outside their cell, so `Front` is GL's front face (the ray enters the cell,
/// dot(normal, dir) < 0) and `Back` the face it leaves through.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Facing {
    Front,
    Back,
}

/// Where a ray meets a triangle.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TriangleHit {
    /// Distance from the ray origin (may be negative: behind the origin).
    pub t: f64,
    /// Barycentric weights of the triangle's three vertices (sum 1).
    pub bary: [f64; 3],
    pub facing: Facing,
}

impl RaySpace {
    /// Woop et al. §3: pick the dominant axis kz of `dir`, the two others in
    /// cyclic order (swapped if `dir[kz]` < 0 to keep the winding), and the shear
    /// that maps `dir` to (0, 0, 1).
    pub fn new(origin: DVec3, dir: DVec3) -> RaySpace {
        let a = dir.abs();
        let kz = if a.x >= a.y && a.x >= a.z {
            0
        } else if a.y >= a.z {
            1
        } else {
            2
        };
        let mut kx = (kz + 1) % 3;
        let mut ky = (kx + 1) % 3;
        if dir[kz] < 0.0 {
            std::mem::swap(&mut kx, &mut ky);
        }
        let scale_z = 1.0 / dir[kz];
        RaySpace {
            origin,
            kx,
            ky,
            kz,
            shear_x: dir[kx] * scale_z,
            shear_y: dir[ky] * scale_z,
            scale_z,
        }
    }

    /// Translates and shears one vertex into ray space.
    #[inline]
    pub fn vertex(&self, p: DVec3) -> RayVertex {
        let a = p - self.origin;
        RayVertex {
            x: a[self.kx] - self.shear_x * a[self.kz],
            y: a[self.ky] - self.shear_y * a[self.kz],
            z: self.scale_z * a[self.kz],
        }
    }
}

/// Edge function of the directed edge p→q at the ray (the origin of ray
/// space): its approximate value and its exact sign, ties broken by the
/// infinitesimal displacement ε·(1, δ) of the origin. 0 only for an edge that
/// projects to a point.
#[inline]
fn edge(p: RayVertex, q: RayVertex) -> (f64, i8) {
    let w = orient2d(
        Coord { x: p.x, y: p.y },
        Coord { x: q.x, y: q.y },
        Coord { x: 0.0, y: 0.0 },
    );
    let sign = if w > 0.0 {
        1
    } else if w < 0.0 {
        -1
    } else if q.y != p.y {
        // E(ε(1,δ)) = ε·((q−p).x·δ − (q−p).y): the y difference decides …
        if q.y > p.y {
            -1
        } else {
            1
        }
    } else if q.x != p.x {
        // … and the x difference only for a horizontal edge.
        if q.x > p.x {
            1
        } else {
            -1
        }
    } else {
        0
    };
    (w, sign)
}

/// Intersects the ray with triangle (a, b, c) given in ray space. A hit needs
/// all three edge signs equal; the common sign is the projected winding: CCW
/// in ray space (all +) means the normal points along the ray, a back face.
#[inline]
pub fn intersect(a: RayVertex, b: RayVertex, c: RayVertex) -> Option<TriangleHit> {
    let (wa, sa) = edge(b, c);
    let (wb, sb) = edge(c, a);
    let (wc, sc) = edge(a, b);
    if sa == 0 || sa != sb || sa != sc {
        return None;
    }
    let det = wa + wb + wc;
    let bary = if det != 0.0 {
        [wa / det, wb / det, wc / det]
    } else {
        // Unreachable for exact signs (equal non-zero signs imply a non-zero
        // area); kept so that no NaN can ever leave this function.
        [1.0 / 3.0; 3]
    };
    let t = bary[0] * a.z + bary[1] * b.z + bary[2] * c.z;
    Some(TriangleHit {
        t,
        bary,
        facing: if sa > 0 { Facing::Back } else { Facing::Front },
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn hit(o: DVec3, d: DVec3, tri: [DVec3; 3]) -> Option<TriangleHit> {
        let rs = RaySpace::new(o, d.normalize());
        intersect(rs.vertex(tri[0]), rs.vertex(tri[1]), rs.vertex(tri[2]))
    }

    /// Facing agrees with dot(normal, dir) for CCW-wound triangles, for rays
    /// along every axis sign (each picks another kz and swap).
    #[test]
    fn facing_matches_normal_and_distance_is_exact() {
        let tri = [
            DVec3::new(0.0, 0.0, 0.0),
            DVec3::new(1.0, 0.0, 0.0),
            DVec3::new(0.0, 1.0, 0.0),
        ]; // normal +z
        let p = DVec3::new(0.25, 0.25, 0.0);
        for d in [
            DVec3::new(0.1, 0.2, 1.0),
            DVec3::new(0.1, 0.2, -1.0),
            DVec3::new(1.0, 0.2, 0.3),
            DVec3::new(-1.0, 0.2, 0.3),
            DVec3::new(0.3, 1.0, 0.2),
            DVec3::new(0.3, -1.0, 0.2),
        ] {
            let d = d.normalize();
            let o = p - 2.0 * d;
            let h = hit(o, d, tri).expect("ray through the interior hits");
            let expected = if d.z > 0.0 {
                Facing::Back
            } else {
                Facing::Front
            };
            assert_eq!(h.facing, expected, "dir {d}");
            // The hit lies 2 units along the ray; only rounding separates them.
            assert!((h.t - 2.0).abs() < 1e-14, "t = {}", h.t);
            let q = h.bary[0] * tri[0] + h.bary[1] * tri[1] + h.bary[2] * tri[2];
            assert!((q - p).length() < 1e-14);
        }
    }

    /// A ray exactly through a shared diagonal, a shared edge or a vertex
    /// shared by up to six triangles hits exactly one of them — seen from
    /// either side (both windings) and at a tilt. The mesh is 2×2 quads split
    /// along their (0,0)–(1,1) diagonals, as the grid's faces are; every
    /// probe point is interior to it.
    #[test]
    fn shared_edges_and_vertices_hit_exactly_once() {
        let v = |i: usize, j: usize| DVec3::new(i as f64, j as f64, 0.0);
        let mut tris = Vec::new();
        for j in 0..2 {
            for i in 0..2 {
                tris.push([v(i, j), v(i + 1, j), v(i + 1, j + 1)]);
                tris.push([v(i, j), v(i + 1, j + 1), v(i, j + 1)]);
            }
        }
        let points = [
            DVec3::new(1.0, 1.0, 0.0), // centre vertex (six triangles)
            DVec3::new(0.5, 0.5, 0.0), // diagonals
            DVec3::new(1.5, 1.5, 0.0),
            DVec3::new(0.5, 1.5, 0.0),
            DVec3::new(1.0, 0.5, 0.0), // edges between quads
            DVec3::new(0.5, 1.0, 0.0),
            DVec3::new(1.5, 1.0, 0.0),
            DVec3::new(1.0, 1.5, 0.0),
        ];
        for p in points {
            for dz in [1.0, -1.0] {
                for tilt in [
                    DVec3::ZERO,
                    DVec3::new(0.25, 0.5, 0.0),
                    DVec3::new(-0.5, 0.125, 0.0),
                ] {
                    let d = (DVec3::new(0.0, 0.0, dz) + tilt).normalize();
                    let o = p - 3.0 * d;
                    let n = tris.iter().filter(|t| hit(o, d, **t).is_some()).count();
                    assert_eq!(n, 1, "point {p} dir {d}: {n} hits");
                }
            }
        }
    }

    /// A ray in the plane of a triangle never hits it (zero projected area).
    #[test]
    fn edge_on_triangle_is_missed() {
        let tri = [
            DVec3::new(0.0, 0.0, 0.0),
            DVec3::new(1.0, 0.0, 0.0),
            DVec3::new(0.0, 0.0, 1.0),
        ];
        let d = DVec3::new(0.0, 0.0, 1.0);
        assert!(hit(DVec3::new(0.2, 0.0, -1.0), d, tri).is_none());
    }
}
