//! Bellegarda et al.'s task pieces in the `VecEnv`: Cartesian foot-position
//! actions (each leg's foot reaches `centre + half_range · a` in its hip
//! frame), the checks that refuse what does not go with them, the payload
//! attached with a probability, and Gaussian observation noise.

mod common;

use burn::tensor::{Device, Tensor, TensorData};
use common::*;
use glam::Vec3;
use pronk::config::Config;
use pronk::gpu::layout::env_param;
use pronk::gpu::Selected;
use pronk::physics::kinematics::leg_foot;
use pronk::task::EnvConfig;
use pronk::task::ObsPreset;
use pronk::task::{ActionSpace, Randomization, StateView, VecEnv};

fn host(t: Tensor<2>) -> Vec<f32> {
    t.into_data().convert::<f32>().try_to_vec().unwrap()
}

/// An A1 task with Cartesian actions at the paper's 100 Hz over 1 kHz, no
/// randomisation and no noise.
fn cartesian(n: usize) -> EnvConfig {
    let mut cfg = EnvConfig {
        num_envs: n,
        seed: 5,
        ..EnvConfig::default()
    };
    cfg.control.action_space = ActionSpace::Cartesian;
    cfg.control.clip_actions = 1.0;
    cfg.sim.dt = 0.001;
    cfg.sim.decimation = 10;
    cfg.observations.noise.enabled = false;
    cfg.observations.preset = ObsPreset::Bellegarda;
    cfg.init.joint_pos_scale = [1.0, 1.0];
    cfg.init.base_vel = 0.0;
    cfg.randomization.friction = [0.8, 0.8];
    cfg.randomization.push_interval_s = 0.0;
    cfg
}

/// In zero gravity the robot floats and each foot settles where its
/// action puts it: `a = ±1` spans the configured ranges, the y range sits
/// about the thigh's lateral offset, and action slot `3l + k` is leg `l`'s
/// axis `k` (x, y, z). Tolerance 2 mm after 1 s (the 500 N/m PD settles in
/// well under that; the floating base leaves no load on the feet).
#[test]
fn cartesian_actions_place_each_foot_in_its_hip_frame() {
    let _rng = rng_lock();
    let n = 3;
    let mut cfg = cartesian(n);
    cfg.sim.gravity = [0.0; 3];
    let mut env = VecEnv::new(&cfg, &Selected::Cpu).unwrap();
    let robot = shipped("a1");
    let m = &robot.model;
    let c = &cfg.control.cartesian;
    let a: Vec<f32> = (0..n * 12)
        .map(|i| 0.5 * ((i as f32) * 1.7).sin())
        .collect();
    let actions = Tensor::<2>::from_data(TensorData::new(a.clone(), [n, 12]), &env.device);
    for _ in 0..100 {
        env.step(actions.clone());
    }
    let q = host(StateView::new(&env.sim.tensors.state, &env.sim.layout).joint_pos);
    let ranges = [c.x, c.y, c.z];
    let mut worst = 0.0f32;
    for e in 0..n {
        let qe = &q[e * 12..(e + 1) * 12];
        for (l, leg) in m.legs().unwrap().iter().enumerate() {
            let (p, _) = leg_foot(m, leg, qe);
            let lateral = leg_foot(m, leg, &[0.0; 12]).0.y;
            let want = Vec3::from_array(std::array::from_fn(|k| {
                let [lo, hi] = ranges[k];
                let centre = 0.5 * (lo + hi) + if k == 1 { lateral } else { 0.0 };
                centre + 0.5 * (hi - lo) * a[e * 12 + 3 * l + k]
            }));
            worst = worst.max((p - want).length());
        }
    }
    println!("largest foot error after 1 s: {worst:.2e} m");
    assert!(worst < 2e-3, "feet {worst} m from their targets");
}

/// Actions beyond ±1 are clipped to the range ends.
#[test]
fn cartesian_actions_clip_to_the_ranges() {
    let _rng = rng_lock();
    let mut cfg = cartesian(1);
    cfg.sim.gravity = [0.0; 3];
    cfg.control.clip_actions = 100.0;
    let run = |scale: f32| {
        let mut env = VecEnv::new(&cfg, &Selected::Cpu).unwrap();
        let a = Tensor::<2>::ones([1, 12], &env.device).mul_scalar(scale);
        for _ in 0..60 {
            env.step(a.clone());
        }
        host(env.sim.tensors.state.clone())
    };
    assert_eq!(run(1.0), run(5.0));
}

#[test]
fn cartesian_actions_refuse_joint_only_features() {
    let _rng = rng_lock();
    let mut cfg = cartesian(2);
    cfg.randomization.joint_offset = [-0.02, 0.02];
    let e = cfg.validate().unwrap_err();
    assert!(e.contains("randomization.joint_offset"), "{e}");
    let mut env = VecEnv::new(&cartesian(2), &Selected::Cpu).unwrap();
    let e = env
        .set_reference(Tensor::zeros([2, 12], &env.device))
        .unwrap_err();
    assert!(e.contains("cartesian"), "{e}");
    let mut bad = cartesian(2);
    bad.control.cartesian.z = [-0.1, -0.2];
    let e = bad.validate().unwrap_err();
    assert!(e.contains("control.cartesian.z"), "{e}");
    let text = "[control]\naction_space = \"cartesion\"\n";
    let e = toml::from_str::<Config>(text).unwrap_err().to_string();
    assert!(e.contains("cartesion"), "{e}");
}

/// With `payload_probability = 0.8` about 80 % of the envs carry a payload
/// (4000 draws: 3 standard deviations of the fraction are 0.019), each
/// inside the mass range; the others carry none.
#[test]
fn the_payload_is_attached_with_its_probability() {
    let _rng = rng_lock();
    let d = Device::flex();
    d.seed(11);
    let r = Randomization {
        payload_mass: [0.5, 5.0],
        payload_probability: 0.8,
        ..Randomization::default()
    };
    r.validate().unwrap();
    let n = 4000;
    let p = host(r.sample_env_params(n, 13, &d));
    let masses = &p[env_param::PAYLOAD as usize * n..][..n];
    let carried = masses.iter().filter(|m| **m > 0.0).count() as f32 / n as f32;
    println!("fraction carrying a payload: {carried}");
    assert!((carried - 0.8).abs() < 0.019, "{carried}");
    assert!(masses.iter().all(|m| *m == 0.0 || (0.5..=5.0).contains(m)));
    let bad = Randomization {
        payload_probability: 1.5,
        ..Randomization::default()
    };
    assert!(bad
        .validate()
        .unwrap_err()
        .contains("randomization.payload_probability"));
}

/// Gaussian noise of standard deviation 0.05 on every slot of the policy
/// observation (uniform noise off): the policy's observation minus the
/// critic's clean one has mean 0 and standard deviation 0.05 (64 × 60
/// samples: within 5 % of σ, and the mean within 4 standard errors).
#[test]
fn gaussian_observation_noise_has_its_standard_deviation() {
    let _rng = rng_lock();
    let mut cfg = cartesian(64);
    cfg.observations.noise.enabled = true;
    cfg.observations.noise.level = 0.0;
    cfg.observations.noise.gaussian_std = 0.05;
    let env = VecEnv::new(&cfg, &Selected::Cpu).unwrap();
    let (obs, critic) = env.observations();
    let d: Vec<f32> = host(obs)
        .iter()
        .zip(host(critic))
        .map(|(a, b)| a - b)
        .collect();
    let k = d.len() as f32;
    let mean = d.iter().sum::<f32>() / k;
    let std = (d.iter().map(|x| (x - mean).powi(2)).sum::<f32>() / k).sqrt();
    println!("noise mean {mean:.2e}, std {std:.4}");
    assert!((std - 0.05).abs() < 0.0025, "std {std}");
    assert!(mean.abs() < 4.0 * 0.05 / k.sqrt(), "mean {mean}");
}
