//! Run configurations: every shipped preset loads and builds an env, the
//! resolved TOML reads back to the same config, reward scales merge over
//! the defaults, and bad files are refused with the file and key named.

use std::path::{Path, PathBuf};
use std::process::Command;

use pronk::config::Config;
use pronk::task::RewardTerm;

fn configs() -> Vec<PathBuf> {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("configs");
    let mut v: Vec<PathBuf> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|x| x == "toml"))
        .collect();
    v.sort();
    v
}

fn temp(name: &str, text: &str) -> PathBuf {
    let p = std::env::temp_dir().join(format!("pronk_cfg_{}_{name}.toml", std::process::id()));
    std::fs::write(&p, text).unwrap();
    p
}

#[test]
fn every_preset_loads_round_trips_and_builds() {
    let files = configs();
    assert!(files.len() >= 2, "{files:?}");
    for f in files {
        let cfg = Config::load(&f).unwrap_or_else(|e| panic!("{e}"));
        let back: Config = toml::from_str(&cfg.to_toml()).unwrap();
        assert_eq!(back, cfg, "{} round trip", f.display());
        let mut small = cfg.env;
        small.num_envs = 2;
        pronk::task::VecEnv::new(&small, &pronk::gpu::Selected::Cpu)
            .unwrap_or_else(|e| panic!("{}: {e}", f.display()));
    }
}

#[test]
fn reward_scales_merge_over_the_defaults() {
    let p = temp(
        "merge",
        "[rewards.scales]\ntorques = 0.0\norientation = -5.0\n",
    );
    let cfg = Config::load(&p).unwrap();
    let s = &cfg.env.rewards.scales;
    assert_eq!(s[&RewardTerm::Torques], 0.0);
    assert_eq!(s[&RewardTerm::Orientation], -5.0);
    assert_eq!(s[&RewardTerm::TrackingLinVel], 1.0, "a default kept");
}

#[test]
fn bad_files_name_the_file_and_key() {
    for (name, text, key) in [
        (
            "unknown_key",
            "[rewards]\ntrackin_sigma = 0.3\n",
            "trackin_sigma",
        ),
        ("unknown_term", "[rewards.scales]\nflying = 1.0\n", "flying"),
        (
            "inverted",
            "[randomization]\nfriction = [1.0, 0.5]\n",
            "randomization.friction",
        ),
        ("zero_envs", "num_envs = 0\n", "num_envs"),
        ("bad_type", "seed = \"one\"\n", "seed"),
        ("bad_terrain", "terrain = \"lava\"\n", "lava"),
        ("negative_dt", "[sim]\ndt = -0.005\n", "sim.dt"),
        ("one_second_dt", "[sim]\ndt = 1.0\n", "sim.dt"),
        ("nan_dt", "[sim]\ndt = nan\n", "sim.dt"),
        (
            "zero_decimation",
            "[sim]\ndecimation = 0\n",
            "sim.decimation",
        ),
        (
            "absurd_gravity",
            "[sim]\ngravity = [0.0, 0.0, 1e30]\n",
            "sim.gravity",
        ),
        (
            "infinite_gravity",
            "[sim]\ngravity = [0.0, inf, -9.81]\n",
            "sim.gravity",
        ),
        (
            "negative_stiffness",
            "[sim.contact]\nstiffness_hz = -50.0\n",
            "sim.contact.stiffness_hz",
        ),
        (
            "nan_margin",
            "[sim.contact]\nmargin = nan\n",
            "sim.contact.margin",
        ),
        (
            "no_sweeps",
            "[sim.contact]\niterations = 0\n",
            "sim.contact.iterations",
        ),
        (
            "mappo_without_agents",
            "[ppo]\nalgorithm = \"mappo\"\n",
            "observations.preset",
        ),
        (
            "masq_without_gait",
            "[observations]\npreset = \"masq\"\n",
            "gait.enabled",
        ),
        (
            "raibert_without_gait",
            "[rewards.scales]\nraibert_heuristic = -10.0\n",
            "gait.enabled",
        ),
        (
            "bad_gait_frequency",
            "[gait]\nenabled = true\nfrequency = [3.0, 2.0]\n",
            "gait.frequency",
        ),
        (
            "unknown_gait",
            "[gait]\ncurriculum = [\"gallop\"]\n",
            "gallop",
        ),
        (
            "search_with_ppo",
            "[reference]\nenabled = true\nsearch = \"genetic\"\n",
            "ppo.algorithm",
        ),
        (
            "search_without_reference",
            "[ppo]\nalgorithm = \"sac\"\n[reference]\nsearch = \"genetic\"\n",
            "reference.enabled",
        ),
        (
            "reference_out_of_step_with_gait",
            "[reference]\nenabled = true\nperiod = 1.0\n[gait]\nenabled = true\nfrequency = [0.5, 0.5]\ncurriculum = [\"trot\"]\n",
            "1 / reference.period",
        ),
        (
            "nan_sigma2",
            "[reference]\nsigma2 = nan\n",
            "reference.sigma2",
        ),
        (
            "zero_sac_batch",
            "[sac]\nbatch_size = 0\n",
            "sac.batch_size",
        ),
        (
            "tau_above_one",
            "[sac]\ntau = 2.0\n",
            "sac.tau",
        ),
        (
            "sac_with_memory",
            "[ppo]\nalgorithm = \"sac\"\nrnn_type = \"gru\"\n",
            "ppo.rnn_type",
        ),
        (
            "no_sac_updates",
            "[sac]\nupdates_per_step = 0\n",
            "sac.updates_per_step",
        ),
        (
            "stiff_oscillator",
            "[reference]\nenabled = true\nconvergence = 1000.0\n",
            "reference.convergence",
        ),
        (
            "negative_init_height",
            "[init]\nbase_height = -0.3\n",
            "init.base_height",
        ),
    ] {
        let p = temp(name, text);
        let e = Config::load(&p).expect_err(name);
        assert!(e.contains(p.to_str().unwrap()), "{name}: {e}");
        assert!(e.contains(key), "{name}: {e}");
        assert_eq!(e.lines().count(), 1, "{name}: one line: {e}");
    }
    let e = Config::load(Path::new("/nonexistent/c.toml")).unwrap_err();
    assert!(e.contains("/nonexistent/c.toml"), "{e}");
}

#[test]
fn pronk_config_prints_the_resolved_file() {
    let bin = env!("CARGO_BIN_EXE_pronk");
    let f = Path::new(env!("CARGO_MANIFEST_DIR")).join("configs/a1_flat.toml");
    let out = Command::new(bin)
        .args(["config", f.to_str().unwrap()])
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let text = String::from_utf8(out.stdout).unwrap();
    let cfg: Config = toml::from_str(&text).unwrap();
    assert_eq!(cfg, Config::load(&f).unwrap());
    assert!(text.contains("tracking_sigma"), "defaults are filled in");
    let out = Command::new(bin)
        .args(["config", "/nonexistent/c.toml"])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&out.stderr).contains("/nonexistent/c.toml"));
}
