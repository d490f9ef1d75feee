//! Layout detection for PLOT3D binary files, after VTK's
//! `vtkMultiBlockPLOT3DReader` (`AutoDetectionCheck` and the helpers of
//! `vtkMultiBlockPLOT3DReaderInternals`):
//!
//! 1. byte order (`CheckByteOrder`): the first word is a record length, a
//!    block count or a dimension, all below 2²⁴; if its first byte is 0 and
//!    its last is not, the file is big-endian, else little-endian;
//! 2. record markers (`CheckByteCount`): read the first int, skip that many
//!    bytes, read the next int; equal values mean Fortran record markers;
//! 3. block-count word (`CheckMultiGrid`, `CheckCFile`): with markers, a first
//!    record of 4 bytes is the block count; without, single-block is tried
//!    before multi-block;
//! 4. precision and iblank (`CheckBlankingAndPrecision`, `CheckCFile`): the
//!    layout whose computed size equals the file size, float32 before float64,
//!    no iblank before iblank.
//!
//! VTK takes the guesses of steps 1–2 as facts and then requires an exact size
//! match. Here every combination is tried, in VTK's order of preference, and
//! the file's size (and, with markers, every record marker) must fit; the
//! guesses only decide the order and which candidate an error message
//! describes. Unlike VTK, trailing zero padding is tolerated up to
//! [`MAX_TRAILING_PADDING`] bytes, because the NASA distribution padded files
//! to 512-byte blocks (Blunt Fin Q carries 484 zero bytes, the 2001 XYZ
//! revision 500). An exact fit is always preferred to a padded one.
//!
//! Not supported (VTK reads them): ASCII files, 2-D files (two dims per
//! block), Fortran sub-records (records over 2 GiB), OVERFLOW-style Q files.

use super::{dims_str, Endian, Plot3dLayout, Plot3dOverrides, Precision};
use crate::error::{Error, Result};
use crate::grid::MAX_NODES;
use std::path::Path;

/// Longest run of trailing zero bytes accepted after the last block: less
/// than one 512-byte block, the unit the original NASA files were padded to.
pub const MAX_TRAILING_PADDING: usize = 511;

/// Which of the two PLOT3D files a byte stream is.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum FileKind {
    /// Grid: dims, then X, Y, Z (and iblank) per block.
    Xyz,
    /// Solution: dims, then 4 header reals and ρ, ρu, ρv, ρw, e per block.
    Q,
}

impl FileKind {
    fn as_str(self) -> &'static str {
        match self {
            FileKind::Xyz => "XYZ",
            FileKind::Q => "Q",
        }
    }
}

/// A layout that fits the file, and where each record's payload lies.
#[derive(Clone, Debug)]
pub struct Detection {
    pub layout: Plot3dLayout,
    pub block_dims: Vec<[usize; 3]>,
    /// Trailing zero bytes after the last record.
    pub padding: usize,
    /// Per block, (offset, length) of each record payload (markers excluded).
    /// XYZ: one record (X, Y, Z, iblank); Q: two (header reals, five arrays).
    records: Vec<Vec<(usize, usize)>>,
}

impl Detection {
    pub fn data_record<'a>(&self, bytes: &'a [u8], block: usize, record: usize) -> &'a [u8] {
        let (off, len) = self.records[block][record];
        &bytes[off..off + len]
    }
}

/// Why one candidate layout does not fit the file.
#[derive(Clone, Debug)]
enum Miss {
    /// The file ends before byte `needed`.
    Truncated {
        needed: usize,
    },
    /// A Fortran record marker does not hold the record's length.
    Marker {
        at: usize,
        expected: usize,
        found: u32,
    },
    BlockCount {
        found: i32,
    },
    /// A dim ≤ 0.
    Dims {
        block: usize,
        dims: [i32; 3],
    },
    /// ni·nj·nk (or the sum over blocks) overflows or exceeds `MAX_NODES`.
    TooManyNodes {
        block: usize,
        dims: [i32; 3],
    },
    /// More than `MAX_TRAILING_PADDING` bytes after the computed end.
    TooLong,
    /// Trailing bytes after the computed end that are not zero.
    NonZeroPadding {
        end: usize,
        at: usize,
    },
}

fn word(bytes: &[u8], at: usize, endian: Endian) -> Option<i32> {
    let b: [u8; 4] = bytes.get(at..at.checked_add(4)?)?.try_into().ok()?;
    Some(match endian {
        Endian::Big => i32::from_be_bytes(b),
        Endian::Little => i32::from_le_bytes(b),
    })
}

/// Step 1, VTK's `CheckByteOrder`.
fn guess_endian(bytes: &[u8]) -> Endian {
    if bytes[0] == 0 && bytes[3] != 0 {
        Endian::Big
    } else {
        Endian::Little
    }
}

/// Step 2, VTK's `CheckByteCount`.
fn guess_markers(bytes: &[u8], endian: Endian) -> bool {
    match word(bytes, 0, endian) {
        Some(count) if count >= 0 => {
            word(bytes, 4 + count as usize, endian).is_some_and(|again| again == count)
        }
        _ => false,
    }
}

/// Walks records: with markers, checks the leading and trailing length word.
struct Cursor<'a> {
    bytes: &'a [u8],
    endian: Endian,
    markers: bool,
    pos: usize,
}

impl Cursor<'_> {
    /// Steps over a record of `len` payload bytes; returns the payload offset.
    fn record(&mut self, len: usize) -> Result<usize, Miss> {
        let m = if self.markers { 4 } else { 0 };
        let start = self.pos + m;
        let end = start + len + m;
        if end > self.bytes.len() {
            return Err(Miss::Truncated { needed: end });
        }
        if self.markers {
            for at in [self.pos, start + len] {
                let found = word(self.bytes, at, self.endian).expect("inside the file") as u32;
                if found as usize != len {
                    return Err(Miss::Marker {
                        at,
                        expected: len,
                        found,
                    });
                }
            }
        }
        self.pos = end;
        Ok(start)
    }
}

struct Header {
    block_dims: Vec<[usize; 3]>,
    /// Offset of the first block's first record.
    end: usize,
}

/// Block count (if any) and dims; every dim ≥ 1, every count ≤ `MAX_NODES`.
fn parse_header(bytes: &[u8], endian: Endian, markers: bool, multi: bool) -> Result<Header, Miss> {
    let mut c = Cursor {
        bytes,
        endian,
        markers,
        pos: 0,
    };
    let blocks = if multi {
        let at = c.record(4)?;
        let n = word(bytes, at, endian).expect("record inside the file");
        // Each block needs at least its 12 bytes of dims: a bound that keeps a
        // corrupt count from allocating before the size check.
        if n < 1 || n as usize > bytes.len() / 12 {
            return Err(Miss::BlockCount { found: n });
        }
        n as usize
    } else {
        1
    };
    let at = c.record(12 * blocks)?;
    let mut block_dims = Vec::with_capacity(blocks);
    let mut total: usize = 0;
    for block in 0..blocks {
        let raw: [i32; 3] =
            std::array::from_fn(|a| word(bytes, at + 12 * block + 4 * a, endian).expect("in file"));
        if raw.iter().any(|&d| d < 1) {
            return Err(Miss::Dims { block, dims: raw });
        }
        let dims = raw.map(|d| d as usize);
        let nodes = dims[0]
            .checked_mul(dims[1])
            .and_then(|n| n.checked_mul(dims[2]))
            .and_then(|n| n.checked_add(total))
            .filter(|&n| n <= MAX_NODES)
            .ok_or(Miss::TooManyNodes { block, dims: raw })?;
        total = nodes;
        block_dims.push(dims);
    }
    Ok(Header {
        block_dims,
        end: c.pos,
    })
}

/// Payload lengths of each block's records for one precision/iblank choice.
fn record_lengths(
    kind: FileKind,
    dims: [usize; 3],
    precision: Precision,
    iblank: bool,
) -> Vec<usize> {
    let n = dims[0] * dims[1] * dims[2]; // ≤ MAX_NODES: no overflow below
    let p = precision.bytes();
    match kind {
        FileKind::Xyz => vec![n * (3 * p + if iblank { 4 } else { 0 })],
        FileKind::Q => vec![4 * p, 5 * n * p],
    }
}

/// Where the last record ends for this header and layout. No overflow: at
/// most `MAX_NODES` nodes of at most 40 bytes each.
fn expected_end(kind: FileKind, header: &Header, layout: Plot3dLayout) -> usize {
    let m = if layout.record_markers { 8 } else { 0 };
    header.block_dims.iter().fold(header.end, |acc, &d| {
        acc + record_lengths(kind, d, layout.precision, layout.iblank)
            .iter()
            .map(|l| l + m)
            .sum::<usize>()
    })
}

/// Computes where every record lies and checks that the file ends there
/// (markers included), up to zero padding.
fn fit(
    bytes: &[u8],
    kind: FileKind,
    header: &Header,
    layout: Plot3dLayout,
) -> Result<Detection, Miss> {
    let mut c = Cursor {
        bytes,
        endian: layout.endian,
        markers: layout.record_markers,
        pos: header.end,
    };
    // Size first (cheap arithmetic), markers second, so that a short file is
    // reported as truncated rather than as a bad marker.
    let end = expected_end(kind, header, layout);
    if end > bytes.len() {
        return Err(Miss::Truncated { needed: end });
    }
    if bytes.len() - end > MAX_TRAILING_PADDING {
        return Err(Miss::TooLong);
    }
    if let Some(at) = bytes[end..].iter().position(|&b| b != 0) {
        return Err(Miss::NonZeroPadding { end, at: end + at });
    }
    let mut records = Vec::with_capacity(header.block_dims.len());
    for &d in &header.block_dims {
        let lens = record_lengths(kind, d, layout.precision, layout.iblank);
        records.push(
            lens.into_iter()
                .map(|len| c.record(len).map(|off| (off, len)))
                .collect::<Result<Vec<_>, Miss>>()?,
        );
    }
    debug_assert_eq!(c.pos, end);
    Ok(Detection {
        layout,
        block_dims: header.block_dims.clone(),
        padding: bytes.len() - end,
        records,
    })
}

fn options<T: Copy>(pinned: Option<T>, preferred: [T; 2]) -> Vec<T> {
    pinned.map_or(preferred.to_vec(), |v| vec![v])
}

/// Finds the layout of a PLOT3D file (module docs: steps 1–4), or an error
/// naming the file, the layout that came closest and the sizes it expected.
pub fn detect(
    path: &Path,
    bytes: &[u8],
    kind: FileKind,
    ov: &Plot3dOverrides,
) -> Result<Detection> {
    if bytes.len() < 12 {
        return Err(Error::format(
            path,
            format!(
                "a PLOT3D {} file: at least 12 bytes (three int32 dims)",
                kind.as_str()
            ),
            format!("{} bytes", bytes.len()),
        ));
    }
    let endians = options(ov.endian, {
        let g = guess_endian(bytes);
        [g, g.other()]
    });
    let precisions = options(ov.precision, [Precision::F32, Precision::F64]);
    let iblanks = match kind {
        FileKind::Xyz => options(ov.iblank, [false, true]),
        FileKind::Q => vec![false],
    };
    let mut best: Option<Detection> = None;
    for &endian in &endians {
        let g = guess_markers(bytes, endian);
        for &record_markers in &options(ov.record_markers, [g, !g]) {
            for &multi_block in &options(ov.multi_block, [false, true]) {
                let Ok(header) = parse_header(bytes, endian, record_markers, multi_block) else {
                    continue;
                };
                for &precision in &precisions {
                    for &iblank in &iblanks {
                        let layout = Plot3dLayout {
                            endian,
                            precision,
                            record_markers,
                            multi_block,
                            iblank,
                        };
                        if let Ok(d) = fit(bytes, kind, &header, layout) {
                            // Earlier candidates win ties: VTK's preference order.
                            if best.as_ref().is_none_or(|b| d.padding < b.padding) {
                                best = Some(d);
                            }
                        }
                    }
                }
            }
        }
    }
    best.ok_or_else(|| explain(path, bytes, kind, ov, &endians, &precisions, &iblanks))
}

/// The error for a file that fits no layout, told for the most plausible
/// candidate: the byte order with the smallest leading words, VTK's guess of
/// the markers, and the block-count choice whose header parses.
fn explain(
    path: &Path,
    bytes: &[u8],
    kind: FileKind,
    ov: &Plot3dOverrides,
    endians: &[Endian],
    precisions: &[Precision],
    iblanks: &[bool],
) -> Error {
    // VTK's byte-order rule fails on a first word of 0 (a broken dim); for
    // the message, the order that makes the first three words smallest (a
    // negative word counting as huge) is the more telling one; ties keep
    // VTK's guess.
    let magnitude = |e: Endian| {
        (0..3)
            .map(|w| match word(bytes, 4 * w, e) {
                Some(v) if v >= 0 => v as u64,
                _ => u64::MAX,
            })
            .max()
    };
    let endian = *endians
        .iter()
        .min_by_key(|&&e| magnitude(e))
        .expect("at least one byte order");
    let markers = ov
        .record_markers
        .unwrap_or_else(|| guess_markers(bytes, endian));
    let multi_guess = ov
        .multi_block
        .unwrap_or(markers && word(bytes, 0, endian) == Some(4));
    let multis = options(ov.multi_block, [multi_guess, !multi_guess]);
    let parsed = multis
        .iter()
        .map(|&m| (m, parse_header(bytes, endian, markers, m)))
        .collect::<Vec<_>>();
    let (multi, header) = match parsed.iter().find(|(_, h)| h.is_ok()) {
        Some((m, Ok(h))) => (*m, h),
        _ => {
            let (m, h) = &parsed[0];
            let miss = h.as_ref().err().expect("no header parsed");
            let how = describe(kind, endian, markers, *m, None);
            let (expected, found) = header_words(miss, bytes.len());
            return Error::format(path, expected, format!("{found} (read as {how})"));
        }
    };
    let how = describe(kind, endian, markers, multi, Some(&header.block_dims));
    let len = bytes.len();
    let mut sizes = Vec::new();
    let mut misses = Vec::new();
    for &precision in precisions {
        for &iblank in iblanks {
            let layout = Plot3dLayout {
                endian,
                precision,
                record_markers: markers,
                multi_block: multi,
                iblank,
            };
            let label = match (kind, iblank) {
                (FileKind::Xyz, true) => format!("{} + iblank", precision.as_str()),
                _ => precision.as_str().to_string(),
            };
            sizes.push((label.clone(), expected_end(kind, header, layout)));
            if let Err(miss) = fit(bytes, kind, header, layout) {
                misses.push((label, miss));
            }
        }
    }
    // A size that fits but whose markers or padding do not: say exactly that.
    for (label, miss) in &misses {
        match miss {
            Miss::Marker {
                at,
                expected,
                found,
            } => {
                return Error::format(
                    path,
                    format!("a record marker of {expected} at byte {at} ({how}, {label})"),
                    format!("{found}"),
                )
            }
            Miss::NonZeroPadding { end, at } => {
                return Error::format(
                    path,
                    format!(
                        "{end} bytes ({how}, {label}) followed by at most \
                         {MAX_TRAILING_PADDING} zero bytes of padding"
                    ),
                    format!("{len} bytes with a non-zero byte at offset {at}"),
                )
            }
            _ => {}
        }
    }
    let list = sizes
        .iter()
        .map(|(l, s)| format!("{s} ({l})"))
        .collect::<Vec<_>>()
        .join(", ");
    let min = sizes.iter().map(|s| s.1).min().expect("at least one size");
    if len < min {
        Error::format(
            path,
            format!("at least {min} bytes for {how}: one of {list}"),
            format!("{len} bytes: the file is truncated"),
        )
    } else {
        Error::format(
            path,
            format!(
                "a size that fits a PLOT3D {} layout for {how}: one of {list} bytes, \
                 plus at most {MAX_TRAILING_PADDING} zero bytes of padding",
                kind.as_str()
            ),
            format!("{len} bytes"),
        )
    }
}

fn describe(
    kind: FileKind,
    endian: Endian,
    markers: bool,
    multi: bool,
    dims: Option<&[[usize; 3]]>,
) -> String {
    let mut s = format!(
        "{} {}, {}, {}",
        endian.as_str(),
        kind.as_str(),
        if markers {
            "Fortran record markers"
        } else {
            "no record markers"
        },
        if multi {
            "block-count word"
        } else {
            "single block"
        },
    );
    if let Some(d) = dims {
        let list = d
            .iter()
            .take(4)
            .map(|&b| dims_str(b))
            .collect::<Vec<_>>()
            .join(", ");
        let more = if d.len() > 4 { ", …" } else { "" };
        let blocks = if d.len() == 1 {
            "dims".into()
        } else {
            format!("{} blocks with dims", d.len())
        };
        s += &format!(", {blocks} {list}{more}");
    }
    s
}

fn header_words(miss: &Miss, len: usize) -> (String, String) {
    match miss {
        Miss::Truncated { needed } => (
            format!("at least {needed} bytes for the header"),
            format!("{len} bytes: the file is truncated"),
        ),
        Miss::Marker {
            at,
            expected,
            found,
        } => (
            format!("a record marker of {expected} at byte {at}"),
            format!("{found}"),
        ),
        Miss::BlockCount { found } => (
            format!(
                "a block count between 1 and {} (12 bytes of dims per block)",
                len / 12
            ),
            format!("{found}"),
        ),
        Miss::Dims { block, dims } => (
            "positive node dims (ni, nj, nk ≥ 1)".into(),
            format!("{} {} {} in block {block}", dims[0], dims[1], dims[2]),
        ),
        Miss::TooManyNodes { block, dims } => (
            format!("at most {MAX_NODES} nodes in all blocks together"),
            format!(
                "dims {}×{}×{} in block {block} ({} nodes{})",
                dims[0],
                dims[1],
                dims[2],
                dims.iter().map(|&d| d as u128).product::<u128>(),
                if dims.iter().map(|&d| d as u128).product::<u128>() > usize::MAX as u128 {
                    ", overflows"
                } else {
                    ""
                }
            ),
        ),
        Miss::TooLong | Miss::NonZeroPadding { .. } => unreachable!("not a header fault"),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn vtk_byte_order_rule() {
        // 40 as big-endian: 00 00 00 28 → first byte 0, last not 0.
        assert_eq!(guess_endian(&40i32.to_be_bytes()), Endian::Big);
        assert_eq!(guess_endian(&40i32.to_le_bytes()), Endian::Little);
    }

    #[test]
    fn vtk_byte_count_rule() {
        // A Fortran record of 12 bytes: 12, three ints, 12.
        let mut b = Vec::new();
        for w in [12i32, 2, 3, 4, 12] {
            b.extend_from_slice(&w.to_le_bytes());
        }
        assert!(guess_markers(&b, Endian::Little));
        assert!(!guess_markers(&b[4..], Endian::Little));
    }

    #[test]
    fn negative_block_count_is_rejected_before_allocation() {
        let mut b = Vec::new();
        for w in [-5i32, 2, 2, 2] {
            b.extend_from_slice(&w.to_le_bytes());
        }
        assert!(matches!(
            parse_header(&b, Endian::Little, false, true),
            Err(Miss::BlockCount { found: -5 })
        ));
    }
}
