//! Which of Mesa's software rasterisers draws the passes: llvmpipe (the
//! default on a machine without a GPU: LLVM-compiled shaders, binned 64×64
//! tiles on several threads, vertices snapped to 1/256 px) or softpipe
//! (Mesa's reference rasteriser: interpreted shaders, one thread, its own
//! triangle setup). Both ship in Debian's `libgl1-mesa-dri`
//! (`swrast_dri.so`). The paper's counts surviving a second, independent
//! rasteriser is what a regression user wants to know (docs/results.md).
//!
//! Mesa reads `GALLIUM_DRIVER` once, when the process's one EGL display is
//! initialised (`gl::context`), so the choice is made before the first
//! `GlContext`, like `LP_NUM_THREADS` (`thread_pools`): [`Rasterizer::select`]
//! puts it into the environment and refuses once the display is open.
//! `LIBGL_ALWAYS_SOFTWARE=1` goes with it, so that on a machine with a GPU
//! the named software rasteriser is used rather than the GPU's driver.
//! Every context made afterwards checks that `GL_RENDERER` names the
//! rasteriser asked for ([`Rasterizer::check_renderer`]).

use crate::error::{Error, Result};
use std::sync::OnceLock;

/// A Mesa software rasteriser (`--rasterizer`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize)]
#[cfg_attr(feature = "cli", derive(clap::ValueEnum))]
#[serde(rename_all = "lowercase")]
pub enum Rasterizer {
    Llvmpipe,
    Softpipe,
}

/// The rasteriser this process selected (None: whatever EGL gives).
static SELECTED: OnceLock<Rasterizer> = OnceLock::new();

impl Rasterizer {
    /// Mesa's name of the driver (`GALLIUM_DRIVER`, the start of `GL_RENDERER`).
    pub fn name(self) -> &'static str {
        match self {
            Rasterizer::Llvmpipe => "llvmpipe",
            Rasterizer::Softpipe => "softpipe",
        }
    }

    /// The rasteriser a `GL_RENDERER` string names, if it is one of these.
    pub fn of_renderer(renderer: &str) -> Option<Rasterizer> {
        [Rasterizer::Llvmpipe, Rasterizer::Softpipe]
            .into_iter()
            .find(|r| renderer.starts_with(r.name()))
    }

    /// Makes this rasteriser the one every GL context of the process uses:
    /// sets `GALLIUM_DRIVER` and `LIBGL_ALWAYS_SOFTWARE=1`. Call it before
    /// any other thread runs and before the first `GlContext` (the CLI's
    /// first step for `--rasterizer`); fails once the EGL display is open
    /// or when another rasteriser was selected before. Selecting the same
    /// one again is a no-op.
    pub fn select(self) -> Result<()> {
        if let Some(&chosen) = SELECTED.get() {
            return match chosen == self {
                true => Ok(()),
                false => Err(Error::setting(
                    "rasterizer",
                    "one rasteriser per process",
                    format!("{} after {}", self.name(), chosen.name()),
                )),
            };
        }
        if super::context::display_is_open() {
            return Err(Error::setting(
                "rasterizer",
                "a rasteriser chosen before the first GL context (Mesa reads GALLIUM_DRIVER once)",
                "a GL context already exists in this process",
            ));
        }
        std::env::set_var("GALLIUM_DRIVER", self.name());
        std::env::set_var("LIBGL_ALWAYS_SOFTWARE", "1");
        let _ = SELECTED.set(self);
        Ok(())
    }

    /// The rasteriser [`Rasterizer::select`] chose in this process.
    pub fn selected() -> Option<Rasterizer> {
        SELECTED.get().copied()
    }

    /// Fails when a rasteriser was selected and `renderer` (GL_RENDERER)
    /// is not it: Mesa falls back to another driver silently when the one
    /// named in `GALLIUM_DRIVER` was not built in.
    pub fn check_renderer(renderer: &str) -> Result<()> {
        match Rasterizer::selected() {
            Some(r) if Rasterizer::of_renderer(renderer) != Some(r) => {
                Err(Error::GlUnavailable(format!(
                    "the rasteriser {} was asked for (GALLIUM_DRIVER={} LIBGL_ALWAYS_SOFTWARE=1), \
                     but GL_RENDERER is \"{renderer}\": this Mesa's swrast_dri.so does not \
                     provide it (Debian: apt-get install -y libgl1-mesa-dri)",
                    r.name(),
                    r.name()
                )))
            }
            _ => Ok(()),
        }
    }
}

impl std::fmt::Display for Rasterizer {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn renderer_strings_name_their_rasteriser() {
        assert_eq!(
            Rasterizer::of_renderer("llvmpipe (LLVM 15.0.6, 256 bits)"),
            Some(Rasterizer::Llvmpipe)
        );
        assert_eq!(
            Rasterizer::of_renderer("softpipe"),
            Some(Rasterizer::Softpipe)
        );
        assert_eq!(
            Rasterizer::of_renderer("NVIDIA GeForce RTX 4090/PCIe/SSE2"),
            None
        );
    }
}
