//! The command-grid heatmap of [`super::command_grid_svg`] as a PNG
//! (Margolis et al. Fig. 3a/b): the same cells, colours, axes, colour bar
//! and title, lettered in the bitmap font; cells where a trial fell are
//! grey and crossed.

use std::path::Path;

use super::bitmap_font::text_width;
use super::command_grid_svg::{cell_index, error_colour, grid_axes, HeatCell, ERROR_MAX};
use super::raster_canvas::{Anchor, Canvas, SCALE, TEXT_H};

/// Cell size and margins in pixels.
const CELL: i64 = 48;
const LEFT: i64 = 96;
const TOP: i64 = 56;
const BOTTOM: i64 = 64;
const BAR_W: i64 = 18;
/// Colour of a cell where a trial fell.
pub const FALLEN: [u8; 3] = [170, 170, 170];
const BLACK: [u8; 3] = [0, 0, 0];
const WHITE: [u8; 3] = [255, 255, 255];

/// Write the heatmap of `cells` (`resolution` wide in both axes) to `path`
/// as PNG.
pub fn write_command_grid_png(
    path: &Path,
    cells: &[HeatCell],
    resolution: f32,
    title: &str,
) -> Result<(), String> {
    let (vxs, wzs) = grid_axes(cells);
    let (w, h) = (vxs.len() as i64 * CELL, wzs.len() as i64 * CELL);
    let bar_x = LEFT + w + 40;
    let y_label = "commanded yaw rate w_z (rad/s)";
    let x_label = format!("commanded v_x (m/s), cells {resolution} wide");
    let width = (bar_x + 260)
        .max(LEFT + text_width(title, SCALE) as i64 + 16)
        .max(LEFT + text_width(&x_label, SCALE) as i64 + 16);
    // A short grid still has room for the ω_z label beside it.
    let height = (TOP + h + BOTTOM).max(text_width(y_label, SCALE) as i64 + 2 * TOP);
    let mut cv = Canvas::new(width as usize, height as usize);
    cv.text(title, LEFT, 16, Anchor::Start, BLACK);
    for c in cells {
        let (col, row) = cell_index(c, &vxs, &wzs);
        let (x, y) = (LEFT + col as i64 * CELL, TOP + h - (row as i64 + 1) * CELL);
        let fill = c.error.map_or(FALLEN, error_colour);
        cv.fill_rect((x + 1, y + 1), (x + CELL - 1, y + CELL - 1), fill);
        if c.error.is_none() {
            let (a, b) = ((x + 4) as f64, (x + CELL - 4) as f64);
            let (t, u) = ((y + 4) as f64, (y + CELL - 4) as f64);
            cv.line((a, t), (b, u), 1, WHITE);
            cv.line((b, t), (a, u), 1, WHITE);
        }
    }
    for (i, v) in vxs.iter().enumerate() {
        let x = LEFT + i as i64 * CELL + CELL / 2;
        cv.text(&format!("{v:.2}"), x, TOP + h + 8, Anchor::Middle, BLACK);
    }
    for (i, v) in wzs.iter().enumerate() {
        let y = TOP + h - i as i64 * CELL - CELL / 2 - TEXT_H / 2;
        cv.text(&format!("{v:.2}"), LEFT - 8, y, Anchor::End, BLACK);
    }
    if text_width(&x_label, SCALE) as i64 > w {
        cv.text(&x_label, LEFT, TOP + h + 34, Anchor::Start, BLACK);
    } else {
        cv.text(&x_label, LEFT + w / 2, TOP + h + 34, Anchor::Middle, BLACK);
    }
    cv.vertical_text(y_label, 14, (TOP + h / 2).max(height / 2), BLACK);
    // Colour bar: one pixel row per colour from 0 (bottom) to ERROR_MAX.
    for k in 0..h {
        let e = ERROR_MAX * (k as f32 + 0.5) / h as f32;
        let y = TOP + h - 1 - k;
        cv.fill_rect((bar_x, y), (bar_x + BAR_W, y + 1), error_colour(e));
    }
    for q in 0..=4 {
        let e = ERROR_MAX * q as f32 / 4.0;
        let y = TOP + h - h * q / 4 - TEXT_H / 2;
        let label = if q == 4 {
            format!(">= {e:.2}")
        } else {
            format!("{e:.2}")
        };
        cv.text(&label, bar_x + BAR_W + 6, y, Anchor::Start, BLACK);
    }
    cv.text(
        "error (max of m/s, rad/s)",
        bar_x,
        TOP - 22,
        Anchor::Start,
        BLACK,
    );
    cv.text(
        "grey x: a trial fell",
        bar_x,
        TOP + h + 22,
        Anchor::Start,
        BLACK,
    );
    cv.save(path)
}
