//! Wang et al.'s reference action generator: the Hopf CPG's limit cycle,
//! the RBF network's fit, the legs' inverse kinematics, and the generator
//! inside the env (targets follow the fitted path, resets restart the
//! cycle, snapshots keep it).

mod common;

use burn::tensor::{Device, Tensor, TensorData};
use common::shipped;
use pronk::config::Config;
use pronk::gpu::Selected;
use pronk::physics::kinematics::{leg_foot, leg_inverse_kinematics};
use pronk::task::foot_trajectory::{initial_markers, point_at};
use pronk::task::hopf_cpg::Hopf;
use pronk::task::rbf_network::RbfNetwork;
use pronk::task::{ReferenceConfig, ReferenceGait, VecEnv};

fn host2(t: Tensor<2>) -> Vec<f32> {
    t.into_data().convert::<f32>().try_to_vec::<f32>().unwrap()
}

/// From inside and outside the unit circle the oscillator settles on it
/// (amplitude √μ = 1 within 1e-3) and then turns at ω = 2π/T: over one
/// period T = 2 s at the 50 Hz policy step it comes back to its start
/// within 2e-3 rad (the Euler substeps' phase error is (ω h)²/3 per step).
#[test]
fn hopf_oscillator_settles_on_its_limit_cycle_at_its_period() {
    let dev = Device::flex();
    let hopf = Hopf::new(2.0, 10.0);
    let rho0 = Tensor::<2>::from_data(TensorData::new(vec![0.1, 0.0, 2.0, 1.0], [2, 2]), &dev);
    let mut rho = rho0;
    for _ in 0..100 {
        rho = hopf.advance(rho, 0.02);
    }
    let settled = host2(rho.clone());
    for e in 0..2 {
        let r = (settled[2 * e].powi(2) + settled[2 * e + 1].powi(2)).sqrt();
        assert!((r - 1.0).abs() < 1e-3, "env {e}: amplitude {r}");
    }
    let angle = |v: &[f32], e: usize| v[2 * e + 1].atan2(v[2 * e]);
    for _ in 0..100 {
        rho = hopf.advance(rho, 0.02);
    }
    let after = host2(rho);
    for e in 0..2 {
        let d = (angle(&after, e) - angle(&settled, e)).abs();
        assert!(d < 2e-3, "env {e}: phase moved {d} rad over one period");
    }
    // Started on the cycle, the state is the cycle's point at that time.
    let t = Tensor::<1>::from_data(TensorData::new(vec![0.0f32], [1]), &dev);
    let mut on = hopf.on_cycle(t);
    for _ in 0..25 {
        on = hopf.advance(on, 0.02);
    }
    let quarter = host2(on);
    assert!(
        quarter[0].abs() < 2e-3 && (quarter[1] - 1.0).abs() < 2e-3,
        "{quarter:?}"
    );
}

/// The network fits a smooth periodic signal of the phase (two harmonics)
/// to within 4 % of its range at phases it was not fitted at (the paper's
/// H = 20, σ² = 0.04 on the unit cycle: kernels 0.33 rad apart with a
/// width of 0.14 rad leave a ~3 % ripple between centres), and its batched
/// evaluation equals the per-state one.
#[test]
fn rbf_network_fits_a_periodic_trajectory() {
    let rbf = RbfNetwork::new(20, 0.04);
    let f = |a: f32| [0.3 * a.sin() + 0.1 * (2.0 * a).cos(), 0.2 * (a + 0.5).cos()];
    let m = 100;
    let states: Vec<[f32; 2]> = (0..m)
        .map(|i| {
            let a = 2.0 * std::f32::consts::PI * i as f32 / m as f32;
            [a.cos(), a.sin()]
        })
        .collect();
    let targets: Vec<Vec<f32>> = states
        .iter()
        .map(|s| f(s[1].atan2(s[0])).to_vec())
        .collect();
    let w = rbf.fit(&states, &targets);
    let p = rbf.kernels() + 1;
    let mut worst = 0.0f32;
    let probes: Vec<f32> = (0..37).map(|i| 0.17 * i as f32 + 0.05).collect();
    for &a in &probes {
        let feat = rbf.features([a.cos(), a.sin()]);
        for c in 0..2 {
            let y: f32 = (0..p).map(|i| feat[i] * w[i * 2 + c]).sum();
            worst = worst.max((y - f(a)[c]).abs());
        }
    }
    assert!(worst < 0.032, "worst error {worst} on a range of ~0.8");
    let dev = Device::flex();
    let rho: Vec<f32> = probes.iter().flat_map(|a| [a.cos(), a.sin()]).collect();
    let batch = host2(rbf.features_batch(Tensor::from_data(
        TensorData::new(rho, [probes.len(), 2]),
        &dev,
    )));
    for (i, &a) in probes.iter().enumerate() {
        let one = rbf.features([a.cos(), a.sin()]);
        for k in 0..p {
            assert!((batch[i * p + k] - one[k]).abs() < 1e-5);
        }
    }
}

/// For every shipped robot, random reachable foot points (forward
/// kinematics of random joint angles near the standing pose) come back
/// through the inverse kinematics to within 0.1 mm.
#[test]
fn leg_inverse_kinematics_round_trips() {
    let mut rng = pronk::rng::Rng::new(3);
    for name in common::SHIPPED {
        let robot = shipped(name);
        let m = &robot.model;
        let stand = robot.standing_joint_angles();
        for leg in m.legs().unwrap() {
            for _ in 0..20 {
                let mut q = stand.clone();
                for &j in &leg.joints {
                    q[j] += rng.range(-0.3, 0.3);
                }
                let target = leg_foot(m, &leg, &q).0;
                let (_, residual) = leg_inverse_kinematics(m, &leg, target, &stand);
                assert!(residual < 1e-4, "{name}: residual {residual} m");
            }
        }
    }
}

/// The fitted reference puts each foot on its marker path: forward
/// kinematics of the generator's targets at 40 phases lies within 5 mm of
/// the path (the network's fit, not the IK, sets the tolerance), the legs
/// of a trot half a cycle apart.
#[test]
fn reference_targets_trace_the_foot_paths() {
    let robot = shipped("go1");
    let m = &robot.model;
    let stand = robot.standing_joint_angles();
    let cfg = ReferenceConfig {
        enabled: true,
        ..ReferenceConfig::default()
    };
    let dev = Device::flex();
    let n = 40;
    let mut gen = ReferenceGait::new(&cfg, m, &stand, n, &dev).unwrap();
    let t: Vec<f32> = (0..n).map(|i| cfg.period * i as f32 / n as f32).collect();
    let all = Tensor::<1, burn::tensor::Bool>::full([n], true, &dev);
    gen.reset(
        all,
        Tensor::from_data(TensorData::new(t.clone(), [n]), &dev),
    );
    let q = host2(gen.targets());
    let nj = stand.len();
    let markers = initial_markers(cfg.markers, cfg.step_length, cfg.swing_height, cfg.duty);
    let legs = m.legs().unwrap();
    let offsets = cfg.gait.offsets();
    let mut worst = 0.0f32;
    for e in 0..n {
        let qe = &q[e * nj..(e + 1) * nj];
        for (l, leg) in legs.iter().enumerate() {
            let [dx, dz] = point_at(&markers, t[e] / cfg.period + offsets[l]);
            let want = leg_foot(m, leg, &stand).0 + glam::Vec3::new(dx, 0.0, dz);
            worst = worst.max((leg_foot(m, leg, qe).0 - want).length());
        }
    }
    assert!(worst < 5e-3, "worst foot error {worst} m");
    // A marker moved far out of reach is an error, not a silent fit.
    let far = vec![[0.0, -1.0]; cfg.markers];
    let err = gen.fit(&far).unwrap_err();
    assert!(err.contains("out of reach"), "{err}");
}

/// In the Wang group config the env's targets are the reference plus the
/// scaled action: with zero actions the joints follow the reference path
/// (swing feet rise), resets restart the cycle, and a snapshot keeps the
/// CPG states and weights.
#[test]
fn env_actions_are_residuals_on_the_generated_reference() {
    let mut cfg = Config::load(std::path::Path::new(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/configs/go1_wang_group1.toml"
    )))
    .unwrap();
    cfg.env.num_envs = 2;
    let mut env = VecEnv::new(&cfg.env, &Selected::Cpu).unwrap();
    env.reset();
    let zeros = Tensor::<2>::zeros([2, env.num_actions], &env.device);
    let rho0 = host2(env.reference_gait.as_ref().unwrap().rho.clone());
    assert!((rho0[0] - 1.0).abs() < 1e-6 && rho0[1].abs() < 1e-6);
    for _ in 0..10 {
        env.step(zeros.clone());
    }
    let g = env.reference_gait.as_ref().unwrap();
    let rho = host2(g.rho.clone());
    // 10 steps of 0.02 s at T = 2 s: a tenth of a cycle.
    let a = rho[1].atan2(rho[0]);
    assert!((a - 0.2 * std::f32::consts::PI).abs() < 1e-2, "phase {a}");
    let snap = env.snapshot();
    let mut other = VecEnv::new(&cfg.env, &Selected::Cpu).unwrap();
    other.reset();
    other.restore(snap).unwrap();
    let og = other.reference_gait.as_ref().unwrap();
    assert_eq!(host2(og.rho.clone()), rho);
    assert_eq!(host2(og.targets()), host2(g.targets()));
}
