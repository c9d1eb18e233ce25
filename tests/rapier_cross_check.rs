//! Cross-check against an independent engine (needs `--features rapier`): the same robot as a rapier3d
//! reduced-coordinate multibody, same initial state (random base twist and
//! joint rates), same constant joint torques, gravity, no contact. Base
//! position, orientation and joint angles agree after 0.2 s.
//!
//! Rapier treats Coriolis and gyroscopic terms linearly-implicitly where
//! pronk is explicit, so the engines differ by O(dt). We run both at 0.5 ms
//! and 0.25 ms: the differences must shrink with the step (both converge to
//! one trajectory) and, at 0.25 ms, be under 0.5 mm on the base, 2 mrad on
//! its orientation and, on every joint, 1 % of the largest joint travel
//! (plus 2 mrad). Measured on
//! the A1 at 0.25 ms: 0.15 mm, 1.0 mrad, 6.5 mrad on a joint that moved 1.4 rad.

#![cfg(feature = "rapier")]

mod common;

use common::*;
use glam::{Quat, Vec3};
use pronk::model::RobotModel;
use pronk::physics::integrate::{integrate_position, integrate_velocity};
use pronk::physics::{aba, AbaWorkspace, RobotState};
use pronk::rapier::RapierWorld;
use pronk::rng::Rng;

const DURATION: f32 = 0.2;
const G: [f32; 3] = [0.0, 0.0, -9.81];

/// Base pose and joint angles after rapier's steps with constant torques.
fn run_rapier(model: &RobotModel, s: &RobotState, tau: &[f32], dt: f32) -> (Vec3, Quat, Vec<f32>) {
    let mut world = RapierWorld::new(dt, Vec3::from_array(G), false);
    let r = world.add(model, s, false);
    for _ in 0..(DURATION / dt).round() as usize {
        world.set_torques(r, model, tau);
        world.step();
    }
    let (pos, quat) = world.base(r);
    (pos, quat, world.joints(r).0)
}

fn run_pronk(model: &RobotModel, s: &RobotState, tau: &[f32], dt: f32) -> RobotState {
    let mut st = s.clone();
    let mut ws = AbaWorkspace::new(model);
    for _ in 0..(DURATION / dt).round() as usize {
        assert!(aba(model, &st, tau, &[], &[], Vec3::from_array(G), &mut ws));
        integrate_velocity(&mut st, &ws.base_acc.clone(), &ws.qdd.clone(), dt);
        integrate_position(&mut st, dt);
    }
    st
}

#[test]
fn free_flight_matches_rapier_multibody() {
    let mut rng = Rng::new(99);
    for name in ["a1", "go2"] {
        let robot = shipped(name);
        let model = &robot.model;
        let mut s = robot.standing_state(1.0);
        s.base_vel = pronk::spatial::Motion::new(
            Vec3::new(
                rng.range(-1.0, 1.0),
                rng.range(-1.0, 1.0),
                rng.range(-1.0, 1.0),
            ),
            Vec3::new(
                rng.range(-1.0, 1.0),
                rng.range(-1.0, 1.0),
                rng.range(0.0, 2.0),
            ),
        );
        for v in s.qd.iter_mut() {
            *v = rng.range(-2.0, 2.0);
        }
        let tau: Vec<f32> = (0..model.num_joints())
            .map(|_| rng.range(-1.0, 1.0))
            .collect();
        // Errors at a step and at half that step: both engines must converge
        // to the same trajectory (first order), and be close at the finer one.
        let errors = |dt: f32| {
            let ours = run_pronk(model, &s, &tau, dt);
            let (pos, quat, q) = run_rapier(model, &s, &tau, dt);
            let dq = ours.base_quat.inverse() * quat;
            let joint: Vec<f32> = (0..q.len()).map(|j| (ours.q[j] - q[j]).abs()).collect();
            let travel: Vec<f32> = (0..q.len()).map(|j| (ours.q[j] - s.q[j]).abs()).collect();
            (
                (ours.base_pos - pos).length(),
                2.0 * dq.xyz().length().min(1.0).asin(),
                joint,
                travel,
            )
        };
        let (p1, o1, j1, _) = errors(0.0005);
        let (p2, o2, j2, travel) = errors(0.00025);
        let worst = |v: &[f32]| v.iter().cloned().fold(0.0f32, f32::max);
        println!(
            "{name}: after 0.2 s, dt 0.5 ms → 0.25 ms: base Δ {:.3} → {:.3} mm, orientation Δ {:.2} → {:.2} mrad, worst joint Δ {:.2} → {:.2} mrad",
            p1 * 1e3, p2 * 1e3, o1 * 1e3, o2 * 1e3, worst(&j1) * 1e3, worst(&j2) * 1e3
        );
        assert!(p2 < 5e-4, "{name}: base position differs by {p2} m");
        assert!(o2 < 2e-3, "{name}: orientation differs by {o2} rad");
        let max_travel = worst(&travel);
        assert!(
            worst(&j2) < 0.01 * max_travel + 2e-3,
            "{name}: joints differ by up to {} rad",
            worst(&j2)
        );
        assert!(
            p2 < 0.6 * p1 && o2 < 0.6 * o1 && worst(&j2) < 0.6 * worst(&j1),
            "{name}: the engines do not converge together"
        );
    }
}
