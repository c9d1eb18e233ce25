//! `pronk compare`: learning curves of several methods, each over seeds
//! (run directories written by `pronk train`), on one plot with the
//! seeds' spread, and a table of final returns and of the env steps each
//! method needed to reach the baseline's final return.

use std::path::{Path, PathBuf};

use crate::record::{write_band_plot, write_band_plot_svg, Band, PlotText};

/// The SVG's default title.
pub const DEFAULT_TITLE: &str = "mean return over seeds";

/// Arguments of `pronk compare`.
#[derive(Clone, Debug, clap::Args)]
pub struct CompareArgs {
    /// One method: `LABEL=RUN_DIR,RUN_DIR,…` (one run per seed); repeat
    /// for each method.
    #[arg(long = "method", required = true)]
    pub methods: Vec<String>,
    /// The label whose final return the others are measured against
    /// (default: the last method).
    #[arg(long)]
    pub baseline: Option<String>,
    /// Iterations in the moving average of each run's mean return.
    #[arg(long, default_value_t = 10)]
    pub window: usize,
    /// Iterations at the end over which the final return is averaged.
    #[arg(long, default_value_t = 10)]
    pub last: usize,
    /// Write the plot here as PNG (must not exist), with the SVG's title,
    /// labelled axes, ticks and legend in a bitmap font.
    #[arg(long)]
    pub png: Option<PathBuf>,
    /// Write the plot here as SVG (must not exist), with a title, labelled
    /// axes and ticks, and a legend.
    #[arg(long)]
    pub svg: Option<PathBuf>,
    /// The plot's title (SVG and PNG).
    #[arg(long, default_value = DEFAULT_TITLE)]
    pub title: String,
    /// Compare command areas instead: each method's files are
    /// `pronk eval --command-grid --json` reports (one per seed), plotted
    /// as command area against the error threshold (`--svg`, `--png`).
    #[arg(long)]
    pub command_area: bool,
    /// Write the table as JSON here too (must not exist), or print it
    /// instead of the table with `-` (or `--json` alone).
    #[arg(long, num_args = 0..=1, default_missing_value = crate::json_file::STDOUT)]
    pub json: Option<PathBuf>,
}

/// One method's figures.
#[derive(Clone, Debug, serde::Serialize)]
pub struct MethodSummary {
    /// Label.
    pub label: String,
    /// Seeds (runs).
    pub seeds: usize,
    /// Env steps compared (the shortest run's).
    pub env_steps: f64,
    /// Mean over seeds of each run's final return.
    pub final_return_mean: f64,
    /// Standard deviation over seeds of the final returns.
    pub final_return_std: f64,
    /// Each seed's final return.
    pub final_returns: Vec<f64>,
    /// First env step where the seed-mean (smoothed) curve reached the
    /// baseline's final mean return; `None` if it never did.
    pub steps_to_baseline_final: Option<f64>,
}

/// The whole comparison.
#[derive(Clone, Debug, serde::Serialize)]
pub struct CompareReport {
    /// Baseline label.
    pub baseline: String,
    /// Per method, in the order given.
    pub methods: Vec<MethodSummary>,
    /// Plot axes: env steps and mean return ranges.
    pub x_range: (f64, f64),
    /// See `x_range`.
    pub y_range: (f64, f64),
}

/// `(env_steps, mean_return)` per iteration of a run's `metrics.csv`.
fn read_curve(run: &Path) -> Result<Vec<(f64, f64)>, String> {
    let path = run.join("metrics.csv");
    let text = std::fs::read_to_string(&path).map_err(|e| format!("{}: {e}", path.display()))?;
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().unwrap_or("").split(',').collect();
    let col = |name: &str| {
        header
            .iter()
            .position(|h| *h == name)
            .ok_or_else(|| format!("{}: no `{name}` column", path.display()))
    };
    let (steps, ret) = (col("env_steps")?, col("mean_return")?);
    let mut total = 0.0;
    let mut curve = Vec::new();
    for (i, l) in lines.enumerate() {
        let f: Vec<&str> = l.split(',').collect();
        let num = |k: usize| {
            f.get(k).and_then(|v| v.parse::<f64>().ok()).ok_or_else(|| {
                format!(
                    "{}: line {}: bad value in column {k}",
                    path.display(),
                    i + 2
                )
            })
        };
        total += num(steps)?;
        curve.push((total, num(ret)?));
    }
    if curve.is_empty() {
        return Err(format!("{}: no iterations", path.display()));
    }
    Ok(curve)
}

/// Moving average over the last `w` finite values (NaN until one exists).
fn smooth(y: &[f64], w: usize) -> Vec<f64> {
    (0..y.len())
        .map(|i| {
            let v: Vec<f64> = y[i.saturating_sub(w - 1)..=i]
                .iter()
                .copied()
                .filter(|v| v.is_finite())
                .collect();
            if v.is_empty() {
                f64::NAN
            } else {
                v.iter().sum::<f64>() / v.len() as f64
            }
        })
        .collect()
}

/// Mean and (population) standard deviation.
pub fn mean_std(v: &[f64]) -> (f64, f64) {
    let m = v.iter().sum::<f64>() / v.len() as f64;
    let var = v.iter().map(|x| (x - m).powi(2)).sum::<f64>() / v.len() as f64;
    (m, var.sqrt())
}

/// A method's smoothed curves (one per seed) and their band.
fn method_band(runs: &[PathBuf], window: usize) -> Result<(Band, Vec<Vec<f64>>), String> {
    let curves = runs
        .iter()
        .map(|r| read_curve(r))
        .collect::<Result<Vec<_>, _>>()?;
    let len = curves.iter().map(Vec::len).min().unwrap_or(0);
    let x: Vec<f64> = curves[0][..len].iter().map(|p| p.0).collect();
    let smoothed: Vec<Vec<f64>> = curves
        .iter()
        .map(|c| smooth(&c[..len].iter().map(|p| p.1).collect::<Vec<_>>(), window))
        .collect();
    let at = |i: usize| -> Vec<f64> {
        smoothed
            .iter()
            .map(|s| s[i])
            .filter(|v| v.is_finite())
            .collect()
    };
    let stat = |f: fn(&[f64]) -> f64| (0..len).map(|i| f(&at(i))).collect::<Vec<_>>();
    let nan_if_empty = |v: &[f64], g: fn(f64, f64) -> f64, init: f64| {
        if v.is_empty() {
            f64::NAN
        } else {
            v.iter().copied().fold(init, g)
        }
    };
    let band = Band {
        x,
        mean: stat(|v| {
            if v.is_empty() {
                f64::NAN
            } else {
                v.iter().sum::<f64>() / v.len() as f64
            }
        }),
        lo: (0..len)
            .map(|i| nan_if_empty(&at(i), f64::min, f64::INFINITY))
            .collect(),
        hi: (0..len)
            .map(|i| nan_if_empty(&at(i), f64::max, f64::NEG_INFINITY))
            .collect(),
    };
    Ok((band, smoothed))
}

/// Parse `LABEL=RUN,RUN,…`.
pub fn parse_method(s: &str) -> Result<(String, Vec<PathBuf>), String> {
    let (label, runs) = s
        .split_once('=')
        .ok_or_else(|| format!("--method `{s}`: expected LABEL=RUN_DIR,RUN_DIR,…"))?;
    let runs: Vec<PathBuf> = runs
        .split(',')
        .filter(|r| !r.is_empty())
        .map(PathBuf::from)
        .collect();
    if label.is_empty() || runs.is_empty() {
        return Err(format!(
            "--method `{s}`: needs a label and at least one run"
        ));
    }
    Ok((label.to_string(), runs))
}

/// `pronk compare`.
pub fn run(args: &CompareArgs) -> Result<CompareReport, String> {
    if args.png.is_none() && args.svg.is_none() {
        return Err("give --png FILE or --svg FILE (or both) for the plot".into());
    }
    for p in args.png.iter().chain(&args.svg).chain(&args.json) {
        crate::json_file::check_target(p)?;
    }
    if args.window == 0 || args.last == 0 {
        return Err("--window and --last must be at least 1".into());
    }
    let methods = args
        .methods
        .iter()
        .map(|m| parse_method(m))
        .collect::<Result<Vec<_>, _>>()?;
    let baseline = args
        .baseline
        .clone()
        .unwrap_or_else(|| methods.last().expect("required").0.clone());
    let mut bands = Vec::new();
    let mut finals = Vec::new();
    for (_, runs) in &methods {
        let (band, seeds) = method_band(runs, args.window)?;
        let f: Vec<f64> = seeds
            .iter()
            .map(|s| {
                let tail: Vec<f64> = s[s.len().saturating_sub(args.last)..]
                    .iter()
                    .copied()
                    .filter(|v| v.is_finite())
                    .collect();
                mean_std(&tail).0
            })
            .collect();
        bands.push(band);
        finals.push(f);
    }
    let b = methods
        .iter()
        .position(|(l, _)| *l == baseline)
        .ok_or_else(|| format!("--baseline `{baseline}` is not one of the methods"))?;
    let target = mean_std(&finals[b]).0;
    let summaries = methods
        .iter()
        .zip(bands.iter().zip(&finals))
        .map(|((label, runs), (band, f))| {
            let (m, sd) = mean_std(f);
            MethodSummary {
                label: label.clone(),
                seeds: runs.len(),
                env_steps: *band.x.last().unwrap_or(&0.0),
                final_return_mean: m,
                final_return_std: sd,
                final_returns: f.clone(),
                steps_to_baseline_final: band
                    .x
                    .iter()
                    .zip(&band.mean)
                    .find(|(_, y)| **y >= target)
                    .map(|(x, _)| *x),
            }
        })
        .collect();
    let labels: Vec<String> = methods
        .iter()
        .map(|(l, r)| format!("{l} ({})", seeds_label(r.len())))
        .collect();
    let y_label = format!("mean return ({}-iteration moving average)", args.window);
    let text = PlotText {
        title: &args.title,
        x_label: "env steps",
        y_label: &y_label,
        labels: &labels,
    };
    let mut ranges = None;
    if let Some(p) = &args.png {
        ranges = Some(write_band_plot(p, &bands, &text)?);
    }
    if let Some(p) = &args.svg {
        ranges = Some(write_band_plot_svg(p, &bands, &text)?);
    }
    let (x_range, y_range) = ranges.expect("a plot was asked for");
    let report = CompareReport {
        baseline,
        methods: summaries,
        x_range,
        y_range,
    };
    if let Some(p) = &args.json {
        crate::json_file::write(p, &report)?;
    }
    Ok(report)
}

/// The report as a Markdown table.
pub fn report_table(r: &CompareReport) -> String {
    let mut s = format!(
        "| method | seeds | env steps | final return (mean ± sd) | env steps to {}'s final |\n|---|---|---|---|---|\n",
        r.baseline
    );
    for m in &r.methods {
        let reach = m
            .steps_to_baseline_final
            .map_or("not reached".to_string(), |x| format!("{x:.0}"));
        s += &format!(
            "| {} | {} | {:.0} | {:.3} ± {:.3} | {} |\n",
            m.label, m.seeds, m.env_steps, m.final_return_mean, m.final_return_std, reach
        );
    }
    s += &format!(
        "plot: x = env steps {:.0} … {:.0}, y = mean return {:.3} … {:.3}; method colours in order: blue, red, green, purple\n",
        r.x_range.0, r.x_range.1, r.y_range.0, r.y_range.1
    );
    s
}

/// "1 seed", "3 seeds": a legend's count of runs.
pub fn seeds_label(n: usize) -> String {
    if n == 1 {
        "1 seed".into()
    } else {
        format!("{n} seeds")
    }
}
