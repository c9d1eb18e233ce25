//! `pronk export`: a trained feed-forward PPO actor (with empirical
//! normalisation, folded into the first layer) as ONNX, run for real in
//! onnxruntime (`tests/onnx_check.py`) on random observations against
//! pronk's own actions; the deployment JSON beside it; refusals.
//!
//! onnxruntime comes from PyPI (`pip install onnxruntime`; `.ci/run`
//! installs it and sets `PRONK_REQUIRE_ONNXRUNTIME=1`, which turns its
//! absence into a failure instead of a printed skip); so does MuJoCo, in
//! which the exported MLP policy is replayed (`PRONK_REQUIRE_MUJOCO=1`).

mod common;

use common::pronk;

use std::path::{Path, PathBuf};

use burn::tensor::{Distribution, Tensor};
use pronk::config::Config;
use pronk::gpu::Selected;
use pronk::learn::{checkpoint, Normalizer, PolicyKind, Ppo, Sac};
use pronk::task::VecEnv;

const TINY: &str = r#"
robot = "a1"
num_envs = 8
seed = 3

[ppo]
num_steps_per_env = 4
num_learning_epochs = 2
num_mini_batches = 2
actor_hidden_dims = [16, 8]
critic_hidden_dims = [16]
empirical_normalization = true

[runner]
max_iterations = 3
save_interval = 1
"#;

fn scratch(name: &str) -> PathBuf {
    let p = std::env::temp_dir().join(format!("pronk_export_{}_{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&p);
    let _ = std::fs::remove_file(&p);
    p
}

/// A tensor's rows as JSON arrays.
fn rows(t: Tensor<2>) -> Vec<Vec<f32>> {
    let [n, w] = t.dims();
    let v: Vec<f32> = t.into_data().convert::<f32>().try_to_vec().unwrap();
    (0..n).map(|r| v[r * w..(r + 1) * w].to_vec()).collect()
}

/// Five random observations `[5, width]` in ±2.
fn random_obs(width: usize, device: &burn::tensor::Device) -> Tensor<2> {
    Tensor::<2>::random([5, width], Distribution::Uniform(-2.0, 2.0), device)
}

/// Three steps of random observations `[5, num_obs]` and pronk's
/// deterministic actions for them from the run's newest checkpoint, as
/// `play` computes them (a recurrent policy's state carried from step to
/// step), as the JSON `tests/onnx_check.py` reads.
fn pronk_actions(run: &Path) -> serde_json::Value {
    let mut cfg = Config::load(&run.join("config.toml")).unwrap();
    cfg.env.num_envs = 1;
    let env = VecEnv::new(&cfg.env, &Selected::Cpu).unwrap();
    let mut ppo = Ppo::new(
        &cfg.ppo,
        env.layout,
        env.num_critic_obs,
        env.num_actions,
        &env.device,
    );
    let ckpt = checkpoint::newest(run).unwrap();
    let sizes = [env.num_obs, env.num_critic_obs, env.num_actions];
    let state = checkpoint::load(&ckpt, &mut ppo, sizes).unwrap();
    let norm = state
        .normalizers
        .map(|[o, _]| Normalizer::from_state(&o, &env.device));
    let policy = ppo.inference();
    let student = policy.policy_kind() == PolicyKind::Student;
    let mut hidden = policy.initial_hidden(5, &env.device);
    let steps: Vec<serde_json::Value> = (0..3)
        .map(|_| {
            let obs = random_obs(env.num_obs, &env.device);
            let input = match &norm {
                Some(n) => n.normalize(obs.clone()),
                None => obs.clone(),
            };
            let act = policy.act_inference(input, &mut hidden);
            // A student's model reads no privileged columns: its input is
            // the observation without them.
            let keep = env.num_obs - if student { env.layout.privileged } else { 0 };
            serde_json::json!({"obs": rows(obs.narrow(1, 0, keep)), "actions": rows(act)})
        })
        .collect();
    let (layers, lstm) = policy.memory_a.as_ref().map_or((0, false), |m| {
        (m.gru_layers().len() + m.lstm_layers().len(), m.is_lstm())
    });
    let h = cfg.ppo.rnn_hidden_dim;
    let agents = policy.agents;
    let names: &[&str] = if lstm { &["h", "c"] } else { &["h"] };
    let state: Vec<serde_json::Value> = (0..layers)
        .flat_map(|l| {
            names.iter().map(move |n| {
                serde_json::json!([format!("{n}{l}_in"), format!("{n}{l}_out"), h, agents])
            })
        })
        .collect();
    serde_json::json!({"steps": steps, "state": state})
}

/// pronk's deployed SAC actions `tanh(μ(s))` for three steps of random
/// observations `[5, num_obs]` from the run's newest checkpoint.
fn sac_actions(run: &Path) -> serde_json::Value {
    let mut cfg = Config::load(&run.join("config.toml")).unwrap();
    cfg.env.num_envs = 1;
    let env = VecEnv::new(&cfg.env, &Selected::Cpu).unwrap();
    let mut sac = Sac::new(&cfg.sac, env.num_obs, env.num_actions, &env.device);
    let sizes = [env.num_obs, env.num_critic_obs, env.num_actions];
    checkpoint::load_sac(&checkpoint::newest(run).unwrap(), &mut sac, sizes).unwrap();
    let actor = sac.inference();
    let steps: Vec<serde_json::Value> = (0..3)
        .map(|_| {
            let obs = random_obs(env.num_obs, &env.device);
            let act = actor.deterministic(obs.clone());
            serde_json::json!({"obs": rows(obs), "actions": rows(act)})
        })
        .collect();
    serde_json::json!({"steps": steps})
}

/// Train `config` (TOML text) into a fresh run directory.
fn train(tag: &str, config: &str) -> PathBuf {
    let cfg = scratch(&format!("{tag}.toml"));
    std::fs::write(&cfg, config).unwrap();
    let run = scratch(&format!("{tag}_run"));
    let (code, out, err) = pronk(&[
        "train",
        "--config",
        cfg.to_str().unwrap(),
        "--device",
        "cpu",
        "--run-dir",
        run.to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{out}{err}");
    let _ = std::fs::remove_file(&cfg);
    run
}

/// Run `tests/onnx_check.py` on `onnx` with `data`: pass, or skip with a
/// notice where onnxruntime is absent and not required.
fn check_in_onnxruntime(onnx: &Path, data: serde_json::Value, tag: &str) {
    let file = scratch(&format!("{tag}_data.json"));
    std::fs::write(&file, data.to_string()).unwrap();
    let script = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/onnx_check.py");
    let py = std::process::Command::new("python3")
        .args([script.as_os_str(), onnx.as_os_str(), file.as_os_str()])
        .output();
    let required = std::env::var("PRONK_REQUIRE_ONNXRUNTIME").is_ok_and(|v| v == "1");
    match py {
        Ok(o) if o.status.code() == Some(0) => {
            println!("{tag}: {}", String::from_utf8_lossy(&o.stdout));
        }
        Ok(o) if o.status.code() == Some(3) && !required => {
            println!(
                "SKIPPED the onnxruntime check (pip install onnxruntime to run it): {}",
                String::from_utf8_lossy(&o.stdout)
            );
        }
        Ok(o) => panic!(
            "{tag}: onnxruntime check failed: {}{}",
            String::from_utf8_lossy(&o.stdout),
            String::from_utf8_lossy(&o.stderr)
        ),
        Err(e) if !required => println!("SKIPPED the onnxruntime check: no python3 ({e})"),
        Err(e) => panic!("python3: {e}"),
    }
    let _ = std::fs::remove_file(&file);
}

/// `pronk export` of `run` into a scratch `{tag}.onnx`: the model's and
/// the JSON's paths and the JSON.
fn export(run: &Path, tag: &str) -> (PathBuf, PathBuf, serde_json::Value) {
    let onnx = scratch(&format!("{tag}.onnx"));
    let json = PathBuf::from(format!("{}.json", onnx.display()));
    let _ = std::fs::remove_file(&json);
    let (code, out, err) = pronk(&[
        "export",
        "--run",
        run.to_str().unwrap(),
        "--onnx",
        onnx.to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{out}{err}");
    let d = serde_json::from_str(&std::fs::read_to_string(&json).unwrap()).unwrap();
    (onnx, json, d)
}

/// `benches/mujoco_policy_replay.py` runs the exported policy in MuJoCo
/// (the same URDF, pronk's motor model): a nearly untrained policy told to
/// stand for 2 s stands. Skipped with a notice where `mujoco` is not
/// installed, unless `PRONK_REQUIRE_MUJOCO=1` (`.ci/run` installs it).
fn replay_in_mujoco(onnx: &Path) {
    let required = std::env::var("PRONK_REQUIRE_MUJOCO").is_ok_and(|v| v == "1");
    let has = std::process::Command::new("python3")
        .args(["-c", "import mujoco, onnxruntime"])
        .status()
        .is_ok_and(|s| s.success());
    if !has && !required {
        println!("SKIPPED the MuJoCo replay (pip install mujoco onnxruntime to run it)");
        return;
    }
    let script = Path::new(env!("CARGO_MANIFEST_DIR")).join("benches/mujoco_policy_replay.py");
    let o = std::process::Command::new("python3")
        .arg(&script)
        .args([
            "--policy",
            onnx.to_str().unwrap(),
            "--speeds",
            "0.0",
            "--seconds",
            "2",
        ])
        .output()
        .unwrap();
    let out = String::from_utf8_lossy(&o.stdout);
    assert!(
        o.status.success(),
        "{out}{}",
        String::from_utf8_lossy(&o.stderr)
    );
    assert!(out.contains("success rate 1.00 (1 trials)"), "{out}");
}

#[test]
fn exported_policy_runs_in_onnxruntime_as_in_pronk() {
    let run = train("mlp", TINY);
    let onnx = scratch("policy.onnx");
    let json = PathBuf::from(format!("{}.json", onnx.display()));
    let _ = std::fs::remove_file(&json);
    let r = run.to_str().unwrap();
    let (code, out, err) = pronk(&["export", "--run", r, "--onnx", onnx.to_str().unwrap()]);
    assert_eq!(code, 0, "{out}{err}");
    assert!(out.contains("48 observations -> 12 actions"), "{out}");
    // The deployment JSON: A1's 12 joints by URDF name with gains and the
    // standing pose, the observation's slots adding up to its width.
    let d: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&json).unwrap()).unwrap();
    let joints = d["joints"].as_array().unwrap();
    assert_eq!(joints.len(), 12);
    let a1 = pronk::model::Robot::load("a1").unwrap();
    for (j, want) in joints.iter().zip(&a1.model.joints) {
        assert_eq!(j["name"], want.name.as_str(), "joint order is the model's");
    }
    assert!(joints.iter().all(|j| j["kp"].as_f64().unwrap() > 0.0));
    let slots = d["observation"]["frame"].as_array().unwrap();
    let width: u64 = slots.iter().map(|s| s["width"].as_u64().unwrap()).sum();
    assert_eq!(width, 48);
    assert_eq!(slots[0]["name"], "base_lin_vel");
    assert_eq!(d["action"]["scale"], 0.25);
    assert!(d["model"]["recurrent_state"].is_null());
    assert!((d["policy_dt"].as_f64().unwrap() - 0.02).abs() < 1e-6);
    assert_eq!(d["motor"]["model"], "dc_motor", "a1.toml's DC motor");
    assert_eq!(d["motor"]["velocity_limit"], 21.0);
    assert!(joints.iter().all(|j| j["damping"].as_f64() == Some(0.0)));
    check_in_onnxruntime(&onnx, pronk_actions(&run), "mlp");
    replay_in_mujoco(&onnx);
    // Existing outputs are not overwritten; a missing checkpoint is named.
    let (code, _, err) = pronk(&["export", "--run", r, "--onnx", onnx.to_str().unwrap()]);
    assert_ne!(code, 0);
    assert!(err.contains("already exists"), "{err}");
    let other = scratch("other.onnx");
    let (code, _, err) = pronk(&[
        "export",
        "--run",
        r,
        "--checkpoint",
        "99",
        "--onnx",
        other.to_str().unwrap(),
    ]);
    assert_ne!(code, 0);
    assert!(err.contains("--checkpoint 99"), "{err}");
    assert!(!other.exists());
    for p in [&onnx, &json] {
        let _ = std::fs::remove_file(p);
    }
    let _ = std::fs::remove_dir_all(&run);
}

/// rsl_rl's recurrent actors (two GRU layers, or an LSTM, then the MLP):
/// the states are explicit inputs and outputs, and three steps with them
/// fed back give pronk's actions in onnxruntime.
#[test]
fn exported_recurrent_policies_carry_their_state_in_onnxruntime() {
    let mut runs = Vec::new();
    for (tag, cell, layers, inputs) in [
        ("gru", "gru", 2, serde_json::json!(["h0_in", "h1_in"])),
        ("lstm", "lstm", 1, serde_json::json!(["h0_in", "c0_in"])),
    ] {
        // Run directories are removed at the end: a loaded checkpoint's
        // tensors may still be read from their files until then.
        let cfg = TINY.replace(
            "[ppo]\n",
            &format!(
                "[ppo]\nrnn_type = \"{cell}\"\nrnn_hidden_dim = 8\nrnn_num_layers = {layers}\n"
            ),
        );
        let run = train(tag, &cfg);
        let (onnx, json, d) = export(&run, tag);
        assert_eq!(d["model"]["recurrent_state"]["inputs"], inputs, "{tag}");
        check_in_onnxruntime(&onnx, pronk_actions(&run), tag);
        for p in [&onnx, &json] {
            let _ = std::fs::remove_file(p);
        }
        runs.push(run);
    }
    for r in runs {
        let _ = std::fs::remove_dir_all(r);
    }
}

/// MAPPO's shared actor (MASQ): each agent's row of the observation (all
/// four blocks, own first, or its own), layer norms, the base, a GRU
/// between base and head, the normaliser in the model; three steps in
/// onnxruntime give pronk's actions, the per-agent states fed back.
#[test]
fn exported_mappo_actors_run_in_onnxruntime_as_in_pronk() {
    let mut runs = Vec::new();
    for (tag, input, rnn) in [
        (
            "mappo_all_gru",
            "all_agents",
            "rnn_type = \"gru\"\nrnn_hidden_dim = 8\n",
        ),
        ("mappo_own_mlp", "own", ""),
    ] {
        let cfg = format!(
            r#"
robot = "go2"
num_envs = 4
[gait]
enabled = true
[observations]
preset = "masq"
[ppo]
algorithm = "mappo"
mappo_actor_input = "{input}"
empirical_normalization = true
num_steps_per_env = 2
num_mini_batches = 1
num_learning_epochs = 1
actor_hidden_dims = [16, 8]
critic_hidden_dims = [8]
{rnn}[runner]
max_iterations = 2
"#
        );
        let run = train(tag, &cfg);
        let (onnx, json, d) = export(&run, tag);
        assert_eq!(d["model"]["agents"]["count"], 4, "{tag}");
        assert_eq!(d["model"]["agents"]["actor_input"], input, "{tag}");
        assert_eq!(
            d["model"]["num_obs"], 140,
            "{tag}: four 35-wide agent blocks"
        );
        check_in_onnxruntime(&onnx, pronk_actions(&run), tag);
        for p in [&onnx, &json] {
            let _ = std::fs::remove_file(p);
        }
        runs.push(run);
    }
    for r in runs {
        let _ = std::fs::remove_dir_all(r);
    }
}

#[test]
fn exported_sac_actors_run_in_onnxruntime_as_in_pronk() {
    // Wang's Group 1 (SAC on residuals of the CPG + RBFN reference), tiny.
    let cfg = Path::new(env!("CARGO_MANIFEST_DIR")).join("configs/go1_wang_group1.toml");
    let run = scratch("sac_run");
    let (code, out, err) = pronk(&[
        "train",
        "--config",
        cfg.to_str().unwrap(),
        "--device",
        "cpu",
        "--envs",
        "4",
        "--iterations",
        "3",
        "--set",
        "sac.learning_starts=8",
        "--set",
        "sac.batch_size=8",
        "--set",
        "sac.num_steps_per_env=4",
        "--set",
        "sac.hidden_dims=[16, 16]",
        "--run-dir",
        run.to_str().unwrap(),
        "--quiet",
    ]);
    assert_eq!(code, 0, "{out}{err}");
    let (onnx, json, d) = export(&run, "sac");
    assert!(
        d["model"]["output_is"].as_str().unwrap().contains("tanh"),
        "{d}"
    );
    assert_eq!(d["reference"]["config"]["enabled"], true, "{d}");
    assert!(d["reference"]["actions_are"]
        .as_str()
        .unwrap()
        .contains("residuals"));
    check_in_onnxruntime(&onnx, sac_actions(&run), "sac");
    for p in [&onnx, &json] {
        let _ = std::fs::remove_file(p);
    }
    let _ = std::fs::remove_dir_all(run);
}

const TINY_TEACHER: &str = r#"
robot = "mini_cheetah"
num_envs = 4
seed = 3
[observations]
preset = "margolis"
privileged = true
privileged_policy = true
[randomization]
friction = [0.5, 1.25]
motor_strength = [0.9, 1.1]
[ppo]
policy = "teacher"
empirical_normalization = EMPIRICAL
num_steps_per_env = 4
num_learning_epochs = 1
num_mini_batches = 1
actor_hidden_dims = [16]
critic_hidden_dims = [16]
encoder_hidden_dims = [8]
latent_dim = 4
adaptation_hidden_dims = [16]
adaptation_history = 3
[runner]
max_iterations = 2
"#;

#[test]
fn exported_teachers_and_students_run_in_onnxruntime_as_in_pronk() {
    // A normalised teacher (the normaliser folds into both modules) reads
    // d_t; a student (of an unnormalised teacher: `--student-of` refuses
    // normalised ones) reads only the history and the frame.
    let normalised = train("teacher_norm", &TINY_TEACHER.replace("EMPIRICAL", "true"));
    let (onnx, json, d) = export(&normalised, "teacher");
    assert_eq!(d["model"]["policy"]["kind"], "teacher");
    assert!(d["model"]["policy"]["privileged_columns"].as_u64().unwrap() > 0);
    check_in_onnxruntime(&onnx, pronk_actions(&normalised), "teacher");
    for p in [&onnx, &json] {
        let _ = std::fs::remove_file(p);
    }
    let teacher = train("teacher_plain", &TINY_TEACHER.replace("EMPIRICAL", "false"));
    let student = scratch("student_run");
    let (code, out, err) = pronk(&[
        "train",
        "--student-of",
        teacher.to_str().unwrap(),
        "--device",
        "cpu",
        "--iterations",
        "2",
        "--run-dir",
        student.to_str().unwrap(),
        "--quiet",
    ]);
    assert_eq!(code, 0, "{out}{err}");
    let (onnx, json, d) = export(&student, "student");
    let p = &d["model"]["policy"];
    assert_eq!(p["kind"], "student");
    assert_eq!(p["privileged_columns"], 0);
    assert_eq!(
        d["model"]["num_obs"].as_u64(),
        Some(p["history_columns"].as_u64().unwrap() + p["frame_columns"].as_u64().unwrap()),
        "the student's model reads no d_t"
    );
    check_in_onnxruntime(&onnx, pronk_actions(&student), "student");
    for p in [&onnx, &json] {
        let _ = std::fs::remove_file(p);
    }
    for r in [normalised, teacher, student] {
        let _ = std::fs::remove_dir_all(r);
    }
}
