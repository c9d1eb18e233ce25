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
