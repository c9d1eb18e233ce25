//! Learning curves as PNG with what a reader needs to read them: a title,
//! labelled axes with ticks at round values (the SVG plots' ticks) and a
//! grid, lettered in the 3 × 5 bitmap font. `compare --png` draws several
//! methods on shared axes with a legend; `train` draws two series of one
//! run, each on its own axis (left blue, right red).

use std::path::Path;

use super::band_plot_svg::{padded, tick_label, PlotText};
use super::bitmap_font::text_width;
use super::raster_canvas::{Anchor, Canvas, SCALE, TEXT_H};

/// Image height and the plot area's width and margins, in pixels.
const H: usize = 480;
const PLOT_W: usize = 600;
const LEFT: usize = 88;
const TOP: usize = 40;
const BOTTOM: usize = 56;
const BLACK: [u8; 3] = [0, 0, 0];
const GRID: [u8; 3] = [225, 225, 225];
const NOTE: [u8; 3] = [90, 90, 90];
/// Line colours in order: blue, red, green, purple.
pub const COLOURS: [[u8; 3]; 4] = [[31, 79, 216], [214, 39, 40], [44, 160, 44], [142, 68, 173]];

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

/// One axis: the data range widened to round ticks, and the ticks.
struct Axis {
    range: (f64, f64),
    ticks: Vec<f64>,
}

impl Axis {
    /// The axis over data `(lo, hi)`; an empty or one-valued range gets a
    /// unit-wide axis so that it still has ticks.
    fn new((lo, hi): (f64, f64)) -> Self {
        let (lo, hi) = if !(lo.is_finite() && hi.is_finite()) {
            (0.0, 1.0)
        } else if hi <= lo {
            (lo - 0.5, lo + 0.5)
        } else {
            (lo, hi)
        };
        let (range, ticks) = padded(lo, hi);
        Axis { range, ticks }
    }

    /// Where `v` lies along the axis, 0 at its low end and 1 at its high one.
    fn frac(&self, v: f64) -> f64 {
        let (lo, hi) = self.range;
        if hi > lo {
            (v - lo) / (hi - lo)
        } else {
            0.5
        }
    }
}

/// The plot area inside its margins, and data-to-pixel mapping.
struct Frame {
    x: Axis,
    y: Axis,
}

impl Frame {
    const PH: f64 = (H - TOP - BOTTOM) as f64;

    fn px(&self, x: f64, y: f64) -> (f64, f64) {
        (
            LEFT as f64 + self.x.frac(x) * PLOT_W as f64,
            TOP as f64 + (1.0 - self.y.frac(y)) * Self::PH,
        )
    }

    /// Grid, box, ticks and their labels, axis labels and the title.
    fn draw(&self, cv: &mut Canvas, title: &str, x_label: &str, y_label: &str, y_colour: [u8; 3]) {
        let (l, t) = (LEFT as f64, TOP as f64);
        let (r, b) = (l + PLOT_W as f64, t + Self::PH);
        for &v in &self.x.ticks {
            let (x, _) = self.px(v, 0.0);
            cv.line((x, t), (x, b), 1, GRID);
            cv.text(
                &tick_label(v),
                x as i64,
                b as i64 + 8,
                Anchor::Middle,
                BLACK,
            );
        }
        for &v in &self.y.ticks {
            let (_, y) = self.px(0.0, v);
            cv.line((l, y), (r, y), 1, GRID);
            let at = (LEFT as i64 - 8, y as i64 - TEXT_H / 2);
            cv.text(&tick_label(v), at.0, at.1, Anchor::End, y_colour);
        }
        for (a, z) in [
            ((l, t), (r, t)),
            ((l, b), (r, b)),
            ((l, t), (l, b)),
            ((r, t), (r, b)),
        ] {
            cv.line(a, z, 1, BLACK);
        }
        cv.text(title, LEFT as i64, 12, Anchor::Start, BLACK);
        let x_mid = (LEFT + PLOT_W / 2) as i64;
        cv.text(x_label, x_mid, H as i64 - 22, Anchor::Middle, BLACK);
        cv.vertical_text(y_label, 12, (t + Self::PH / 2.0) as i64, y_colour);
    }

    /// A line through the finite points of `(x, y)`, 2 px deep.
    fn polyline(&self, cv: &mut Canvas, pts: impl Iterator<Item = (f64, f64)>, c: [u8; 3]) {
        let pts: Vec<(f64, f64)> = pts
            .filter(|p| p.1.is_finite())
            .map(|(x, y)| self.px(x, y))
            .collect();
        for w in pts.windows(2) {
            cv.line(w[0], w[1], 2, c);
        }
    }

    /// The area between `lo` and `hi` over `x`, filled pixel column by column.
    fn fill(&self, cv: &mut Canvas, x: &[f64], lo: &[f64], hi: &[f64], c: [u8; 3]) {
        for (xs, (lo, hi)) in x.windows(2).zip(lo.windows(2).zip(hi.windows(2))) {
            let (x0, x1) = (self.px(xs[0], 0.0).0, self.px(xs[1], 0.0).0);
            let mut px = x0;
            while px <= x1 {
                let t = if x1 > x0 { (px - x0) / (x1 - x0) } else { 0.0 };
                let (l, h) = (lo[0] + t * (lo[1] - lo[0]), hi[0] + t * (hi[1] - hi[0]));
                if l.is_finite() && h.is_finite() {
                    cv.line((px, self.px(0.0, l).1), (px, self.px(0.0, h).1), 1, c);
                }
                px += 1.0;
            }
        }
    }
}

/// (min, max) of the finite values, (∞, −∞) when there are none.
fn finite_range(v: impl Iterator<Item = f64>) -> (f64, f64) {
    v.filter(|y| y.is_finite())
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), y| {
            (a.min(y), b.max(y))
        })
}

/// `c` mixed three parts white to one: a band's fill.
fn pale(c: [u8; 3]) -> [u8; 3] {
    c.map(|v| ((v as u16 + 3 * 255) / 4) as u8)
}

/// Plot `bands` on one shared pair of axes: each band's spread as a pale
/// fill and its mean as a line (colours in order: blue, red, green,
/// purple), with `text`'s title, axis labels and one legend entry per
/// band. Returns the data ranges `((x_lo, x_hi), (y_lo, y_hi))`.
pub fn write_band_plot(
    path: &Path,
    bands: &[Band],
    text: &PlotText,
) -> Result<((f64, f64), (f64, f64)), String> {
    let xr = finite_range(bands.iter().flat_map(|b| b.x.iter().copied()));
    let yr = finite_range(bands.iter().flat_map(|b| b.lo.iter().chain(&b.hi).copied()));
    let frame = Frame {
        x: Axis::new(xr),
        y: Axis::new(yr),
    };
    let note = "band: seeds' range";
    let longest = text.labels.iter().map(|l| 30 + text_width(l, SCALE));
    let right = longest.chain([text_width(note, SCALE)]).max().unwrap_or(0) + 40;
    let mut cv = Canvas::new(LEFT + PLOT_W + right, H);
    frame.draw(&mut cv, text.title, text.x_label, text.y_label, BLACK);
    for (b, c) in bands.iter().zip(COLOURS.iter().cycle()) {
        frame.fill(&mut cv, &b.x, &b.lo, &b.hi, pale(*c));
    }
    for (b, c) in bands.iter().zip(COLOURS.iter().cycle()) {
        frame.polyline(&mut cv, b.x.iter().copied().zip(b.mean.iter().copied()), *c);
    }
    let x = (LEFT + PLOT_W + 16) as f64;
    for (i, (label, c)) in text.labels.iter().zip(COLOURS.iter().cycle()).enumerate() {
        let y = (TOP + 12 + 22 * i) as f64;
        cv.line((x, y - 1.0), (x + 22.0, y - 1.0), 3, *c);
        cv.text(
            label,
            x as i64 + 30,
            y as i64 - TEXT_H / 2,
            Anchor::Start,
            BLACK,
        );
    }
    let y = (TOP + 12 + 22 * text.labels.len()) as i64 - TEXT_H / 2;
    cv.text(note, x as i64, y, Anchor::Start, NOTE);
    cv.save(path)?;
    Ok((xr, yr))
}

/// Plot two series of `(x, y)` over a shared x axis, `left` in blue on the
/// left axis and `right` in red on its own axis at the right, each axis
/// lettered in its series' colour with the series' label. Returns each
/// series' (min, max) of y.
pub fn write_learning_curve(
    path: &Path,
    title: &str,
    x_label: &str,
    left: (&str, &[(f64, f64)]),
    right: (&str, &[(f64, f64)]),
) -> Result<[(f64, f64); 2], String> {
    let xr = finite_range(left.1.iter().chain(right.1).map(|p| p.0));
    let ranges = [left.1, right.1].map(|s| finite_range(s.iter().map(|p| p.1)));
    let frames = ranges.map(|yr| Frame {
        x: Axis::new(xr),
        y: Axis::new(yr),
    });
    let mut cv = Canvas::new(LEFT + PLOT_W + LEFT, H);
    frames[0].draw(&mut cv, title, x_label, left.0, COLOURS[0]);
    let edge = (LEFT + PLOT_W) as f64;
    for &v in &frames[1].y.ticks {
        let (_, y) = frames[1].px(0.0, v);
        cv.line((edge, y), (edge + 5.0, y), 1, COLOURS[1]);
        let at = (edge as i64 + 9, y as i64 - TEXT_H / 2);
        cv.text(&tick_label(v), at.0, at.1, Anchor::Start, COLOURS[1]);
    }
    let mid = (TOP as f64 + Frame::PH / 2.0) as i64;
    let x = (cv.w - 12) as i64 - TEXT_H;
    cv.vertical_text(right.0, x, mid, COLOURS[1]);
    for (f, (s, c)) in frames.iter().zip([left.1, right.1].iter().zip(COLOURS)) {
        f.polyline(&mut cv, s.iter().copied(), c);
    }
    cv.save(path)?;
    Ok(ranges)
}
