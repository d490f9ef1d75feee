//! Figure 9: "Left column shows remaining cells and right column shows so
//! far accumulated image." At chosen iterations of one frame, the cells the
//! iteration renders (the active list of §3.3, drawn with the ID pass in
//! false colour per cell, exit faces as the loop draws them) beside the
//! image accumulated so far.

use super::figures::{id_image, side_by_side};
use super::views::ViewSetup;
use crate::error::{Error, Result};
use crate::frame::Image;
use crate::peel::{PassState, PeelingRenderer};
use image::RgbImage;

/// Where to stop: an iteration number, a fraction of the frame's
/// iterations, or the last one.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum StepAt {
    Iteration(usize),
    Fraction(f64),
    Final,
}

/// Parses `1,20,40,final` or `0.25,0.5,final` (a number with a point is a
/// fraction in (0, 1]).
pub fn parse_at(s: &str) -> Result<Vec<StepAt>> {
    let bad = |p: &str| {
        Error::argument(
            "--at",
            "iterations ≥ 1, fractions in (0, 1] (with a decimal point) or final, comma-separated",
            p,
        )
    };
    s.split(',')
        .map(|p| {
            let p = p.trim();
            if p.eq_ignore_ascii_case("final") {
                Ok(StepAt::Final)
            } else if p.contains('.') {
                let f: f64 = p.parse().map_err(|_| bad(p))?;
                if f > 0.0 && f <= 1.0 {
                    Ok(StepAt::Fraction(f))
                } else {
                    Err(bad(p))
                }
            } else {
                let n: usize = p.parse().map_err(|_| bad(p))?;
                if n >= 1 {
                    Ok(StepAt::Iteration(n))
                } else {
                    Err(bad(p))
                }
            }
        })
        .collect()
}

/// One step of Figure 9.
pub struct Step {
    pub iteration: usize,
    pub active_cells: usize,
    pub active_rays: usize,
    /// Remaining cells | accumulated image.
    pub panel: RgbImage,
}

/// Renders the frame of `setup` at `size`² and the panels at `at`.
pub fn steps(setup: &ViewSetup, size: usize, at: &[StepAt]) -> Result<(Vec<Step>, usize)> {
    let config = setup.config(size, size);
    let mesh = setup.mesh();
    let mut r = PeelingRenderer::new(&setup.grid, mesh)?;
    // A first frame gives the iteration count that fractions refer to (the
    // renderer is deterministic: the second frame takes the same path).
    let (_, s) = r.render(&config, &setup.transfer)?;
    let total = s.peel.iterations;
    let mut wanted: Vec<usize> = at
        .iter()
        .map(|a| match *a {
            StepAt::Iteration(n) => n.min(total),
            StepAt::Fraction(f) => ((f * total as f64).round() as usize).clamp(1, total),
            StepAt::Final => total,
        })
        .collect();
    wanted.sort_unstable();
    wanted.dedup();
    let mut captured: Vec<(usize, Vec<u32>, usize, Image)> = Vec::new();
    r.render_observed(&config, &setup.transfer, &mut |v| {
        if wanted.contains(&v.iteration) {
            captured.push((
                v.iteration,
                v.active_cells.to_vec(),
                v.active_rays,
                v.image.clone(),
            ));
        }
    })?;
    let mut out = Vec::new();
    for (iteration, cells, active_rays, image) in captured {
        let triangles = PeelingRenderer::cell_triangles(&cells);
        let (ids, _) = r.draw_triangle_ids(&config, &triangles, PassState::EXIT)?;
        let left = id_image(size, size, &ids, true);
        let right = image.to_rgb8();
        out.push(Step {
            iteration,
            active_cells: cells.len(),
            active_rays,
            panel: side_by_side(&[&left, &right], 4),
        });
    }
    Ok((out, total))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn at_parses_iterations_fractions_and_final() {
        assert_eq!(
            parse_at("1, 0.5,final").unwrap(),
            vec![StepAt::Iteration(1), StepAt::Fraction(0.5), StepAt::Final]
        );
        for bad in ["0", "1.5", "x", ""] {
            assert!(
                parse_at(bad).unwrap_err().to_string().contains("--at"),
                "{bad}"
            );
        }
    }
}
