//! The binary blocks of VTK's XML formats (inline `binary` and
//! `<AppendedData>`): a header of `header_type` words, then the values,
//! uncompressed or in compressed blocks.
//!
//! Uncompressed: one word, the byte count, then the bytes. Compressed
//! (`compressor="vtkZLibDataCompressor"`, `vtkLZ4DataCompressor`,
//! `vtkLZMADataCompressor`): the words `[nblocks, block size, last block
//! size, compressed size of each block]`, then the compressed blocks one
//! after another; every block but the last holds `block size` bytes, the
//! last `last block size` (0: a full block). zlib blocks are zlib streams
//! (`compress2`), LZ4 blocks raw LZ4 blocks (`LZ4_compress_default`), LZMA
//! blocks .xz streams (`lzma_easy_buffer_encode`).
//!
//! Nothing is allocated from a header before it is checked against the
//! bytes that are there: every block's compressed size must fit in the
//! data, the sizes must add up to the array's size (from the piece's
//! extent, which `checked_node_count` bounds), and a block may claim at
//! most its compressed size times its codec's maximum expansion (zlib
//! 1032:1, LZ4 255:1). A decoder never writes past the size its block
//! claims.

use std::io::{Read, Write};

/// Width of every header word.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum HeaderType {
    UInt32,
    UInt64,
}

impl HeaderType {
    pub fn bytes(self) -> usize {
        match self {
            HeaderType::UInt32 => 4,
            HeaderType::UInt64 => 8,
        }
    }
}

/// The codec of a compressed file.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Codec {
    Zlib,
    Lz4,
    Lzma,
}

impl Codec {
    /// The `compressor` attribute's value (None: no compression).
    pub fn from_attribute(name: &str) -> Result<Option<Codec>, String> {
        match name {
            "" => Ok(None),
            "vtkZLibDataCompressor" => Ok(Some(Codec::Zlib)),
            "vtkLZ4DataCompressor" => Ok(Some(Codec::Lz4)),
            "vtkLZMADataCompressor" => Ok(Some(Codec::Lzma)),
            other => Err(format!("compressor {other:?}")),
        }
    }

    /// The largest ratio of decoded to encoded bytes the codec can reach,
    /// where the format states one: deflate's 1032:1 (zlib's own figure),
    /// LZ4's 255:1 (a byte per 255 bytes of match length). LZMA states no
    /// such bound; its blocks are bounded by the array's size alone.
    pub fn max_expansion(self) -> Option<u64> {
        match self {
            Codec::Zlib => Some(1032),
            Codec::Lz4 => Some(255),
            Codec::Lzma => None,
        }
    }

    fn name(self) -> &'static str {
        match self {
            Codec::Zlib => "zlib",
            Codec::Lz4 => "LZ4",
            Codec::Lzma => "LZMA (.xz)",
        }
    }
}

/// How the file's blocks are written: header words, byte order, codec.
#[derive(Clone, Copy, Debug)]
pub struct BlockFormat {
    pub header: HeaderType,
    pub big_endian: bool,
    pub codec: Option<Codec>,
}

impl BlockFormat {
    fn word(&self, bytes: &[u8], at: usize, what: &str) -> Result<u64, String> {
        let w = self.header.bytes();
        let b = at
            .checked_add(w)
            .and_then(|end| bytes.get(at..end))
            .ok_or_else(|| {
                format!(
                    "a header word ({what}) at byte {at} of a block of {} bytes",
                    bytes.len()
                )
            })?;
        Ok(match (self.header, self.big_endian) {
            (HeaderType::UInt32, false) => u32::from_le_bytes(b.try_into().unwrap()) as u64,
            (HeaderType::UInt32, true) => u32::from_be_bytes(b.try_into().unwrap()) as u64,
            (HeaderType::UInt64, false) => u64::from_le_bytes(b.try_into().unwrap()),
            (HeaderType::UInt64, true) => u64::from_be_bytes(b.try_into().unwrap()),
        })
    }

    /// The `expected` bytes of one array from its block `bytes` (which may
    /// run on past the block: appended data). Err: what was found instead.
    pub fn decode(&self, bytes: &[u8], expected: usize) -> Result<Vec<u8>, String> {
        match self.codec {
            None => {
                let n = self.word(bytes, 0, "byte count")?;
                let w = self.header.bytes();
                if n != expected as u64 {
                    return Err(format!("a block of {n} bytes, not the array's {expected}"));
                }
                bytes
                    .get(w..w + expected)
                    .map(<[u8]>::to_vec)
                    .ok_or_else(|| {
                        format!(
                            "{} bytes after the header, fewer than its count {n}",
                            bytes.len().saturating_sub(w)
                        )
                    })
            }
            Some(codec) => self.decompress(codec, bytes, expected),
        }
    }

    fn decompress(&self, codec: Codec, bytes: &[u8], expected: usize) -> Result<Vec<u8>, String> {
        let w = self.header.bytes() as u64;
        let blocks = self.word(bytes, 0, "block count")?;
        let block_size = self.word(bytes, w as usize, "block size")?;
        let last_size = self.word(bytes, 2 * w as usize, "last block size")?;
        // Each block needs a size word: a count the data cannot hold is refused
        // before anything is allocated for it.
        let room = (bytes.len() as u64).saturating_sub(3 * w) / w;
        if blocks > room {
            return Err(format!(
                "{blocks} compressed blocks in a header with room for {room} sizes"
            ));
        }
        let last = if last_size == 0 {
            block_size
        } else {
            last_size
        };
        if last > block_size && blocks > 1 || last_size > block_size {
            return Err(format!(
                "a last block of {last_size} bytes, larger than the block size {block_size}"
            ));
        }
        let total = match blocks {
            0 => 0,
            n => (n - 1)
                .checked_mul(block_size)
                .and_then(|t| t.checked_add(last))
                .ok_or_else(|| format!("{n} blocks of {block_size} bytes: overflows"))?,
        };
        if total != expected as u64 {
            return Err(format!(
                "{blocks} {} blocks of {total} bytes in all, not the array's {expected}",
                codec.name()
            ));
        }
        let mut at = (3 + blocks) * w;
        let mut out = Vec::new();
        for b in 0..blocks {
            let size = self.word(bytes, ((3 + b) * w) as usize, "compressed size")?;
            let claimed = if b + 1 == blocks { last } else { block_size };
            if let Some(ratio) = codec.max_expansion() {
                if claimed > size.saturating_mul(ratio) {
                    return Err(format!(
                        "block {b}: {claimed} bytes from {size} compressed, beyond {}'s \
                         maximum expansion {ratio}:1",
                        codec.name()
                    ));
                }
            }
            let end = at.checked_add(size).filter(|&e| e <= bytes.len() as u64);
            let Some(end) = end else {
                return Err(format!(
                    "block {b}: {size} compressed bytes at byte {at}, past the {} bytes there",
                    bytes.len()
                ));
            };
            let input = &bytes[at as usize..end as usize];
            let before = out.len();
            inflate(codec, input, claimed as usize, &mut out)
                .map_err(|e| format!("block {b}: a {} stream that fails: {e}", codec.name()))?;
            let got = out.len() - before;
            if got as u64 != claimed {
                return Err(format!(
                    "block {b}: {got} bytes decoded, not the {claimed} its header gives"
                ));
            }
            at = end;
        }
        Ok(out)
    }
}

/// Appends at most `limit` decoded bytes of `input` to `out`; more is an error.
fn inflate(codec: Codec, input: &[u8], limit: usize, out: &mut Vec<u8>) -> Result<(), String> {
    match codec {
        Codec::Zlib => {
            let mut d = flate2::read::ZlibDecoder::new(input).take(limit as u64 + 1);
            d.read_to_end(out).map_err(|e| e.to_string())?;
        }
        Codec::Lz4 => {
            // The block's claimed size is bounded by 255 × its input (checked).
            let start = out.len();
            out.resize(start + limit, 0);
            let n = lz4_flex::block::decompress_into(input, &mut out[start..])
                .map_err(|e| e.to_string())?;
            out.truncate(start + n);
        }
        Codec::Lzma => {
            let mut sink = Limited { out, left: limit };
            lzma_rs::xz_decompress(&mut &input[..], &mut sink).map_err(|e| e.to_string())?;
        }
    }
    Ok(())
}

/// A writer that refuses to grow `out` by more than `left` bytes.
struct Limited<'a> {
    out: &'a mut Vec<u8>,
    left: usize,
}

impl Write for Limited<'_> {
    fn write(&mut self, buf: &[u8]) -> std::io::Result<usize> {
        if buf.len() > self.left {
            return Err(std::io::Error::other(
                "more bytes than the block's header gives",
            ));
        }
        self.left -= buf.len();
        self.out.extend_from_slice(buf);
        Ok(buf.len())
    }
    fn flush(&mut self) -> std::io::Result<()> {
        Ok(())
    }
}

/// Base64 as VTK writes it: whitespace anywhere, and several padded
/// streams one after another (a compressed block's header is encoded apart
/// from its data). Err: what was found.
pub fn base64_streams(text: &[u8]) -> Result<Vec<u8>, String> {
    let clean: Vec<u8> = text
        .iter()
        .copied()
        .filter(|c| !c.is_ascii_whitespace())
        .collect();
    let mut out = Vec::with_capacity(clean.len() / 4 * 3);
    let mut start = 0;
    let mut i = 0;
    while i < clean.len() {
        let end = (i + 4).min(clean.len());
        if clean[i..end].contains(&b'=') || end == clean.len() {
            base64::decode_config_buf(&clean[start..end], base64::STANDARD, &mut out)
                .map_err(|e| format!("base64 that does not decode ({e})"))?;
            start = end;
        }
        i = end;
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn fmt(codec: Option<Codec>) -> BlockFormat {
        BlockFormat {
            header: HeaderType::UInt32,
            big_endian: false,
            codec,
        }
    }

    fn words(w: &[u32]) -> Vec<u8> {
        w.iter().flat_map(|v| v.to_le_bytes()).collect()
    }

    /// Two streams, the first padded: "f" then "foo" (RFC 4648 vectors).
    #[test]
    fn base64_reads_streams_one_after_another() {
        assert_eq!(base64_streams(b"Zg==\n Zm9v").unwrap(), b"ffoo");
        assert_eq!(base64_streams(b"Zm9vYmFy").unwrap(), b"foobar");
        assert!(base64_streams(b"Zm9v!!!!").is_err());
    }

    #[test]
    fn zlib_blocks_decode_and_lying_headers_are_refused() {
        let data: Vec<u8> = (0..100u8).collect();
        let mut z = flate2::write::ZlibEncoder::new(Vec::new(), flate2::Compression::default());
        z.write_all(&data[..64]).unwrap();
        let b0 = z.finish().unwrap();
        let mut z = flate2::write::ZlibEncoder::new(Vec::new(), flate2::Compression::default());
        z.write_all(&data[64..]).unwrap();
        let b1 = z.finish().unwrap();
        let mut file = words(&[2, 64, 36, b0.len() as u32, b1.len() as u32]);
        file.extend(&b0);
        file.extend(&b1);
        assert_eq!(fmt(Some(Codec::Zlib)).decode(&file, 100).unwrap(), data);
        // The array is 100 bytes; a header adding up to another size is refused.
        let e = fmt(Some(Codec::Zlib)).decode(&file, 99).unwrap_err();
        assert!(e.contains("not the array's 99"), "{e}");
        // A block count the header has no room for: refused before allocating.
        let mut huge = file.clone();
        huge[..4].copy_from_slice(&u32::MAX.to_le_bytes());
        let e = fmt(Some(Codec::Zlib)).decode(&huge, 100).unwrap_err();
        assert!(e.contains("room for"), "{e}");
        // A compressed size past the data.
        let mut long = file.clone();
        long[16..20].copy_from_slice(&1000u32.to_le_bytes());
        let e = fmt(Some(Codec::Zlib)).decode(&long, 100).unwrap_err();
        assert!(e.contains("past the"), "{e}");
        // A block claiming more than 1032 × its compressed bytes.
        let mut wide = words(&[1, 2_000_000, 0, 10]);
        wide.extend([0u8; 10]);
        let e = fmt(Some(Codec::Zlib)).decode(&wide, 2_000_000).unwrap_err();
        assert!(e.contains("maximum expansion 1032:1"), "{e}");
    }

    #[test]
    fn lz4_and_lzma_blocks_decode() {
        let data: Vec<u8> = (0..300u32).map(|v| (v % 7) as u8).collect();
        let c = lz4_flex::block::compress(&data);
        let mut file = words(&[1, 300, 0, c.len() as u32]);
        file.extend(&c);
        assert_eq!(fmt(Some(Codec::Lz4)).decode(&file, 300).unwrap(), data);
        let mut xz = Vec::new();
        lzma_rs::xz_compress(&mut &data[..], &mut xz).unwrap();
        let mut file = words(&[1, 300, 0, xz.len() as u32]);
        file.extend(&xz);
        assert_eq!(fmt(Some(Codec::Lzma)).decode(&file, 300).unwrap(), data);
        // A block that decodes to more than its header claims is refused.
        let mut short = words(&[1, 200, 0, xz.len() as u32]);
        short.extend(&xz);
        assert!(fmt(Some(Codec::Lzma)).decode(&short, 200).is_err());
    }

    #[test]
    fn uncompressed_block_is_the_count_then_the_bytes() {
        let mut b = words(&[3]);
        b.extend([7, 8, 9, 10]);
        assert_eq!(fmt(None).decode(&b, 3).unwrap(), vec![7, 8, 9]);
        assert!(fmt(None)
            .decode(&b, 4)
            .unwrap_err()
            .contains("not the array's 4"));
        let big = BlockFormat {
            header: HeaderType::UInt64,
            big_endian: true,
            codec: None,
        };
        let mut b = 2u64.to_be_bytes().to_vec();
        b.extend([1, 2]);
        assert_eq!(big.decode(&b, 2).unwrap(), vec![1, 2]);
    }
}
