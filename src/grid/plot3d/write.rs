//! PLOT3D writers, in any layout: how tests make files to detect, and how a
//! synthetic grid is exported for other tools (ParaView, VisIt).

use super::{Endian, Plot3dLayout, Precision};
use glam::DVec3;

/// One XYZ block to write: node dims, positions (i fastest), optional iblank.
#[derive(Clone, Copy, Debug)]
pub struct XyzBlockData<'a> {
    pub dims: [usize; 3],
    pub positions: &'a [DVec3],
    pub iblank: Option<&'a [i32]>,
}

/// One Q block to write: dims, the four header reals (fsmach, alpha, re,
/// time) and the five arrays ρ, ρu, ρv, ρw, e.
#[derive(Clone, Copy, Debug)]
pub struct QBlockData<'a> {
    pub dims: [usize; 3],
    pub header: [f64; 4],
    pub q: [&'a [f64]; 5],
}

struct Out {
    bytes: Vec<u8>,
    layout: Plot3dLayout,
}

impl Out {
    fn int(&mut self, v: i32) {
        match self.layout.endian {
            Endian::Big => self.bytes.extend_from_slice(&v.to_be_bytes()),
            Endian::Little => self.bytes.extend_from_slice(&v.to_le_bytes()),
        }
    }
    fn real(&mut self, v: f64) {
        match (self.layout.precision, self.layout.endian) {
            (Precision::F32, Endian::Big) => {
                self.bytes.extend_from_slice(&(v as f32).to_be_bytes())
            }
            (Precision::F32, Endian::Little) => {
                self.bytes.extend_from_slice(&(v as f32).to_le_bytes())
            }
            (Precision::F64, Endian::Big) => self.bytes.extend_from_slice(&v.to_be_bytes()),
            (Precision::F64, Endian::Little) => self.bytes.extend_from_slice(&v.to_le_bytes()),
        }
    }
    /// Writes one record: `body` appends the payload, markers go around it.
    fn record(&mut self, body: impl FnOnce(&mut Out)) {
        let at = self.bytes.len();
        if self.layout.record_markers {
            self.int(0); // patched below
        }
        let start = self.bytes.len();
        body(self);
        if self.layout.record_markers {
            let len = (self.bytes.len() - start) as i32;
            self.int(len);
            let word = match self.layout.endian {
                Endian::Big => len.to_be_bytes(),
                Endian::Little => len.to_le_bytes(),
            };
            self.bytes[at..at + 4].copy_from_slice(&word);
        }
    }
    fn header(&mut self, dims: &[[usize; 3]]) {
        if self.layout.multi_block {
            let n = dims.len() as i32;
            self.record(|o| o.int(n));
        } else {
            assert_eq!(
                dims.len(),
                1,
                "a single-block layout holds exactly one block"
            );
        }
        self.record(|o| {
            for d in dims {
                for &v in d {
                    o.int(v as i32);
                }
            }
        });
    }
}

/// The bytes of an XYZ file holding `blocks` in `layout`.
///
/// # Panics
/// If a block's arrays do not match its dims, if `layout.iblank` and a block
/// has no iblank, or if a single-block layout is given several blocks.
pub fn encode_xyz(layout: Plot3dLayout, blocks: &[XyzBlockData]) -> Vec<u8> {
    let mut o = Out {
        bytes: Vec::new(),
        layout,
    };
    o.header(&blocks.iter().map(|b| b.dims).collect::<Vec<_>>());
    for b in blocks {
        let n = b.dims.iter().product::<usize>();
        assert_eq!(b.positions.len(), n, "positions for dims {:?}", b.dims);
        o.record(|o| {
            for axis in 0..3 {
                for p in b.positions {
                    o.real(p[axis]);
                }
            }
            if layout.iblank {
                let ib = b.iblank.expect("an iblank layout needs iblank values");
                assert_eq!(ib.len(), n, "iblank values for dims {:?}", b.dims);
                for &v in ib {
                    o.int(v);
                }
            }
        });
    }
    o.bytes
}

/// The bytes of a Q file holding `blocks` in `layout` (`layout.iblank` is ignored).
///
/// # Panics
/// If an array does not match its block's dims, or if a single-block layout
/// is given several blocks.
pub fn encode_q(layout: Plot3dLayout, blocks: &[QBlockData]) -> Vec<u8> {
    let mut o = Out {
        bytes: Vec::new(),
        layout,
    };
    o.header(&blocks.iter().map(|b| b.dims).collect::<Vec<_>>());
    for b in blocks {
        let n = b.dims.iter().product::<usize>();
        o.record(|o| b.header.iter().for_each(|&h| o.real(h)));
        o.record(|o| {
            for a in b.q {
                assert_eq!(a.len(), n, "Q values for dims {:?}", b.dims);
                a.iter().for_each(|&v| o.real(v));
            }
        });
    }
    o.bytes
}

/// The bytes of a function file: per block its dims and `arrays.len()`,
/// then the arrays (each of the block's node count).
pub fn encode_function_file(
    layout: Plot3dLayout,
    blocks: &[([usize; 3], Vec<Vec<f64>>)],
) -> Vec<u8> {
    let mut o = Out {
        bytes: Vec::new(),
        layout,
    };
    if layout.multi_block {
        let n = blocks.len() as i32;
        o.record(|o| o.int(n));
    }
    o.record(|o| {
        for (d, arrays) in blocks {
            d.iter().for_each(|&v| o.int(v as i32));
            o.int(arrays.len() as i32);
        }
    });
    for (_, arrays) in blocks {
        o.record(|o| arrays.iter().flatten().for_each(|&v| o.real(v)));
    }
    o.bytes
}

/// The bytes of an OVERFLOW Q file (Fortran records): dims then nq, nqc;
/// per block a free-stream record (7 reals, igam, `extra` reals) and the
/// `nq` arrays.
pub fn encode_overflow_q(
    layout: Plot3dLayout,
    blocks: &[([usize; 3], Vec<Vec<f64>>)],
    nqc: i32,
    extra: usize,
) -> Vec<u8> {
    let mut o = Out {
        bytes: Vec::new(),
        layout,
    };
    if layout.multi_block {
        let n = blocks.len() as i32;
        o.record(|o| o.int(n));
    }
    let nq = blocks.first().map_or(5, |b| b.1.len()) as i32;
    o.record(|o| {
        for (d, _) in blocks {
            d.iter().for_each(|&v| o.int(v as i32));
        }
        o.int(nq);
        o.int(nqc);
    });
    for (_, arrays) in blocks {
        o.record(|o| {
            [0.8, 2.0, 1e6, 0.5, 1.4, 0.0, 300.0]
                .iter()
                .for_each(|&v| o.real(v));
            o.int(1);
            (0..extra).for_each(|e| o.real(e as f64));
        });
        o.record(|o| arrays.iter().flatten().for_each(|&v| o.real(v)));
    }
    o.bytes
}
