//! `pronk compare --command-area`: Margolis et al.'s Fig. 3c, the command
//! area (the area of the (v_x, ω_z) cells tracked within a threshold)
//! against the threshold, per method over seeds, from the JSON reports of
//! `pronk eval --command-grid` (one per seed); an SVG or PNG with the
//! seeds' spread and a table at a few thresholds.

use std::path::{Path, PathBuf};

use super::compare::{mean_std, parse_method, CompareArgs};
use crate::record::{write_band_plot, write_band_plot_svg, Band, PlotText};

/// One method's curve.
#[derive(Clone, Debug, serde::Serialize)]
pub struct AreaSummary {
    /// Label.
    pub label: String,
    /// Reports (seeds).
    pub seeds: usize,
    /// Mean command area over seeds at each threshold (m/s · rad/s).
    pub mean: Vec<f64>,
    /// Standard deviation over seeds at each threshold.
    pub std: Vec<f64>,
    /// Each seed's curve.
    pub per_seed: Vec<Vec<f64>>,
}

/// The whole comparison.
#[derive(Clone, Debug, serde::Serialize)]
pub struct AreaReport {
    /// Thresholds shared by every report (error, max of m/s and rad/s).
    pub thresholds: Vec<f64>,
    /// The grid's whole area (m/s · rad/s).
    pub grid_area: f64,
    /// Per method, in the order given.
    pub methods: Vec<AreaSummary>,
}

/// `(thresholds, command_area, grid_area)` of one `eval --command-grid`
/// report.
fn read_report(path: &Path) -> Result<(Vec<f64>, Vec<f64>, f64), String> {
    let text = std::fs::read_to_string(path).map_err(|e| format!("{}: {e}", path.display()))?;
    let v: serde_json::Value =
        serde_json::from_str(&text).map_err(|e| format!("{}: not JSON: {e}", path.display()))?;
    let nums = |key: &str| -> Result<Vec<f64>, String> {
        v[key]
            .as_array()
            .and_then(|a| a.iter().map(|x| x.as_f64()).collect::<Option<Vec<_>>>())
            .ok_or_else(|| {
                format!(
                    "{}: no `{key}` list of numbers (write it with `pronk eval --command-grid --json`)",
                    path.display()
                )
            })
    };
    let (t, a) = (nums("thresholds")?, nums("command_area")?);
    if t.len() != a.len() || t.is_empty() {
        return Err(format!(
            "{}: {} thresholds but {} command areas",
            path.display(),
            t.len(),
            a.len()
        ));
    }
    let grid = v["grid_area"].as_f64().unwrap_or(f64::NAN);
    Ok((t, a, grid))
}

/// `pronk compare --command-area`.
pub fn run(args: &CompareArgs) -> Result<AreaReport, String> {
    if args.png.is_none() && args.svg.is_none() {
        return Err("give --png FILE or --svg FILE (or both) for the plot".into());
    }
    for p in args.png.iter().chain(&args.svg).chain(&args.json) {
        crate::json_file::check_target(p)?;
    }
    let methods = args
        .methods
        .iter()
        .map(|m| parse_method(m))
        .collect::<Result<Vec<(String, Vec<PathBuf>)>, _>>()?;
    let mut shared: Option<(Vec<f64>, f64)> = None;
    let mut summaries = Vec::new();
    let mut bands = Vec::new();
    for (label, files) in &methods {
        let mut per_seed = Vec::new();
        for f in files {
            let (t, a, grid) = read_report(f)?;
            match &shared {
                None => shared = Some((t, grid)),
                Some((t0, _)) if *t0 != t => {
                    return Err(format!(
                        "{}: thresholds differ from the first report's",
                        f.display()
                    ))
                }
                _ => {}
            }
            per_seed.push(a);
        }
        let k = per_seed[0].len();
        let at = |i: usize| per_seed.iter().map(|s| s[i]).collect::<Vec<_>>();
        let stats: Vec<(f64, f64)> = (0..k).map(|i| mean_std(&at(i))).collect();
        let fold = |i: usize, f: fn(f64, f64) -> f64, init| at(i).into_iter().fold(init, f);
        bands.push(Band {
            x: shared.as_ref().expect("set").0.clone(),
            mean: stats.iter().map(|s| s.0).collect(),
            lo: (0..k).map(|i| fold(i, f64::min, f64::INFINITY)).collect(),
            hi: (0..k)
                .map(|i| fold(i, f64::max, f64::NEG_INFINITY))
                .collect(),
        });
        summaries.push(AreaSummary {
            label: label.clone(),
            seeds: files.len(),
            mean: stats.iter().map(|s| s.0).collect(),
            std: stats.iter().map(|s| s.1).collect(),
            per_seed,
        });
    }
    let (thresholds, grid_area) = shared.expect("at least one method");
    let labels: Vec<String> = summaries
        .iter()
        .map(|m| format!("{} ({})", m.label, super::compare::seeds_label(m.seeds)))
        .collect();
    let title = if args.title == super::compare::DEFAULT_TITLE {
        "command area over seeds"
    } else {
        &args.title
    };
    let text = PlotText {
        title,
        x_label: "error threshold (max of m/s and rad/s)",
        y_label: "command area (m/s · rad/s)",
        labels: &labels,
    };
    if let Some(p) = &args.png {
        write_band_plot(p, &bands, &text)?;
    }
    if let Some(p) = &args.svg {
        write_band_plot_svg(p, &bands, &text)?;
    }
    let report = AreaReport {
        thresholds,
        grid_area,
        methods: summaries,
    };
    if let Some(p) = &args.json {
        crate::json_file::write(p, &report)?;
    }
    Ok(report)
}

/// The report as a Markdown table at thresholds 0.1, 0.25, 0.5 and 1.0
/// (those the reports have).
pub fn area_table(r: &AreaReport) -> String {
    let cols: Vec<usize> = [0.1, 0.25, 0.5, 1.0]
        .iter()
        .filter_map(|t| r.thresholds.iter().position(|x| (x - t).abs() < 1e-6))
        .collect();
    let mut s = String::from("| method | seeds |");
    for c in &cols {
        s += &format!(" area at {} |", r.thresholds[*c]);
    }
    s += &format!("\n|---|---|{}\n", "---|".repeat(cols.len()));
    for m in &r.methods {
        s += &format!("| {} | {} |", m.label, m.seeds);
        for c in &cols {
            s += &format!(" {:.2} ± {:.2} |", m.mean[*c], m.std[*c]);
        }
        s.push('\n');
    }
    s += &format!("grid area {} m/s · rad/s\n", r.grid_area);
    s
}
