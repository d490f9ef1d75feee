//! Exact ray casting through the cells of the peeling mesh, in f64: what the
//! CPU reference (`reference`) and the GL renderer's exact CPU step
//! (`peel::repairs::cpu_step`) both need, so that neither imports the other.
//!
//! - [`watertight`]: the watertight ray–triangle test (Woop, Benthin, Wald
//!   2013) with exact edge signs;
//! - [`cells`]: where a ray is: the exit of a cell beyond a distance, the
//!   cell among candidates that holds the ray, the next hull entry;
//! - [`barycentric_value`]: the data value at a point of a triangle, what
//!   GL's perspective-correct interpolation computes.

pub mod cells;
pub mod watertight;

use crate::preprocess::PeelingMesh;

/// The scalar at barycentric coordinates `bary` of `triangle` (node order
/// of `PeelingMesh::triangle_nodes`).
#[inline]
pub fn barycentric_value(
    mesh: &PeelingMesh,
    scalars: &[f32],
    triangle: u32,
    bary: [f64; 3],
) -> f64 {
    let n = mesh.triangle_nodes(triangle);
    bary[0] * scalars[n[0]] as f64 + bary[1] * scalars[n[1]] as f64 + bary[2] * scalars[n[2]] as f64
}
