//! The flags that say how a frame is drawn and integrated (on top of the
//! paper's rules, which none of them changes), and how many frames are
//! rendered in one process.

use curvipeel::integrate::IntegrationMethod;
use curvipeel::peel::{PassCount, Pipeline};
use curvipeel::{Error, Result};

/// `--pipeline`: the four drawing choices below at once.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum PipelinePreset {
    /// 1 draw, closed-form, CPU cull, scissor.
    Fast,
    /// 2 passes, sampled, no CPU cull, whole image.
    Paper,
}

/// `--passes`: draws per pass.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum Passes {
    #[value(name = "1")]
    One,
    #[value(name = "2")]
    Two,
}

/// `--integration`: how a segment is integrated.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum Integration {
    ClosedForm,
    Sampled,
}

/// A switch flag's value: `on` or `off`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum OnOff {
    On,
    Off,
}

impl OnOff {
    pub fn on(self) -> bool {
        self == OnOff::On
    }
}

#[derive(clap::Args, Clone, Debug, Default)]
pub struct PipelineArgs {
    /// All of the four below at once: `fast` (the default: 1 draw, closed-form, CPU cull, scissor) or `paper` (2 passes, sampled, no CPU cull, whole image); the flags below override it.
    #[arg(long, value_enum, value_name = "fast|paper")]
    pub pipeline: Option<PipelinePreset>,
    /// Draws per pass: 1 (IDs and values into two attachments in one draw) or 2 (the paper's ID pass, then value pass).
    #[arg(long, value_enum, value_name = "1|2")]
    pub passes: Option<Passes>,
    /// Segment integration: closed-form (exact per piece of the transfer function) or sampled (the paper's §3.4 global sample grid).
    #[arg(long, value_enum, value_name = "closed-form|sampled")]
    pub integration: Option<Integration>,
    /// Leave out on the CPU the faces of the active cells that are surely front faces (the GL would cull them): on or off.
    #[arg(long, value_enum, value_name = "on|off")]
    pub cpu_cull: Option<OnOff>,
    /// Clear, draw and read only the bounding box of the live rays: on or off.
    #[arg(long, value_enum, value_name = "on|off")]
    pub scissor: Option<OnOff>,
    /// Draw each iteration's exit pass with N GL contexts, in N bands of rows, one per context, each but the first on a thread of its own, so their vertex work and binning run side by side and the rays of one band are stepped while the next is read (1: one pass on one context; needs the CPU cull and one draw per pass). With --gl-contexts every iteration is drawn in bands; the default (2 contexts) only iterations with at least --band-cells active cells. Never changes the image.
    #[arg(long, value_name = "N")]
    pub gl_contexts: Option<usize>,
    /// Draw an iteration in bands only when its render list holds at least N active cells (0: every iteration; default 3000, or 0 with --gl-contexts).
    #[arg(long, value_name = "N")]
    pub band_cells: Option<usize>,
}

impl PipelineArgs {
    /// The drawing pipeline and the integration method these flags select.
    pub fn resolve(&self) -> Result<(Pipeline, IntegrationMethod)> {
        let (mut pipeline, mut method) = match self.pipeline {
            None | Some(PipelinePreset::Fast) => {
                (Pipeline::default(), IntegrationMethod::ClosedForm)
            }
            Some(PipelinePreset::Paper) => (Pipeline::LITERAL, IntegrationMethod::Sampled),
        };
        if let Some(p) = self.passes {
            pipeline.passes = match p {
                Passes::One => PassCount::One,
                Passes::Two => PassCount::Two,
            };
        }
        if let Some(m) = self.integration {
            method = match m {
                Integration::ClosedForm => IntegrationMethod::ClosedForm,
                Integration::Sampled => IntegrationMethod::Sampled,
            };
        }
        if let Some(c) = self.cpu_cull {
            pipeline.cpu_cull = c.on();
        }
        if let Some(s) = self.scissor {
            pipeline.scissor = s.on();
        }
        match self.gl_contexts {
            Some(0) => return Err(Error::argument("--gl-contexts", "a context count ≥ 1", "0")),
            Some(n) => {
                pipeline.gl_contexts = n;
                pipeline.band_cells = 0;
            }
            None => {}
        }
        if let Some(n) = self.band_cells {
            pipeline.band_cells = n;
        }
        Ok((pipeline, method))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// `--gl-contexts N` draws every iteration in N bands (one per
    /// context), 1 in one pass; 0 is refused by name.
    #[test]
    fn gl_contexts_bring_their_bands() {
        let two = PipelineArgs {
            gl_contexts: Some(2),
            ..Default::default()
        };
        let (p, _) = two.resolve().unwrap();
        // Asked for explicitly: every iteration in bands.
        assert_eq!((p.gl_contexts, p.band_cells, p.banded()), (2, 0, true));
        let one = PipelineArgs {
            gl_contexts: Some(1),
            ..Default::default()
        };
        let (p, _) = one.resolve().unwrap();
        assert!(!p.banded());
        let zero = PipelineArgs {
            gl_contexts: Some(0),
            ..Default::default()
        };
        let e = zero.resolve().unwrap_err().to_string();
        assert!(e.contains("--gl-contexts"), "{e}");
    }

    #[test]
    fn presets_and_overrides() {
        let fast = PipelineArgs::default().resolve().unwrap();
        assert_eq!(fast, (Pipeline::default(), IntegrationMethod::ClosedForm));
        let paper = PipelineArgs {
            pipeline: Some(PipelinePreset::Paper),
            ..Default::default()
        };
        assert_eq!(
            paper.resolve().unwrap(),
            (Pipeline::LITERAL, IntegrationMethod::Sampled)
        );
        let mixed = PipelineArgs {
            pipeline: Some(PipelinePreset::Paper),
            passes: Some(Passes::One),
            cpu_cull: Some(OnOff::On),
            ..Default::default()
        };
        let (p, _) = mixed.resolve().unwrap();
        assert_eq!(
            (p.passes, p.cpu_cull, p.scissor),
            (PassCount::One, true, false)
        );
    }

    /// The values are typed: clap refuses others, naming the flag and the
    /// values it takes.
    #[test]
    fn bad_values_name_the_flag() {
        use clap::Parser;
        #[derive(clap::Parser)]
        struct Cli {
            #[command(flatten)]
            pipeline: PipelineArgs,
        }
        for (args, flag) in [
            (["x", "--passes", "3"], "--passes"),
            (["x", "--integration", "exact"], "--integration"),
            (["x", "--cpu-cull", "yes"], "--cpu-cull"),
            (["x", "--pipeline", "turbo"], "--pipeline"),
        ] {
            let e = Cli::try_parse_from(args).err().map(|e| e.to_string());
            let e = e.unwrap_or_else(|| panic!("{args:?} accepted"));
            assert!(e.contains(flag) && e.contains(args[2]), "{e}");
        }
        let ok = Cli::try_parse_from(["x", "--passes", "2", "--scissor", "off"]).unwrap();
        assert_eq!(ok.pipeline.passes, Some(Passes::Two));
        assert_eq!(ok.pipeline.scissor, Some(OnOff::Off));
    }
}
