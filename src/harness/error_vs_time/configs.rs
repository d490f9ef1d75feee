//! The configurations of the error-against-time study: which knobs change
//! the error, and which change only the time.
//!
//! Knobs that change the error (each its own curve or point):
//! - the paper's sampled integration (§3.4) over Δs, as factors of the
//!   view's own sample distance (Table 1's);
//! - the closed form (no sampling error; Δs unused): its own point;
//! - the data-value target: R32F, or 8 bits (a 2004 card's RGBA8);
//! - the depth buffer: 24-bit fixed point (the paper's card) or 32F;
//! - the image size (a separate curve per size);
//! - the paper's whole configuration (`--pipeline paper`: two passes,
//!   sampled, no CPU cull, whole image), a labelled curve over Δs.
//!
//! - fast previews on the default closed-form frame: the image sample
//!   distance (the frame at ½, ¼ and ⅛ of the pixels per side, upsampled, as
//!   VTK's ray caster's `ImageSampleDistance`; `render
//!   --image-sample-distance`) and early ray termination at 0.99 (the
//!   study's frames otherwise run without it), alone and together.
//!
//! Knobs that change only the time (`--passes 2`, `--cpu-cull off`,
//! `--scissor off` on the default closed-form frame): marked so, and the
//! sweep checks that their image is bit for bit the default's.

use crate::frame::{DepthFormat, ValueFormat};
use crate::integrate::IntegrationMethod;
use crate::peel::{PassCount, Pipeline};

/// Whether a configuration's knob may change the image, or only the time.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Changes {
    Error,
    /// Only the time; the sweep verifies the image equals the default
    /// closed-form frame's of the same size.
    TimeOnly,
}

/// One configuration of the GL renderer.
#[derive(Clone, Debug, PartialEq)]
pub struct Setting {
    /// The curve it belongs to (one per curve and size in the plot).
    pub curve: &'static str,
    pub size: usize,
    pub method: IntegrationMethod,
    /// Δs as a factor of the view's own (unused by the closed form: 1).
    pub factor: f64,
    pub depth: DepthFormat,
    pub values: ValueFormat,
    pub pipeline: Pipeline,
    pub changes: Changes,
    /// Rendered at 1/k of the pixels per side and upsampled (1: not).
    pub image_sample_distance: usize,
    /// Early ray termination (1: none, the study's default).
    pub termination: f64,
}

pub const CURVE_SAMPLED: &str = "sampled";
pub const CURVE_CLOSED: &str = "closed form";
pub const CURVE_PAPER: &str = "--pipeline paper";
pub const CURVE_TWO_PASSES: &str = "time only: --passes 2";
pub const CURVE_NO_CULL: &str = "time only: --cpu-cull off";
pub const CURVE_NO_SCISSOR: &str = "time only: --scissor off";
pub const CURVE_PREVIEW: &str = "preview";

/// The previews swept: (image sample distance, termination).
pub const PREVIEWS: [(usize, f64); 5] = [(2, 1.0), (4, 1.0), (8, 1.0), (1, 0.99), (8, 0.99)];

/// The fewest pixels per side a preview is rendered at: a smaller frame
/// (⅛ of a 32-pixel image is 4 × 4) is a few blocks of colour, no preview
/// of the image, so the sweep leaves that preview out at that size.
pub const MIN_PREVIEW_SIDE: usize = 8;

/// The value/depth formats swept: the paper's (D24 + R32F here), D32F, and
/// 8-bit values.
pub const FORMATS: [(DepthFormat, ValueFormat); 3] = [
    (DepthFormat::Depth24, ValueFormat::R32F),
    (DepthFormat::Depth32F, ValueFormat::R32F),
    (DepthFormat::Depth24, ValueFormat::Unorm8),
];

/// "D24 R32F", "D32F R32F", "D24 u8".
pub fn format_name(depth: DepthFormat, values: ValueFormat) -> &'static str {
    match (depth, values) {
        (DepthFormat::Depth24, ValueFormat::R32F) => "D24 R32F",
        (DepthFormat::Depth32F, ValueFormat::R32F) => "D32F R32F",
        (DepthFormat::Depth24, ValueFormat::Unorm8) => "D24 u8",
        (DepthFormat::Depth32F, ValueFormat::Unorm8) => "D32F u8",
    }
}

/// Every configuration for `sizes` × `factors`, size by size in this order:
/// sampled (factors × formats), closed form (formats), the paper's pipeline
/// (factors, D24 R32F), and the three time-only knobs.
pub fn settings(sizes: &[usize], factors: &[f64]) -> Vec<Setting> {
    let fast = Pipeline::default();
    let base = |curve, size, method, factor, (depth, values), pipeline, changes| Setting {
        curve,
        size,
        method,
        factor,
        depth,
        values,
        pipeline,
        changes,
        image_sample_distance: 1,
        termination: 1.0,
    };
    let paper_formats = FORMATS[0];
    let mut out = Vec::new();
    for &size in sizes {
        for format in FORMATS {
            for &f in factors {
                out.push(base(
                    CURVE_SAMPLED,
                    size,
                    IntegrationMethod::Sampled,
                    f,
                    format,
                    fast,
                    Changes::Error,
                ));
            }
        }
        for format in FORMATS {
            out.push(base(
                CURVE_CLOSED,
                size,
                IntegrationMethod::ClosedForm,
                1.0,
                format,
                fast,
                Changes::Error,
            ));
        }
        for &f in factors {
            out.push(base(
                CURVE_PAPER,
                size,
                IntegrationMethod::Sampled,
                f,
                paper_formats,
                Pipeline::LITERAL,
                Changes::Error,
            ));
        }
        for (curve, pipeline) in [
            (
                CURVE_TWO_PASSES,
                Pipeline {
                    passes: PassCount::Two,
                    ..fast
                },
            ),
            (
                CURVE_NO_CULL,
                Pipeline {
                    cpu_cull: false,
                    ..fast
                },
            ),
            (
                CURVE_NO_SCISSOR,
                Pipeline {
                    scissor: false,
                    ..fast
                },
            ),
        ] {
            out.push(base(
                curve,
                size,
                IntegrationMethod::ClosedForm,
                1.0,
                paper_formats,
                pipeline,
                Changes::TimeOnly,
            ));
        }
        for (k, termination) in PREVIEWS {
            if size / k < MIN_PREVIEW_SIDE {
                continue;
            }
            out.push(Setting {
                image_sample_distance: k,
                termination,
                ..base(
                    CURVE_PREVIEW,
                    size,
                    IntegrationMethod::ClosedForm,
                    1.0,
                    paper_formats,
                    fast,
                    Changes::Error,
                )
            });
        }
    }
    out
}

/// The label of a point in the plot: (Δs factor, format), e.g. "×0.5 D24 u8";
/// the closed form "CF D24 R32F".
pub fn point_label(s: &Setting) -> String {
    let ds = match s.method {
        IntegrationMethod::ClosedForm => "CF".to_string(),
        IntegrationMethod::Sampled => format!("×{}", s.factor),
    };
    let mut label = format!("{ds} {}", format_name(s.depth, s.values));
    if s.image_sample_distance > 1 {
        label += &format!(" 1/{} px", s.image_sample_distance);
    }
    if s.termination < 1.0 {
        label += &format!(" ert {}", s.termination);
    }
    label
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_error_knob_and_every_time_knob_is_swept() {
        let s = settings(&[64, 128], &[2.0, 1.0]);
        // Per size: 2 factors × 3 formats sampled, 3 closed form, 2 paper,
        // 3 time-only, 5 previews.
        assert_eq!(s.len(), 2 * (6 + 3 + 2 + 3 + 5));
        let previews: Vec<_> = s.iter().filter(|s| s.curve == CURVE_PREVIEW).collect();
        assert_eq!(previews.len(), 10);
        assert!(previews
            .iter()
            .all(|p| p.image_sample_distance > 1 || p.termination < 1.0));
        assert_eq!(point_label(previews[4]), "CF D24 R32F 1/8 px ert 0.99");
        let time_only: Vec<_> = s
            .iter()
            .filter(|s| s.changes == Changes::TimeOnly)
            .collect();
        assert_eq!(time_only.len(), 6);
        // The time-only knobs differ from the default frame in the pipeline only.
        for t in time_only {
            assert_eq!(t.method, IntegrationMethod::ClosedForm);
            assert_ne!(t.pipeline, Pipeline::default());
            assert_eq!(format_name(t.depth, t.values), "D24 R32F");
        }
        assert!(s
            .iter()
            .any(|s| s.curve == CURVE_PAPER && s.pipeline == Pipeline::LITERAL));
        assert_eq!(point_label(&s[0]), "×2 D24 R32F");
        // At 16 px only the ½-side preview and termination alone keep 8
        // pixels per side.
        let small = settings(&[16], &[1.0]);
        let kept: Vec<_> = small.iter().filter(|s| s.curve == CURVE_PREVIEW).collect();
        assert_eq!(kept.len(), 2, "{kept:?}");
        assert!(kept
            .iter()
            .all(|p| 16 / p.image_sample_distance >= MIN_PREVIEW_SIDE));
    }
}
