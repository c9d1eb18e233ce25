//! An RGB raster for the PNG plots: lines, filled rectangles and text in
//! the 3 × 5 bitmap font at two image pixels per font pixel, saved as PNG.

use std::path::Path;

use super::bitmap_font::{draw_text, text_width, GLYPH};
use super::png_encoder::encode_png;

/// Image pixels per font pixel.
pub(super) const SCALE: usize = 2;
/// Height of a line of text in image pixels.
pub(super) const TEXT_H: i64 = (GLYPH[1] * SCALE) as i64;

/// Where text is anchored horizontally.
#[derive(Clone, Copy)]
pub(super) enum Anchor {
    Start,
    Middle,
    End,
}

/// An RGB image `[h][w][3]` on a white ground.
pub(super) struct Canvas {
    pub(super) w: usize,
    pub(super) h: usize,
    pub(super) px: Vec<u8>,
}

fn set(px: &mut [u8], (w, h): (usize, usize), x: i64, y: i64, c: [u8; 3]) {
    if (0..w as i64).contains(&x) && (0..h as i64).contains(&y) {
        let i = 3 * (y as usize * w + x as usize);
        px[i..i + 3].copy_from_slice(&c);
    }
}

impl Canvas {
    pub(super) fn new(w: usize, h: usize) -> Self {
        Canvas {
            w,
            h,
            px: vec![255; w * h * 3],
        }
    }

    /// The rectangle `[x0, x1) × [y0, y1)` filled with `c`.
    pub(super) fn fill_rect(&mut self, (x0, y0): (i64, i64), (x1, y1): (i64, i64), c: [u8; 3]) {
        for y in y0..y1 {
            for x in x0..x1 {
                set(&mut self.px, (self.w, self.h), x, y, c);
            }
        }
    }

    /// A straight line `thick` pixels deep (downwards) from `a` to `b`.
    pub(super) fn line(&mut self, a: (f64, f64), b: (f64, f64), thick: i64, c: [u8; 3]) {
        let n = ((b.0 - a.0).abs().max((b.1 - a.1).abs()).ceil() as usize).max(1);
        for k in 0..=n {
            let t = k as f64 / n as f64;
            let (x, y) = (a.0 + t * (b.0 - a.0), a.1 + t * (b.1 - a.1));
            for d in 0..thick {
                set(
                    &mut self.px,
                    (self.w, self.h),
                    x.round() as i64,
                    y.round() as i64 + d,
                    c,
                );
            }
        }
    }

    /// `text` with its top at `y`, anchored at `x`.
    pub(super) fn text(&mut self, text: &str, x: i64, y: i64, anchor: Anchor, c: [u8; 3]) {
        let width = text_width(text, SCALE) as i64;
        let x0 = match anchor {
            Anchor::Start => x,
            Anchor::Middle => x - width / 2,
            Anchor::End => x - width,
        };
        let (px, size) = (&mut self.px, (self.w, self.h));
        draw_text(text, x0, y, SCALE, false, |x, y| set(px, size, x, y, c));
    }

    /// `text` reading bottom to top, its left edge at `x`, centred on `y`.
    pub(super) fn vertical_text(&mut self, text: &str, x: i64, y: i64, c: [u8; 3]) {
        let y0 = y + text_width(text, SCALE) as i64 / 2;
        let (px, size) = (&mut self.px, (self.w, self.h));
        draw_text(text, x, y0, SCALE, true, |x, y| set(px, size, x, y, c));
    }

    pub(super) fn save(&self, path: &Path) -> Result<(), String> {
        std::fs::write(path, encode_png(&self.px, self.w, self.h))
            .map_err(|e| format!("{}: {e}", path.display()))
    }
}
