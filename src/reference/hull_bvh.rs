//! A bounding-volume hierarchy over the outer-hull triangles: the CPU's
//! counterpart of the entry passes (§3.2, Figure 6 rows 1–9), which find
//! every front-facing hull triangle along a ray.
//!
//! The box test only prunes; the exact triangle test decides. To keep the
//! whole search watertight the box test must therefore never reject a box
//! that the ray touches, so every box is padded by a small absolute margin
//! (1e-9 of the scene size, far above the rounding of the slab test) and a
//! ray parallel to a slab is tested by exact comparison instead of division.

use crate::raycast::watertight::{intersect, Facing, RaySpace};
use glam::DVec3;

/// Triangles per leaf: a few, since the exact test is cheap next to the
/// traversal.
const LEAF_SIZE: usize = 4;

#[derive(Clone, Copy, Debug)]
struct Node {
    min: DVec3,
    max: DVec3,
    /// Leaf: first triangle in `order`; inner: index of the second child
    /// (the first child is the next node).
    index: u32,
    /// Triangles in a leaf, 0 for an inner node.
    count: u32,
}

/// One front-facing hull triangle met by a ray.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct EntryHit {
    pub t: f64,
    pub triangle: u32,
    pub bary: [f64; 3],
}

/// A BVH over triangles given by their three corner positions.
pub struct HullBvh {
    nodes: Vec<Node>,
    /// Triangle IDs in leaf order.
    order: Vec<u32>,
    /// Corner positions in leaf order (same index as `order`).
    corners: Vec<[DVec3; 3]>,
}

impl HullBvh {
    /// Builds the hierarchy by median splits along the widest axis of the
    /// triangle centroids (deterministic: ties broken by triangle ID).
    pub fn build(triangles: Vec<(u32, [DVec3; 3])>, scene_size: f64) -> HullBvh {
        let pad = 1e-9 * scene_size.max(f64::MIN_POSITIVE);
        let mut items = triangles;
        let mut nodes = Vec::with_capacity(2 * items.len() / LEAF_SIZE + 1);
        if !items.is_empty() {
            build_node(&mut items, 0, pad, &mut nodes);
        }
        HullBvh {
            nodes,
            order: items.iter().map(|t| t.0).collect(),
            corners: items.iter().map(|t| t.1).collect(),
        }
    }

    pub fn len(&self) -> usize {
        self.order.len()
    }
    pub fn is_empty(&self) -> bool {
        self.order.is_empty()
    }

    /// Every front-facing triangle that the ray meets at t ≥ 0, sorted by
    /// distance (then by triangle ID, so that the order is deterministic).
    pub fn front_hits(&self, origin: DVec3, dir: DVec3, out: &mut Vec<EntryHit>) {
        out.clear();
        if self.nodes.is_empty() {
            return;
        }
        let rs = RaySpace::new(origin, dir);
        let inv = DVec3::ONE / dir;
        let mut stack = [0u32; 64];
        let mut top = 1;
        while top > 0 {
            top -= 1;
            let at = stack[top];
            let node = self.nodes[at as usize];
            if !ray_meets_box(origin, dir, inv, node.min, node.max) {
                continue;
            }
            if node.count > 0 {
                let first = node.index as usize;
                for k in first..first + node.count as usize {
                    let [a, b, c] = self.corners[k];
                    if let Some(h) = intersect(rs.vertex(a), rs.vertex(b), rs.vertex(c)) {
                        if h.facing == Facing::Front && h.t >= 0.0 {
                            out.push(EntryHit {
                                t: h.t,
                                triangle: self.order[k],
                                bary: h.bary,
                            });
                        }
                    }
                }
            } else {
                // Inner node: first child right after it, second at `index`.
                // Median splits keep the depth at log2(n / LEAF_SIZE) + 1,
                // far below the stack size for any grid that fits in memory.
                stack[top] = node.index;
                stack[top + 1] = at + 1;
                top += 2;
            }
        }
        out.sort_by(|a, b| a.t.total_cmp(&b.t).then(a.triangle.cmp(&b.triangle)));
    }
}

fn build_node(
    items: &mut [(u32, [DVec3; 3])],
    base: usize,
    pad: f64,
    nodes: &mut Vec<Node>,
) -> u32 {
    let (mut min, mut max) = (DVec3::splat(f64::INFINITY), DVec3::splat(f64::NEG_INFINITY));
    for (_, c) in items.iter() {
        for p in c {
            min = min.min(*p);
            max = max.max(*p);
        }
    }
    let me = nodes.len() as u32;
    nodes.push(Node {
        min: min - DVec3::splat(pad),
        max: max + DVec3::splat(pad),
        index: base as u32,
        count: items.len() as u32,
    });
    if items.len() <= LEAF_SIZE {
        return me;
    }
    let centroid = |c: &[DVec3; 3]| (c[0] + c[1] + c[2]) / 3.0;
    let (mut cmin, mut cmax) = (DVec3::splat(f64::INFINITY), DVec3::splat(f64::NEG_INFINITY));
    for (_, c) in items.iter() {
        cmin = cmin.min(centroid(c));
        cmax = cmax.max(centroid(c));
    }
    let ext = cmax - cmin;
    let axis = if ext.x >= ext.y && ext.x >= ext.z {
        0
    } else if ext.y >= ext.z {
        1
    } else {
        2
    };
    items.sort_by(|a, b| {
        centroid(&a.1)[axis]
            .total_cmp(&centroid(&b.1)[axis])
            .then(a.0.cmp(&b.0))
    });
    let mid = items.len() / 2;
    let (left, right) = items.split_at_mut(mid);
    build_node(left, base, pad, nodes);
    let second = build_node(right, base + mid, pad, nodes);
    nodes[me as usize].index = second;
    nodes[me as usize].count = 0;
    me
}

/// Slab test, conservative: boxes are already padded, and an axis the ray
/// runs parallel to is tested by exact comparison of the origin.
#[inline]
fn ray_meets_box(o: DVec3, d: DVec3, inv: DVec3, min: DVec3, max: DVec3) -> bool {
    let mut t0 = 0.0f64;
    let mut t1 = f64::INFINITY;
    for a in 0..3 {
        if d[a] == 0.0 {
            if o[a] < min[a] || o[a] > max[a] {
                return false;
            }
        } else {
            let (mut near, mut far) = ((min[a] - o[a]) * inv[a], (max[a] - o[a]) * inv[a]);
            if near > far {
                std::mem::swap(&mut near, &mut far);
            }
            t0 = t0.max(near);
            t1 = t1.min(far);
            if t0 > t1 {
                return false;
            }
        }
    }
    true
}
