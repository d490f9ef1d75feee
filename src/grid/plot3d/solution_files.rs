//! The PLOT3D files beside XYZ and standard Q that VTK's
//! `vtkMultiBlockPLOT3DReader` reads, decoded with the layout (byte order,
//! precision, record markers, block-count word) detected for their XYZ file:
//!
//! - **OVERFLOW Q** (VTK reads it when the dims record holds two more ints):
//!   `[block count]`, the record `ni nj nk` per block then `nq nqc`; per
//!   block a free-stream record (fsmach, alpha, re, time, gaminf, beta,
//!   tinf as reals, igam as an int, then more reals: its length gives how
//!   many) and one record of `nq` arrays: ρ, ρu, ρv, ρw, e, then (nq ≥ 6)
//!   γ, `nqc` species densities and turbulence quantities.
//! - **function files** (`.f`): `[block count]`, the record `ni nj nk nf`
//!   per block, then per block one record of `nf` arrays.
//!
//! Every length is checked against the file before anything is read or
//! allocated; errors name the file, what was expected and what was found.

use super::{decode_reals, dims_str, Plot3dLayout, Plot3dSolution};
use crate::error::{Error, Result};
use std::path::Path;

struct Records<'a> {
    path: &'a Path,
    bytes: &'a [u8],
    layout: Plot3dLayout,
    pos: usize,
    what: &'static str,
}

impl<'a> Records<'a> {
    fn int(&self, at: usize) -> i32 {
        let b: [u8; 4] = self.bytes[at..at + 4].try_into().expect("checked length");
        match self.layout.endian {
            super::Endian::Big => i32::from_be_bytes(b),
            super::Endian::Little => i32::from_le_bytes(b),
        }
    }

    /// The next record's payload; with markers its length is the marker's
    /// (checked against `expect` when given, and against the file).
    fn record(&mut self, expect: Option<usize>, name: &str) -> Result<&'a [u8]> {
        let left = self.bytes.len() - self.pos;
        let len = if self.layout.record_markers {
            if left < 4 {
                return Err(self.error(
                    format!("the record marker of {name}"),
                    "the end of the file",
                ));
            }
            let m = self.int(self.pos);
            let len = usize::try_from(m)
                .ok()
                .filter(|&l| l + 8 <= left)
                .ok_or_else(|| {
                    self.error(
                        format!("a record marker of {name} within the {left} bytes left"),
                        format!("{m} at byte {}", self.pos),
                    )
                })?;
            if let Some(e) = expect.filter(|&e| e != len) {
                return Err(self.error(
                    format!("a record of {e} bytes for {name}"),
                    format!("{len} at byte {}", self.pos),
                ));
            }
            let end = self.int(self.pos + 4 + len);
            if end != m {
                return Err(self.error(
                    format!("the trailing marker {m} of {name}"),
                    format!("{end} at byte {}", self.pos + 4 + len),
                ));
            }
            self.pos += 4;
            len
        } else {
            match expect {
                Some(e) if e <= left => e,
                Some(e) => {
                    return Err(self.error(
                        format!("{e} bytes for {name}"),
                        format!("{left} bytes left"),
                    ))
                }
                None => {
                    return Err(self.error(
                        format!("Fortran record markers around {name}"),
                        "a file without them",
                    ))
                }
            }
        };
        let payload = &self.bytes[self.pos..self.pos + len];
        self.pos += len + if self.layout.record_markers { 4 } else { 0 };
        Ok(payload)
    }

    fn error(&self, expected: impl Into<String>, found: impl Into<String>) -> Error {
        Error::format(
            self.path,
            format!("{}: {}", self.what, expected.into()),
            found.into(),
        )
    }

    fn block_count(&mut self, blocks: usize) -> Result<()> {
        if self.layout.multi_block {
            let r = self.record(Some(4), "the block count")?;
            let n = self.int(self.pos - r.len() - if self.layout.record_markers { 4 } else { 0 });
            if n as i64 != blocks as i64 {
                return Err(self.error(
                    format!("{blocks} blocks, as the XYZ file holds"),
                    format!("{n}"),
                ));
            }
        }
        Ok(())
    }

    /// The dims of each block (then `extra` more ints), checked against the XYZ dims.
    fn dims(&mut self, xyz: &[[usize; 3]], per_block: usize, extra: usize) -> Result<Vec<i32>> {
        let len = 4 * (per_block * xyz.len() + extra);
        let r = self.record(Some(len), "the dims record")?;
        let start = self.pos - len - if self.layout.record_markers { 4 } else { 0 };
        let _ = r;
        let ints: Vec<i32> = (0..len / 4).map(|w| self.int(start + 4 * w)).collect();
        for (b, d) in xyz.iter().enumerate() {
            let got = &ints[per_block * b..per_block * b + 3];
            if got.iter().zip(d).any(|(&g, &x)| g as i64 != x as i64) {
                return Err(self.error(
                    format!("the XYZ dims {} of block {b}", dims_str(*d)),
                    format!("{} {} {}", got[0], got[1], got[2]),
                ));
            }
        }
        Ok(ints)
    }

    fn arrays(&mut self, count: usize, n: usize, name: &str) -> Result<Vec<Vec<f64>>> {
        let p = self.layout.precision.bytes();
        let len = count
            .checked_mul(n)
            .and_then(|v| v.checked_mul(p))
            .filter(|&l| l <= self.bytes.len())
            .ok_or_else(|| {
                self.error(
                    format!("{count} arrays of {n} values for {name}"),
                    "more bytes than the file holds",
                )
            })?;
        let data = self.record(Some(len), name)?;
        Ok(data
            .chunks_exact(n * p)
            .map(|a| {
                let mut v = Vec::new();
                decode_reals(a, self.layout.precision, self.layout.endian, &mut v);
                v
            })
            .collect())
    }
}

/// Whether `bytes` (a Q file in `layout`) has OVERFLOW's dims record: the
/// first record after the block count holds 3 ints per block plus 2.
pub fn is_overflow_q(bytes: &[u8], layout: Plot3dLayout, blocks: usize) -> bool {
    if !layout.record_markers {
        return false;
    }
    let mut r = Records {
        path: Path::new(""),
        bytes,
        layout,
        pos: 0,
        what: "",
    };
    if r.block_count(blocks).is_err() || r.pos + 4 > bytes.len() {
        return false;
    }
    r.int(r.pos) as i64 == (4 * (3 * blocks + 2)) as i64
}

/// Reads an OVERFLOW Q file whose XYZ file has `layout` and block dims `xyz`.
pub fn read_overflow_q(
    path: &Path,
    bytes: &[u8],
    layout: Plot3dLayout,
    xyz: &[[usize; 3]],
) -> Result<Vec<Plot3dSolution>> {
    let mut r = Records {
        path,
        bytes,
        layout,
        pos: 0,
        what: "an OVERFLOW PLOT3D Q file",
    };
    r.block_count(xyz.len())?;
    let ints = r.dims(xyz, 3, 2)?;
    let (nq, nqc) = (ints[3 * xyz.len()], ints[3 * xyz.len() + 1]);
    if nq < 5 || nqc < 0 || nqc > nq {
        return Err(r.error("nq ≥ 5 and 0 ≤ nqc ≤ nq", format!("nq {nq}, nqc {nqc}")));
    }
    let p = layout.precision.bytes();
    let mut out = Vec::with_capacity(xyz.len());
    for (b, &dims) in xyz.iter().enumerate() {
        let props = r.record(None, "the free-stream record")?;
        // 7 reals, igam (an int), then more reals: at least the 7 and the int.
        if props.len() < 7 * p + 4 || (props.len() - 4) % p != 0 {
            return Err(r.error(
                format!("a free-stream record of 7 reals, an int and more reals (block {b})"),
                format!("{} bytes", props.len()),
            ));
        }
        // fsmach, alpha, re, time, gaminf.
        let mut head = Vec::new();
        decode_reals(&props[..5 * p], layout.precision, layout.endian, &mut head);
        let n = dims[0] * dims[1] * dims[2];
        let mut q = r.arrays(nq as usize, n, "the Q arrays")?.into_iter();
        let mut next = || q.next().expect("nq ≥ 5 arrays");
        let (rho, rho_u, rho_v, rho_w, e) = (next(), next(), next(), next(), next());
        for (name, v) in [
            ("Q1 (density)", &rho),
            ("Q2", &rho_u),
            ("Q3", &rho_v),
            ("Q4", &rho_w),
            ("Q5 (stagnation energy)", &e),
        ] {
            if let Some(i) = v.iter().position(|x| !x.is_finite()) {
                return Err(r.error(
                    format!("finite {name} values"),
                    format!("{} at node {i} of block {b}", v[i]),
                ));
            }
        }
        if let Some(i) = head.iter().position(|x| !x.is_finite()) {
            return Err(r.error(
                "a finite free-stream record",
                format!("{} at value {i} of block {b}", head[i]),
            ));
        }
        out.push(Plot3dSolution {
            path: path.to_path_buf(),
            layout,
            block: b,
            block_count: xyz.len(),
            dims,
            fsmach: head[0],
            alpha: head[1],
            re: head[2],
            time: head[3],
            gamma: head[4],
            rho,
            rho_u,
            rho_v,
            rho_w,
            e,
            trailing_padding: 0,
        });
    }
    Ok(out)
}

/// Reads a function file: per block, its `nf` arrays.
pub fn read_function_file(
    path: &Path,
    bytes: &[u8],
    layout: Plot3dLayout,
    xyz: &[[usize; 3]],
) -> Result<Vec<Vec<Vec<f64>>>> {
    let mut r = Records {
        path,
        bytes,
        layout,
        pos: 0,
        what: "a PLOT3D function file",
    };
    r.block_count(xyz.len())?;
    let ints = r.dims(xyz, 4, 0)?;
    let mut out = Vec::with_capacity(xyz.len());
    for (b, &dims) in xyz.iter().enumerate() {
        let nf = ints[4 * b + 3];
        if nf < 1 {
            return Err(r.error(
                format!("at least one function in block {b}"),
                format!("{nf}"),
            ));
        }
        let n = dims[0] * dims[1] * dims[2];
        out.push(r.arrays(nf as usize, n, "the function arrays")?);
    }
    Ok(out)
}
