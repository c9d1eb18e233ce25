//! The `pronk` binary: `info` prints a robot and its JSON, `sim` runs, and
//! bad input exits non-zero with a one-line error and no panic.

mod common;

use common::pronk;

use std::process::Command;

#[test]
fn info_json_reports_mass_joints_bodies_and_feet() {
    let (code, out, err) = pronk(&["info", "a1", "--json"]);
    assert_eq!(code, 0, "{err}");
    let v: serde_json::Value = serde_json::from_str(out.trim()).expect("one JSON object");
    assert_eq!(v["num_actuated"], 12);
    assert_eq!(v["bodies"].as_array().unwrap().len(), 13);
    assert_eq!(v["bodies"][0], "base");
    assert_eq!(v["feet"].as_array().unwrap().len(), 4);
    let m = v["total_mass"].as_f64().unwrap();
    assert!((m - 12.45).abs() < 0.1, "A1 mass {m}");
}

#[test]
fn info_text_prints_the_tree() {
    let (code, out, _) = pronk(&["info", "go2"]);
    assert_eq!(code, 0);
    assert!(out.contains("total mass"));
    assert!(out.contains("FL_calf_joint"));
    assert!(out.contains("foot"));
}

/// `info` takes the robot as `sim`, `bench` and `train` do (`--robot R`)
/// as well as positionally, the same output either way; not both at once.
#[test]
fn info_takes_the_robot_as_a_flag_too() {
    let (code, positional, _) = pronk(&["info", "go2"]);
    assert_eq!(code, 0);
    let (code, flag, err) = pronk(&["info", "--robot", "go2"]);
    assert_eq!(code, 0, "{err}");
    assert_eq!(flag, positional);
    let (code, _, err) = pronk(&["info", "a1", "--robot", "go2"]);
    assert_eq!(code, 2, "{err}");
    let (code, _, err) = pronk(&["info"]);
    assert_eq!(code, 2, "{err}");
}

#[test]
fn bad_robot_exits_nonzero_with_one_line_error() {
    let (code, out, err) = pronk(&["info", "/nonexistent/x.urdf"]);
    assert_ne!(code, 0);
    assert!(out.is_empty());
    assert!(err.contains("/nonexistent/x.urdf"), "{err}");
    assert_eq!(err.trim().lines().count(), 1, "{err}");
    assert!(!err.contains("panicked"));
}

#[test]
fn sim_runs_and_reports_throughput() {
    let (code, out, err) = pronk(&[
        "sim",
        "--robot",
        "a1",
        "--envs",
        "8",
        "--seconds",
        "0.2",
        "--device",
        "cpu",
        "--json",
    ]);
    assert_eq!(code, 0, "{err}");
    let v: serde_json::Value = serde_json::from_str(out.trim()).unwrap();
    assert_eq!(v["envs"], 8);
    assert_eq!(v["policy_steps"], 10);
    assert_eq!(v["faulted"], 0);
    assert!(v["env_steps_per_s"].as_f64().unwrap() > 0.0);
}

#[test]
fn unavailable_device_is_a_clear_error() {
    let (code, _, err) = pronk(&["sim", "--envs", "2", "--seconds", "0.1", "--device", "gpu"]);
    assert_ne!(code, 0);
    assert!(err.contains("available: cpu"), "{err}");
}

#[test]
fn sim_runs_on_every_terrain_preset_without_faults() {
    for terrain in ["rough", "slopes", "stairs", "obstacles", "boxes", "grid"] {
        let (code, out, err) = pronk(&[
            "sim",
            "--envs",
            "6",
            "--seconds",
            "0.3",
            "--device",
            "cpu",
            "--terrain",
            terrain,
            "--json",
        ]);
        assert_eq!(code, 0, "{terrain}: {err}");
        let v: serde_json::Value = serde_json::from_str(out.trim()).unwrap();
        assert_eq!(v["faulted"], 0, "{terrain}");
        assert_eq!(v["terrain"], terrain);
    }
}

#[test]
fn bad_numbers_and_existing_output_files_are_refused() {
    let (code, _, err) = pronk(&["sim", "--envs", "0"]);
    assert_ne!(code, 0);
    assert!(err.contains("--envs"), "{err}");
    let (code, _, err) = pronk(&["sim", "--seconds=-1", "--envs", "2"]);
    assert_ne!(code, 0);
    assert!(err.contains("--seconds"), "{err}");
    let path = std::env::temp_dir().join(format!("pronk_bench_{}.json", std::process::id()));
    std::fs::write(&path, "keep me").unwrap();
    let (code, _, err) = pronk(&[
        "bench",
        "--envs",
        "2",
        "--seconds",
        "0.1",
        "--json",
        path.to_str().unwrap(),
    ]);
    assert_ne!(code, 0);
    assert!(err.contains("already exists"), "{err}");
    assert_eq!(
        std::fs::read_to_string(&path).unwrap(),
        "keep me",
        "nothing overwritten"
    );
    std::fs::remove_file(&path).ok();
    // A report into a directory that does not exist is refused before the
    // work, not lost after it (a soak of 15 minutes was, once).
    let (code, out, err) = pronk(&[
        "soak",
        "--envs",
        "2",
        "--steps",
        "20",
        "--device",
        "cpu",
        "--json",
        "/nonexistent_pronk_dir/soak.json",
    ]);
    assert_eq!(code, 1, "{out}{err}");
    assert!(
        err.contains("/nonexistent_pronk_dir does not exist"),
        "{err}"
    );
    assert!(out.is_empty(), "refused before running: {out}");
}

#[test]
fn bench_writes_a_table_and_json() {
    let path = std::env::temp_dir().join(format!("pronk_bench_new_{}.json", std::process::id()));
    std::fs::remove_file(&path).ok();
    let (code, out, err) = pronk(&[
        "bench",
        "--envs",
        "1,4",
        "--device",
        "cpu",
        "--seconds",
        "0.1",
        "--json",
        path.to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{err}");
    assert!(
        out.contains("env-steps/s") && out.contains("B per env"),
        "{out}"
    );
    let v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&path).unwrap()).unwrap();
    assert_eq!(v["rows"].as_array().unwrap().len(), 2);
    assert!(v["memory"]["bytes_per_env"].as_u64().unwrap() > 0);
    std::fs::remove_file(&path).ok();
}

#[test]
fn bench_measures_sweep_and_contact_variants() {
    let path = std::env::temp_dir().join(format!("pronk_bench_var_{}.json", std::process::id()));
    std::fs::remove_file(&path).ok();
    let (code, out, err) = pronk(&[
        "bench",
        "--envs",
        "2",
        "--device",
        "cpu",
        "--seconds",
        "0.1",
        "--pgs-sweeps",
        "0,12",
        "--contacts",
        "on,off",
        "--json",
        path.to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{err}");
    assert!(out.contains("sweeps") && out.contains("contacts"), "{out}");
    let v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&path).unwrap()).unwrap();
    let got: Vec<(u64, bool)> = v["rows"]
        .as_array()
        .unwrap()
        .iter()
        .map(|r| {
            (
                r["pgs_sweeps"].as_u64().unwrap(),
                r["contacts"].as_bool().unwrap(),
            )
        })
        .collect();
    assert_eq!(got, [(0, true), (0, false), (12, true), (12, false)]);
    std::fs::remove_file(&path).ok();
    let (code, _, err) = pronk(&["bench", "--envs", "2", "--contacts", "maybe"]);
    assert_ne!(code, 0);
    assert!(
        err.contains("maybe") && err.contains("`on` or `off`"),
        "{err}"
    );
    assert!(!err.contains("panicked"), "{err}");
}

/// `--json` has one meaning in every command: a file that must not exist,
/// or `-` (and `--json` alone) for standard output instead of the text.
#[test]
fn json_is_a_file_or_stdout_in_every_command() {
    let (code, out, err) = pronk(&["bench", "--envs", "2", "--seconds", "0.05", "--json", "-"]);
    assert_eq!(code, 0, "{err}");
    let v: serde_json::Value = serde_json::from_str(out.trim()).expect("only JSON on stdout");
    assert_eq!(v["rows"][0]["envs"], 2);
    let path = std::env::temp_dir().join(format!("pronk_sim_json_{}.json", std::process::id()));
    std::fs::remove_file(&path).ok();
    let p = path.to_str().unwrap();
    let args = [
        "sim",
        "--envs",
        "2",
        "--seconds",
        "0.05",
        "--device",
        "cpu",
        "--json",
        p,
    ];
    let (code, out, err) = pronk(&args);
    assert_eq!(code, 0, "{err}");
    assert!(out.contains("env-steps/s"), "the text form too: {out}");
    let v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&path).unwrap()).unwrap();
    assert_eq!(v["envs"], 2);
    for cmd in [&args[..], &["info", "a1", "--json", p][..]] {
        let (code, _, err) = pronk(cmd);
        assert_ne!(code, 0);
        assert!(err.contains("already exists"), "{err}");
    }
    std::fs::remove_file(&path).ok();
    let (code, out, err) = pronk(&["info", "a1", "--json", p]);
    assert_eq!(code, 0, "{err}");
    assert!(out.contains("base"), "{out}");
    let v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&path).unwrap()).unwrap();
    assert_eq!(v["num_actuated"], 12);
    std::fs::remove_file(&path).ok();
}

/// An env count whose buffers pass the adapter's storage-binding limit is
/// refused before anything is allocated, naming the count that fits
/// (lavapipe: 128 MiB, 356 962 A1 envs).
#[test]
fn env_counts_beyond_the_adapters_binding_limit_are_refused() {
    if common::lavapipe_or_skip().is_none() {
        return;
    }
    let (code, _, err) = pronk(&[
        "sim",
        "--device",
        "lavapipe",
        "--envs",
        "400000",
        "--seconds",
        "0.02",
    ]);
    assert_ne!(code, 0);
    assert!(
        err.contains("--envs: 400000 envs")
            && err.contains("storage-binding limit")
            && err.contains("at most 356962"),
        "{err}"
    );
    assert!(
        !err.contains("panicked") && !err.contains("never written"),
        "{err}"
    );
}

#[test]
fn bench_measures_whole_task_steps_of_a_config() {
    let path = std::env::temp_dir().join(format!("pronk_bench_task_{}.json", std::process::id()));
    std::fs::remove_file(&path).ok();
    let (code, out, err) = pronk(&[
        "bench",
        "--task",
        "a1_flat",
        "--envs",
        "3",
        "--device",
        "cpu",
        "--seconds",
        "0.1",
        "--json",
        path.to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{err}");
    assert!(out.contains("whole task steps of `a1_flat`"), "{out}");
    let v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&path).unwrap()).unwrap();
    let rows = v["rows"].as_array().unwrap();
    assert_eq!(rows.len(), 1);
    assert_eq!(rows[0]["envs"], 3);
    assert!(rows[0]["env_steps_per_s"].as_f64().unwrap() > 0.0);
    std::fs::remove_file(&path).ok();
    let (code, _, err) = pronk(&["bench", "--task", "no_such_task", "--envs", "2"]);
    assert_ne!(code, 0);
    assert!(
        err.contains("no_such_task") && err.contains("a1_flat_cpu"),
        "{err}"
    );
    let (code, out, err) = pronk(&[
        "bench",
        "--task",
        "a1_flat_cpu",
        "--set",
        "num_envs=3",
        "--set",
        "sim.decimation=2",
        "--envs",
        "3",
        "--device",
        "cpu",
        "--seconds",
        "0.05",
        "--json",
        "-",
    ]);
    assert_eq!(code, 0, "{err}");
    let v: serde_json::Value = serde_json::from_str(out.trim()).unwrap();
    let row = &v["rows"][0];
    let ratio =
        row["physics_steps_per_s"].as_f64().unwrap() / row["env_steps_per_s"].as_f64().unwrap();
    assert!(
        (ratio - 2.0).abs() < 1e-9,
        "the override's decimation: {ratio}"
    );
    let (code, _, err) = pronk(&[
        "bench",
        "--task",
        "a1_flat_cpu",
        "--set",
        "sim.nope=1",
        "--envs",
        "2",
    ]);
    assert_ne!(code, 0);
    assert!(err.contains("nope"), "{err}");
}

#[test]
fn bench_measures_each_workgroup_size_and_refuses_bad_ones() {
    for (cmd, says) in [
        ("bench", "--workgroup-size needs a WGSL device"),
        ("sim", "--workgroup-size applies to the WGSL stepper"),
    ] {
        let (code, _, err) = pronk(&[
            cmd,
            "--envs",
            "2",
            "--device",
            "cpu",
            "--workgroup-size",
            "32",
        ]);
        assert_ne!(code, 0);
        assert!(err.contains(says), "{cmd}: {err}");
    }
    for (cmd, size) in [("sim", "300"), ("bench", "0")] {
        let (code, _, err) = pronk(&[cmd, "--device", "lavapipe", "--workgroup-size", size]);
        assert_ne!(code, 0);
        assert!(
            err.contains("--workgroup-size") && err.contains(size) && err.contains("1..=256"),
            "{cmd}: {err}"
        );
        assert!(!err.contains("panicked"), "{err}");
    }
    if common::lavapipe_or_skip().is_none() {
        return;
    }
    // Sizes whose A1 kernels the WGSL tests compile too (llvmpipe caches
    // them on disk; a cold compile takes about 45 s).
    let path = std::env::temp_dir().join(format!("pronk_bench_wg_{}.json", std::process::id()));
    std::fs::remove_file(&path).ok();
    let (code, out, err) = pronk(&[
        "bench",
        "--envs",
        "3",
        "--device",
        "lavapipe,cpu",
        "--workgroup-size",
        "5,64",
        "--seconds",
        "0.02",
        "--json",
        path.to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{err}");
    assert!(out.contains("workgroup"), "{out}");
    let v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&path).unwrap()).unwrap();
    let sizes: Vec<_> = v["rows"]
        .as_array()
        .unwrap()
        .iter()
        .map(|r| {
            (
                r["device"].as_str().unwrap().to_string(),
                r["workgroup_size"].as_u64(),
            )
        })
        .collect();
    assert_eq!(sizes.len(), 3, "{sizes:?}");
    assert!(
        sizes[0].0.starts_with("lavapipe") && sizes[0].1 == Some(5),
        "{sizes:?}"
    );
    assert!(
        sizes[1].0.starts_with("lavapipe") && sizes[1].1 == Some(64),
        "{sizes:?}"
    );
    assert_eq!(sizes[2], ("cpu".to_string(), None), "{sizes:?}");
    std::fs::remove_file(&path).ok();
}

/// `--kernel` measures each kernel variant on a WGSL device (a column and
/// a JSON field, with the first step's wall time), and is refused where no
/// WGSL device runs.
#[test]
fn bench_measures_each_kernel_variant_and_refuses_it_on_the_cpu() {
    for (cmd, says) in [
        ("bench", "--kernel needs a WGSL device"),
        ("sim", "--kernel applies to the WGSL stepper"),
    ] {
        let (code, _, err) = pronk(&[cmd, "--envs", "2", "--device", "cpu", "--kernel", "generic"]);
        assert_ne!(code, 0);
        assert!(err.contains(says), "{cmd}: {err}");
    }
    let (code, _, err) = pronk(&["bench", "--device", "lavapipe", "--kernel", "fast"]);
    assert_ne!(code, 0);
    assert!(err.contains("fast") && err.contains("specialised"), "{err}");
    if common::lavapipe_or_skip().is_none() {
        return;
    }
    // The A1 kernels of the WGSL tests (cached on disk by llvmpipe).
    let (code, out, err) = pronk(&[
        "bench",
        "--envs",
        "3",
        "--device",
        "lavapipe",
        "--kernel",
        "generic,specialised",
        "--seconds",
        "0.02",
        "--json",
        "-",
    ]);
    assert_eq!(code, 0, "{err}");
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    let rows = v["rows"].as_array().unwrap();
    let kernels: Vec<_> = rows.iter().map(|r| r["kernel"].as_str()).collect();
    assert_eq!(kernels, [Some("generic"), Some("specialised")], "{out}");
    for r in rows {
        let first = r["first_step_seconds"].as_f64().unwrap();
        assert!(first > 0.0, "{r}");
        assert!(r["env_steps_per_s"].as_f64().unwrap() > 0.0, "{r}");
    }
}

/// A healthy run on a headless machine prints no error line while it probes
/// the Vulkan adapters (`auto` probes them; lavapipe's window-system code
/// complained about a missing XDG_RUNTIME_DIR).
#[test]
fn probing_adapters_prints_no_error_without_a_runtime_dir() {
    let out = Command::new(env!("CARGO_BIN_EXE_pronk"))
        .args([
            "sim",
            "--device",
            "auto",
            "--envs",
            "1",
            "--seconds",
            "0.02",
        ])
        .env_remove("XDG_RUNTIME_DIR")
        .output()
        .expect("run pronk");
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "{err}");
    assert!(!err.to_lowercase().contains("error"), "stderr: {err}");
}

/// An env count the machine cannot hold is refused before anything is
/// allocated or written: `sim` and `train` on the CPU name the flag or key
/// and the memory it would need.
#[test]
fn env_counts_beyond_host_memory_are_refused() {
    let (code, _, err) = pronk(&["sim", "--device", "cpu", "--envs", "1000000000000"]);
    assert_eq!(code, 1, "{err}");
    assert!(
        err.contains("--envs 1000000000000 needs at least") && err.contains("GB"),
        "{err}"
    );
    let dir = std::env::temp_dir().join(format!("pronk_cli_{}_huge", std::process::id()));
    let (code, _, err) = pronk(&[
        "train",
        "--device",
        "cpu",
        "--envs",
        "1000000000000",
        "--run-dir",
        dir.to_str().unwrap(),
    ]);
    assert_eq!(code, 1, "{err}");
    assert!(
        err.contains("num_envs 1000000000000 needs at least"),
        "{err}"
    );
    assert!(!dir.exists(), "nothing written");
    assert!(pronk::host_memory::check_fits("--envs", 10, 100, Some(1000)).is_ok());
    assert!(pronk::host_memory::check_fits("--envs", 10, 100, None).is_ok());
    let e = pronk::host_memory::check_fits("--envs", 10, 100, Some(999)).unwrap_err();
    assert!(
        e.contains("--envs 10") && e.contains("100 B per env"),
        "{e}"
    );
}
