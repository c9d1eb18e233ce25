//! A zlib stream (RFC 1950) of one deflate block (RFC 1951) with the fixed
//! Huffman code: greedy LZ77 matches (3–258 bytes, up to 32 KiB back)
//! found through hash chains of 3-byte prefixes. Plots and rendered frames
//! are mostly runs and repeats, which this takes to a few per cent of
//! their size without a compression library.

/// Match lengths and distances: each code's base and extra bits (RFC 1951
/// §3.2.5).
const LEN_BASE: [u16; 29] = [
    3, 4, 5, 6, 7, 8, 9, 10, 11, 13, 15, 17, 19, 23, 27, 31, 35, 43, 51, 59, 67, 83, 99, 115, 131,
    163, 195, 227, 258,
];
const LEN_EXTRA: [u8; 29] = [
    0, 0, 0, 0, 0, 0, 0, 0, 1, 1, 1, 1, 2, 2, 2, 2, 3, 3, 3, 3, 4, 4, 4, 4, 5, 5, 5, 5, 0,
];
const DIST_BASE: [u16; 30] = [
    1, 2, 3, 4, 5, 7, 9, 13, 17, 25, 33, 49, 65, 97, 129, 193, 257, 385, 513, 769, 1025, 1537,
    2049, 3073, 4097, 6145, 8193, 12289, 16385, 24577,
];
const DIST_EXTRA: [u8; 30] = [
    0, 0, 0, 0, 1, 1, 2, 2, 3, 3, 4, 4, 5, 5, 6, 6, 7, 7, 8, 8, 9, 9, 10, 10, 11, 11, 12, 12, 13,
    13,
];
const WINDOW: usize = 32_768;
const MIN_MATCH: usize = 3;
const MAX_MATCH: usize = 258;
/// Candidates tried per position.
const CHAIN: usize = 16;
const HASH_BITS: u32 = 15;

/// Bits packed least significant first, as deflate reads them.
#[derive(Default)]
struct BitWriter {
    out: Vec<u8>,
    acc: u64,
    n: u32,
}

impl BitWriter {
    /// The low `n` bits of `v`.
    fn bits(&mut self, v: u32, n: u32) {
        self.acc |= (v as u64) << self.n;
        self.n += n;
        while self.n >= 8 {
            self.out.push(self.acc as u8);
            self.acc >>= 8;
            self.n -= 8;
        }
    }

    /// A Huffman code of `len` bits, most significant bit first.
    fn code(&mut self, code: u32, len: u32) {
        self.bits(code.reverse_bits() >> (32 - len), len);
    }

    fn finish(mut self) -> Vec<u8> {
        if self.n > 0 {
            self.out.push(self.acc as u8);
        }
        self.out
    }
}

/// Symbol `s` (0–287) of the fixed literal/length code.
fn literal(w: &mut BitWriter, s: u32) {
    match s {
        0..=143 => w.code(0x30 + s, 8),
        144..=255 => w.code(0x190 + s - 144, 9),
        256..=279 => w.code(s - 256, 7),
        _ => w.code(0xC0 + s - 280, 8),
    }
}

/// A match of `len` bytes `dist` back.
fn back_reference(w: &mut BitWriter, len: usize, dist: usize) {
    let l = LEN_BASE
        .iter()
        .rposition(|b| *b as usize <= len)
        .expect("len >= 3");
    literal(w, 257 + l as u32);
    w.bits((len - LEN_BASE[l] as usize) as u32, LEN_EXTRA[l] as u32);
    let d = DIST_BASE
        .iter()
        .rposition(|b| *b as usize <= dist)
        .expect("dist >= 1");
    w.code(d as u32, 5);
    w.bits((dist - DIST_BASE[d] as usize) as u32, DIST_EXTRA[d] as u32);
}

fn hash(b: &[u8]) -> usize {
    let v = (b[0] as u32) << 16 | (b[1] as u32) << 8 | b[2] as u32;
    (v.wrapping_mul(0x9E37_79B1) >> (32 - HASH_BITS)) as usize
}

/// Adler-32 of `data`.
pub fn adler32(data: &[u8]) -> u32 {
    let (mut a, mut b) = (1u32, 0u32);
    for chunk in data.chunks(5552) {
        for x in chunk {
            a += *x as u32;
            b += a;
        }
        a %= 65_521;
        b %= 65_521;
    }
    (b << 16) | a
}

/// `raw` as a zlib stream: header, one final fixed-Huffman block, Adler-32.
pub fn zlib_compress(raw: &[u8]) -> Vec<u8> {
    let mut w = BitWriter::default();
    w.out.extend([0x78, 0x01]);
    w.bits(1, 1); // BFINAL
    w.bits(1, 2); // BTYPE = 01, fixed Huffman
    let mut head = vec![usize::MAX; 1 << HASH_BITS];
    let mut prev = vec![usize::MAX; raw.len()];
    let insert = |i: usize, head: &mut Vec<usize>, prev: &mut Vec<usize>| {
        if i + MIN_MATCH <= raw.len() {
            let h = hash(&raw[i..]);
            prev[i] = head[h];
            head[h] = i;
        }
    };
    let mut i = 0;
    while i < raw.len() {
        let (mut best, mut dist) = (0, 0);
        if i + MIN_MATCH <= raw.len() {
            let mut c = head[hash(&raw[i..])];
            let limit = (raw.len() - i).min(MAX_MATCH);
            for _ in 0..CHAIN {
                if c == usize::MAX || i - c > WINDOW {
                    break;
                }
                let n = (0..limit).take_while(|k| raw[c + k] == raw[i + k]).count();
                if n > best {
                    (best, dist) = (n, i - c);
                    if n == limit {
                        break;
                    }
                }
                c = prev[c];
            }
        }
        if best >= MIN_MATCH {
            back_reference(&mut w, best, dist);
            for k in i..i + best {
                insert(k, &mut head, &mut prev);
            }
            i += best;
        } else {
            literal(&mut w, raw[i] as u32);
            insert(i, &mut head, &mut prev);
            i += 1;
        }
    }
    literal(&mut w, 256);
    let mut z = w.finish();
    z.extend(adler32(raw).to_be_bytes());
    z
}
