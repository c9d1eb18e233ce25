//! A learning-curve plot as a PNG (RGB, zlib "stored" blocks, no
//! compression library): one polyline per series over a shared x axis,
//! on a light grid with ten divisions per axis. Axis ranges are not drawn
//! as text; the caller prints them.

use std::path::Path;

const W: usize = 800;
const H: usize = 480;
const MARGIN: usize = 40;
const COLOURS: [[u8; 3]; 4] = [
    [31, 119, 180],
    [214, 39, 40],
    [44, 160, 44],
    [148, 103, 189],
];

/// CRC-32 (IEEE), as PNG chunks use it.
pub fn crc32(data: &[u8]) -> u32 {
    let mut c = !0u32;
    for b in data {
        c ^= *b as u32;
        for _ in 0..8 {
            c = if c & 1 != 0 {
                0xEDB8_8320 ^ (c >> 1)
            } else {
                c >> 1
            };
        }
    }
    !c
}

fn chunk(kind: &[u8; 4], data: &[u8], out: &mut Vec<u8>) {
    out.extend((data.len() as u32).to_be_bytes());
    let mut body = kind.to_vec();
    body.extend_from_slice(data);
    out.extend_from_slice(&body);
    out.extend(crc32(&body).to_be_bytes());
}

/// zlib stream of stored (uncompressed) deflate blocks.
fn zlib_stored(raw: &[u8]) -> Vec<u8> {
    let mut z = vec![0x78, 0x01];
    let blocks: Vec<&[u8]> = raw.chunks(65_535).collect();
    for (i, b) in blocks.iter().enumerate() {
        z.push((i + 1 == blocks.len()) as u8);
        z.extend((b.len() as u16).to_le_bytes());
        z.extend((!(b.len() as u16)).to_le_bytes());
        z.extend_from_slice(b);
    }
    let (mut a, mut b) = (1u32, 0u32);
    for x in raw {
        a = (a + *x as u32) % 65_521;
        b = (b + a) % 65_521;
    }
    z.extend(((b << 16) | a).to_be_bytes());
    z
}

/// Encode an RGB image `[H][W][3]` as PNG bytes.
pub fn encode_png(pixels: &[u8], width: usize, height: usize) -> Vec<u8> {
    let mut out = vec![0x89, b'P', b'N', b'G', 0x0D, 0x0A, 0x1A, 0x0A];
    let mut ihdr = (width as u32).to_be_bytes().to_vec();
    ihdr.extend((height as u32).to_be_bytes());
    ihdr.extend([8, 2, 0, 0, 0]);
    chunk(b"IHDR", &ihdr, &mut out);
    let mut raw = Vec::with_capacity(height * (1 + 3 * width));
    for row in pixels.chunks(3 * width) {
        raw.push(0);
        raw.extend_from_slice(row);
    }
    chunk(b"IDAT", &zlib_stored(&raw), &mut out);
    chunk(b"IEND", &[], &mut out);
    out
}

fn put(px: &mut [u8], x: i64, y: i64, c: [u8; 3]) {
    if (0..W as i64).contains(&x) && (0..H as i64).contains(&y) {
        let i = 3 * (y as usize * W + x as usize);
        px[i..i + 3].copy_from_slice(&c);
    }
}

fn line(px: &mut [u8], (x0, y0): (f64, f64), (x1, y1): (f64, f64), c: [u8; 3]) {
    let n = ((x1 - x0).abs().max((y1 - y0).abs()).ceil() as usize).max(1);
    for k in 0..=n {
        let t = k as f64 / n as f64;
        let (x, y) = (x0 + t * (x1 - x0), y0 + t * (y1 - y0));
        for d in [0, 1] {
            put(px, x.round() as i64, y.round() as i64 + d, c);
        }
    }
}

/// One method's curve over seeds: mean and spread at shared x values.
#[derive(Clone, Debug, PartialEq)]
pub struct Band {
    /// x values (e.g. env steps), increasing.
    pub x: Vec<f64>,
    /// Mean over seeds at each x.
    pub mean: Vec<f64>,
    /// Lowest and highest seed at each x.
    pub lo: Vec<f64>,
    /// See `lo`.
    pub hi: Vec<f64>,
}

/// A light grid with ten divisions per axis on a white canvas.
fn canvas() -> Vec<u8> {
    let mut px = vec![255u8; W * H * 3];
    let (pw, ph) = ((W - 2 * MARGIN) as f64, (H - 2 * MARGIN) as f64);
    for k in 0..=10 {
        let gx = MARGIN as f64 + pw * k as f64 / 10.0;
        let gy = MARGIN as f64 + ph * k as f64 / 10.0;
        let grey = if k == 0 || k == 10 {
            [0, 0, 0]
        } else {
            [225, 225, 225]
        };
        line(&mut px, (gx, MARGIN as f64), (gx, MARGIN as f64 + ph), grey);
        line(&mut px, (MARGIN as f64, gy), (MARGIN as f64 + pw, gy), grey);
    }
    px
}

/// Plot `bands` on one shared pair of axes: each band's spread as a pale
/// fill and its mean as a line (colours in order: blue, red, green,
/// purple). Returns the axes' ranges `((x_lo, x_hi), (y_lo, y_hi))`.
pub fn write_band_plot(path: &Path, bands: &[Band]) -> Result<((f64, f64), (f64, f64)), String> {
    let mut px = canvas();
    let (pw, ph) = ((W - 2 * MARGIN) as f64, (H - 2 * MARGIN) as f64);
    let range = |v: &mut dyn Iterator<Item = f64>| {
        v.filter(|y| y.is_finite())
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), y| {
                (a.min(y), b.max(y))
            })
    };
    let xr = range(&mut bands.iter().flat_map(|b| b.x.iter().copied()));
    let yr = range(&mut bands.iter().flat_map(|b| b.lo.iter().chain(&b.hi).copied()));
    let frac = |v: f64, (lo, hi): (f64, f64)| if hi > lo { (v - lo) / (hi - lo) } else { 0.5 };
    let to_px = |x: f64, y: f64| {
        (
            MARGIN as f64 + frac(x, xr) * pw,
            MARGIN as f64 + (1.0 - frac(y, yr)) * ph,
        )
    };
    for (b, c) in bands.iter().zip(COLOURS.iter().cycle()) {
        let pale = c.map(|v| ((v as u16 + 3 * 255) / 4) as u8);
        for w in b.x.windows(2).zip(b.lo.windows(2).zip(b.hi.windows(2))) {
            let (xs, (lo, hi)) = w;
            let (x0, x1) = (to_px(xs[0], 0.0).0, to_px(xs[1], 0.0).0);
            let mut x = x0;
            while x <= x1 {
                let t = if x1 > x0 { (x - x0) / (x1 - x0) } else { 0.0 };
                let (l, h) = (lo[0] + t * (lo[1] - lo[0]), hi[0] + t * (hi[1] - hi[0]));
                if l.is_finite() && h.is_finite() {
                    line(&mut px, (x, to_px(0.0, l).1), (x, to_px(0.0, h).1), pale);
                }
                x += 1.0;
            }
        }
    }
    for (b, c) in bands.iter().zip(COLOURS.iter().cycle()) {
        let pts: Vec<(f64, f64)> =
            b.x.iter()
                .zip(&b.mean)
                .filter(|(_, y)| y.is_finite())
                .map(|(x, y)| to_px(*x, *y))
                .collect();
        for w in pts.windows(2) {
            line(&mut px, w[0], w[1], *c);
        }
    }
    std::fs::write(path, encode_png(&px, W, H)).map_err(|e| format!("{}: {e}", path.display()))?;
    Ok((xr, yr))
}

/// Plot `series` (each a list of (x, y)), each scaled to its own y range,
/// into a PNG at `path`. Returns each series' (min, max) of y.
pub fn write_learning_curve(
    path: &Path,
    series: &[Vec<(f64, f64)>],
) -> Result<Vec<(f64, f64)>, String> {
    let mut px = canvas();
    let (pw, ph) = ((W - 2 * MARGIN) as f64, (H - 2 * MARGIN) as f64);
    let xs = series.iter().flatten().map(|p| p.0);
    let (x_lo, x_hi) = xs.fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), x| {
        (a.min(x), b.max(x))
    });
    let mut ranges = Vec::new();
    for (s, c) in series.iter().zip(COLOURS.iter().cycle()) {
        let finite: Vec<(f64, f64)> = s.iter().copied().filter(|p| p.1.is_finite()).collect();
        let (lo, hi) = finite
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), p| {
                (a.min(p.1), b.max(p.1))
            });
        ranges.push((lo, hi));
        let to_px = |(x, y): (f64, f64)| {
            let fx = if x_hi > x_lo {
                (x - x_lo) / (x_hi - x_lo)
            } else {
                0.5
            };
            let fy = if hi > lo { (y - lo) / (hi - lo) } else { 0.5 };
            (MARGIN as f64 + fx * pw, MARGIN as f64 + (1.0 - fy) * ph)
        };
        for w in finite.windows(2) {
            line(&mut px, to_px(w[0]), to_px(w[1]), *c);
        }
    }
    std::fs::write(path, encode_png(&px, W, H)).map_err(|e| format!("{}: {e}", path.display()))?;
    Ok(ranges)
}
