//! `pronk compare` on crafted run directories: final returns over seeds,
//! the env steps to reach the baseline's final return, the PNG, and clear
//! errors for bad input.

mod common;

use common::pronk;

use std::path::{Path, PathBuf};

/// A run whose 20 iterations of 100 env steps return `top · i / 19`
/// (iteration 3 ended no episode: NaN).
fn run(dir: &Path, name: &str, top: f64) -> PathBuf {
    let d = dir.join(name);
    std::fs::create_dir_all(&d).unwrap();
    let mut csv = "iteration,env_steps,mean_return,other\n".to_string();
    for i in 0..20 {
        let r = if i == 3 {
            f64::NAN
        } else {
            top * i as f64 / 19.0
        };
        csv += &format!("{},100,{r},7\n", i + 1);
    }
    std::fs::write(d.join("metrics.csv"), csv).unwrap();
    d
}

#[test]
fn compare_reports_final_returns_and_steps_to_the_baseline() {
    let dir = std::env::temp_dir().join(format!("pronk_compare_{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let s = |p: PathBuf| p.to_str().unwrap().to_string();
    let (a1, a2) = (s(run(&dir, "a1", 1.0)), s(run(&dir, "a2", 0.8)));
    let (b1, b2) = (s(run(&dir, "b1", 0.5)), s(run(&dir, "b2", 0.5)));
    let png = dir.join("cmp.png");
    let json = dir.join("cmp.json");
    let (ma, mb) = (format!("fast={a1},{a2}"), format!("slow={b1},{b2}"));
    let args = [
        "compare", "--method", &ma, "--method", &mb, "--window", "1", "--last", "1", "--png",
    ];
    let (code, out, err) = pronk(
        &[
            &args[..],
            &[png.to_str().unwrap(), "--json", json.to_str().unwrap()],
        ]
        .concat(),
    );
    assert_eq!(code, 0, "{err}");
    assert!(std::fs::read(&png).unwrap().starts_with(b"\x89PNG"));
    let r: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&json).unwrap()).unwrap();
    let m = &r["methods"];
    assert_eq!(r["baseline"], "slow");
    // Final returns: 1.0 and 0.8 → 0.9 ± 0.1; the baseline's 0.5 ± 0.
    assert!(
        (m[0]["final_return_mean"].as_f64().unwrap() - 0.9).abs() < 1e-9,
        "{out}"
    );
    assert!((m[0]["final_return_std"].as_f64().unwrap() - 0.1).abs() < 1e-9);
    assert!((m[1]["final_return_mean"].as_f64().unwrap() - 0.5).abs() < 1e-9);
    // The fast method's seed mean 0.9 i / 19 first reaches 0.5 at i = 11,
    // after 12 iterations of 100 steps; the baseline at its last.
    assert_eq!(m[0]["steps_to_baseline_final"], 1200.0);
    assert_eq!(m[1]["steps_to_baseline_final"], 2000.0);
    assert_eq!(m[0]["env_steps"], 2000.0);
    assert!(
        out.contains("| fast | 2 | 2000 | 0.900 ± 0.100 | 1200 |"),
        "{out}"
    );
    // Existing outputs are not overwritten; bad specs and runs are named.
    let (code, _, err) = pronk(&[&args[..], &[png.to_str().unwrap()]].concat());
    assert_ne!(code, 0);
    assert!(err.contains("already exists"), "{err}");
    let other = dir.join("other.png");
    let o = other.to_str().unwrap();
    let (code, _, err) = pronk(&["compare", "--method", "nolabel", "--png", o]);
    assert_ne!(code, 0);
    assert!(err.contains("LABEL=RUN_DIR"), "{err}");
    let missing = format!("x={}", dir.join("nope").display());
    let (code, _, err) = pronk(&["compare", "--method", &missing, "--png", o]);
    assert_ne!(code, 0);
    assert!(err.contains("nope") && err.contains("metrics.csv"), "{err}");
    let (code, _, err) = pronk(&[
        "compare",
        "--method",
        &ma,
        "--baseline",
        "ghost",
        "--png",
        o,
    ]);
    assert_ne!(code, 0);
    assert!(err.contains("ghost"), "{err}");
    let _ = std::fs::remove_dir_all(&dir);
}

/// `--svg` draws the comparison with what a reader needs: the title, both
/// axis labels, round ticks over the data's range, a legend entry and a
/// mean line and a spread band per method, the mean line's ends at the
/// plot's left and right edges; without any plot file it is an error.
#[test]
fn compare_svg_has_axes_ticks_and_a_legend() {
    use pronk::record::band_plot_svg::ticks;
    assert_eq!(ticks(0.0, 2000.0), vec![0.0, 500.0, 1000.0, 1500.0, 2000.0]);
    assert_eq!(ticks(0.05, 0.93), vec![0.2, 0.4, 0.6, 0.8]);
    assert_eq!(ticks(-1.0, 1.0).len(), 5, "{:?}", ticks(-1.0, 1.0));
    assert_eq!(ticks(2.0, 2.0), vec![2.0]);
    let dir = std::env::temp_dir().join(format!("pronk_compare_svg_{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let s = |p: PathBuf| p.to_str().unwrap().to_string();
    let (a1, b1) = (s(run(&dir, "a1", 1.0)), s(run(&dir, "b1", 0.5)));
    let svg = dir.join("cmp.svg");
    let (ma, mb) = (format!("mappo={a1}"), format!("ppo & co={b1}"));
    let (code, _, err) = pronk(&[
        "compare",
        "--method",
        &ma,
        "--method",
        &mb,
        "--window",
        "1",
        "--svg",
        svg.to_str().unwrap(),
        "--title",
        "Go2 uneven",
    ]);
    assert_eq!(code, 0, "{err}");
    let text = std::fs::read_to_string(&svg).unwrap();
    for want in [
        "Go2 uneven",
        "env steps",
        "mean return (1-iteration moving average)",
        "mappo (1 seed)",
        "ppo &amp; co (1 seed)",
        ">1000<",
    ] {
        assert!(text.contains(want), "no {want:?} in\n{text}");
    }
    assert_eq!(text.matches("<polyline").count(), 2);
    assert_eq!(text.matches("<polygon").count(), 2);
    // The first method's mean line: the x axis runs over round ticks,
    // 0 to 2000 env steps, on x = 80 … 570, so the first iteration (100
    // steps) is at 104.5 and the last (2000) at the right edge.
    let line = text.lines().find(|l| l.starts_with("<polyline")).unwrap();
    let xs: Vec<f64> = line
        .split('"')
        .nth(1)
        .unwrap()
        .split(' ')
        .map(|p| p.split(',').next().unwrap().parse().unwrap())
        .collect();
    assert_eq!((xs[0], *xs.last().unwrap()), (104.5, 570.0));
    let (code, _, err) = pronk(&["compare", "--method", &ma]);
    assert_ne!(code, 0);
    assert!(err.contains("--png") && err.contains("--svg"), "{err}");
    let _ = std::fs::remove_dir_all(&dir);
}

/// `--command-area` on crafted `eval --command-grid` reports: per method
/// and threshold the mean and spread over seeds, the table at the usual
/// thresholds, the SVG's axes and legend; reports with other thresholds or
/// without the curve are refused by file name.
#[test]
fn compare_command_area_curves_over_seeds() {
    let dir = std::env::temp_dir().join(format!("pronk_compare_area_{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    let report = |name: &str, th: &[f64], area: &[f64]| {
        let p = dir.join(name);
        let v = serde_json::json!({"thresholds": th, "command_area": area, "grid_area": 20.0});
        std::fs::write(&p, v.to_string()).unwrap();
        p.to_str().unwrap().to_string()
    };
    let th = [0.1, 0.25, 0.5, 1.0];
    let t1 = report("t1.json", &th, &[0.0, 2.0, 6.0, 10.0]);
    let t2 = report("t2.json", &th, &[1.0, 4.0, 8.0, 12.0]);
    let d1 = report("d1.json", &th, &[0.0, 1.0, 3.0, 5.0]);
    let svg = dir.join("area.svg");
    let png = dir.join("area.png");
    let json = dir.join("area.json");
    let (ma, mb) = (format!("teacher={t1},{t2}"), format!("dr={d1}"));
    let (code, out, err) = pronk(&[
        "compare",
        "--command-area",
        "--method",
        &ma,
        "--method",
        &mb,
        "--svg",
        svg.to_str().unwrap(),
        "--png",
        png.to_str().unwrap(),
        "--json",
        json.to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{err}");
    assert!(std::fs::read(&png).unwrap().starts_with(b"\x89PNG"));
    assert!(
        out.contains("| teacher | 2 | 0.50 ± 0.50 | 3.00 ± 1.00 | 7.00 ± 1.00 | 11.00 ± 1.00 |"),
        "{out}"
    );
    assert!(
        out.contains("| dr | 1 | 0.00 ± 0.00 | 1.00 ± 0.00 |"),
        "{out}"
    );
    let text = std::fs::read_to_string(&svg).unwrap();
    for want in [
        "error threshold",
        "command area (m/s · rad/s)",
        "teacher (2 seeds)",
        "dr (1 seed)",
    ] {
        assert!(text.contains(want), "no {want:?}");
    }
    let r: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&json).unwrap()).unwrap();
    assert_eq!(r["methods"][0]["mean"][3], 11.0);
    let other = report("o.json", &[0.1, 0.2], &[0.0, 1.0]);
    let s2 = dir.join("b.svg");
    let (code, _, err) = pronk(&[
        "compare",
        "--command-area",
        "--method",
        &format!("a={t1},{other}"),
        "--svg",
        s2.to_str().unwrap(),
    ]);
    assert_ne!(code, 0);
    assert!(
        err.contains("o.json") && err.contains("thresholds"),
        "{err}"
    );
    std::fs::write(dir.join("bad.json"), "{\"thresholds\": [0.1]}").unwrap();
    let bad = dir.join("bad.json");
    let (code, _, err) = pronk(&[
        "compare",
        "--command-area",
        "--method",
        &format!("a={}", bad.display()),
        "--svg",
        s2.to_str().unwrap(),
    ]);
    assert_ne!(code, 0);
    assert!(
        err.contains("bad.json") && err.contains("command_area"),
        "{err}"
    );
    assert!(!s2.exists(), "nothing written on a refusal");
    let _ = std::fs::remove_dir_all(&dir);
}
