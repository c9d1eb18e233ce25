//! rapier3d as the second engine of sim-to-sim evaluation (`sim.engine =
//! "rapier"`, `pronk eval --engine rapier`; needs `--features rapier`).
//!
//! The observation, reward and termination code is pronk's in both engines,
//! so what can go wrong is the conversion between rapier's bodies and
//! pronk's state. Checked here:
//! - a state written into rapier and read back is the same state (every
//!   shipped robot, random states, with a payload, a shifted centre of mass
//!   and per-body mass scales, and after a reset that rebuilds the robot):
//!   to 1e-4, f32 rounding through rapier's poses;
//! - rapier's ground is the heightfield (rays against it, within 1 mm);
//! - a standing A1 under PD stands in rapier for 2 s (base within 5 cm of
//!   its standing height and 10 cm of its start, upright within 8°: under
//!   kp 20 it sways slowly, about 6 cm at first) and its contact forces
//!   carry its weight (mean over the last 0.5 s, within 2 %);
//! - the same env in both engines gives the same first observation
//!   exactly, and after 0.5 s (standing, or with the front-left leg bent)
//!   the observations agree within 0.04 for every preset without gaits
//!   (legged_gym, Margolis, Bellegarda, Wang full and partial; Wang's
//!   per-foot contact forces within 0.2, see `FORCE_TOLERANCE`) (measured
//!   0.009 and 0.027: the
//!   engines' contact models differ, pronk's soft step against rapier's
//!   solver, and they settle the legs slightly apart); the same targets
//!   sent to the front-right leg instead in one engine (a policy run with
//!   its joint order swapped) puts the joint angles 0.21 rad apart, over
//!   4× the tolerance, so the comparison catches it.

#![cfg(feature = "rapier")]

mod common;

use burn::tensor::{Tensor, TensorData};
use common::*;
use glam::Vec3;
use pronk::gpu::Selected;
use pronk::physics::{PhysicsEngine, RobotState};
use pronk::rapier::{RapierWorld, RobotParams};
use pronk::rng::Rng;
use pronk::task::{EnvConfig, ObsPreset, VecEnv};
use pronk::terrain::Heightfield;

fn assert_same_state(a: &RobotState, b: &RobotState, what: &str) {
    let close = |x: f32, y: f32| (x - y).abs() <= 1e-4 * (1.0 + y.abs());
    let pairs = [
        (
            a.base_pos.to_array().to_vec(),
            b.base_pos.to_array().to_vec(),
        ),
        (
            a.base_quat.to_array().to_vec(),
            b.base_quat.to_array().to_vec(),
        ),
        (
            a.base_vel.ang.to_array().to_vec(),
            b.base_vel.ang.to_array().to_vec(),
        ),
        (
            a.base_vel.lin.to_array().to_vec(),
            b.base_vel.lin.to_array().to_vec(),
        ),
        (a.q.clone(), b.q.clone()),
        (a.qd.clone(), b.qd.clone()),
    ];
    for (k, (x, y)) in pairs.iter().enumerate() {
        for (u, v) in x.iter().zip(y) {
            assert!(close(*u, *v), "{what}: field {k}: {x:?} vs {y:?}");
        }
    }
}

#[test]
fn states_round_trip_through_rapier() {
    let mut rng = Rng::new(7);
    for name in ["a1", "go1", "go2", "mini_cheetah"] {
        let robot = shipped(name);
        let m = &robot.model;
        let mut world = RapierWorld::new(0.001, Vec3::new(0.0, 0.0, -9.81), true);
        let p = RobotParams {
            friction: 0.7,
            restitution: 0.1,
            mass_scale: (0..m.num_bodies()).map(|i| 0.8 + 0.05 * i as f32).collect(),
            com_offset: Vec3::new(0.02, -0.01, 0.005),
            payload: [3.0, 0.1, -0.04, 0.03],
        };
        let s = random_state(m, &mut rng);
        world.add_with(m, &s, true, &p);
        let other = random_state(m, &mut rng);
        world.add_with(m, &other, true, &RobotParams::nominal(m));
        assert_same_state(&world.state(0), &s, name);
        assert_same_state(&world.state(1), &other, name);
        let fresh = random_state(m, &mut rng);
        world.replace(0, m, &fresh, &RobotParams::nominal(m));
        assert_same_state(&world.state(0), &fresh, &format!("{name} after a reset"));
        assert_same_state(&world.state(1), &other, &format!("{name}, the other robot"));
    }
}

/// rapier's ground is pronk's heightfield: the same height at points
/// inside cells (within 1 mm where the bilinear patch and rapier's two
/// triangles coincide: a plane tilted along x and y), at the samples, and
/// the lowest height beyond the field.
#[test]
fn rapier_ground_is_the_heightfield() {
    let (nx, ny, spacing) = (9, 5, 0.25);
    let plane = |x: f32, y: f32| 0.1 * x - 0.05 * y + 0.3;
    let t = Heightfield {
        origin: [-1.0, 0.5],
        spacing,
        nx,
        ny,
        heights: (0..ny)
            .flat_map(|iy| {
                (0..nx).map(move |ix| plane(-1.0 + ix as f32 * spacing, 0.5 + iy as f32 * spacing))
            })
            .collect(),
    };
    let world = RapierWorld::on_terrain(0.005, Vec3::new(0.0, 0.0, -9.81), &t);
    for (x, y) in [
        (-0.9, 0.6),
        (0.13, 1.21),
        (0.99, 1.49),
        (-1.0, 0.5),
        (1.0, 1.5),
    ] {
        let h = world.ground_height(x, y).unwrap();
        assert!(
            (h - t.height_and_normal(x, y).0).abs() < 1e-3,
            "({x}, {y}): rapier {h}, pronk {}",
            t.height_and_normal(x, y).0
        );
    }
    let low = t.heights.iter().copied().fold(f32::INFINITY, f32::min);
    assert!((world.ground_height(5.0, -3.0).unwrap() - low).abs() < 1e-4);
}

#[test]
fn standing_a1_carries_its_weight_in_rapier() {
    let robot = shipped("a1");
    let m = &robot.model;
    let acts = robot.actuators();
    let h = robot.defaults.stand.base_height;
    let s = robot.standing_state(h);
    let dt = 0.005;
    let mut world = RapierWorld::new(dt, Vec3::new(0.0, 0.0, -9.81), true);
    world.add(m, &s, true);
    let nj = m.num_joints();
    let (mut tau, mut implicit) = (vec![0.0; nj], vec![0.0; nj]);
    let (steps, last) = (400, 100);
    let mut fz = 0.0;
    for k in 0..steps {
        let (q, qd) = world.joints(0);
        acts.torques(m, &q, &qd, &s.q, 1.0, dt, &mut tau, &mut implicit);
        world.set_torques(0, m, &tau);
        world.step();
        if k >= steps - last {
            fz += world.contact_forces(0).chunks(3).map(|f| f[2]).sum::<f32>() / last as f32;
        }
    }
    let st = world.state(0);
    let weight = m.bodies.iter().map(|b| b.mass).sum::<f32>() * 9.81;
    assert!(
        (fz - weight).abs() < 0.02 * weight,
        "contact z {fz} N vs weight {weight} N"
    );
    assert!(
        (st.base_pos.z - h).abs() < 0.05 && st.base_pos.truncate().length() < 0.1,
        "base at {:?}, stood at {h} m",
        st.base_pos
    );
    let up = st.base_quat * Vec3::Z;
    assert!(up.z > 0.99, "base tilted: up = {up:?}");
}

/// A standing A1 task with every draw constant, in `engine`.
fn standing(engine: PhysicsEngine, preset: ObsPreset) -> EnvConfig {
    let mut cfg = EnvConfig {
        num_envs: 2,
        seed: 4,
        ..EnvConfig::default()
    };
    cfg.sim.engine = engine;
    cfg.observations.preset = preset;
    cfg.observations.noise.enabled = false;
    cfg.init.joint_pos_scale = [1.0, 1.0];
    cfg.init.base_vel = 0.0;
    cfg.randomization.friction = [0.8, 0.8];
    cfg.randomization.push_interval_s = 0.0;
    cfg.commands.lin_vel_x = [0.5, 0.5];
    cfg.commands.lin_vel_y = [0.0, 0.0];
    cfg.commands.heading_command = false;
    cfg.commands.ang_vel_yaw = [0.0, 0.0];
    cfg
}

fn host(t: Tensor<2>) -> Vec<f32> {
    t.into_data().convert::<f32>().try_to_vec().unwrap()
}

fn largest_difference(a: &[f32], b: &[f32]) -> f32 {
    a.iter()
        .zip(b)
        .map(|(x, y)| (x - y).abs())
        .fold(0.0, f32::max)
}

/// Observations after `steps` of the same actions `[N, 12]` (0: the
/// standing pose).
fn observations_after(env: &mut VecEnv, actions: &[f32], steps: usize) -> Vec<f32> {
    let n = env.num_envs;
    let a = Tensor::<2>::from_data(TensorData::new(actions.to_vec(), [n, 12]), &env.device);
    let mut obs = env.reset().0;
    for _ in 0..steps {
        obs = env.step(a.clone()).obs;
    }
    host(obs)
}

/// Actions bending the front-left leg's hip and thigh (0.8 · 0.25 rad), or
/// with `swapped` the same numbers in the front-right leg's slots (a
/// policy run with its joint order swapped).
fn bend_front_left(n: usize, swapped: bool) -> Vec<f32> {
    let leg = if swapped { 3 } else { 0 };
    let mut a = vec![0.0; n * 12];
    for e in 0..n {
        a[e * 12 + leg] = 0.8;
        a[e * 12 + leg + 1] = 0.8;
    }
    a
}

/// The engines' observations after 0.5 s, the pronk env under
/// `pronk_actions` and the rapier env under `rapier_actions`.
fn both_after(
    preset: ObsPreset,
    pronk_actions: &[f32],
    rapier_actions: &[f32],
) -> (Vec<f32>, Vec<f32>) {
    let mut a = VecEnv::new(&standing(PhysicsEngine::Pronk, preset), &Selected::Cpu).unwrap();
    let mut b = VecEnv::new(&standing(PhysicsEngine::Rapier, preset), &Selected::Cpu).unwrap();
    (
        observations_after(&mut a, pronk_actions, 25),
        observations_after(&mut b, rapier_actions, 25),
    )
}

/// Agreement of the engines' observations after 0.5 s (see the module doc).
const TOLERANCE: f32 = 0.04;

/// Agreement of Wang's per-foot contact forces (× 0.01 per N): how four
/// stance feet share the weight is statically indeterminate, so two
/// solvers may split it differently (measured 0.109: 11 N on one foot);
/// their sum is checked to 2 % in `standing_a1_carries_its_weight_in_rapier`.
const FORCE_TOLERANCE: f32 = 0.2;

/// The contact-force slots of one env's observation (Wang's presets: after
/// the body velocity, joint rates, angles, their rates and the contacts).
fn force_slots(preset: ObsPreset) -> Option<std::ops::Range<usize>> {
    matches!(preset, ObsPreset::Wang | ObsPreset::WangPartial).then_some(25..37)
}

#[test]
fn both_engines_observe_the_same_robot() {
    let _rng = rng_lock();
    for preset in [
        ObsPreset::LeggedGym,
        ObsPreset::Margolis,
        ObsPreset::Bellegarda,
        ObsPreset::Wang,
        ObsPreset::WangPartial,
    ] {
        let cfg = |e| standing(e, preset);
        let mut a = VecEnv::new(&cfg(PhysicsEngine::Pronk), &Selected::Cpu).unwrap();
        let mut b = VecEnv::new(&cfg(PhysicsEngine::Rapier), &Selected::Cpu).unwrap();
        let n = a.num_envs;
        let zero = vec![0.0; n * 12];
        let first = largest_difference(
            &observations_after(&mut a, &zero, 0),
            &observations_after(&mut b, &zero, 0),
        );
        assert_eq!(first, 0.0, "{preset:?}: first observation");
        for actions in [zero.clone(), bend_front_left(n, false)] {
            let (x, y) = both_after(preset, &actions, &actions);
            let w = x.len() / n;
            let forces = force_slots(preset);
            let (mut apart, mut forces_apart) = (0.0f32, 0.0f32);
            for (i, (a, b)) in x.iter().zip(&y).enumerate() {
                let d = (a - b).abs();
                if forces.as_ref().is_some_and(|r| r.contains(&(i % w))) {
                    forces_apart = forces_apart.max(d);
                } else {
                    apart = apart.max(d);
                }
            }
            assert!(
                apart < TOLERANCE,
                "{preset:?}: observations {apart} apart after 0.5 s"
            );
            assert!(
                forces_apart < FORCE_TOLERANCE,
                "{preset:?}: contact forces {forces_apart} apart after 0.5 s"
            );
        }
    }
}

#[test]
fn a_swapped_joint_order_is_caught_by_the_comparison() {
    let _rng = rng_lock();
    let n = 2;
    let (x, y) = both_after(
        ObsPreset::LeggedGym,
        &bend_front_left(n, false),
        &bend_front_left(n, true),
    );
    // Only the joint-angle slots (12..24 of legged_gym's 48), not the
    // previous actions, which differ by construction.
    let joints =
        |o: &[f32]| -> Vec<f32> { o.chunks(48).flat_map(|e| e[12..24].to_vec()).collect() };
    let apart = largest_difference(&joints(&x), &joints(&y));
    eprintln!("swapped joint order: joint angles {apart} apart");
    assert!(
        apart > 4.0 * TOLERANCE,
        "a swapped joint order moved the observation by only {apart}"
    );
}
