//! A heatmap of per-cell tracking errors over the (v_x, ω_z) command plane
//! as SVG (Margolis et al. Fig. 3a/b): darker is better, cells where a
//! trial fell are grey and crossed; labelled axes with ticks at the cell
//! centres, a colour bar and a title.

use std::fmt::Write;
use std::path::Path;

/// One cell of the heatmap.
pub struct HeatCell {
    /// Commanded forward velocity at its centre (m/s).
    pub vx: f32,
    /// Commanded yaw rate at its centre (rad/s).
    pub wz: f32,
    /// Its error, `None` where a trial fell.
    pub error: Option<f32>,
    /// Text shown when hovering over it.
    pub note: String,
}

/// Errors at or above this are drawn in the colour bar's last colour.
pub(super) const ERROR_MAX: f32 = 1.0;
const CELL: f32 = 48.0;
const LEFT: f32 = 90.0;
const TOP: f32 = 50.0;

/// The colour of error `e` in `[0, ERROR_MAX]`: dark blue (0) through
/// purple and orange to pale yellow (≥ `ERROR_MAX`).
pub fn error_colour(e: f32) -> [u8; 3] {
    const STOPS: [[f32; 3]; 4] = [
        [13.0, 8.0, 135.0],
        [156.0, 23.0, 158.0],
        [237.0, 121.0, 83.0],
        [240.0, 249.0, 33.0],
    ];
    let t = (e / ERROR_MAX).clamp(0.0, 1.0) * (STOPS.len() - 1) as f32;
    let i = (t.floor() as usize).min(STOPS.len() - 2);
    let f = t - i as f32;
    let mix = |k: usize| (STOPS[i][k] + f * (STOPS[i + 1][k] - STOPS[i][k])).round() as u8;
    [mix(0), mix(1), mix(2)]
}

/// The grid's distinct v_x (columns) and ω_z (rows) centres, increasing.
pub(super) fn grid_axes(cells: &[HeatCell]) -> (Vec<f32>, Vec<f32>) {
    let axis = |f: fn(&HeatCell) -> f32| {
        let mut v: Vec<f32> = cells.iter().map(f).collect();
        v.sort_by(f32::total_cmp);
        v.dedup();
        v
    };
    (axis(|c| c.vx), axis(|c| c.wz))
}

/// `(column, row)` of `c` on the axes of [`grid_axes`] (row 0 at the
/// lowest ω_z).
pub(super) fn cell_index(c: &HeatCell, vxs: &[f32], wzs: &[f32]) -> (usize, usize) {
    (
        vxs.iter().position(|v| *v == c.vx).unwrap_or(0),
        wzs.iter().position(|v| *v == c.wz).unwrap_or(0),
    )
}

/// Write the heatmap of `cells` (`resolution` wide in both axes) to `path`.
pub fn write_command_grid_svg(
    path: &Path,
    cells: &[HeatCell],
    resolution: f32,
    title: &str,
) -> Result<(), String> {
    let (vxs, wzs) = grid_axes(cells);
    let (w, h) = (vxs.len() as f32 * CELL, wzs.len() as f32 * CELL);
    let bar_x = LEFT + w + 40.0;
    let mut s = String::new();
    let _ = writeln!(
        s,
        r#"<svg xmlns="http://www.w3.org/2000/svg" width="{}" height="{}" font-family="sans-serif" font-size="12">"#,
        bar_x + 110.0,
        TOP + h + 70.0
    );
    let _ = writeln!(s, r#"<rect width="100%" height="100%" fill="white"/>"#);
    let _ = writeln!(
        s,
        r#"<text x="{}" y="25" font-size="14">{}</text>"#,
        LEFT,
        escape(title)
    );
    for c in cells {
        let (col, row) = cell_index(c, &vxs, &wzs);
        let (x, y) = (LEFT + col as f32 * CELL, TOP + h - (row + 1) as f32 * CELL);
        let fill = match c.error {
            None => "rgb(170,170,170)".to_string(),
            Some(e) => {
                let [r, g, b] = error_colour(e);
                format!("rgb({r},{g},{b})")
            }
        };
        let _ = writeln!(
            s,
            r#"<rect x="{x}" y="{y}" width="{CELL}" height="{CELL}" fill="{fill}" stroke="white"><title>{}</title></rect>"#,
            escape(&c.note)
        );
        if c.error.is_none() {
            let (x1, y1) = (x + CELL, y + CELL);
            let _ = writeln!(
                s,
                r#"<path d="M{x} {y} L{x1} {y1} M{x1} {y} L{x} {y1}" stroke="white"/>"#
            );
        }
    }
    for (i, v) in vxs.iter().enumerate() {
        let x = LEFT + (i as f32 + 0.5) * CELL;
        let _ = writeln!(
            s,
            r#"<text x="{x}" y="{}" text-anchor="middle">{v:.2}</text>"#,
            TOP + h + 16.0
        );
    }
    for (i, v) in wzs.iter().enumerate() {
        let y = TOP + h - (i as f32 + 0.5) * CELL + 4.0;
        let _ = writeln!(
            s,
            r#"<text x="{}" y="{y}" text-anchor="end">{v:.2}</text>"#,
            LEFT - 6.0
        );
    }
    let _ = writeln!(
        s,
        r#"<text x="{}" y="{}" text-anchor="middle">commanded v_x (m/s), cells {resolution} wide</text>"#,
        LEFT + w / 2.0,
        TOP + h + 40.0
    );
    let _ = writeln!(
        s,
        r#"<text transform="translate(30 {}) rotate(-90)" text-anchor="middle">commanded ω_z (rad/s)</text>"#,
        TOP + h / 2.0
    );
    // Colour bar: 20 steps from 0 to ERROR_MAX, ticks every quarter.
    let steps = 20;
    for k in 0..steps {
        let e = ERROR_MAX * (k as f32 + 0.5) / steps as f32;
        let [r, g, b] = error_colour(e);
        let y = TOP + h - (k + 1) as f32 * h / steps as f32;
        let _ = writeln!(
            s,
            r#"<rect x="{bar_x}" y="{y}" width="18" height="{}" fill="rgb({r},{g},{b})"/>"#,
            h / steps as f32 + 0.5
        );
    }
    for q in 0..=4 {
        let e = ERROR_MAX * q as f32 / 4.0;
        let y = TOP + h - h * q as f32 / 4.0 + 4.0;
        let label = if q == 4 {
            format!("≥ {e:.2}")
        } else {
            format!("{e:.2}")
        };
        let _ = writeln!(s, r#"<text x="{}" y="{y}">{label}</text>"#, bar_x + 24.0);
    }
    let _ = writeln!(
        s,
        r#"<text x="{bar_x}" y="{}">error (max of m/s, rad/s)</text>"#,
        TOP - 10.0
    );
    let _ = writeln!(
        s,
        r#"<text x="{bar_x}" y="{}">grey ×: a trial fell</text>"#,
        TOP + h + 40.0
    );
    s.push_str("</svg>\n");
    std::fs::write(path, s).map_err(|e| format!("{}: {e}", path.display()))
}

/// `text` with XML's special characters escaped.
pub fn escape(text: &str) -> String {
    text.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
}
