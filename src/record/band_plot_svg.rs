//! Learning curves of several methods as SVG, with what a reader needs to
//! read them: a title, labelled axes with ticks at round values and a grid,
//! a legend, each method's seed mean as a line and its seeds' spread
//! (lowest to highest) as a pale band — `pronk compare --svg`.

use std::fmt::Write;
use std::path::Path;

use super::command_grid_svg::escape;
use super::learning_curve_png::Band;

/// What the plot says beside the curves.
pub struct PlotText<'a> {
    /// Title above the plot.
    pub title: &'a str,
    /// x axis label.
    pub x_label: &'a str,
    /// y axis label.
    pub y_label: &'a str,
    /// One legend entry per band, in order.
    pub labels: &'a [String],
}

/// Line colours in order (the PNG's: blue, red, green, purple).
const COLOURS: [&str; 4] = ["#1f4fd8", "#d62728", "#2ca02c", "#8e44ad"];
/// The plot area's size and margins (the right one grows with the legend).
const PLOT_W: f64 = 490.0;
const H: f64 = 440.0;
const LEFT: f64 = 80.0;
const TOP: f64 = 40.0;
const BOTTOM: f64 = 60.0;

/// `[lo, hi]` widened to the round ticks just outside it, and the ticks.
pub(super) fn padded(lo: f64, hi: f64) -> ((f64, f64), Vec<f64>) {
    let t = ticks(lo, hi);
    if t.len() < 2 {
        return ((lo, hi), t);
    }
    let step = t[1] - t[0];
    let (a, b) = (t[0] - step, t[t.len() - 1] + step);
    let lo2 = if t[0] - lo > 1e-9 * step { a } else { t[0] };
    let hi2 = if hi - t[t.len() - 1] > 1e-9 * step {
        b
    } else {
        t[t.len() - 1]
    };
    ((lo2, hi2), ticks(lo2, hi2))
}

/// Round tick values covering `[lo, hi]`: steps of 1, 2 or 5 × 10^k, about
/// five of them.
pub fn ticks(lo: f64, hi: f64) -> Vec<f64> {
    if !(lo.is_finite() && hi.is_finite()) || hi <= lo {
        return vec![lo];
    }
    let raw = (hi - lo) / 5.0;
    let e = raw.log10().floor() as i32;
    let p = 10f64.powi(e);
    let m = [1i64, 2, 5, 10]
        .into_iter()
        .find(|m| *m as f64 * p >= raw)
        .unwrap_or(10);
    let step = m as f64 * p;
    // k·m·10^e, divided rather than multiplied for e < 0 so that 0.6 is
    // 6 / 10 and not 3 × 0.2.
    let value = |k: i64| {
        let n = (k * m) as f64;
        if e < 0 {
            n / 10f64.powi(-e)
        } else {
            n * p
        }
    };
    let first = (lo / step).ceil() as i64;
    let last = (hi / step).floor() as i64;
    (first..=last).map(value).collect()
}

/// A tick label: scientific for large values (env steps: `1.5e6`).
pub(super) fn tick_label(v: f64) -> String {
    if v != 0.0 && v.abs() >= 1e4 {
        let e = v.abs().log10().floor() as i32;
        let m = v / 10f64.powi(e);
        format!("{}e{e}", trim(m))
    } else {
        trim(v)
    }
}

fn trim(v: f64) -> String {
    let s = format!("{v:.3}");
    let s = s.trim_end_matches('0').trim_end_matches('.');
    if s == "-0" {
        "0".into()
    } else {
        s.to_string()
    }
}

/// Write `bands` on one pair of axes to `path` as SVG; returns the axes'
/// data ranges `((x_lo, x_hi), (y_lo, y_hi))`.
pub fn write_band_plot_svg(
    path: &Path,
    bands: &[Band],
    text: &PlotText,
) -> Result<((f64, f64), (f64, f64)), String> {
    let range = |v: &mut dyn Iterator<Item = f64>| {
        v.filter(|y| y.is_finite())
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), y| {
                (a.min(y), b.max(y))
            })
    };
    let xr = range(&mut bands.iter().flat_map(|b| b.x.iter().copied()));
    let yr = range(&mut bands.iter().flat_map(|b| b.lo.iter().chain(&b.hi).copied()));
    let ((xa, xt), (ya, yt)) = (padded(xr.0, xr.1), padded(yr.0, yr.1));
    let longest = text
        .labels
        .iter()
        .map(|l| l.chars().count())
        .max()
        .unwrap_or(0);
    let right = (60.0 + 7.5 * longest as f64).max(190.0);
    let w = LEFT + PLOT_W + right;
    let (pw, ph) = (PLOT_W, H - TOP - BOTTOM);
    let frac = |v: f64, (lo, hi): (f64, f64)| if hi > lo { (v - lo) / (hi - lo) } else { 0.5 };
    let px = |x: f64| LEFT + frac(x, xa) * pw;
    let py = |y: f64| TOP + (1.0 - frac(y, ya)) * ph;
    let mut s = String::new();
    let _ = writeln!(
        s,
        r#"<svg xmlns="http://www.w3.org/2000/svg" width="{w}" height="{H}" font-family="sans-serif" font-size="12">"#
    );
    let _ = writeln!(s, r#"<rect width="100%" height="100%" fill="white"/>"#);
    let _ = writeln!(
        s,
        r#"<text x="{LEFT}" y="24" font-size="14">{}</text>"#,
        escape(text.title)
    );
    for t in xt {
        let x = px(t);
        let _ = writeln!(
            s,
            r##"<line x1="{x:.1}" y1="{TOP}" x2="{x:.1}" y2="{:.1}" stroke="#e4e4e4"/><text x="{x:.1}" y="{:.1}" text-anchor="middle">{}</text>"##,
            TOP + ph,
            TOP + ph + 16.0,
            tick_label(t)
        );
    }
    for t in yt {
        let y = py(t);
        let _ = writeln!(
            s,
            r##"<line x1="{LEFT}" y1="{y:.1}" x2="{:.1}" y2="{y:.1}" stroke="#e4e4e4"/><text x="{:.1}" y="{:.1}" text-anchor="end">{}</text>"##,
            LEFT + pw,
            LEFT - 6.0,
            y + 4.0,
            tick_label(t)
        );
    }
    let _ = writeln!(
        s,
        r#"<rect x="{LEFT}" y="{TOP}" width="{pw}" height="{ph}" fill="none" stroke="black"/>"#
    );
    for (b, c) in bands.iter().zip(COLOURS.iter().cycle()) {
        let pts = |ys: &[f64]| -> Vec<String> {
            b.x.iter()
                .zip(ys)
                .filter(|(_, y)| y.is_finite())
                .map(|(x, y)| format!("{:.1},{:.1}", px(*x), py(*y)))
                .collect()
        };
        let mut area = pts(&b.hi);
        area.extend(pts(&b.lo).into_iter().rev());
        if !area.is_empty() {
            let _ = writeln!(
                s,
                r#"<polygon points="{}" fill="{c}" fill-opacity="0.18" stroke="none"/>"#,
                area.join(" ")
            );
        }
        let _ = writeln!(
            s,
            r#"<polyline points="{}" fill="none" stroke="{c}" stroke-width="2"/>"#,
            pts(&b.mean).join(" ")
        );
    }
    for (i, (label, c)) in text.labels.iter().zip(COLOURS.iter().cycle()).enumerate() {
        let y = TOP + 14.0 + 20.0 * i as f64;
        let x = LEFT + pw + 16.0;
        let _ = writeln!(
            s,
            r#"<line x1="{x}" y1="{y}" x2="{}" y2="{y}" stroke="{c}" stroke-width="3"/><text x="{}" y="{}">{}</text>"#,
            x + 22.0,
            x + 28.0,
            y + 4.0,
            escape(label)
        );
    }
    let _ = writeln!(
        s,
        r##"<text x="{}" y="{}" fill="#555">band: seeds' range</text>"##,
        LEFT + pw + 16.0,
        TOP + 14.0 + 20.0 * text.labels.len() as f64 + 4.0
    );
    let _ = writeln!(
        s,
        r#"<text x="{:.1}" y="{:.1}" text-anchor="middle">{}</text>"#,
        LEFT + pw / 2.0,
        H - 18.0,
        escape(text.x_label)
    );
    let _ = writeln!(
        s,
        r#"<text transform="translate(22 {:.1}) rotate(-90)" text-anchor="middle">{}</text>"#,
        TOP + ph / 2.0,
        escape(text.y_label)
    );
    s.push_str("</svg>\n");
    std::fs::write(path, s).map_err(|e| format!("{}: {e}", path.display()))?;
    Ok((xr, yr))
}
