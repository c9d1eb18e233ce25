//! `pronk export`: a trained feed-forward PPO actor (with empirical
//! normalisation, folded into the first layer) as ONNX, run for real in
//! onnxruntime (`tests/onnx_check.py`) on random observations against
//! pronk's own actions; the deployment JSON beside it; refusals.
//!
//! onnxruntime comes from PyPI (`pip install onnxruntime`; `.ci/run`
//! installs it and sets `PRONK_REQUIRE_ONNXRUNTIME=1`, which turns its
//! absence into a failure instead of a printed skip).

mod common;

use common::pronk;

use std::path::{Path, PathBuf};

use burn::tensor::{Distribution, Tensor};
use pronk::config::Config;
use pronk::gpu::Selected;
use pronk::learn::{checkpoint, Hidden, Normalizer, Ppo};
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

/// Random observations `[5, num_obs]` and pronk's deterministic actions
/// for them from the run's newest checkpoint, as `play` computes them.
fn pronk_actions(run: &Path) -> (Vec<Vec<f32>>, Vec<Vec<f32>>) {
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
    let [o, _] = state.normalizers.expect("the run normalises");
    let norm = Normalizer::from_state(&o, &env.device);
    let obs = Tensor::<2>::random(
        [5, env.num_obs],
        Distribution::Uniform(-2.0, 2.0),
        &env.device,
    );
    let act = ppo
        .inference()
        .act_inference(norm.normalize(obs.clone()), &mut Hidden::default());
    let rows = |t: Tensor<2>| {
        let [n, w] = t.dims();
        let v: Vec<f32> = t.into_data().convert::<f32>().try_to_vec().unwrap();
        (0..n).map(|r| v[r * w..(r + 1) * w].to_vec()).collect()
    };
    (rows(obs), rows(act))
}

#[test]
fn exported_policy_runs_in_onnxruntime_as_in_pronk() {
    let cfg = scratch("cfg.toml");
    std::fs::write(&cfg, TINY).unwrap();
    let run = scratch("run");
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
    assert!((d["policy_dt"].as_f64().unwrap() - 0.02).abs() < 1e-6);
    // onnxruntime on random observations against pronk's actions.
    let (obs, actions) = pronk_actions(&run);
    let data = scratch("data.json");
    std::fs::write(
        &data,
        serde_json::json!({"obs": obs, "actions": actions}).to_string(),
    )
    .unwrap();
    let script = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/onnx_check.py");
    let py = std::process::Command::new("python3")
        .args([script.as_os_str(), onnx.as_os_str(), data.as_os_str()])
        .output();
    let required = std::env::var("PRONK_REQUIRE_ONNXRUNTIME").is_ok_and(|v| v == "1");
    match py {
        Ok(o) if o.status.code() == Some(0) => {
            println!("{}", String::from_utf8_lossy(&o.stdout));
        }
        Ok(o) if o.status.code() == Some(3) && !required => {
            println!(
                "SKIPPED the onnxruntime check (pip install onnxruntime to run it): {}",
                String::from_utf8_lossy(&o.stdout)
            );
        }
        Ok(o) => panic!(
            "onnxruntime check failed: {}{}",
            String::from_utf8_lossy(&o.stdout),
            String::from_utf8_lossy(&o.stderr)
        ),
        Err(e) if !required => println!("SKIPPED the onnxruntime check: no python3 ({e})"),
        Err(e) => panic!("python3: {e}"),
    }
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
    for p in [&cfg, &onnx, &json, &data] {
        let _ = std::fs::remove_file(p);
    }
    let _ = std::fs::remove_dir_all(&run);
}

/// A recurrent run is refused by name, nothing written.
#[test]
fn recurrent_runs_are_refused() {
    let cfg = scratch("gru.toml");
    std::fs::write(
        &cfg,
        format!("{TINY}rnn_type = \"gru\"\nrnn_hidden_dim = 8\n").replace(
            "[runner]\nmax_iterations = 3",
            "[runner]\nmax_iterations = 1",
        ),
    )
    .unwrap();
    let text = std::fs::read_to_string(&cfg).unwrap();
    // `rnn_type` must sit in [ppo]: move it there.
    let text = text
        .replace("rnn_type = \"gru\"\nrnn_hidden_dim = 8\n", "")
        .replace("[ppo]\n", "[ppo]\nrnn_type = \"gru\"\nrnn_hidden_dim = 8\n");
    std::fs::write(&cfg, text).unwrap();
    let run = scratch("gru_run");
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
    let onnx = scratch("gru.onnx");
    let (code, _, err) = pronk(&[
        "export",
        "--run",
        run.to_str().unwrap(),
        "--onnx",
        onnx.to_str().unwrap(),
    ]);
    assert_ne!(code, 0);
    assert!(
        err.contains("rnn_type") && err.contains("recurrent"),
        "{err}"
    );
    assert!(!onnx.exists());
    let _ = std::fs::remove_file(&cfg);
    let _ = std::fs::remove_dir_all(&run);
}
