//! A PLOT3D solution (Q file) block as read: the conserved variables per
//! node and the header. The readers in `plot3d` make it; the derived
//! scalars of `grid::q_functions` are computed from it (a type of its own
//! so that those functions need nothing else of the readers).

use super::format::Plot3dLayout;
use std::path::PathBuf;

/// One block of a PLOT3D Q file: the conserved variables per node.
#[derive(Clone, Debug)]
pub struct Plot3dSolution {
    pub path: PathBuf,
    pub layout: Plot3dLayout,
    pub block: usize,
    pub block_count: usize,
    pub dims: [usize; 3],
    /// Free-stream Mach number, angle of attack, Reynolds number, time.
    pub fsmach: f64,
    pub alpha: f64,
    pub re: f64,
    pub time: f64,
    /// The ratio of specific heats γ the derived functions use: VTK's
    /// default 1.4 for a standard Q file, the free-stream record's gaminf
    /// for an OVERFLOW file (as VTK's reader takes it).
    pub gamma: f64,
    pub rho: Vec<f64>,
    pub rho_u: Vec<f64>,
    pub rho_v: Vec<f64>,
    pub rho_w: Vec<f64>,
    /// Stagnation energy per unit volume.
    pub e: Vec<f64>,
    pub trailing_padding: usize,
}

impl Plot3dSolution {
    pub fn node_count(&self) -> usize {
        self.rho.len()
    }
    /// (i, j, k) of a linear node index, for error messages.
    pub fn node_ijk(&self, n: usize) -> [usize; 3] {
        ijk(self.dims, n)
    }
}

pub(crate) fn ijk(dims: [usize; 3], n: usize) -> [usize; 3] {
    [
        n % dims[0],
        (n / dims[0]) % dims[1],
        n / (dims[0] * dims[1]),
    ]
}
