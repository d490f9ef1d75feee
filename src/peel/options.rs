//! What a frame is told besides its `FrameConfig`, three orthogonal
//! choices:
//!
//! - `RepairSet`: which of the repairs run on top of the paper's rules
//!   (what a ray does with what it sees); empty: Figure 6 literally; it
//!   and the repairs themselves are made from the table of `peel::repairs`;
//! - [`Pipeline`]: how an iteration is drawn (passes, CPU cull, scissor);
//!   no choice changes an image;
//! - [`Shortcuts`]: work a scene does not need, left out exactly.

use super::pass_state::PassCount;
use crate::integrate::IntegrationSettings;

/// The shortcuts that leave out work a scene does not need. All on by
/// default; each one can be turned off to check it changes nothing.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Shortcuts {
    /// Skip the GREATER re-entry passes when the hull is convex.
    pub reentry_only_if_possible: bool,
    /// Skip the value passes when the transfer function is constant.
    pub values_only_if_needed: bool,
    /// Skip integration when the transfer function is fully transparent.
    pub integrate_only_if_visible: bool,
    /// Use the hull for entries (not all cells) when the eye is outside.
    pub hull_entry_when_outside: bool,
}

impl Default for Shortcuts {
    fn default() -> Self {
        Shortcuts {
            reentry_only_if_possible: true,
            values_only_if_needed: true,
            integrate_only_if_visible: true,
            hull_entry_when_outside: true,
        }
    }
}

impl Shortcuts {
    pub const NONE: Shortcuts = Shortcuts {
        reentry_only_if_possible: false,
        values_only_if_needed: false,
        integrate_only_if_visible: false,
        hull_entry_when_outside: false,
    };
}

/// How a frame is drawn, on top of the paper's rules (which no option
/// changes). `Pipeline::default()` is the fast configuration;
/// [`Pipeline::LITERAL`] draws as the paper does. The integration (closed
/// form or the paper's sampling) is chosen in `IntegrationSettings`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Pipeline {
    /// One draw into two attachments per pass, or the paper's two passes.
    pub passes: PassCount,
    /// Leave out on the CPU the triangles of the active cells that are
    /// surely front faces (`cull::ExitFaceCuller`), before the GL's
    /// front-face culling sees them.
    pub cpu_cull: bool,
    /// Clear, draw and read only the bounding box of the live rays.
    pub scissor: bool,
    /// GL contexts that draw an iteration's exit pass (1: one pass on the
    /// calling thread's context). With more, the pass is split into as many
    /// bands of image rows (`peel::bands`), each drawn with the triangles
    /// that may touch its rows (the CPU cull's bounds; needs `cpu_cull` and
    /// one draw per pass): band 0 by the calling thread's context while
    /// band b is drawn by context b on a thread of its own
    /// (`peel::band_contexts`), so their vertex work and binning run side
    /// by side, and the rays of a band read are stepped while the next is
    /// drawn. Bands on one context would only add a pass's overhead per
    /// band, so there are none. The bits never depend on it.
    pub gl_contexts: usize,
    /// An iteration is drawn in bands only when its render list holds at
    /// least this many active cells (0: every iteration); a smaller draw
    /// does not pay for a pass per band. A grid with fewer cells never
    /// starts the other contexts.
    pub band_cells: usize,
}

impl Default for Pipeline {
    fn default() -> Self {
        Pipeline {
            passes: PassCount::One,
            cpu_cull: true,
            scissor: true,
            gl_contexts: DEFAULT_GL_CONTEXTS,
            band_cells: DEFAULT_BAND_CELLS,
        }
    }
}

/// The fast pipeline's GL contexts, each drawing one band of the exit
/// pass: two (docs/performance.md, "Two GL contexts": on two, Neghip's
/// frame is 15–19 % shorter at 256² and 512², LOX Post's and Blunt Fin's
/// within the noise; on one context bands only added a pass's overhead
/// per band).
pub const DEFAULT_GL_CONTEXTS: usize = 2;

/// The fast pipeline draws in bands from this many active cells in an
/// iteration's render list. Measured at 256² (docs/performance.md): from
/// 2,000 cells Neghip's frame is 20 % shorter and LOX Post's 19 iterations
/// above 2,000 cells gain nothing (a little slower); from 3,000 Neghip keeps
/// its gain (218 band passes) and LOX Post draws no band; from 4,000 Neghip
/// gains less. Blunt Fin's iterations never reach 2,000.
pub const DEFAULT_BAND_CELLS: usize = 3_000;

impl Pipeline {
    /// The paper's drawing: two passes per iteration, every triangle of
    /// every active cell to the GL, the whole image cleared and read.
    pub const LITERAL: Pipeline = Pipeline {
        passes: PassCount::Two,
        cpu_cull: false,
        scissor: false,
        gl_contexts: 1,
        band_cells: 0,
    };

    /// Whether the exit passes are drawn in bands, one per GL context (see
    /// `gl_contexts`).
    pub fn banded(&self) -> bool {
        self.gl_contexts > 1 && self.cpu_cull && self.passes == PassCount::One
    }

    /// In words, for the statistics.
    pub fn describe(&self, settings: &IntegrationSettings) -> String {
        let bands = if self.banded() {
            format!(
                ", {} bands on as many GL contexts (rays of one stepped while the next is \
                 drawn){}",
                self.gl_contexts,
                if self.band_cells > 0 {
                    format!(" from {} active cells", self.band_cells)
                } else {
                    String::new()
                }
            )
        } else {
            String::new()
        };
        format!(
            "{} per iteration, {} integration, CPU exit-face cull {}, scissor {}{bands}",
            match self.passes {
                PassCount::One => "1 draw (IDs + values)",
                PassCount::Two => "2 passes (IDs, then values)",
            },
            settings.method.name(),
            if self.cpu_cull { "on" } else { "off" },
            if self.scissor { "on" } else { "off" },
        )
    }
}
