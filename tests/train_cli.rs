//! `pronk train` end to end on the CPU path with a tiny config (empirical
//! observation normalisation on): it writes the run directory, refuses to
//! overwrite one, `--resume` from a checkpoint gives exactly the run that
//! was not interrupted, and `play`/`eval` run the result.

mod common;

use common::{metrics, pronk};

use std::path::{Path, PathBuf};

use burn::module::Module;
use burn::tensor::{Device, Tensor, TensorData};
use pronk::learn::{ActorCritic, Hidden, MemoryShape};

const TINY: &str = r#"
robot = "a1"
num_envs = 8
seed = 11

[ppo]
num_steps_per_env = 4
num_learning_epochs = 2
num_mini_batches = 2
actor_hidden_dims = [16]
critic_hidden_dims = [16]
empirical_normalization = true

[runner]
max_iterations = 4
save_interval = 1
"#;

fn scratch(name: &str) -> PathBuf {
    let p = std::env::temp_dir().join(format!("pronk_train_{}_{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&p);
    p
}

#[test]
fn resume_continues_exactly_and_existing_runs_are_not_overwritten() {
    let cfg = scratch("cfg.toml");
    std::fs::write(&cfg, TINY).unwrap();
    let (a, b) = (scratch("a"), scratch("b"));
    let c = cfg.to_str().unwrap();
    let (code, out, err) = pronk(&[
        "train",
        "--config",
        c,
        "--device",
        "cpu",
        "--run-dir",
        a.to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{out}{err}");
    assert!(out.contains("it     4/4"), "{out}");
    assert!(
        out.contains("0.00 M steps") && out.contains("elapsed, ETA 0:00"),
        "progress line with total steps, elapsed time and ETA: {out}"
    );
    assert!(a.join("config.toml").is_file());
    assert!(a.join("checkpoints/model_000004/model.bpk").is_file());
    assert!(a.join("learning_curve.png").is_file());
    let svg = std::fs::read_to_string(a.join("learning_curve.svg")).unwrap();
    assert!(
        svg.contains("iteration") && svg.contains("mean return") && svg.contains("<polyline"),
        "{svg}"
    );
    // `env_steps` is per iteration; `total_env_steps` sums them (8 envs × 4 steps).
    let rows = std::fs::read_to_string(a.join("metrics.csv")).unwrap();
    let header: Vec<&str> = rows.lines().next().unwrap().split(',').collect();
    let col = |n: &str| header.iter().position(|h| *h == n).unwrap();
    let last: Vec<&str> = rows.lines().last().unwrap().split(',').collect();
    assert_eq!(last[col("env_steps")], "32");
    assert_eq!(last[col("total_env_steps")], "128");
    let tb = std::fs::read_dir(a.join("tensorboard")).unwrap().count();
    assert_eq!(tb, 1, "one event file");
    check_play_and_eval(&a);
    let args = [
        "train",
        "--config",
        c,
        "--device",
        "cpu",
        "--iterations",
        "2",
        "--run-dir",
        b.to_str().unwrap(),
    ];
    let (code, _, err) = pronk(&args);
    assert_eq!(code, 0, "{err}");
    // The same command again: the run exists, nothing is touched.
    let before = std::fs::read(b.join("metrics.csv")).unwrap();
    let (code, _, err) = pronk(&args);
    assert_ne!(code, 0);
    assert!(
        err.contains("already exists") && err.contains("--resume"),
        "{err}"
    );
    assert_eq!(std::fs::read(b.join("metrics.csv")).unwrap(), before);
    let (code, out, err) = pronk(&[
        "train",
        "--resume",
        b.to_str().unwrap(),
        "--device",
        "cpu",
        "--iterations",
        "4",
    ]);
    assert_eq!(code, 0, "{out}{err}");
    assert!(out.contains("resuming"), "{out}");
    assert_eq!(metrics(&a), metrics(&b), "resumed metrics differ");
    assert_eq!(outputs(&a), outputs(&b), "resumed weights differ");
}

/// Two identical 4-iteration runs of `TINY` (`<name>_a`, `<name>_b`), then
/// `_b`'s checkpoints 3 and 4 removed (its metrics keep all four rows).
fn run_twice_and_drop_checkpoints_3_4(name: &str) -> (PathBuf, PathBuf) {
    let cfg = scratch(&format!("cfg_{name}.toml"));
    std::fs::write(&cfg, TINY).unwrap();
    let (a, b) = (scratch(&format!("{name}_a")), scratch(&format!("{name}_b")));
    for dir in [&a, &b] {
        let (code, _, err) = pronk(&[
            "train",
            "--config",
            cfg.to_str().unwrap(),
            "--device",
            "cpu",
            "--run-dir",
            dir.to_str().unwrap(),
            "--quiet",
        ]);
        assert_eq!(code, 0, "{err}");
    }
    for k in [3, 4] {
        std::fs::remove_dir_all(b.join(format!("checkpoints/model_00000{k}"))).unwrap();
    }
    (a, b)
}

/// A run stopped after its newest checkpoint has metrics rows that the
/// checkpoint does not hold; resuming drops them instead of repeating them,
/// so the metrics equal an uninterrupted run's.
#[test]
fn resume_drops_metrics_rows_past_the_newest_checkpoint() {
    // b as if killed after iteration 4's row but with only 2 checkpointed.
    let (a, b) = run_twice_and_drop_checkpoints_3_4("rows");
    let (code, _, err) = pronk(&[
        "train",
        "--resume",
        b.to_str().unwrap(),
        "--device",
        "cpu",
        "--quiet",
    ]);
    assert_eq!(code, 0, "{err}");
    assert_eq!(metrics(&b).len(), 5, "header and four iterations");
    assert_eq!(metrics(&a), metrics(&b));
}

/// A run written by an older pronk (its `metrics.csv` lacks a column this
/// binary writes) resumes into a file where every row has every column: the
/// new column is added at the end, `nan` in the old rows, and the other
/// columns keep their values.
#[test]
fn resume_of_an_older_run_adds_new_metrics_columns_to_every_row() {
    let (a, b) = run_twice_and_drop_checkpoints_3_4("cols");
    // b as an older binary wrote it: no `alpha` column, two rows.
    let path = b.join("metrics.csv");
    let text = std::fs::read_to_string(&path).unwrap();
    let col = text
        .lines()
        .next()
        .unwrap()
        .split(',')
        .position(|h| h == "alpha")
        .unwrap();
    let old: Vec<String> = text
        .lines()
        .take(3)
        .map(|l| {
            l.split(',')
                .enumerate()
                .filter(|(i, _)| *i != col)
                .map(|(_, f)| f)
                .collect::<Vec<_>>()
                .join(",")
        })
        .collect();
    std::fs::write(&path, old.join("\n") + "\n").unwrap();
    let (code, _, err) = pronk(&[
        "train",
        "--resume",
        b.to_str().unwrap(),
        "--device",
        "cpu",
        "--quiet",
    ]);
    assert_eq!(code, 0, "{err}");
    let table = |run: &std::path::Path| -> Vec<std::collections::HashMap<String, String>> {
        let text = std::fs::read_to_string(run.join("metrics.csv")).unwrap();
        let mut lines = text.lines();
        let header: Vec<&str> = lines.next().unwrap().split(',').collect();
        lines
            .map(|l| {
                let f: Vec<&str> = l.split(',').collect();
                assert_eq!(f.len(), header.len(), "row {l} against header {header:?}");
                header
                    .iter()
                    .zip(f)
                    .map(|(h, v)| (h.to_string(), v.to_string()))
                    .collect()
            })
            .collect()
    };
    let header = std::fs::read_to_string(&path)
        .unwrap()
        .lines()
        .next()
        .unwrap()
        .to_string();
    assert!(header.ends_with(",alpha"), "{header}");
    let (ta, tb) = (table(&a), table(&b));
    assert_eq!(tb.len(), 4);
    for (i, (ra, rb)) in ta.iter().zip(&tb).enumerate() {
        for (k, v) in rb {
            match k.as_str() {
                "alpha" if i < 2 => assert_eq!(v, "nan", "old row {i}"),
                "sim_seconds" | "learn_seconds" | "steps_per_s" => {}
                _ => assert_eq!(v, &ra[k], "row {i} column {k}"),
            }
        }
    }
}

#[test]
fn a_wall_time_budget_stops_the_run_with_a_checkpoint() {
    let cfg = scratch("budget.toml");
    std::fs::write(&cfg, TINY).unwrap();
    let run = scratch("budget");
    // A budget smaller than one iteration: the first one passes it.
    let (code, out, err) = pronk(&[
        "train",
        "--config",
        cfg.to_str().unwrap(),
        "--device",
        "cpu",
        "--minutes",
        "0.000001",
        "--run-dir",
        run.to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{out}{err}");
    let ckpts: Vec<String> = std::fs::read_dir(run.join("checkpoints"))
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    assert_eq!(
        ckpts,
        vec!["model_000001".to_string()],
        "stopped after one iteration"
    );
    assert_eq!(metrics(&run).len(), 2, "header and one row");
    let (code, _, err) = pronk(&["train", "--config", cfg.to_str().unwrap(), "--minutes=-1"]);
    assert_ne!(code, 0);
    assert!(err.contains("--minutes"), "{err}");
    let _ = std::fs::remove_dir_all(&run);
}

#[test]
fn bad_resume_and_config_input_are_clear_errors() {
    let missing = scratch("missing");
    let (code, _, err) = pronk(&[
        "train",
        "--resume",
        missing.to_str().unwrap(),
        "--device",
        "cpu",
    ]);
    assert_ne!(code, 0);
    assert!(err.contains("config.toml"), "{err}");
    assert!(!err.contains("panicked"), "{err}");
    let cfg = scratch("bad.toml");
    std::fs::write(&cfg, "[ppo]\ngamma = 1.5\n").unwrap();
    let (code, _, err) = pronk(&[
        "train",
        "--config",
        cfg.to_str().unwrap(),
        "--device",
        "cpu",
    ]);
    assert_ne!(code, 0);
    assert!(
        err.contains("ppo.gamma") && err.contains("bad.toml"),
        "{err}"
    );
}

/// legged_gym's spellings (`--task` with a preset's name, `--num_envs`,
/// `--max_iterations`), `--robot` and `--set` overrides reach the run's
/// resolved config; bad overrides are refused by name before a run directory exists.
#[test]
fn set_overrides_and_legged_gym_spellings_reach_the_run() {
    let run = scratch("overrides");
    let (code, out, err) = pronk(&[
        "train",
        "--task",
        "a1_flat_cpu",
        "--device",
        "cpu",
        "--num_envs",
        "4",
        "--max_iterations",
        "1",
        "--set",
        "ppo.num_steps_per_env=2",
        "--set",
        "ppo.actor_hidden_dims=[8]",
        "--set",
        "ppo.critic_hidden_dims=[8]",
        "--set",
        "seed=5",
        "--robot",
        "go2",
        "--terrain",
        "wang_up_down_stairs",
        "--run-dir",
        run.to_str().unwrap(),
        "--quiet",
    ]);
    assert_eq!(code, 0, "{out}{err}");
    let cfg = pronk::config::Config::load(&run.join("config.toml")).unwrap();
    assert_eq!(
        cfg.env.terrain,
        pronk::terrain::TerrainPreset::WangUpDownStairs
    );
    let (code, _, err) = pronk(&[
        "train",
        "--resume",
        run.to_str().unwrap(),
        "--terrain",
        "flat",
    ]);
    assert_eq!(code, 1, "a resumed run keeps its ground: {err}");
    assert!(err.contains("--terrain"), "{err}");
    assert_eq!(
        (cfg.env.num_envs, cfg.env.seed, cfg.ppo.num_steps_per_env),
        (4, 5, 2)
    );
    assert_eq!(cfg.env.robot, "go2");
    assert_eq!(cfg.ppo.actor_hidden_dims, vec![8]);
    let _ = std::fs::remove_dir_all(&run);
    for (set, says) in [
        ("ppo.no_such_key=1", "no_such_key"),
        ("num_envs=0", "num_envs"),
        ("ppo.gamma=\"high\"", "gamma"),
        ("ppo", "key.path=value"),
        ("seed.x=1", "seed"),
    ] {
        let (code, _, err) = pronk(&[
            "train",
            "--task",
            "a1_flat_cpu",
            "--device",
            "cpu",
            "--set",
            set,
            "--run-dir",
            run.to_str().unwrap(),
        ]);
        assert_ne!(code, 0, "{set}");
        assert!(err.contains(says) && err.contains("--set"), "{set}: {err}");
        assert!(!err.contains("panicked"), "{err}");
        assert!(!run.exists(), "{set}: no run directory");
    }
}

/// MAPPO trains on the one-hot agent identifiers (`masq_one_hot`: 38 per
/// agent), and a per-agent preset is still required.
#[test]
fn mappo_trains_with_one_hot_agent_ids() {
    let cfg = concat!(env!("CARGO_MANIFEST_DIR"), "/configs/masq_go2_flat.toml");
    let run = scratch("one_hot");
    let (code, out, err) = pronk(&[
        "train",
        "--config",
        cfg,
        "--device",
        "cpu",
        "--num_envs",
        "4",
        "--max_iterations",
        "1",
        "--set",
        "observations.preset=\"masq_one_hot\"",
        "--set",
        "ppo.num_steps_per_env=4",
        "--run-dir",
        run.to_str().unwrap(),
        "--quiet",
    ]);
    assert_eq!(code, 0, "{out}{err}");
    let text = std::fs::read_to_string(run.join("config.toml")).unwrap();
    assert!(text.contains("masq_one_hot"), "{text}");
    let _ = std::fs::remove_dir_all(&run);
    let (code, _, err) = pronk(&[
        "train",
        "--config",
        cfg,
        "--device",
        "cpu",
        "--set",
        "observations.preset=\"masq_global\"",
        "--run-dir",
        run.to_str().unwrap(),
    ]);
    assert_ne!(code, 0);
    assert!(err.contains("masq_one_hot"), "{err}");
}

/// The final networks' outputs on a fixed input (the files themselves
/// differ: they also store each parameter's random id).
fn outputs(run: &Path) -> Vec<f32> {
    let d = Device::flex();
    let m = ActorCritic::new(48, 48, 12, &[16], &[16], 1.0, MemoryShape::NONE, &d)
        .try_load_file(run.join("checkpoints/model_000004/model.bpk"))
        .unwrap();
    let x = Tensor::<2>::from_data(
        TensorData::new(
            (0..96).map(|i| (i as f32 * 0.37).sin()).collect::<Vec<_>>(),
            [2, 48],
        ),
        &d,
    );
    let mut v: Vec<f32> = m
        .act_inference(x.clone(), &mut Hidden::default())
        .into_data()
        .convert::<f32>()
        .try_to_vec()
        .unwrap();
    v.extend(
        m.value(x, &mut Hidden::default())
            .into_data()
            .convert::<f32>()
            .try_to_vec::<f32>()
            .unwrap(),
    );
    v.extend(
        m.log_std
            .val()
            .into_data()
            .convert::<f32>()
            .try_to_vec::<f32>()
            .unwrap(),
    );
    v
}

fn check_play_and_eval(run: &Path) {
    let r = run.to_str().unwrap();
    let (code, out, err) = pronk(&["play", "--run", r, "--device", "cpu", "--seconds", "0.5"]);
    assert_eq!(code, 0, "{err}");
    let table: Vec<&str> = out.lines().take_while(|l| !l.is_empty()).collect();
    assert_eq!(table.len(), 4, "header + three speeds: {out}");
    // A list that starts with a backward speed is a value, not a flag.
    let (code, out, err) = pronk(&[
        "play",
        "--run",
        r,
        "--device",
        "cpu",
        "--seconds",
        "0.2",
        "--speeds",
        "-0.5,0.5",
    ]);
    assert_eq!(code, 0, "{err}");
    assert!(out.contains("-0.50"), "{out}");
    // `--checkpoint N` plays that iteration's policy (an older one moves
    // otherwise: the table differs); an absent one is named.
    let at = |k: &str| {
        let base = ["play", "--run", r, "--device", "cpu", "--seconds", "0.5"];
        pronk(&[&base[..], &["--checkpoint", k][..]].concat())
    };
    let newest = pronk(&["play", "--run", r, "--device", "cpu", "--seconds", "0.5"]);
    let (last, first) = (at("4"), at("1"));
    assert_eq!((last.0, first.0), (0, 0), "{}{}", last.2, first.2);
    assert_eq!(last.1, newest.1, "iteration 4 is the newest");
    assert_ne!(first.1, newest.1, "iteration 1's policy is another");
    let (code, _, err) = at("99");
    assert_eq!(code, 1);
    assert!(err.contains("--checkpoint 99"), "{err}");
    let (code, out, err) = pronk(&["play", "--run", r, "--device", "cpu", "--seconds", "0.5"]);
    assert_eq!(code, 0, "{err}");
    // Then per speed a line and the four legs' contact diagrams.
    let legs: Vec<&str> = out
        .lines()
        .filter(|l| {
            ["FL", "FR", "RL", "RR"]
                .iter()
                .any(|g| l.starts_with(&format!("  {g} ")))
        })
        .collect();
    assert_eq!(legs.len(), 12, "{out}");
    assert!(
        legs[0].starts_with("  FL ") && legs[3].starts_with("  RR "),
        "{out}"
    );
    // An MCAP recording of one of the envs: one joint-state message per
    // policy step (0.5 s at 50 Hz), that env only; a missing env and an
    // existing file are refused.
    let mcap_path = run.join("play.mcap");
    let m = mcap_path.to_str().unwrap();
    let play = ["play", "--run", r, "--device", "cpu", "--seconds", "0.5"];
    let (code, _, err) = pronk(&[&play[..], &["--record", m, "--record-envs", "1"]].concat());
    assert_eq!(code, 0, "{err}");
    let bytes = std::fs::read(&mcap_path).unwrap();
    let joints: Vec<serde_json::Value> = mcap::MessageStream::new(&bytes)
        .unwrap()
        .map(|msg| msg.unwrap())
        .filter(|msg| msg.channel.topic == "/joint_states")
        .map(|msg| serde_json::from_slice(&msg.data).unwrap())
        .collect();
    assert_eq!(joints.len(), 25);
    let tf = mcap::MessageStream::new(&bytes)
        .unwrap()
        .map(|msg| msg.unwrap())
        .find(|msg| msg.channel.topic == "/tf")
        .unwrap();
    assert_eq!(
        tf.channel.message_encoding, "protobuf",
        "the default encoding"
    );
    // pronk's JSON topics conform to their schemas (each reward term named).
    for msg in mcap::MessageStream::new(&bytes)
        .unwrap()
        .map(|m| m.unwrap())
    {
        let schema = msg.channel.schema.as_ref().unwrap();
        if schema.encoding == "jsonschema" {
            let s: serde_json::Value = serde_json::from_slice(&schema.data).unwrap();
            let v: serde_json::Value = serde_json::from_slice(&msg.data).unwrap();
            common::conforms(&v, &s, &msg.channel.topic);
        }
    }
    assert!(joints
        .iter()
        .all(|j| j["envs"].as_array().unwrap().len() == 1 && j["envs"][0]["env"] == 1));
    let other = run.join("other.mcap");
    for (file, env, says) in [
        (other.to_str().unwrap(), "7", "--record-envs"),
        (m, "0", "already exists"),
    ] {
        let (code, _, err) =
            pronk(&[&play[..], &["--record", file, "--record-envs", env]].concat());
        assert_eq!(code, 1, "{err}");
        assert!(err.contains(says), "{err}");
    }
    assert!(!other.exists(), "nothing written for a refused recording");
    // `--terrain` plays on other ground: the recorded terrain is Wang's
    // 55 m stair course, not the run's flat ground.
    let terrain_bytes = |extra: &[&str], name: &str| -> usize {
        let path = run.join(name);
        let (code, _, err) = pronk(
            &[
                &play[..],
                &["--record", path.to_str().unwrap(), "--record-envs", "0"],
                extra,
            ]
            .concat(),
        );
        assert_eq!(code, 0, "{err}");
        let bytes = std::fs::read(&path).unwrap();
        mcap::MessageStream::new(&bytes)
            .unwrap()
            .map(|msg| msg.unwrap())
            .filter(|msg| msg.channel.topic == "/terrain")
            .map(|msg| msg.data.len())
            .sum()
    };
    let (flat, stairs) = (
        terrain_bytes(&[], "flat.mcap"),
        terrain_bytes(&["--terrain", "wang_stairs"], "stairs.mcap"),
    );
    assert!(
        flat > 0 && stairs > 10 * flat,
        "terrain messages: flat {flat} B, stairs {stairs} B"
    );
    // Holding a gait needs a run trained with gaits.
    let (code, _, err) = pronk(&["play", "--run", r, "--device", "cpu", "--gait", "trot"]);
    assert_ne!(code, 0);
    assert!(err.contains("gait"), "{err}");
    let json = run.join("eval.json");
    let args = [
        "eval",
        "--run",
        r,
        "--device",
        "cpu",
        "--trials",
        "2",
        "--seconds",
        "0.5",
        "--speeds",
        "0.5,1.0",
    ];
    let (code, out, err) = pronk(&[&args[..], &["--json", json.to_str().unwrap()]].concat());
    assert_eq!(code, 0, "{err}");
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    assert_eq!(v["trials"], 2);
    assert_eq!(v["speeds"].as_array().unwrap().len(), 2);
    assert_eq!(v["speeds"][1]["command"], 1.0);
    // Each trial is in the report with its feet's duty factors and gait diagram.
    let trials = v["speeds"][1]["trials"].as_array().unwrap();
    assert_eq!(trials.len(), 2);
    for t in trials {
        assert_eq!(t["command"], 1.0);
        let duty = t["duty_factor"].as_array().unwrap();
        assert_eq!(duty.len(), 4);
        // 0.5 s trials end before the first second's warm-up, after
        // which duty factors are counted: NaN (JSON null) here.
        assert!(
            duty.iter()
                .all(|d| d.is_null() || (0.0..=1.0).contains(&d.as_f64().unwrap())),
            "{t}"
        );
        assert_eq!(t["contact_pattern"].as_array().unwrap().len(), 4);
        // Progress along +x is part of the horizontal distance, and at
        // most the farthest point along +x the base reached (≥ 0, the
        // start).
        let f = |k: &str| t[k].as_f64().unwrap();
        let (progress, farthest, distance) = (f("progress"), f("farthest"), f("distance"));
        assert!(progress.abs() <= distance + 1e-6, "{t}");
        assert!(progress <= farthest + 1e-6 && farthest >= 0.0, "{t}");
    }
    let rate = v["success_rate"].as_f64().unwrap();
    assert!((0.0..=1.0).contains(&rate));
    let saved: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&json).unwrap()).unwrap();
    assert_eq!(saved, v);
    let (code, _, err) = pronk(&[&args[..], &["--json", json.to_str().unwrap()]].concat());
    assert_ne!(code, 0, "an existing report is not overwritten");
    assert!(err.contains("already exists"), "{err}");
    assert_eq!(v["engine"], "pronk");
    assert_eq!(v["terrain"], "flat", "the run's own ground");
    let (code, out, err) = pronk(
        &[
            &args[..],
            &["--terrain", "wang_up_down_slope", "--json", "-"],
        ]
        .concat(),
    );
    assert_eq!(code, 0, "{err}");
    let w: serde_json::Value = serde_json::from_str(&out).unwrap();
    assert_eq!(w["terrain"], "wang_up_down_slope");
    let (code, _, err) = pronk(&[&args[..], &["--terrain", "moon"]].concat());
    assert_eq!(code, 2, "clap refuses an unknown terrain: {err}");
    assert!(err.contains("moon") && err.contains("wang_stairs"), "{err}");
    // The same trials in rapier3d, with a fixed load: same report, the
    // engine and the load named.
    #[cfg(feature = "rapier")]
    {
        let extra = ["--engine", "rapier", "--payload", "5", "--json", "-"];
        let (code, out, err) = pronk(&[&args[..], &extra[..]].concat());
        assert_eq!(code, 0, "{err}");
        let r: serde_json::Value = serde_json::from_str(&out).unwrap();
        assert_eq!(
            (r["engine"].clone(), r["payload"].clone()),
            ("rapier".into(), 5.0.into())
        );
        assert_eq!(r["speeds"].as_array().unwrap().len(), 2);
        let (code, _, err) = pronk(&[&args[..], &["--payload", "-1"]].concat());
        assert_eq!(code, 1, "{err}");
        assert!(err.contains("--payload"), "{err}");
    }
    // Speeds that are no speeds are refused by name, in play and eval.
    for (cmd, bad) in [("eval", "nan,1"), ("play", "nan"), ("eval", "0.5,1e9")] {
        let (code, _, err) = pronk(&[cmd, "--run", r, "--device", "cpu", "--speeds", bad]);
        assert_eq!(code, 1, "{cmd} --speeds {bad}: {err}");
        assert!(
            err.contains("--speeds") && err.contains("not a forward speed"),
            "{cmd} --speeds {bad}: {err}"
        );
    }
}

/// MASQ's MAPPO through the command line: a tiny run on the masq task
/// (with the command curriculum on too), resumed mid-way (gaits, the
/// unlocked count, the curriculum's weights and the per-agent GRU states
/// come back: the metrics match the uninterrupted run's, curriculum columns
/// included), then `play --gait` and `eval` on the result.
#[test]
fn mappo_runs_resume_exactly_and_play_a_held_gait() {
    let cfg = scratch("masq.toml");
    let text = r#"
robot = "go2"
num_envs = 8
seed = 5

[gait]
enabled = true
curriculum_threshold = -1.0

[observations]
preset = "masq"

[terminations]
max_episode_steps = 5

[rewards]
exp_negative_sigma = 0.02

[rewards.scales]
raibert_heuristic = -10.0
tracking_contacts_shaped_vel = 4.0
action_smoothness_2 = -0.00625

[ppo]
algorithm = "mappo"
num_steps_per_env = 4
num_learning_epochs = 2
num_mini_batches = 2
actor_hidden_dims = [16]
critic_hidden_dims = [16]
rnn_type = "gru"
rnn_hidden_dim = 8

[runner]
max_iterations = 4
save_interval = 1

[commands]
heading_command = false

[command_curriculum]
enabled = true
"#;
    std::fs::write(&cfg, text).unwrap();
    let c = cfg.to_str().unwrap();
    let (a, b) = (scratch("masq_a"), scratch("masq_b"));
    let train = |dir: &Path, its: &str| {
        pronk(&[
            "train",
            "--config",
            c,
            "--device",
            "cpu",
            "--iterations",
            its,
            "--run-dir",
            dir.to_str().unwrap(),
        ])
    };
    let (code, out, err) = train(&a, "4");
    assert_eq!(code, 0, "{out}{err}");
    let (code, _, err) = train(&b, "2");
    assert_eq!(code, 0, "{err}");
    let (code, out, err) = pronk(&[
        "train",
        "--resume",
        b.to_str().unwrap(),
        "--device",
        "cpu",
        "--iterations",
        "4",
    ]);
    assert_eq!(code, 0, "{out}{err}");
    let m = metrics(&a);
    assert!(
        m[0].contains("gaits_unlocked,gait_score_pace,gait_score_trot"),
        "{}",
        m[0]
    );
    assert_eq!(m, metrics(&b), "resumed MAPPO metrics differ");
    let unlocked: Vec<&str> = m
        .iter()
        .map(|l| {
            l.split(',')
                .nth(m[0].split(',').position(|h| h == "gaits_unlocked").unwrap())
                .unwrap()
        })
        .collect();
    let last: usize = unlocked.last().unwrap().parse().unwrap();
    assert!(last >= 2, "short episodes unlock gaits: {unlocked:?}");
    // With the exp combination, each row has the mean factor exp(M/σ) in
    // (0, 1] (a penalty-free step gives 1; these penalties are not zero).
    let col = m[0].split(',').position(|h| h == "reward_factor").unwrap();
    for row in &m[1..] {
        let f: f32 = row.split(',').nth(col).unwrap().parse().unwrap();
        assert!(f > 0.0 && f < 1.0, "reward_factor {f} in {row}");
    }
    let (code, out, err) = pronk(&[
        "play",
        "--run",
        a.to_str().unwrap(),
        "--device",
        "cpu",
        "--seconds",
        "0.5",
        "--gait",
        "trot",
    ]);
    assert_eq!(code, 0, "{err}");
    assert!(
        out.contains("  RR ") && out.contains("duty factor"),
        "{out}"
    );
    // Eval commands its own speeds, with the run's command curriculum off.
    let (code, out, err) = pronk(&[
        "eval",
        "--run",
        a.to_str().unwrap(),
        "--device",
        "cpu",
        "--trials",
        "1",
        "--seconds",
        "0.5",
        "--gait",
        "trot",
    ]);
    assert_eq!(code, 0, "{err}");
    assert!(out.contains("success_rate"), "{out}");
}

/// A SAC run of the Wang group-1 task (CPG + RBFN reference) trains from
/// the CLI, resumes from its checkpoint (networks, targets, optimisers;
/// the replay buffer refilled), plays and evaluates with its
/// deterministic actor, and refuses a PPO checkpoint's pairing.
#[test]
fn sac_runs_train_resume_play_and_eval() {
    let cfg = concat!(env!("CARGO_MANIFEST_DIR"), "/configs/go1_wang_group1.toml");
    let run = scratch("sac");
    let r = run.to_str().unwrap();
    let train = |iterations: &str, extra: &[&str]| {
        let mut a = vec![
            "train",
            "--device",
            "cpu",
            "--iterations",
            iterations,
            "--quiet",
        ];
        a.extend_from_slice(extra);
        pronk(&a)
    };
    let sets = [
        "--config",
        cfg,
        "--envs",
        "8",
        "--run-dir",
        r,
        "--set",
        "ppo.algorithm=\"sac\"",
        "--set",
        "sac.num_steps_per_env=4",
        "--set",
        "sac.learning_starts=16",
        "--set",
        "sac.batch_size=16",
        "--set",
        "sac.buffer_size=1000",
        "--set",
        "sac.hidden_dims=[16, 16]",
    ];
    let (code, out, err) = train("2", &sets);
    assert_eq!(code, 0, "{out}{err}");
    let rows = std::fs::read_to_string(run.join("metrics.csv")).unwrap();
    assert_eq!(rows.lines().count(), 3, "{rows}");
    let state = std::fs::read_to_string(run.join("checkpoints/model_000002/state.json")).unwrap();
    assert!(state.contains("\"algorithm\": \"sac\""), "{state}");
    for f in [
        "model.bpk",
        "target.bpk",
        "optim_actor.bpk",
        "optim_critic.bpk",
        "optim_alpha.bpk",
    ] {
        assert!(
            run.join("checkpoints/model_000002").join(f).is_file(),
            "{f}"
        );
    }
    let (code, out, err) = train("3", &["--resume", r]);
    assert_eq!(code, 0, "{out}{err}");
    assert!(run.join("checkpoints/model_000003").is_dir());
    let rows = std::fs::read_to_string(run.join("metrics.csv")).unwrap();
    assert_eq!(rows.lines().count(), 4, "{rows}");
    let (code, out, err) = pronk(&["play", "--run", r, "--device", "cpu", "--seconds", "0.2"]);
    assert_eq!(code, 0, "{out}{err}");
    let (code, out, err) = pronk(&[
        "eval",
        "--run",
        r,
        "--device",
        "cpu",
        "--seconds",
        "0.2",
        "--trials",
        "1",
    ]);
    assert_eq!(code, 0, "{out}{err}");
    // The run's config asks for SAC; a PPO config over its checkpoint is refused.
    let cfg_path = run.join("config.toml");
    let text = std::fs::read_to_string(&cfg_path).unwrap();
    std::fs::write(
        &cfg_path,
        text.replace("algorithm = \"sac\"", "algorithm = \"ppo\""),
    )
    .unwrap();
    let (code, _, err) = pronk(&["play", "--run", r, "--device", "cpu", "--seconds", "0.2"]);
    assert_eq!(code, 1, "{err}");
    assert!(
        err.contains("written by sac") && err.contains("ppo.algorithm"),
        "{err}"
    );
}

/// A group-2 run (SAC with the genetic reference search) searches on its
/// schedule (training env steps 32, 96, then 160 after a resume), logs each
/// search to `reference_search.csv`, records the genome in its checkpoint,
/// and keeps the schedule and genome across `--resume`.
#[test]
fn reference_search_runs_on_schedule_and_resumes() {
    let cfg = concat!(env!("CARGO_MANIFEST_DIR"), "/configs/go1_wang_group2.toml");
    let run = scratch("ga");
    let r = run.to_str().unwrap();
    let sets = [
        "--config",
        cfg,
        "--envs",
        "8",
        "--run-dir",
        r,
        "--set",
        "sac.num_steps_per_env=4",
        "--set",
        "sac.learning_starts=16",
        "--set",
        "sac.batch_size=16",
        "--set",
        "sac.buffer_size=2000",
        "--set",
        "sac.hidden_dims=[16, 16]",
        "--set",
        "reference.first_update=32",
        "--set",
        "reference.update_interval=64",
        "--set",
        "reference.population=4",
        "--set",
        "reference.generations=2",
        "--set",
        "reference.eval_steps=5",
        "--set",
        "reference.envs_per_candidate=1",
    ];
    let (code, out, err) = pronk(
        &[
            &["train", "--device", "cpu", "--iterations", "4", "--quiet"],
            &sets[..],
        ]
        .concat(),
    );
    assert_eq!(code, 0, "{out}{err}");
    let log = std::fs::read_to_string(run.join("reference_search.csv")).unwrap();
    let rows: Vec<&str> = log.lines().collect();
    assert_eq!(rows.len(), 3, "{log}");
    assert!(rows[0].starts_with("env_steps,best_fitness"), "{log}");
    assert!(
        rows[1].starts_with("32,") && rows[2].starts_with("96,"),
        "{log}"
    );
    let genome = |row: &str| -> Vec<f32> {
        row.rsplit(',')
            .next()
            .unwrap()
            .split(' ')
            .map(|g| g.parse().unwrap())
            .collect()
    };
    let g = genome(rows[2]);
    assert_eq!(g.len(), 24, "{log}");
    let state: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(run.join("checkpoints/model_000004/state.json")).unwrap(),
    )
    .unwrap();
    let saved: Vec<f32> = state["reference_genome"]
        .as_array()
        .unwrap()
        .iter()
        .map(|v| v.as_f64().unwrap() as f32)
        .collect();
    for (a, b) in saved.iter().zip(&g) {
        assert!((a - b).abs() < 1e-5, "{saved:?} vs {g:?}");
    }
    assert_eq!(state["reference_next_update"], 160, "{state}");
    // A search logged after the newest checkpoint (the run was killed
    // before its next one) is dropped on resume and runs again.
    let csv = run.join("reference_search.csv");
    let mut text = std::fs::read_to_string(&csv).unwrap();
    text.push_str("160,1,0,4,20,stale\n");
    std::fs::write(&csv, text).unwrap();
    let (code, out, err) = pronk(&[
        "train",
        "--resume",
        r,
        "--device",
        "cpu",
        "--iterations",
        "6",
        "--quiet",
    ]);
    assert_eq!(code, 0, "{out}{err}");
    let log = std::fs::read_to_string(run.join("reference_search.csv")).unwrap();
    let rows: Vec<&str> = log.lines().collect();
    assert_eq!(rows.len(), 4, "{log}");
    assert!(
        rows[3].starts_with("160,") && !log.contains("stale"),
        "{log}"
    );
    // play runs on the path the search found (from the checkpoint).
    let (code, out, err) = pronk(&["play", "--run", r, "--device", "cpu", "--seconds", "0.2"]);
    assert_eq!(code, 0, "{out}{err}");
}

#[test]
fn a_blown_up_update_stops_the_run_and_keeps_the_last_good_checkpoint() {
    let cfg = scratch("nan_cfg.toml");
    std::fs::write(&cfg, TINY).unwrap();
    let a = scratch("nan");
    let dir = a.to_str().unwrap();
    let train = |iterations: &str, resume: bool| {
        let mut args = vec!["train", "--device", "cpu", "--iterations", iterations];
        if resume {
            args.extend(["--resume", dir]);
        } else {
            args.extend(["--config", cfg.to_str().unwrap(), "--run-dir", dir]);
        }
        pronk(&args)
    };
    let (code, out, err) = train("2", false);
    assert_eq!(code, 0, "{out}{err}");
    // The run's config names the seed and device it ran with.
    let text = std::fs::read_to_string(a.join("config.toml")).unwrap();
    let first = text.lines().next().unwrap();
    assert!(
        first.starts_with("# pronk ") && first.contains("seed 11, device cpu ("),
        "{first}"
    );
    // From iteration 3 on a reward overflows the value loss (f32): a
    // config edited before resuming, as a user might.
    let blown: String = text
        .lines()
        .map(|l| {
            if l.starts_with("tracking_lin_vel = ") {
                "tracking_lin_vel = 1e38".to_string()
            } else {
                l.to_string()
            }
        })
        .collect::<Vec<_>>()
        .join("\n");
    assert_ne!(
        blown,
        text.trim_end(),
        "the config has a tracking_lin_vel scale"
    );
    std::fs::write(a.join("config.toml"), blown).unwrap();
    let (code, out, err) = train("4", true);
    assert_ne!(code, 0, "{out}{err}");
    assert!(
        err.contains("iteration 3:") && err.contains("value loss inf"),
        "{err}"
    );
    assert!(err.contains("model_000002 is the last good one"), "{err}");
    assert_eq!(err.trim_end().lines().count(), 1, "{err}");
    let ckpts = a.join("checkpoints");
    assert!(ckpts.join("model_000002").is_dir());
    assert!(
        !ckpts.join("model_000003").exists(),
        "no checkpoint of the blown-up iteration"
    );
    // The last good checkpoint still plays (with the original config).
    std::fs::write(a.join("config.toml"), &text).unwrap();
    let (code, out, err) = pronk(&["play", "--run", dir, "--seconds", "0.2", "--device", "cpu"]);
    assert_eq!(code, 0, "{out}{err}");
    // A learning rate that overflows the parameters in the first update.
    let b = scratch("nan_lr");
    let (code, out, err) = pronk(&[
        "train",
        "--device",
        "cpu",
        "--config",
        cfg.to_str().unwrap(),
        "--run-dir",
        b.to_str().unwrap(),
        "--set",
        "ppo.learning_rate=1e30",
    ]);
    assert_ne!(code, 0, "{out}{err}");
    assert!(
        err.contains("iteration 1: the update left")
            && err.contains("parameter tensors NaN or infinite"),
        "{err}"
    );
    assert!(err.contains("no checkpoint was written yet"), "{err}");
    assert!(!b.join("checkpoints/model_000001").exists());
}

/// The WGSL path on lavapipe is deterministic too: two runs of one seed
/// give the same metrics and the same env state, bit for bit (the model
/// records differ only in Burn's random parameter ids, as on the CPU).
#[test]
fn lavapipe_training_is_bit_identical_run_to_run() {
    if common::lavapipe_or_skip().is_none() {
        return;
    }
    let _g = common::gpu_lock();
    let cfg = scratch("lava_cfg.toml");
    std::fs::write(&cfg, TINY).unwrap();
    let runs: Vec<PathBuf> = ["lava_a", "lava_b"].iter().map(|n| scratch(n)).collect();
    for run in &runs {
        let (code, out, err) = pronk(&[
            "train",
            "--device",
            "lavapipe",
            "--quiet",
            "--config",
            cfg.to_str().unwrap(),
            "--run-dir",
            run.to_str().unwrap(),
        ]);
        assert_eq!(code, 0, "{out}{err}");
    }
    let text = std::fs::read_to_string(runs[0].join("config.toml")).unwrap();
    assert!(
        text.lines().next().unwrap().contains("device lavapipe"),
        "{text}"
    );
    assert_eq!(metrics(&runs[0]), metrics(&runs[1]));
    for f in ["env.bin", "state.json"] {
        let read = |r: &PathBuf| std::fs::read(r.join("checkpoints/model_000004").join(f)).unwrap();
        assert!(
            read(&runs[0]) == read(&runs[1]),
            "{f} differs between the two runs"
        );
    }
    // Stopped after 2 and resumed to 4: the optimizer state, which Burn
    // loads onto its default device (the CPU backend under `pronk`), moves
    // to the GPU device and the run continues as the uninterrupted one.
    let part = scratch("lava_part");
    let lava = ["--device", "lavapipe", "--quiet"];
    let (c, p) = (cfg.to_str().unwrap(), part.to_str().unwrap());
    let first = ["train", "--config", c, "--iterations", "2", "--run-dir", p];
    let (code, out, err) = pronk(&[&first[..], &lava[..]].concat());
    assert_eq!(code, 0, "{out}{err}");
    let resume = ["train", "--resume", p, "--iterations", "4"];
    let (code, out, err) = pronk(&[&resume[..], &lava[..]].concat());
    assert_eq!(code, 0, "{out}{err}");
    assert_eq!(
        metrics(&runs[0]),
        metrics(&part),
        "resumed on lavapipe = uninterrupted"
    );
    for r in runs.iter().chain([&part]) {
        let _ = std::fs::remove_dir_all(r);
    }
}
