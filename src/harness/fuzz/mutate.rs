//! Seeded mutations of valid files: bit flips, interesting bytes, words and
//! floats (huge and negative counts, NaN, ±Inf), truncations, inserted,
//! deleted and duplicated bytes, and, for text formats, numbers replaced by
//! extreme ones. Input `i` of a run with seed `s` depends only on (s, kind,
//! i), so any finding is replayed from its three numbers.

/// SplitMix64 (Steele, Lea, Flood 2014): a tiny, well-mixed, seedable
/// generator; fuzzing needs reproducibility, not cryptographic quality.
#[derive(Clone, Debug)]
pub struct Rng(u64);

impl Rng {
    pub fn new(seed: u64) -> Rng {
        Rng(seed)
    }
    /// The generator of input `index` of input kind `kind` in a run seeded `seed`.
    pub fn for_input(seed: u64, kind: u64, index: u64) -> Rng {
        let mut r = Rng(seed ^ kind.wrapping_mul(0xA076_1D64_78BD_642F));
        r.0 ^= r.next_u64() ^ index.wrapping_mul(0xE703_7ED1_A0B4_28DB);
        r
    }
    pub fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }
    /// Uniform in `0..n` (n ≥ 1; the modulo bias is irrelevant here).
    pub fn below(&mut self, n: usize) -> usize {
        (self.next_u64() % n.max(1) as u64) as usize
    }
    pub fn chance(&mut self, one_in: usize) -> bool {
        self.below(one_in) == 0
    }
    pub fn pick<'a, T>(&mut self, items: &'a [T]) -> &'a T {
        &items[self.below(items.len())]
    }
}

/// Ints a header may hold that break readers: zero, negative, the sign
/// bit, 2²⁴ (VTK's byte-order bound), 2²⁸ (`MAX_NODES`), 10⁴ (three of them
/// claim 10¹² nodes), and the extremes.
const INTERESTING_I32: &[i32] = &[
    0,
    1,
    2,
    3,
    -1,
    -2,
    4,
    12,
    255,
    256,
    65535,
    10_000,
    1 << 16,
    1 << 24,
    1 << 28,
    1 << 30,
    i32::MAX,
    i32::MIN,
    i32::MAX - 1,
];

/// Floats that break numerics: NaN, ±Inf, the extremes, a denormal, −0.
const INTERESTING_F64: &[f64] = &[
    f64::NAN,
    f64::INFINITY,
    f64::NEG_INFINITY,
    f64::MAX,
    f64::MIN,
    f64::MIN_POSITIVE,
    5e-324,
    -0.0,
    1e300,
    -1e300,
    3.4e38,
    1e-45,
];

/// Tokens that replace a number of a text format (JSON, SLC header, VTK XML).
const INTERESTING_TOKENS: &[&str] = &[
    "NaN",
    "nan",
    "inf",
    "-inf",
    "Infinity",
    "-1",
    "0",
    "-0",
    "1e308",
    "1e309",
    "-1e309",
    "1e-400",
    "4294967296",
    "18446744073709551616",
    "1000000000000",
    "10000",
    "99999999999999999999999999",
    "0.5",
    "2147483648",
    "",
    "\"x\"",
    "null",
    "[]",
    "{}",
    "1.7976931348623157e308",
];

/// Whether the file is text (JSON, SLC header, VTK XML) or binary.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Flavor {
    Binary,
    Text,
}

/// Applies one to four stacked mutations to a copy of `seed`.
pub fn mutate(seed: &[u8], flavor: Flavor, rng: &mut Rng) -> Vec<u8> {
    let mut bytes = seed.to_vec();
    let rounds = 1 + rng.below(4);
    for _ in 0..rounds {
        let choices = if flavor == Flavor::Text { 11 } else { 10 };
        match rng.below(choices) {
            0 | 1 => flip_bit(&mut bytes, rng),
            2 => set_byte(&mut bytes, rng),
            3 => set_word(&mut bytes, rng),
            4 => set_float(&mut bytes, rng),
            5 => truncate(&mut bytes, rng),
            6 => insert(&mut bytes, rng),
            7 => delete(&mut bytes, rng),
            8 => duplicate(&mut bytes, rng),
            9 => huge_header(&mut bytes, rng),
            _ => replace_number(&mut bytes, rng),
        }
    }
    bytes
}

/// An offset biased towards the header: half the time in the first 64 bytes.
fn offset(len: usize, rng: &mut Rng) -> usize {
    if rng.chance(2) {
        rng.below(len.min(64))
    } else {
        rng.below(len)
    }
}

fn flip_bit(b: &mut [u8], rng: &mut Rng) {
    if !b.is_empty() {
        let at = offset(b.len(), rng);
        b[at] ^= 1 << rng.below(8);
    }
}

fn set_byte(b: &mut [u8], rng: &mut Rng) {
    if !b.is_empty() {
        let at = offset(b.len(), rng);
        b[at] = *rng.pick(&[
            0u8, 0xFF, 0x7F, 0x80, b'0', b'9', b'-', b' ', b'X', b'<', b'"',
        ]);
    }
}

fn put(b: &mut [u8], at: usize, word: &[u8]) {
    let end = (at + word.len()).min(b.len());
    b[at..end].copy_from_slice(&word[..end - at]);
}

fn set_word(b: &mut [u8], rng: &mut Rng) {
    if b.is_empty() {
        return;
    }
    // Header words sit on 4-byte boundaries in PLOT3D files.
    let at = offset(b.len(), rng) & !3;
    let v = *rng.pick(INTERESTING_I32);
    let word = if rng.chance(2) {
        v.to_be_bytes()
    } else {
        v.to_le_bytes()
    };
    put(b, at.min(b.len() - 1), &word);
}

fn set_float(b: &mut [u8], rng: &mut Rng) {
    if b.is_empty() {
        return;
    }
    let v = *rng.pick(INTERESTING_F64);
    let at = rng.below(b.len()) & !3;
    let big = rng.chance(2);
    if rng.chance(2) {
        let w = if big {
            (v as f32).to_be_bytes()
        } else {
            (v as f32).to_le_bytes()
        };
        put(b, at, &w);
    } else {
        let w = if big {
            v.to_be_bytes()
        } else {
            v.to_le_bytes()
        };
        put(b, at, &w);
    }
}

fn truncate(b: &mut Vec<u8>, rng: &mut Rng) {
    let len = rng.below(b.len() + 1);
    b.truncate(len);
}

fn insert(b: &mut Vec<u8>, rng: &mut Rng) {
    let at = rng.below(b.len() + 1);
    let n = 1 + rng.below(16);
    let fill: Vec<u8> = (0..n).map(|_| rng.next_u64() as u8).collect();
    b.splice(at..at, fill);
}

fn delete(b: &mut Vec<u8>, rng: &mut Rng) {
    if b.is_empty() {
        return;
    }
    let at = rng.below(b.len());
    let n = (1 + rng.below(16)).min(b.len() - at);
    b.drain(at..at + n);
}

fn duplicate(b: &mut Vec<u8>, rng: &mut Rng) {
    if b.is_empty() {
        return;
    }
    let at = rng.below(b.len());
    let n = (1 + rng.below(32)).min(b.len() - at);
    let copy = b[at..at + n].to_vec();
    let to = rng.below(b.len() + 1);
    b.splice(to..to, copy);
}

/// Three consecutive words of 10⁴ (or 2¹⁶, or i32::MAX) at a header offset:
/// a header that claims 10¹² nodes or more.
fn huge_header(b: &mut [u8], rng: &mut Rng) {
    if b.len() < 12 {
        return;
    }
    let at = 4 * rng.below(4).min((b.len() - 12) / 4);
    let v = *rng.pick(&[10_000i32, 1 << 16, i32::MAX]);
    let big = rng.chance(2);
    for w in 0..3 {
        let word = if big {
            v.to_be_bytes()
        } else {
            v.to_le_bytes()
        };
        put(b, at + 4 * w, &word);
    }
}

/// Text formats: one number (a run of digits, sign, point, exponent)
/// replaced by an extreme token.
fn replace_number(b: &mut Vec<u8>, rng: &mut Rng) {
    let is_num = |c: u8| c.is_ascii_digit() || matches!(c, b'-' | b'+' | b'.' | b'e' | b'E');
    let starts: Vec<usize> = (0..b.len())
        .filter(|&i| b[i].is_ascii_digit() && (i == 0 || !is_num(b[i - 1])))
        .collect();
    if starts.is_empty() {
        return;
    }
    let start = *rng.pick(&starts);
    let mut end = start;
    while end < b.len() && is_num(b[end]) {
        end += 1;
    }
    let token = rng.pick(INTERESTING_TOKENS).as_bytes().to_vec();
    b.splice(start..end, token);
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_same_seed_gives_the_same_mutations_and_seeds_differ() {
        let seed = b"11111 4 4 4 8 1.0 1.0 1.0".to_vec();
        let a = mutate(&seed, Flavor::Text, &mut Rng::for_input(7, 1, 42));
        let b = mutate(&seed, Flavor::Text, &mut Rng::for_input(7, 1, 42));
        assert_eq!(a, b);
        let distinct: std::collections::HashSet<Vec<u8>> = (0..200)
            .map(|i| mutate(&seed, Flavor::Text, &mut Rng::for_input(7, 1, i)))
            .collect();
        // 200 stacked random mutations of a 25-byte text: nearly all differ;
        // 150 leaves room for the few that coincide (e.g. two truncations to 0).
        assert!(distinct.len() > 150, "{} distinct", distinct.len());
    }

    #[test]
    fn huge_header_claims_ten_to_the_twelve_nodes() {
        let mut b = vec![0u8; 16];
        // Find a generator state that picks 10⁴ at offset 0, little-endian.
        let found = (0..10_000u64).any(|s| {
            b.iter_mut().for_each(|x| *x = 0);
            huge_header(&mut b, &mut Rng::new(s));
            b[..12] == [0x10, 0x27, 0, 0, 0x10, 0x27, 0, 0, 0x10, 0x27, 0, 0]
        });
        assert!(found);
    }
}
