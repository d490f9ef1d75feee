//! The scalar of a grid given without a solution: a geometric field a user
//! can see, named as such, instead of a constant that renders black.
//!
//! The field is each node's distance along the grid's longest axis (the
//! axis of the bounding box's largest extent): `p[a] − min[a]`, from 0 at
//! one end of the grid to the extent at the other. It is exact in f64 and
//! depends on positions alone, so every reader (PLOT3D without a Q file, a
//! `.vts` or `.vtk` without point data) gives the same field for the same
//! nodes, and the blocks of a multi-block scene share one field.

use super::CurvilinearGrid;
use crate::error::Result;

/// The start of every geometric scalar's name: what the output says when
/// no solution was given.
pub const NO_SOLUTION: &str = "no solution given";

/// The axis (0 = x, 1 = y, 2 = z) of the largest bounding-box extent; the
/// first of equal ones.
pub fn longest_axis(grid: &CurvilinearGrid) -> usize {
    let b = grid.bounds();
    let e = b.max - b.min;
    let mut axis = 0;
    for a in 1..3 {
        if e[a] > e[axis] {
            axis = a;
        }
    }
    axis
}

/// `grid` with its scalar replaced by each node's distance along its
/// longest axis, named "no solution given: distance along x (…)".
pub fn with_distance_along_longest_axis(
    grid: CurvilinearGrid,
    given: &str,
) -> Result<CurvilinearGrid> {
    let axis = longest_axis(&grid);
    let min = grid.bounds().min[axis];
    let scalars: Vec<f32> = grid
        .positions()
        .iter()
        .map(|p| (p[axis] - min) as f32)
        .collect();
    // Distances beyond f32 (a grid spanning 1e39 or more) cannot be drawn.
    if let Some(n) = scalars.iter().position(|v| !v.is_finite()) {
        return Err(crate::error::Error::grid(
            grid.name(),
            "node distances along the longest axis that fit in f32 (the geometric scalar of a grid \
             without a solution)",
            format!("{} at node {n}", grid.positions()[n][axis] - min),
        ));
    }
    let name = format!(
        "{NO_SOLUTION} ({given}): the geometric scalar distance along {}, the grid's longest axis",
        ["x", "y", "z"][axis]
    );
    grid.with_scalars(scalars, name)
}

/// Whether `grid`'s scalar is the geometric one of this module.
pub fn is_geometric(grid: &CurvilinearGrid) -> bool {
    grid.scalar_name().starts_with(NO_SOLUTION)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::grid::GridKind;
    use glam::DVec3;

    /// A 3×2×2 box 4 long in y: the scalar is y − min y, exactly.
    #[test]
    fn the_scalar_is_the_distance_along_the_longest_axis() {
        let mut p = Vec::new();
        for k in 0..2 {
            for j in 0..2 {
                for i in 0..3 {
                    p.push(DVec3::new(i as f64, 10.0 + 4.0 * j as f64, k as f64));
                }
            }
        }
        let g = CurvilinearGrid::new(
            "b",
            GridKind::Curvilinear,
            [3, 2, 2],
            p,
            vec![0.0; 12],
            "zero",
            None,
        )
        .unwrap();
        assert_eq!(longest_axis(&g), 1);
        let g = with_distance_along_longest_axis(g, "no Q file").unwrap();
        let want: Vec<f32> = (0..12)
            .map(|n| if (n / 3) % 2 == 1 { 4.0 } else { 0.0 })
            .collect();
        assert_eq!(g.scalars(), &want[..]);
        assert!(is_geometric(&g));
        assert!(
            g.scalar_name().contains("distance along y"),
            "{}",
            g.scalar_name()
        );
        assert!(g.scalar_name().contains("no Q file"), "{}", g.scalar_name());
    }
}
