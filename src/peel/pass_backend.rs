//! What Figure 6 asks of the GL, pass by pass (rows 02–06, 08–09, 11–16
//! and the repairs' re-passes): a render list uploaded, the region and the
//! cell filter set, a pass drawn and read back, and its readbacks.
//!
//! The frame's loop (`core`, `entry`, the repairs) sees only this
//! interface. [`GridPasses`] is it, with the GL; the replays' recording
//! and serving (`pass_log::LoggedPasses`, used only by `render --replay`
//! and the bench) wrap it, so the frame's own path carries no recording.

use super::geometry::TriangleList;
use super::pass_state::{PassCount, PassState};
use super::passes::{CellFilter, GridPasses, Readback};
use crate::error::Result;
use crate::gl::{Attachment, Region};
use glam::Mat4;

/// The passes of a frame (see the module doc).
pub trait PassBackend {
    /// Uploads the index list of the following passes (Figure 6 rows 2, 7,
    /// 18: the render list).
    fn upload(&mut self, list: &TriangleList) -> Result<()>;

    /// Restricts the following passes' clears, draws and readbacks to
    /// `region` (`None`: the whole target).
    fn set_region(&mut self, region: Option<Region>);

    /// The re-passes' cell filter (`GridPasses::set_cell_filter`); `None`
    /// restores ordinary passes.
    fn set_cell_filter(&mut self, filter: Option<CellFilter<'_>>) -> Result<()>;

    /// One draw of the uploaded list into `attachment`, read back: IDs and
    /// depth (`Ids`), data values (`Values`) or all three (`Both`).
    fn draw_and_read(&mut self, vp: &Mat4, state: PassState, attachment: Attachment) -> Result<()>;

    /// One draw into two attachments per pass, or the paper's two.
    fn pass_count(&self) -> PassCount;

    /// The last IDs, depths and values read back.
    fn readback(&self) -> Readback<'_>;

    /// The GL passes themselves, for an exit pass drawn in bands by several
    /// GL contexts (`bands`); `None` where the calls are recorded or
    /// answered from a recording (such a frame is drawn one pass per
    /// iteration on one context).
    fn for_bands(&mut self) -> Option<&mut GridPasses>;

    /// A pass: IDs (rows 4/13) and depth (rows 5/14), and, when `values`,
    /// the data values (rows 6/16), in one draw or in the paper's two
    /// (see [`PassCount`]).
    fn pass(&mut self, vp: &Mat4, state: PassState, values: bool) -> Result<()> {
        if values && self.pass_count() == PassCount::One {
            self.draw_and_read(vp, state, Attachment::Both)
        } else {
            self.draw_and_read(vp, state, Attachment::Ids)?;
            if values {
                self.draw_and_read(vp, state, Attachment::Values)?;
            }
            Ok(())
        }
    }

    /// The paper's ID pass alone (rows 3–5, 12–14).
    fn id_pass(&mut self, vp: &Mat4, state: PassState) -> Result<()> {
        self.draw_and_read(vp, state, Attachment::Ids)
    }
}

impl PassBackend for GridPasses {
    fn upload(&mut self, list: &TriangleList) -> Result<()> {
        GridPasses::upload(self, list)
    }

    fn set_region(&mut self, region: Option<Region>) {
        GridPasses::set_region(self, region)
    }

    fn set_cell_filter(&mut self, filter: Option<CellFilter<'_>>) -> Result<()> {
        GridPasses::set_cell_filter(self, filter)
    }

    fn draw_and_read(&mut self, vp: &Mat4, state: PassState, attachment: Attachment) -> Result<()> {
        GridPasses::draw_and_read(self, vp, state, attachment)
    }

    fn pass_count(&self) -> PassCount {
        GridPasses::pass_count(self)
    }

    fn readback(&self) -> Readback<'_> {
        GridPasses::readback(self)
    }

    fn for_bands(&mut self) -> Option<&mut GridPasses> {
        Some(self)
    }
}
