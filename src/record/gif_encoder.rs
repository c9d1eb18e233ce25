//! Animated GIF (GIF89a) written with no dependency: a fixed 256-colour
//! palette (a 6 × 6 × 6 colour cube and 40 more greys; a pixel goes to the
//! nearest grey where it is grey within a few levels, else to the nearest
//! cube entry; no dithering), LZW-coded frames, looping forever.

use std::collections::HashMap;
use std::io::Write;

/// Levels per channel of the colour cube.
const LEVELS: u32 = 6;
/// Greys beyond the cube's six.
const GREYS: u32 = 40;
/// Largest spread of a pixel's channels for which it counts as grey.
const GREY_SPREAD: u8 = 12;

/// The palette, 256 RGB entries: the cube (red slowest), then the greys
/// (dark to light, between the cube's levels).
pub fn palette() -> Vec<[u8; 3]> {
    let level = |i: u32| (i * 255 / (LEVELS - 1)) as u8;
    let mut p = Vec::with_capacity(256);
    for r in 0..LEVELS {
        for g in 0..LEVELS {
            for b in 0..LEVELS {
                p.push([level(r), level(g), level(b)]);
            }
        }
    }
    for k in 0..GREYS {
        let v = grey_level(k);
        p.push([v, v, v]);
    }
    p
}

/// Grey `k` of the 40 extra: the values 0–255 not multiples of 51, evenly.
fn grey_level(k: u32) -> u8 {
    let v = ((k + 1) * 255 / (GREYS + 1)) as u8;
    if v % 51 == 0 {
        v + 1
    } else {
        v
    }
}

/// The palette index nearest to an RGB colour.
pub fn index(rgb: &[u8]) -> u8 {
    let (lo, hi) = (rgb.iter().min().unwrap(), rgb.iter().max().unwrap());
    if hi - lo <= GREY_SPREAD {
        // Greys: the cube's six and the 40, whichever is nearest.
        let v = ((rgb[0] as u32 + rgb[1] as u32 + rgb[2] as u32) / 3) as i32;
        let k = ((v * (GREYS as i32 + 1) / 255) - 1).clamp(0, GREYS as i32 - 1) as u32;
        let cube = (v + 25) / 51;
        let candidates = [k.saturating_sub(1), k, (k + 1).min(GREYS - 1)];
        let (mut best, mut err) = ((cube * 43) as u8, (v - cube * 51).abs());
        for c in candidates {
            let e = (v - grey_level(c) as i32).abs();
            if e < err {
                (best, err) = ((216 + c) as u8, e);
            }
        }
        return best;
    }
    let q = |v: u8| ((v as u32 * (LEVELS - 1) + 127) / 255) as u8;
    q(rgb[0]) * 36 + q(rgb[1]) * 6 + q(rgb[2])
}

/// LSB-first packing of variable-width codes into bytes.
struct BitWriter {
    bytes: Vec<u8>,
    acc: u32,
    bits: u32,
}

impl BitWriter {
    fn put(&mut self, code: u16, size: u32) {
        self.acc |= (code as u32) << self.bits;
        self.bits += size;
        while self.bits >= 8 {
            self.bytes.push(self.acc as u8);
            self.acc >>= 8;
            self.bits -= 8;
        }
    }

    fn finish(mut self) -> Vec<u8> {
        if self.bits > 0 {
            self.bytes.push(self.acc as u8);
        }
        self.bytes
    }
}

/// GIF's LZW code stream of palette indices with 8-bit minimum code size:
/// 9-bit codes growing to 12, a clear code when the table is full.
pub fn lzw(indices: &[u8]) -> Vec<u8> {
    const CLEAR: u16 = 256;
    const END: u16 = 257;
    let mut out = BitWriter {
        bytes: Vec::new(),
        acc: 0,
        bits: 0,
    };
    let mut table: HashMap<(u16, u8), u16> = HashMap::with_capacity(4096);
    let (mut size, mut next) = (9u32, 258u16);
    out.put(CLEAR, size);
    let Some((&first, rest)) = indices.split_first() else {
        out.put(END, size);
        return out.finish();
    };
    let mut prefix = first as u16;
    for &k in rest {
        if let Some(&code) = table.get(&(prefix, k)) {
            prefix = code;
            continue;
        }
        out.put(prefix, size);
        table.insert((prefix, k), next);
        next += 1;
        // The decoder adds each entry one code later: it widens its codes
        // after the entry numbered 2^size, so the encoder does too.
        if next as u32 > (1 << size) && size < 12 {
            size += 1;
        }
        if next == 4096 {
            out.put(CLEAR, size);
            table.clear();
            size = 9;
            next = 258;
        }
        prefix = k as u16;
    }
    out.put(prefix, size);
    // The decoder adds an entry on reading that last code: the end code
    // comes at the width it then reads.
    if next < 4096 && (next + 1) as u32 > (1 << size) && size < 12 {
        size += 1;
    }
    out.put(END, size);
    out.finish()
}

/// An animated GIF being written frame by frame.
pub struct GifEncoder<W: Write> {
    out: W,
    width: u16,
    height: u16,
    delay_cs: u16,
    frames: usize,
}

impl<W: Write> GifEncoder<W> {
    /// Start a `width` × `height` GIF whose frames last `delay_cs`
    /// hundredths of a second each.
    pub fn new(mut out: W, width: u32, height: u32, delay_cs: u16) -> std::io::Result<Self> {
        let too_big = |v: u32| {
            u16::try_from(v).map_err(|_| {
                std::io::Error::other(format!("a GIF is at most 65535 pixels across, not {v}"))
            })
        };
        let (w, h) = (too_big(width)?, too_big(height)?);
        out.write_all(b"GIF89a")?;
        out.write_all(&w.to_le_bytes())?;
        out.write_all(&h.to_le_bytes())?;
        out.write_all(&[0xF7, 0, 0])?;
        for c in palette() {
            out.write_all(&c)?;
        }
        // The application extension that makes viewers loop forever.
        out.write_all(&[0x21, 0xFF, 0x0B])?;
        out.write_all(b"NETSCAPE2.0")?;
        out.write_all(&[0x03, 0x01, 0x00, 0x00, 0x00])?;
        Ok(Self {
            out,
            width: w,
            height: h,
            delay_cs,
            frames: 0,
        })
    }

    /// Append one frame of `3 · width · height` RGB bytes.
    pub fn push(&mut self, rgb: &[u8]) -> std::io::Result<()> {
        let n = self.width as usize * self.height as usize;
        if rgb.len() != 3 * n {
            return Err(std::io::Error::other(format!(
                "a frame of {} bytes for a {}×{} GIF",
                rgb.len(),
                self.width,
                self.height
            )));
        }
        let indices: Vec<u8> = rgb.chunks(3).map(index).collect();
        let o = &mut self.out;
        o.write_all(&[0x21, 0xF9, 0x04, 0x00])?;
        o.write_all(&self.delay_cs.to_le_bytes())?;
        o.write_all(&[0x00, 0x00, 0x2C, 0, 0, 0, 0])?;
        o.write_all(&self.width.to_le_bytes())?;
        o.write_all(&self.height.to_le_bytes())?;
        o.write_all(&[0x00, 0x08])?;
        for block in lzw(&indices).chunks(255) {
            o.write_all(&[block.len() as u8])?;
            o.write_all(block)?;
        }
        o.write_all(&[0x00])?;
        self.frames += 1;
        Ok(())
    }

    /// Write the trailer; returns the writer and the number of frames.
    pub fn finish(mut self) -> std::io::Result<(W, usize)> {
        self.out.write_all(&[0x3B])?;
        self.out.flush()?;
        Ok((self.out, self.frames))
    }
}
