//! VolVis SLC volumes (the original form of Neghip, `neghip.slc`): an ASCII
//! header, a 3-plane RGB icon, then one run-length encoded slice per z.
//!
//! ```text
//! 11111                       magic
//! nx ny nz bits               bits must be 8
//! sx sy sz                    voxel spacing
//! unit origin modification compression   compression 1 = RLE, 0 = none
//! iw ih X<3·iw·ih icon bytes>
//! per slice:  count X<count RLE bytes>     (uncompressed: nx·ny bytes)
//! ```
//!
//! RLE: a control byte c, n = c & 0x7F; n = 0 ends the slice; if c & 0x80 the
//! next n bytes are literal, else the next byte repeats n times.
//!
//! Neghip is read from `neghip.slc` through this decoder
//! (`grid::datasets`: the inner 64³ of the 66³ volume).

use crate::error::{Error, Result};
use std::path::Path;

/// A decoded SLC volume: x fastest, then y, then z (slice).
#[derive(Clone, Debug, PartialEq)]
pub struct SlcVolume {
    pub dims: [usize; 3],
    pub spacing: [f64; 3],
    pub voxels: Vec<u8>,
}

impl SlcVolume {
    /// The sub-volume without a border of `b` voxels on every side.
    pub fn without_border(&self, b: usize) -> SlcVolume {
        let [nx, ny, nz] = self.dims;
        let dims = [nx - 2 * b, ny - 2 * b, nz - 2 * b];
        let mut voxels = Vec::with_capacity(dims.iter().product());
        for z in b..nz - b {
            for y in b..ny - b {
                let row = (z * ny + y) * nx;
                voxels.extend_from_slice(&self.voxels[row + b..row + nx - b]);
            }
        }
        SlcVolume {
            dims,
            spacing: self.spacing,
            voxels,
        }
    }
}

struct Scanner<'a> {
    path: &'a Path,
    bytes: &'a [u8],
    pos: usize,
}

impl Scanner<'_> {
    fn err(&self, expected: impl Into<String>, found: impl Into<String>) -> Error {
        Error::format(self.path, expected, found)
    }
    /// The next whitespace-separated ASCII token; a lone 'X' (which
    /// precedes binary data) is a token of its own.
    fn token(&mut self, what: &str) -> Result<String> {
        let b = self.bytes;
        while self.pos < b.len() && b[self.pos].is_ascii_whitespace() {
            self.pos += 1;
        }
        let start = self.pos;
        if start == b.len() {
            return Err(self.err(
                format!("{what} at byte {start}"),
                "end of file: the file is truncated",
            ));
        }
        if b[start] == b'X' {
            self.pos += 1;
            return Ok("X".into());
        }
        while self.pos < b.len() && !b[self.pos].is_ascii_whitespace() && b[self.pos] != b'X' {
            self.pos += 1;
        }
        Ok(String::from_utf8_lossy(&b[start..self.pos]).into_owned())
    }
    fn number<T: std::str::FromStr>(&mut self, what: &str) -> Result<T> {
        let at = self.pos;
        let t = self.token(what)?;
        t.parse()
            .map_err(|_| self.err(format!("{what} at byte {at}"), format!("{t:?}")))
    }
    fn expect_x(&mut self) -> Result<()> {
        let at = self.pos;
        let t = self.token("X")?;
        if t == "X" {
            Ok(())
        } else {
            Err(self.err(
                format!("'X' before binary data at byte {at}"),
                format!("{t:?}"),
            ))
        }
    }
    fn take(&mut self, n: usize, what: &str) -> Result<&[u8]> {
        let end = self.pos.checked_add(n).filter(|&e| e <= self.bytes.len());
        match end {
            Some(end) => {
                let s = &self.bytes[self.pos..end];
                self.pos = end;
                Ok(s)
            }
            None => Err(self.err(
                format!("{n} bytes of {what} at byte {}", self.pos),
                format!(
                    "{} bytes left: the file is truncated",
                    self.bytes.len() - self.pos
                ),
            )),
        }
    }
}

pub fn read_slc(path: &Path) -> Result<SlcVolume> {
    let bytes = std::fs::read(path).map_err(|e| Error::io(path, e))?;
    decode_slc(path, &bytes)
}

pub fn decode_slc(path: &Path, bytes: &[u8]) -> Result<SlcVolume> {
    let mut s = Scanner {
        path,
        bytes,
        pos: 0,
    };
    let magic: u32 = s.number("SLC magic number")?;
    if magic != 11111 {
        return Err(s.err("SLC magic number 11111", format!("{magic}")));
    }
    let dims: [usize; 3] = [
        s.number("x size")?,
        s.number("y size")?,
        s.number("z size")?,
    ];
    let bits: u32 = s.number("bits per voxel")?;
    if bits != 8 {
        return Err(s.err("8 bits per voxel", format!("{bits}")));
    }
    let nodes = crate::grid::checked_node_count(&path.display().to_string(), dims)?;
    let spacing: [f64; 3] = [
        s.number("x spacing")?,
        s.number("y spacing")?,
        s.number("z spacing")?,
    ];
    if let Some(bad) = spacing.iter().find(|v| !(v.is_finite() && **v > 0.0)) {
        return Err(s.err(
            "three finite voxel spacings > 0",
            format!("{bad} in {spacing:?}"),
        ));
    }
    let _unit: i32 = s.number("unit type")?;
    let _origin: i32 = s.number("data origin")?;
    let _modification: i32 = s.number("data modification")?;
    let compression: i32 = s.number("compression")?;
    let (iw, ih): (usize, usize) = (s.number("icon width")?, s.number("icon height")?);
    s.expect_x()?;
    let icon = iw
        .checked_mul(ih)
        .and_then(|n| n.checked_mul(3))
        .ok_or_else(|| s.err("a small icon", format!("{iw}×{ih}")))?;
    s.take(icon, "RGB icon")?;
    let plane = dims[0] * dims[1];
    // Reserve no more than the rest of the file can decode to (an RLE pair
    // of 2 bytes gives at most 127 voxels), so that a header claiming many
    // voxels in a short file allocates nothing before it is refused.
    let left = bytes.len() - s.pos;
    let mut voxels = Vec::with_capacity(nodes.min(left.saturating_mul(64)));
    for z in 0..dims[2] {
        match compression {
            0 => voxels.extend_from_slice(s.take(plane, "slice")?),
            1 => {
                let count: usize = s.number("RLE byte count")?;
                s.expect_x()?;
                let rle = s.take(count, "RLE slice")?;
                let before = voxels.len();
                decode_rle(rle, &mut voxels);
                if voxels.len() - before != plane {
                    return Err(s.err(
                        format!("{plane} voxels in slice {z} after RLE decoding"),
                        format!("{}", voxels.len() - before),
                    ));
                }
            }
            c => return Err(s.err("compression 0 (none) or 1 (RLE)", format!("{c}"))),
        }
    }
    Ok(SlcVolume {
        dims,
        spacing,
        voxels,
    })
}

fn decode_rle(mut rle: &[u8], out: &mut Vec<u8>) {
    while let Some((&c, rest)) = rle.split_first() {
        let n = (c & 0x7F) as usize;
        if n == 0 {
            break;
        }
        if c & 0x80 != 0 {
            let n = n.min(rest.len());
            out.extend_from_slice(&rest[..n]);
            rle = &rest[n..];
        } else {
            let Some((&v, rest)) = rest.split_first() else {
                break;
            };
            out.extend(std::iter::repeat_n(v, n));
            rle = rest;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rle_runs_and_literals() {
        let mut out = Vec::new();
        // run of 3 × 7, literal [1, 2], end
        decode_rle(&[3, 7, 0x82, 1, 2, 0], &mut out);
        assert_eq!(out, vec![7, 7, 7, 1, 2]);
    }

    #[test]
    fn tiny_volume_round_trip() {
        let mut f = b"11111\n2 2 2 8\n1.0 1.0 1.0\n1 6 0 1\n1 1 X".to_vec();
        f.extend_from_slice(&[9, 9, 9]); // icon
                                         // slice 0: a run of 4 × 5; slice 1: 4 literal bytes; each ends with 0
        for body in [vec![4u8, 5, 0], vec![0x84, 1, 2, 3, 4, 0]] {
            f.extend_from_slice(format!("{} X", body.len()).as_bytes());
            f.extend_from_slice(&body);
        }
        let v = decode_slc(Path::new("t.slc"), &f).unwrap();
        assert_eq!(v.dims, [2, 2, 2]);
        assert_eq!(v.voxels, vec![5, 5, 5, 5, 1, 2, 3, 4]);
    }

    #[test]
    fn truncated_slice_names_file() {
        let f = b"11111\n2 2 2 8\n1.0 1.0 1.0\n1 6 0 1\n1 1 X\x09\x09\x0910 X\x04".to_vec();
        let e = decode_slc(Path::new("t.slc"), &f).unwrap_err().to_string();
        assert!(e.contains("t.slc") && e.contains("truncated"), "{e}");
    }
}
