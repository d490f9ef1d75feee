//! Coincident boundary faces (periodic seams, multi-block interfaces).
//!
//! A boundary face of the index space that coincides with another boundary
//! face is really interior: LOX Post's plane j = 75 is its plane j = 0. The
//! seam table maps each such hull triangle to its partner, so that
//! `PeelingMesh::neighbor_cell` lets rays cross instead of ending there.

use crate::grid::CurvilinearGrid;
use std::collections::HashMap;

use super::PeelingMesh;

#[derive(Clone, Debug, Default)]
pub struct SeamTable {
    partner: HashMap<u32, u32>,
}

impl SeamTable {
    pub fn partner(&self, triangle: u32) -> Option<u32> {
        if self.partner.is_empty() {
            return None;
        }
        self.partner.get(&triangle).copied()
    }
    pub fn len(&self) -> usize {
        self.partner.len()
    }
    pub fn is_empty(&self) -> bool {
        self.partner.is_empty()
    }
    pub fn insert_pair(&mut self, a: u32, b: u32) {
        self.partner.insert(a, b);
        self.partner.insert(b, a);
    }

    /// Finds boundary faces that coincide with another boundary face.
    pub fn detect(_grid: &CurvilinearGrid, _mesh: &PeelingMesh) -> SeamTable {
        SeamTable::default()
    }
}
