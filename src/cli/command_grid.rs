//! `pronk eval --command-grid`: Margolis et al.'s evaluation (paper 002,
//! Section IV, Fig. 3): trials at the centre of every cell of the command
//! curriculum's (v_x, ω_z) grid, the per-cell tracking errors, and the
//! command area (the area of the cells tracked within a threshold) as a
//! curve over thresholds; optionally a heatmap (SVG or PNG).
//!
//! A cell is tracked within `τ` when none of its trials fell and both its
//! mean |v_x − v_x*| (m/s) and its mean |ω_z − ω_z*| (rad/s) are at most
//! `τ`; its area is `resolution²` (m/s · rad/s).

use std::path::PathBuf;

use super::evaluate::{run_trials, EvalArgs, RecordArgs, TrialSetup};
use crate::config::Config;
use crate::record::{write_command_grid_png, write_command_grid_svg, HeatCell};

/// The thresholds of the command-area curve: 0.05 to 1.0 in steps of 0.05
/// (in m/s for v_x and rad/s for ω_z).
pub fn thresholds() -> Vec<f32> {
    (1..=20).map(|k| k as f32 / 20.0).collect()
}

/// One cell of the grid, over its trials.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct GridCell {
    /// Commanded forward velocity at the cell's centre (m/s).
    pub vx: f32,
    /// Commanded yaw rate at the cell's centre (rad/s).
    pub wz: f32,
    /// Mean |v_x − v_x*| over the trials (m/s).
    pub vx_error: f32,
    /// Mean |ω_z − ω_z*| over the trials (rad/s).
    pub wz_error: f32,
    /// Trials that fell / trials.
    pub fall_rate: f32,
}

impl GridCell {
    /// The error that decides whether the cell is tracked: the larger of
    /// its two, infinite when a trial fell.
    pub fn error(&self) -> f32 {
        if self.fall_rate > 0.0 {
            f32::INFINITY
        } else {
            self.vx_error.max(self.wz_error)
        }
    }

    /// The cell as the heatmap draws it.
    fn heat(&self) -> HeatCell {
        HeatCell {
            vx: self.vx,
            wz: self.wz,
            error: (self.fall_rate == 0.0).then(|| self.error()),
            note: format!(
                "v_x {:.2} m/s, ω_z {:.2} rad/s: |e_vx| {:.3} m/s, |e_ωz| {:.3} rad/s, falls {:.0} %",
                self.vx,
                self.wz,
                self.vx_error,
                self.wz_error,
                100.0 * self.fall_rate
            ),
        }
    }
}

/// The JSON report of `pronk eval --command-grid`.
#[derive(Clone, Debug, serde::Serialize)]
pub struct CommandGridReport {
    /// Run directory.
    pub run: PathBuf,
    /// Trials per cell.
    pub trials: usize,
    /// Seconds per trial.
    pub seconds: f32,
    /// Cell size in both axes (m/s and rad/s).
    pub resolution: f32,
    /// The cells, v_x-major.
    pub cells: Vec<GridCell>,
    /// Thresholds of the command-area curve.
    pub thresholds: Vec<f32>,
    /// Command area at each threshold (m/s · rad/s).
    pub command_area: Vec<f32>,
    /// The whole grid's area (m/s · rad/s).
    pub grid_area: f32,
}

/// The command area of `cells` (each `resolution` wide in both axes) at
/// each of `thresholds`.
pub fn command_area(cells: &[GridCell], resolution: f32, thresholds: &[f32]) -> Vec<f32> {
    thresholds
        .iter()
        .map(|t| {
            let tracked = cells.iter().filter(|c| c.error() <= *t).count();
            tracked as f32 * resolution * resolution
        })
        .collect()
}

/// Cell centres of `[lo, hi]` in steps of `res`.
fn centres([lo, hi]: [f32; 2], res: f32) -> Vec<f32> {
    let n = ((hi - lo) / res).round().max(1.0) as usize;
    (0..n).map(|k| lo + res * (k as f32 + 0.5)).collect()
}

/// `pronk eval --command-grid`: the grid of the run's
/// `[command_curriculum]` (its `vx_range`, `wz_range` and `resolution`).
pub fn run(args: &EvalArgs) -> Result<CommandGridReport, String> {
    if args.trials == 0 {
        return Err("--trials must be at least 1".into());
    }
    for p in [&args.json, &args.heatmap].into_iter().flatten() {
        crate::json_file::check_target(p)?;
    }
    if let Some(p) = &args.heatmap {
        if !matches!(p.extension().and_then(|e| e.to_str()), Some("svg" | "png")) {
            return Err(format!(
                "--heatmap {}: write an .svg or a .png file",
                p.display()
            ));
        }
    }
    let cfg = Config::load(&args.run.join("config.toml"))?;
    let c = &cfg.env.command_curriculum;
    let (vxs, wzs) = (
        centres(c.vx_range, c.resolution),
        centres(c.wz_range, c.resolution),
    );
    let cells: Vec<(f32, f32)> = vxs
        .iter()
        .flat_map(|vx| wzs.iter().map(move |wz| (*vx, *wz)))
        .collect();
    let k = args.trials;
    let vx: Vec<f32> = cells
        .iter()
        .flat_map(|c| std::iter::repeat_n(c.0, k))
        .collect();
    let wz: Vec<f32> = cells
        .iter()
        .flat_map(|c| std::iter::repeat_n(c.1, k))
        .collect();
    let setup = TrialSetup::of_eval(args);
    let trials = run_trials(&args.run, &vx, Some(&wz), setup, &RecordArgs::default())?;
    let grid: Vec<GridCell> = trials
        .chunks(k)
        .zip(&cells)
        .map(|(t, &(vx, wz))| {
            let mean =
                |f: fn(&super::evaluate::Trial) -> f32| t.iter().map(f).sum::<f32>() / k as f32;
            GridCell {
                vx,
                wz,
                vx_error: mean(|t| t.tracking_error),
                wz_error: mean(|t| t.yaw_error),
                fall_rate: mean(|t| if t.fell_at.is_some() { 1.0 } else { 0.0 }),
            }
        })
        .collect();
    let th = thresholds();
    let report = CommandGridReport {
        run: args.run.clone(),
        trials: k,
        seconds: args.seconds,
        resolution: c.resolution,
        command_area: command_area(&grid, c.resolution, &th),
        thresholds: th,
        grid_area: cells.len() as f32 * c.resolution * c.resolution,
        cells: grid,
    };
    if let Some(p) = &args.heatmap {
        let title = format!("{}: tracking error per command cell", args.run.display());
        let heat: Vec<HeatCell> = report.cells.iter().map(GridCell::heat).collect();
        if p.extension().and_then(|e| e.to_str()) == Some("png") {
            write_command_grid_png(p, &heat, c.resolution, &title)?;
        } else {
            write_command_grid_svg(p, &heat, c.resolution, &title)?;
        }
    }
    if let Some(p) = &args.json {
        if !crate::json_file::is_stdout(Some(p)) {
            crate::json_file::write(p, &report)?;
        }
    }
    Ok(report)
}
