//! The `VecEnv`: resetting an env touches only that env, time-outs are
//! returned apart from terminations and logged, observation widths follow
//! the config, and a whole env step (physics + task layer) agrees between
//! the CPU path and the WGSL path on lavapipe.

mod common;

use burn::tensor::{Bool, Device, Int, Tensor, TensorData};
use common::*;
use pronk::config::Config;
use pronk::gpu::Selected;
use pronk::task::masq_observations::{AGENT_OBS, GLOBAL_OBS};
use pronk::task::EnvConfig;
use pronk::task::VecEnv;

fn host2(t: &Tensor<2>) -> Vec<f32> {
    t.clone().into_data().convert::<f32>().try_to_vec().unwrap()
}

fn host1(t: &Tensor<1>) -> Vec<f32> {
    t.clone().into_data().convert::<f32>().try_to_vec().unwrap()
}

fn bools(t: &Tensor<1, Bool>) -> Vec<bool> {
    t.clone()
        .int()
        .into_data()
        .convert::<i64>()
        .try_to_vec::<i64>()
        .unwrap()
        .iter()
        .map(|v| *v != 0)
        .collect()
}

fn ints(t: &Tensor<1, Int>) -> Vec<i64> {
    t.clone().into_data().convert::<i64>().try_to_vec().unwrap()
}

fn small(n: usize) -> EnvConfig {
    EnvConfig {
        num_envs: n,
        seed: 3,
        ..EnvConfig::default()
    }
}

fn zeros(env: &VecEnv) -> Tensor<2> {
    Tensor::zeros([env.num_envs, env.num_actions], &env.device)
}

/// `k` steps of zero actions from a fresh env; `tip` rolls env 2 over
/// before the last one.
fn run(cfg: &EnvConfig, k: usize, tip: bool) -> (VecEnv, pronk::task::StepResult) {
    let mut env = VecEnv::new(cfg, &Selected::Cpu).unwrap();
    for _ in 1..k {
        env.step(zeros(&env));
    }
    if tip {
        let n = env.num_envs;
        let st = env.sim.tensors.state.clone();
        // Quaternion of a 90° roll in env 2's column.
        let half = std::f32::consts::FRAC_1_SQRT_2;
        let q = Tensor::<2>::from_data(
            TensorData::new(vec![half, 0.0, 0.0, half], [4, 1]),
            &env.device,
        );
        env.sim.tensors.state = st.slice_assign([3..7, 2..3], q);
        assert_eq!(env.sim.tensors.state.dims()[1], n);
    }
    let r = env.step(zeros(&env));
    (env, r)
}

#[test]
fn resetting_one_env_leaves_the_others_untouched() {
    let _rng = rng_lock();
    let cfg = small(6);
    let (a, ra) = run(&cfg, 4, false);
    let (b, rb) = run(&cfg, 4, true);
    assert_eq!(
        bools(&ra.terminated),
        vec![false; 6],
        "nobody falls in 4 steps"
    );
    let tb = bools(&rb.terminated);
    assert_eq!(tb, vec![false, false, true, false, false, false]);
    assert_eq!(ints(&b.episode_steps), vec![4, 4, 0, 4, 4, 4]);
    let (sa, sb) = (host2(&a.sim.tensors.state), host2(&b.sim.tensors.state));
    let w = sa.len() / 6;
    for e in 0..6 {
        let col = |s: &[f32]| (0..w).map(|k| s[k * 6 + e]).collect::<Vec<f32>>();
        if e == 2 {
            assert_ne!(col(&sa), col(&sb), "env 2 was reset");
            let z = col(&sb)[2];
            let h = shipped("a1").defaults.stand.base_height;
            assert!(
                (z - h).abs() < 1e-6,
                "env 2 restarts at the standing height {h}, got {z}"
            );
        } else {
            assert_eq!(col(&sa), col(&sb), "env {e} must be bit-identical");
        }
    }
    let (oa, ob) = (host2(&ra.obs), host2(&rb.obs));
    let m = a.num_obs;
    for e in [0, 1, 3, 4, 5] {
        assert_eq!(oa[e * m..][..m], ob[e * m..][..m], "obs of env {e}");
    }
}

#[test]
fn time_outs_are_separate_from_terminations_and_logged() {
    let _rng = rng_lock();
    let mut cfg = small(4);
    cfg.terminations.max_episode_steps = 5;
    let mut env = VecEnv::new(&cfg, &Selected::Cpu).unwrap();
    for k in 1..=5 {
        let r = env.step(zeros(&env));
        assert_eq!(bools(&r.terminated), vec![false; 4]);
        assert_eq!(bools(&r.timed_out), vec![k == 5; 4], "step {k}");
    }
    assert_eq!(ints(&env.episode_steps), vec![0; 4]);
    let log = env.take_episode_log();
    assert_eq!(log.episodes, 4);
    assert_eq!(log.terminated, 0);
    assert_eq!(log.mean_length, 5.0);
    assert!(log.terms.iter().any(|(n, _)| n == "tracking_lin_vel"));
    assert_eq!(env.take_episode_log().episodes, 0, "the log is cleared");
}

#[test]
fn observation_widths_follow_the_config() {
    let _rng = rng_lock();
    let mut cfg = small(3);
    cfg.observations.privileged = true;
    let mut env = VecEnv::new(&cfg, &Selected::Cpu).unwrap();
    assert_eq!(
        (env.num_obs, env.num_critic_obs, env.num_actions),
        (48, 75, 12)
    );
    let (obs, critic) = env.reset();
    assert_eq!(obs.dims(), [3, 48]);
    assert_eq!(critic.dims(), [3, 75]);
    // The privileged tail (14 fixed parameters, 13 body mass scales) holds
    // friction from the configured range.
    let c = host2(&critic);
    for e in 0..3 {
        let mu = c[e * 75 + 48];
        assert!((0.5..=1.25).contains(&mu), "friction {mu}");
    }
}

/// A config whose every draw is a constant, so the two devices' different
/// random generators cannot make the runs differ.
fn deterministic(n: usize) -> EnvConfig {
    let mut cfg = small(n);
    cfg.observations.noise.enabled = false;
    cfg.init.joint_pos_scale = [1.0, 1.0];
    cfg.init.base_vel = 0.0;
    cfg.randomization.friction = [0.8, 0.8];
    cfg.randomization.push_interval_s = 0.0;
    cfg.commands.lin_vel_x = [0.5, 0.5];
    cfg.commands.lin_vel_y = [0.0, 0.0];
    cfg.commands.heading_command = false;
    cfg.commands.ang_vel_yaw = [0.2, 0.2];
    cfg.commands.min_speed = 0.0;
    cfg
}

fn actions(t: usize, n: usize, dev: &Device) -> Tensor<2> {
    let v: Vec<f32> = (0..n * 12)
        .map(|i| 0.8 * (0.3 * t as f32 + 0.7 * (i / 12) as f32 + 0.4 * (i % 12) as f32).sin())
        .collect();
    Tensor::<2>::from_data(TensorData::new(v, [n, 12]), dev)
}

#[test]
fn env_step_agrees_between_cpu_and_lavapipe() {
    let _rng = rng_lock();
    let Some(lava) = lavapipe_or_skip() else {
        return;
    };
    let _g = gpu_lock();
    let mut cfg = deterministic(8);
    // The foot-state terms too (they read the steppers' sphere velocities).
    cfg.rewards
        .scales
        .insert(pronk::task::RewardTerm::FeetSlip, -0.04);
    cfg.rewards
        .scales
        .insert(pronk::task::RewardTerm::Energy, -0.008);
    cfg.rewards
        .scales
        .insert(pronk::task::RewardTerm::FeetSwing, 0.2);
    let steps = 25;
    let record = |sel: Selected| {
        let mut env = VecEnv::new(&cfg, &sel).unwrap();
        let mut out = Vec::new();
        for t in 0..steps {
            let r = env.step(actions(t, 8, &env.device));
            out.push((host2(&r.obs), host1(&r.rewards)));
        }
        out
    };
    let cpu = record(Selected::Cpu);
    let gpu = record(Selected::Wgpu(lava, "lavapipe".into()));
    // f32 sums in a different order: 1.6e-7 after 1 step on lavapipe.
    let obs_err = max_rel_err(&gpu[0].0, &cpu[0].0);
    let rew_err = max_rel_err(&gpu[0].1, &cpu[0].1);
    println!("step 1: obs err {obs_err:.2e}, reward err {rew_err:.2e}");
    assert!(
        obs_err < 1e-5 && rew_err < 1e-5,
        "after 1 step: {obs_err} {rew_err}"
    );
    // Later the task's columns (commands, last actions) still agree to
    // rounding; the physics columns are bounded as in the MASQ test below
    // (feet at the speculative/soft contact boundary switch rows on
    // rounding: 9e-3 after 10 steps when the solver's sums changed order).
    let t = steps - 1;
    let (task, physics) = split_cols(&gpu[t].0, &cpu[t].0, 48, &[9..12, 36..48]);
    let rew_err = max_rel_err(&gpu[t].1, &cpu[t].1);
    println!("step {steps}: task obs err {task:.2e}, physics obs err {physics:.2e}, reward err {rew_err:.2e}");
    assert!(task < 1e-5, "task columns after {steps} steps: {task}");
    assert!(
        physics < 0.1,
        "physics columns after {steps} steps: {physics}"
    );
    assert!(rew_err < 1e-3, "reward after {steps} steps: {rew_err}");
}

/// The MASQ task (gait phases, directors, contact-state smoothing, the
/// exp-negative reward) steps the same on lavapipe as on the CPU.
#[test]
fn masq_env_step_agrees_between_cpu_and_lavapipe() {
    let _rng = rng_lock();
    let Some(lava) = lavapipe_or_skip() else {
        return;
    };
    let _g = gpu_lock();
    let mut cfg = masq(8);
    // Constant draws only (see `deterministic`); one gait unlocked.
    cfg.gait.curriculum_mode = pronk::task::gait_curriculum::CurriculumMode::Sequential;
    let d = deterministic(8);
    cfg.init = d.init.clone();
    cfg.commands = d.commands.clone();
    cfg.randomization = d.randomization.clone();
    let steps = 15;
    let record = |sel: Selected| {
        let mut env = VecEnv::new(&cfg, &sel).unwrap();
        let mut out = Vec::new();
        for t in 0..steps {
            let r = env.step(actions(t, 8, &env.device).mul_scalar(0.3));
            out.push((host2(&r.obs), host2(&r.critic_obs), host1(&r.rewards)));
        }
        out
    };
    let cpu = record(Selected::Cpu);
    let gpu = record(Selected::Wgpu(lava, "lavapipe".into()));
    // After one step everything agrees to rounding.
    let errs = [
        max_rel_err(&gpu[0].0, &cpu[0].0),
        max_rel_err(&gpu[0].1, &cpu[0].1),
        max_rel_err(&gpu[0].2, &cpu[0].2),
    ];
    println!("step 1: agent obs, global obs, reward errors {errs:?}");
    assert!(errs.iter().all(|e| *e < 1e-5), "after 1 step: {errs:?}");
    // Later, the task's own columns (actions, gait directors, command, agent
    // id) still agree to rounding. The physics columns may not: feet resting
    // at the boundary between speculative (gap > 0) and soft (gap <= 0)
    // contact rows switch rows on rounding-level differences, which moved
    // a joint speed by 0.4 rad/s for a step (0.02 in obs units) when the
    // steppers' Delassus sums changed order; bound 0.1 there.
    let t = steps - 1;
    let agent_task = [6..13, 16..31, 34..35];
    let global_task = [24..52, 55..70];
    let (agent_cols, global_cols) = (
        split_cols(&gpu[t].0, &cpu[t].0, AGENT_OBS, &agent_task),
        split_cols(&gpu[t].1, &cpu[t].1, GLOBAL_OBS, &global_task),
    );
    println!("step {steps}: agent task/physics {agent_cols:?}, global {global_cols:?}");
    assert!(
        agent_cols.0 < 1e-5 && global_cols.0 < 1e-5,
        "task columns after {steps} steps"
    );
    assert!(
        agent_cols.1 < 0.1 && global_cols.1 < 0.1,
        "physics columns after {steps} steps"
    );
    let rew = max_rel_err(&gpu[t].2, &cpu[t].2);
    assert!(rew < 1e-3, "reward after {steps} steps: {rew}");
}

/// Largest `max_rel_err` of rows of `width` in the columns `task`, and in
/// the other columns.
fn split_cols(a: &[f32], b: &[f32], width: usize, task: &[std::ops::Range<usize>]) -> (f32, f32) {
    let (mut at, mut bt, mut ap, mut bp) = (vec![], vec![], vec![], vec![]);
    for (i, (x, y)) in a.iter().zip(b).enumerate() {
        if task.iter().any(|r| r.contains(&(i % width))) {
            at.push(*x);
            bt.push(*y);
        } else {
            ap.push(*x);
            bp.push(*y);
        }
    }
    (max_rel_err(&at, &bt), max_rel_err(&ap, &bp))
}

#[test]
fn episode_clocks_can_start_spread_out() {
    let _rng = rng_lock();
    let mut cfg = small(64);
    cfg.terminations.max_episode_steps = 50;
    let mut env = VecEnv::new(&cfg, &Selected::Cpu).unwrap();
    env.randomize_episode_starts();
    let s = ints(&env.episode_steps);
    assert!(s.iter().all(|k| (0..50).contains(k)), "{s:?}");
    let distinct: std::collections::BTreeSet<i64> = s.iter().copied().collect();
    assert!(distinct.len() > 20, "spread over the episode: {distinct:?}");
}

#[test]
fn delayed_actions_reach_the_motors_a_step_late() {
    let _rng = rng_lock();
    let cfg = deterministic(3);
    let a = actions(1, 3, &Device::flex());
    let state = |delay: usize, first: Tensor<2>, second: Tensor<2>| {
        let mut c = cfg.clone();
        c.control.action_delay_steps = delay;
        let mut env = VecEnv::new(&c, &Selected::Cpu).unwrap();
        env.step(first);
        env.step(second);
        host2(&env.sim.tensors.state)
    };
    let z = Tensor::<2>::zeros([3, 12], &Device::flex());
    let late = state(1, a.clone(), z.clone());
    let shifted = state(0, z.clone(), a.clone());
    assert_eq!(late, shifted, "delay 1: (a, 0) moves like (0, a)");
    assert_ne!(late, state(0, a, z), "without delay the order matters");
}

#[test]
fn terrain_curriculum_moves_a_far_walker_up_a_level() {
    let _rng = rng_lock();
    let mut cfg = small(4);
    cfg.terrain = pronk::terrain::TerrainPreset::Grid;
    cfg.terrain_curriculum.enabled = true;
    cfg.terrain_curriculum.max_init_level = 0;
    let mut env = VecEnv::new(&cfg, &Selected::Cpu).unwrap();
    assert_eq!(ints(&env.terrain_levels().unwrap()), vec![0; 4]);
    let start = host2(&env.sim.tensors.state);
    // Env 1 starts at the centre of tile (level 0, type 1) = (4, 12) m.
    assert!(
        (start[1] - 4.0).abs() < 1e-5 && (start[4 + 1] - 12.0).abs() < 1e-5,
        "{:?}",
        &start[..8]
    );
    // Carry env 1 5 m along the level axis (more than half a tile) and roll it over.
    let half = std::f32::consts::FRAC_1_SQRT_2;
    let st = env.sim.tensors.state.clone();
    let x = Tensor::<2>::from_data(TensorData::new(vec![9.0f32], [1, 1]), &env.device);
    let q = Tensor::<2>::from_data(
        TensorData::new(vec![half, 0.0, 0.0, half], [4, 1]),
        &env.device,
    );
    env.sim.tensors.state = st
        .slice_assign([0..1, 1..2], x)
        .slice_assign([3..7, 1..2], q);
    let r = env.step(zeros(&env));
    assert_eq!(bools(&r.terminated), vec![false, true, false, false]);
    assert_eq!(ints(&env.terrain_levels().unwrap()), vec![0, 1, 0, 0]);
    let now = host2(&env.sim.tensors.state);
    assert!(
        (now[1] - 12.0).abs() < 1e-5 && (now[4 + 1] - 12.0).abs() < 1e-5,
        "restarts on tile (1, 1)"
    );
    assert!((env.take_episode_log().terrain_level - 0.25).abs() < 1e-6);
}

#[test]
fn observation_history_stacks_the_last_frames() {
    let _rng = rng_lock();
    let n = 4;
    let plain = deterministic(n);
    let mut stacked = plain.clone();
    stacked.observations.history_length = 3;
    let mut a = VecEnv::new(&plain, &Selected::Cpu).unwrap();
    let mut b = VecEnv::new(&stacked, &Selected::Cpu).unwrap();
    let k = a.num_obs;
    assert_eq!(b.num_obs, 3 * k);
    assert_eq!(
        b.num_critic_obs, a.num_critic_obs,
        "the critic sees one frame"
    );
    let block =
        |o: &[f32], e: usize, j: usize| o[e * 3 * k + j * k..e * 3 * k + (j + 1) * k].to_vec();
    // After the reset every slot holds the first frame.
    let (first, _) = a.observations();
    let (hist, _) = b.observations();
    let (first, hist) = (host2(&first), host2(&hist));
    for e in 0..n {
        for j in 0..3 {
            assert_eq!(
                block(&hist, e, j),
                first[e * k..(e + 1) * k].to_vec(),
                "env {e} slot {j}"
            );
        }
    }
    // Then frames shift in, newest last; the plain env gives the frames.
    let mut frames = vec![first];
    for t in 0..3 {
        frames.push(host2(&a.step(actions(t, n, &a.device)).obs));
        let got = host2(&b.step(actions(t, n, &b.device)).obs);
        let m = frames.len();
        for e in 0..n {
            for j in 0..3 {
                let f = &frames[(m + j).saturating_sub(3)];
                assert_eq!(
                    block(&got, e, j),
                    f[e * k..(e + 1) * k].to_vec(),
                    "step {t} env {e} slot {j}"
                );
            }
        }
    }
    // A snapshot carries the history.
    let snap = b.snapshot();
    let before = host2(&b.observations().0);
    let mut c = VecEnv::new(&stacked, &Selected::Cpu).unwrap();
    c.restore(snap).unwrap();
    assert_eq!(host2(&c.observations().0), before);
}

#[test]
fn joint_calibration_offsets_shift_what_the_policy_sees_and_commands() {
    let _rng = rng_lock();
    let n = 3;
    let plain = deterministic(n);
    let mut off = plain.clone();
    off.randomization.joint_offset = [0.1, 0.1];
    let mut a = VecEnv::new(&plain, &Selected::Cpu).unwrap();
    let mut b = VecEnv::new(&off, &Selected::Cpu).unwrap();
    // The same state, observed through encoders 0.1 rad off (joint-angle
    // slots 12..24 of legged_gym's observation).
    let (oa, ob) = (host2(&a.observations().0), host2(&b.observations().0));
    let k = a.num_obs;
    for e in 0..n {
        for j in 0..k {
            let want = if (12..24).contains(&j) {
                oa[e * k + j] + 0.1
            } else {
                oa[e * k + j]
            };
            assert!((ob[e * k + j] - want).abs() < 1e-6, "env {e} slot {j}");
        }
    }
    // A zero action aims 0.1 rad below the pose: what −0.1 / action_scale
    // does without the offset.
    let shift = -0.1 / plain.control.action_scale;
    a.step(Tensor::<2>::full([n, 12], shift, &a.device));
    b.step(Tensor::<2>::zeros([n, 12], &b.device));
    let (sa, sb) = (host2(&a.sim.tensors.state), host2(&b.sim.tensors.state));
    let worst = sa
        .iter()
        .zip(&sb)
        .map(|(x, y)| (x - y).abs())
        .fold(0.0f32, f32::max);
    assert!(worst < 1e-5, "states differ by {worst}");
    // Drawn per env and joint within the range.
    let mut spread = plain.clone();
    spread.randomization.joint_offset = [-0.05, 0.05];
    let c = VecEnv::new(&spread, &Selected::Cpu).unwrap();
    let d = VecEnv::new(&plain, &Selected::Cpu).unwrap();
    let (oc, od) = (host2(&c.observations().0), host2(&d.observations().0));
    let diffs: Vec<f32> = (0..n)
        .flat_map(|e| (12..24).map(move |j| e * k + j))
        .map(|i| oc[i] - od[i])
        .collect();
    assert!(diffs.iter().all(|x| x.abs() <= 0.05 + 1e-6), "{diffs:?}");
    assert!(
        diffs.iter().any(|x| x.abs() > 1e-3),
        "offsets were drawn: {diffs:?}"
    );
}

/// The shipped MASQ preset, small and without noise.
fn masq(n: usize) -> EnvConfig {
    let mut cfg = Config::load(
        &std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("configs/masq_go2_flat.toml"),
    )
    .unwrap()
    .env;
    cfg.num_envs = n;
    cfg.observations.noise.enabled = false;
    cfg.randomization.push_interval_s = 0.0;
    cfg
}

/// MASQ's observations from a live env: each agent's block holds its leg's
/// last two actions, its own director at the episode time, and the same
/// command and body speed as the critic's global observation; the 15-dim
/// command carries the held gait.
#[test]
fn masq_env_observes_actions_directors_and_gait_commands() {
    use pronk::task::Gait;
    let _rng = rng_lock();
    let n = 3;
    let cfg = masq(n);
    let mut env = VecEnv::new(&cfg, &Selected::Cpu).unwrap();
    assert_eq!(
        (env.num_obs, env.num_critic_obs, env.num_actions),
        (140, 73, 12)
    );
    env.hold_gait(Gait::Trot).unwrap();
    env.reset();
    let (a1, a2) = (actions(1, n, &env.device), actions(2, n, &env.device));
    env.step(a1.clone());
    let r = env.step(a2.clone());
    let (obs, glob) = (host2(&r.obs), host2(&r.critic_obs));
    let (a1, a2) = (host2(&a1), host2(&a2));
    let t = host1(&env.episode_steps.clone().float())
        .iter()
        .map(|s| s * cfg.policy_dt())
        .collect::<Vec<_>>();
    let trot = Gait::Trot.offsets();
    let k = cfg.gait.frequency[0];
    for e in 0..n {
        let g = &glob[e * 73..(e + 1) * 73];
        for l in 0..4 {
            let a = &obs[e * 140 + 35 * l..e * 140 + 35 * (l + 1)];
            for j in 0..3 {
                assert_eq!(a[6 + j], a1[e * 12 + 3 * l + j], "previous action");
                assert_eq!(a[9 + j], a2[e * 12 + 3 * l + j], "action");
                assert_eq!(g[24 + 3 * l + j], a1[e * 12 + 3 * l + j]);
            }
            let want = (2.0 * std::f32::consts::PI * (k * t[e] + trot[l])).sin();
            assert!(
                (a[12] - want).abs() < 1e-4,
                "director env {e} leg {l}: {} vs {want}",
                a[12]
            );
            assert_eq!(&a[13..34], &g[52..73], "gravity, command, body speed");
        }
        // Command: vx, vy, ωz scaled, then height 0, k, (Δ_RR, Δ_FR, Δ_RL).
        assert_eq!(&g[58..63], &[0.0, k, trot[3], trot[1], trot[2]]);
    }
    // A gait the config does not train is refused.
    let mut one = cfg.clone();
    one.gait.curriculum = vec![Gait::Pace];
    let mut e1 = VecEnv::new(&one, &Selected::Cpu).unwrap();
    let err = e1.hold_gait(Gait::Pronk).unwrap_err();
    assert!(
        err.contains("Pronk") && err.contains("gait.curriculum"),
        "{err}"
    );
}

/// The multi-gait curriculum inside the env: episodes that end report a
/// tracking score per gait, and the next gait unlocks when the newest one
/// passes the threshold (never with a threshold above the score's maximum).
#[test]
fn masq_env_unlocks_gaits_on_episode_scores() {
    let _rng = rng_lock();
    let mut cfg = masq(4);
    cfg.gait.curriculum_mode = pronk::task::gait_curriculum::CurriculumMode::Sequential;
    cfg.terminations.max_episode_steps = 3;
    for (threshold, unlocked) in [(-1.0, 2), (2.0, 1)] {
        cfg.gait.curriculum_threshold = threshold;
        let mut env = VecEnv::new(&cfg, &Selected::Cpu).unwrap();
        for _ in 0..4 {
            env.step(zeros(&env));
        }
        let log = env.take_episode_log();
        assert!(log.episodes >= 4, "every env timed out: {log:?}");
        assert_eq!(log.gaits_unlocked, unlocked, "threshold {threshold}");
        let (name, score) = &log.gait_scores[0];
        assert_eq!(name, "pace");
        assert!((0.0..=1.0).contains(score), "score {score}");
        assert!(log.gait_scores[1].1.is_nan(), "no trot episodes yet");
    }
}

/// Bellegarda's observation with every draw constant.
fn bellegarda(n: usize) -> EnvConfig {
    let mut cfg = deterministic(n);
    cfg.observations.preset = pronk::task::ObsPreset::Bellegarda;
    cfg
}

/// The foot state is valid from a new episode's first observation (the
/// steppers recompute the spheres after a reset): a standing A1's feet sit
/// one sphere radius above the ground below the base, front feet ahead,
/// left feet to the left, at rest; and the same in every env.
#[test]
fn bellegarda_foot_state_is_valid_from_the_first_observation() {
    let _rng = rng_lock();
    let n = 3;
    let env = VecEnv::new(&bellegarda(n), &Selected::Cpu).unwrap();
    assert_eq!(env.num_obs, 60);
    let (obs, _) = env.observations();
    let o = host2(&obs);
    let robot = shipped("a1");
    let h = robot.defaults.stand.base_height;
    let r = robot.defaults.contact.foot_radius;
    for e in 0..n {
        let feet = &o[e * 60 + 36..e * 60 + 48];
        let vel = &o[e * 60 + 48..e * 60 + 60];
        for f in 0..4 {
            let [x, y, z] = [feet[3 * f], feet[3 * f + 1], feet[3 * f + 2]];
            assert!(
                (z - (r - h)).abs() < 0.02,
                "foot {f} z {z}, expected about {}",
                r - h
            );
            assert_eq!(x > 0.0, f < 2, "foot {f} x {x}");
            assert_eq!(y > 0.0, f % 2 == 0, "foot {f} y {y}");
        }
        assert!(vel.iter().all(|v| v.abs() < 1e-3), "at rest: {vel:?}");
        assert_eq!(&o[e * 60 + 36..e * 60 + 48], &o[36..48], "env {e}");
    }
}

/// The WGSL stepper's kinematics pass gives the same first observation.
#[test]
fn bellegarda_first_observation_agrees_on_lavapipe() {
    let _rng = rng_lock();
    let Some(lava) = lavapipe_or_skip() else {
        return;
    };
    let _g = gpu_lock();
    let cfg = bellegarda(4);
    let cpu = VecEnv::new(&cfg, &Selected::Cpu).unwrap();
    let gpu = VecEnv::new(&cfg, &Selected::Wgpu(lava, "lavapipe".into())).unwrap();
    let (a, b) = (host2(&cpu.observations().0), host2(&gpu.observations().0));
    let err = max_rel_err(&b, &a);
    println!("first Bellegarda observation, lavapipe vs CPU: {err:.2e}");
    assert!(err < 1e-4, "{err}");
    assert!(
        b[36..48].iter().any(|x| x.abs() > 0.01),
        "feet present: {:?}",
        &b[36..48]
    );
}

/// Residual actions: with a reference trajectory set, a zero action aims at
/// the reference — the same step as plain actions that spell the reference
/// out; a reference of the wrong shape is refused.
#[test]
fn residual_actions_add_to_the_reference() {
    let _rng = rng_lock();
    let n = 3;
    let cfg = deterministic(n);
    let mut a = VecEnv::new(&cfg, &Selected::Cpu).unwrap();
    let mut b = VecEnv::new(&cfg, &Selected::Cpu).unwrap();
    let stand = shipped("a1").standing_joint_angles();
    let offset: Vec<f32> = (0..n * 12)
        .map(|i| 0.05 * ((i % 12) as f32 - 5.5) / 5.5)
        .collect();
    let reference: Vec<f32> = (0..n * 12).map(|i| stand[i % 12] + offset[i]).collect();
    let dev = a.device.clone();
    let t = |v: Vec<f32>| Tensor::<2>::from_data(TensorData::new(v, [n, 12]), &dev);
    a.set_reference(t(reference)).unwrap();
    let residual = actions(0, n, &a.device).mul_scalar(0.1);
    a.step(residual.clone());
    let spelled = residual + t(offset).div_scalar(cfg.control.action_scale);
    b.step(spelled);
    let worst = max_rel_err(&host2(&a.sim.tensors.state), &host2(&b.sim.tensors.state));
    assert!(worst < 1e-5, "states differ by {worst}");
    let e = a
        .set_reference(Tensor::zeros([n, 11], &a.device))
        .unwrap_err();
    assert!(e.contains("[3, 12]"), "{e}");
}

/// Wang's observations on a standing A1: 49 (full) and 37 (partial) dims;
/// after settling every foot is in contact, the feet carry the robot's
/// weight, and the full observation's foot positions are Bellegarda's.
#[test]
fn wang_observations_see_contacts_forces_and_feet() {
    let _rng = rng_lock();
    let n = 2;
    let mut cfg = deterministic(n);
    cfg.observations.preset = pronk::task::ObsPreset::Wang;
    let mut env = VecEnv::new(&cfg, &Selected::Cpu).unwrap();
    assert_eq!(env.num_obs, 49);
    let mut obs = env.observations().0;
    for _ in 0..25 {
        obs = env.step(zeros(&env)).obs;
    }
    let o = host2(&obs);
    let robot = shipped("a1");
    let weight = robot.model.total_mass() * 9.81;
    for e in 0..n {
        let row = &o[e * 49..(e + 1) * 49];
        assert_eq!(&row[21..25], &[1.0; 4], "contacts");
        let fz: f32 = (0..4).map(|f| row[25 + 3 * f + 2]).sum::<f32>() / 0.01;
        assert!(
            (fz - weight).abs() < 0.3 * weight,
            "support {fz} N vs weight {weight} N"
        );
    }
    let mut b = cfg.clone();
    b.observations.preset = pronk::task::ObsPreset::Bellegarda;
    let mut bel = VecEnv::new(&b, &Selected::Cpu).unwrap();
    let mut ob = bel.observations().0;
    for _ in 0..25 {
        ob = bel.step(zeros(&bel)).obs;
    }
    let ob = host2(&ob);
    for e in 0..n {
        let got = &o[e * 49 + 37..e * 49 + 49];
        let want = &ob[e * 60 + 36..e * 60 + 48];
        assert!(max_rel_err(got, want) < 1e-5, "{got:?} vs {want:?}");
    }
    cfg.observations.preset = pronk::task::ObsPreset::WangPartial;
    assert_eq!(VecEnv::new(&cfg, &Selected::Cpu).unwrap().num_obs, 37);
}

/// The base-height terms measure the height above the terrain under the
/// base, not world z: on MASQ's uneven ground (a raised pyramid), robots
/// spawned standing on it pay almost nothing for `base_height`, though
/// their world heights are far from the target.
#[test]
fn base_height_is_measured_above_the_terrain() {
    use pronk::task::RewardTerm;
    let mut cfg = small(8);
    cfg.terrain = pronk::terrain::TerrainPreset::Uneven;
    cfg.rewards.scales.clear();
    cfg.rewards.scales.insert(RewardTerm::BaseHeight, -1.0);
    cfg.rewards.only_positive_rewards = false;
    let target = cfg.rewards.base_height_target;
    let (env, r) = run(&cfg, 1, false);
    let z: Vec<f32> = host2(&env.sim.tensors.state.clone().slice([2..3, 0..8]));
    let far = z.iter().filter(|h| (*h - target).abs() > 0.15).count();
    assert!(
        far >= 4,
        "world heights {z:?} should be far from {target} on raised ground"
    );
    let dt = cfg.policy_dt();
    for (e, rew) in host1(&r.rewards).iter().enumerate() {
        // -(h - target)² · dt with h within 8 cm of the target.
        assert!(
            *rew <= 0.0 && *rew > -0.0064 * dt,
            "env {e}: reward {rew} (world z {})",
            z[e]
        );
    }
}

/// `control.effort_limit` replaces every joint's URDF limit: under targets
/// far from the pose, joint torques reach it and never pass it (a1.urdf
/// has no joint damping, so the clipped PD torque is the torque), while the
/// URDF's own limits (33.5 N·m) let them go higher; a negative limit is
/// refused by name.
#[test]
fn a_configured_effort_limit_caps_every_joint() {
    let peak = |limit: f32| {
        let mut cfg = small(4);
        cfg.control.effort_limit = limit;
        let mut env = VecEnv::new(&cfg, &Selected::Cpu).unwrap();
        let far = Tensor::<2>::full([4, 12], 40.0, &env.device);
        env.step(far);
        host2(&env.sim.torques())
            .iter()
            .fold(0.0f32, |m, t| m.max(t.abs()))
    };
    let capped = peak(3.0);
    assert!(
        (capped - 3.0).abs() < 1e-4,
        "peak torque {capped} N·m under a 3 N·m limit"
    );
    assert!(peak(0.0) > 10.0, "the URDF's limits");
    let mut cfg = small(4);
    cfg.control.effort_limit = -1.0;
    let e = VecEnv::new(&cfg, &Selected::Cpu).err().unwrap();
    assert!(e.contains("control.effort_limit"), "{e}");
}

/// The simultaneous gait curriculum inside the env: every gait is drawn
/// from the start, each env's velocity commands are its gait's scale times
/// the draw, a gait whose episodes pass the threshold is commanded more
/// after the next resets, and the scales survive a snapshot.
#[test]
fn masq_env_scales_commands_per_gait_in_the_simultaneous_curriculum() {
    use pronk::task::gait_curriculum::CurriculumMode;
    let _rng = rng_lock();
    let n = 16;
    let mut cfg = masq(n);
    cfg.commands = deterministic(n).commands;
    cfg.commands.lin_vel_x = [0.8, 0.8];
    cfg.commands.ang_vel_yaw = [0.6, 0.6];
    cfg.gait.curriculum_mode = CurriculumMode::Simultaneous;
    cfg.gait.curriculum_scales = [0.5, 1.0];
    cfg.gait.curriculum_step = 0.25;
    cfg.gait.curriculum_threshold = -1.0;
    cfg.terminations.max_episode_steps = 3;
    let mut env = VecEnv::new(&cfg, &Selected::Cpu).unwrap();
    let check = |env: &VecEnv, scale: f32| {
        for (x, w) in host1(&env.commands.lin_vel_x)
            .iter()
            .zip(host1(&env.commands.ang_vel_yaw))
        {
            assert!((x - 0.8 * scale).abs() < 1e-6, "v_x {x} at scale {scale}");
            assert!((w - 0.6 * scale).abs() < 1e-6, "ω_z {w} at scale {scale}");
        }
    };
    check(&env, 0.5);
    for _ in 0..4 {
        env.step(zeros(&env));
    }
    let log = env.take_episode_log();
    assert_eq!(log.gaits_unlocked, 4, "every gait open");
    let drawn = log
        .gait_scores
        .iter()
        .filter(|(_, s)| s.is_finite())
        .count();
    assert!(
        drawn >= 2,
        "16 envs end on several gaits: {:?}",
        log.gait_scores
    );
    // Every gait that had episodes passed the (negative) threshold.
    for ((g, s), scale) in log.gait_scores.iter().zip(&log.gait_scales) {
        let want = if s.is_finite() { 0.75 } else { 0.5 };
        assert!((scale - want).abs() < 1e-6, "{g}: scale {scale}");
    }
    // Each env's next episode carries its gait's new scale.
    let snap = env.snapshot();
    for _ in 0..3 {
        env.step(zeros(&env));
    }
    let scales = log.gait_scales.clone();
    let x = host1(&env.commands.lin_vel_x);
    assert!(
        x.iter()
            .all(|v| scales.iter().any(|s| (v - 0.8 * s).abs() < 1e-6)),
        "commands {x:?} from scales {scales:?}"
    );
    // A fresh env restored from the snapshot has the raised scales (a
    // threshold nothing passes keeps them where they were restored).
    cfg.gait.curriculum_threshold = 2.0;
    let mut back = VecEnv::new(&cfg, &Selected::Cpu).unwrap();
    back.restore(snap).unwrap();
    for _ in 0..3 {
        back.step(zeros(&back));
    }
    assert_eq!(back.take_episode_log().gait_scales, scales);
}

/// Mid-episode redraws of the dynamics parameters (walk-these-ways'
/// `rand_interval_s`): at each interval every env's friction, strength and
/// masses are drawn again, gravity's own rows stay as they were, and
/// between intervals nothing changes.
#[test]
fn dynamics_parameters_are_redrawn_at_the_interval_with_gravity_kept() {
    let _rng = rng_lock();
    let n = 6;
    let mut cfg = deterministic(n);
    cfg.randomization.friction = [0.2, 2.0];
    cfg.randomization.motor_strength = [0.8, 1.2];
    cfg.randomization.gravity_offset = [-1.0, 1.0];
    cfg.randomization.redraw_interval_s = 3.0 * cfg.policy_dt();
    let mut env = VecEnv::new(&cfg, &Selected::Cpu).unwrap();
    let params = |env: &VecEnv| host2(&env.sim.tensors.env_params);
    let rows = env.sim.tensors.env_params.dims()[0];
    let before = params(&env);
    let g = pronk::gpu::layout::env_param::GRAVITY as usize;
    let f = pronk::gpu::layout::env_param::FRICTION as usize;
    let row = |p: &[f32], r: usize| p[r * n..(r + 1) * n].to_vec();
    env.step(zeros(&env));
    env.step(zeros(&env));
    assert_eq!(params(&env), before, "no redraw before the interval");
    env.step(zeros(&env));
    let after = params(&env);
    assert_eq!(after.len(), rows * n);
    assert_ne!(row(&after, f), row(&before, f), "friction redrawn");
    for k in 0..3 {
        assert_eq!(row(&after, g + k), row(&before, g + k), "gravity kept");
    }
    assert!(row(&after, f).iter().all(|x| (0.2..=2.0).contains(x)));
}

/// The same on a tilted terrain: bases placed across the slope of the
/// `slopes` pyramid (world heights over 0.4 m apart), each at the target height
/// above the ground under it or 0.1 m higher, pay `(h − target)²` of that
/// height above the ground (within 2.5 cm of motion in one step), not of
/// their world z.
#[test]
fn base_height_is_measured_above_a_tilted_terrain() {
    use pronk::task::RewardTerm;
    use pronk::terrain::TerrainPreset;
    let _rng = rng_lock();
    let n = 6;
    let mut cfg = small(n);
    cfg.terrain = TerrainPreset::Slopes;
    cfg.rewards.scales.clear();
    cfg.rewards.scales.insert(RewardTerm::BaseHeight, -1.0);
    cfg.rewards.only_positive_rewards = false;
    cfg.randomization.push_interval_s = 0.0;
    let target = cfg.rewards.base_height_target;
    let (hf, _) = TerrainPreset::Slopes.build(cfg.seed);
    let mut env = VecEnv::new(&cfg, &Selected::Cpu).unwrap();
    let xs: Vec<f32> = (0..n).map(|e| 0.4 + 0.3 * e as f32).collect();
    let lift = |e: usize| if e % 2 == 0 { 0.0 } else { 0.1 };
    let ground: Vec<f32> = xs.iter().map(|x| hf.height_and_normal(*x, 4.0).0).collect();
    let spread =
        ground.iter().fold(0.0f32, |m, g| m.max(*g)) - ground.iter().fold(1e9f32, |m, g| m.min(*g));
    assert!(
        spread > 0.4,
        "the bases stand across the slope: ground {ground:?}"
    );
    let mut pos = Vec::new();
    for row in 0..3 {
        for e in 0..n {
            pos.push(match row {
                0 => xs[e],
                1 => 4.0,
                _ => ground[e] + target + lift(e),
            });
        }
    }
    let p = Tensor::<2>::from_data(TensorData::new(pos, [3, n]), &env.device);
    let nj = env.sim.layout.nj as usize;
    let zero = |rows: usize| Tensor::<2>::zeros([rows, n], &env.device);
    // At rest: base velocities (rows 7..13) and joint rates zero.
    env.sim.tensors.state = env
        .sim
        .tensors
        .state
        .clone()
        .slice_assign([0..3, 0..n], p)
        .slice_assign([7..13, 0..n], zero(6))
        .slice_assign([13 + nj..13 + 2 * nj, 0..n], zero(nj));
    let r = env.step(zeros(&env));
    let dt = cfg.policy_dt();
    for (e, rew) in host1(&r.rewards).iter().enumerate() {
        let err = (-rew / dt).sqrt();
        assert!(
            (err - lift(e)).abs() < 0.025,
            "env {e} at x = {}: height error {err} m, placed {} m above target",
            xs[e],
            lift(e)
        );
    }
}
