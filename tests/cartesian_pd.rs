//! Bellegarda et al.'s Cartesian foot PD, `τ = Jᵀ(Kp (p* − p) − Kd v) −
//! k q̇`, on every shipped robot: the foot Jacobian against central finite
//! differences of the foot position, the torques against the virtual-work
//! identity `τ · δq = F · δp`, and the closed loop (a hanging robot's feet
//! settle on their targets).
//!
//! Tolerances: finite differences in f32 with h = 1e-3 rad carry O(h²)
//! truncation (~1e-7 m) and ~1e-4 rounding (1e-7 / 1e-3), so 2e-3 m/rad on
//! columns of 0.1–0.4 m/rad. The closed loop: 1 mm after 2 s (a critically
//! damped-or-better 500 N/m foot settles in well under 0.5 s; zero gravity
//! and a fixed base leave no steady-state error).

mod common;

use common::*;
use glam::Vec3;
use pronk::model::{Leg, RobotModel};
use pronk::physics::kinematics::leg_foot;
use pronk::physics::{Actuators, BatchState, CartesianPd, CpuStepper, EnvParams, SimParams};
use pronk::rng::Rng;
use pronk::task::CartesianConfig;
use pronk::terrain::Heightfield;

fn random_q(m: &RobotModel, rng: &mut Rng) -> Vec<f32> {
    m.joints.iter().map(|_| rng.range(-0.8, 0.8)).collect()
}

fn foot_at(m: &RobotModel, leg: &Leg, q: &[f32]) -> Vec3 {
    leg_foot(m, leg, q).0
}

#[test]
fn legs_are_three_joint_chains_covering_every_joint() {
    for name in SHIPPED {
        let m = shipped(name).model;
        let legs = m.legs().unwrap();
        assert_eq!(legs.len(), 4, "{name}");
        let mut joints: Vec<usize> = legs.iter().flat_map(|l| l.joints).collect();
        joints.sort();
        assert_eq!(joints, (0..12).collect::<Vec<_>>(), "{name}");
    }
}

#[test]
fn foot_jacobian_matches_finite_differences() {
    let mut rng = Rng::new(3);
    let h = 1e-3;
    for name in SHIPPED {
        let m = shipped(name).model;
        for leg in m.legs().unwrap() {
            for _ in 0..10 {
                let q = random_q(&m, &mut rng);
                let (_, jac) = leg_foot(&m, &leg, &q);
                for (k, &j) in leg.joints.iter().enumerate() {
                    let (mut up, mut down) = (q.clone(), q.clone());
                    up[j] += h;
                    down[j] -= h;
                    let fd = (foot_at(&m, &leg, &up) - foot_at(&m, &leg, &down)) / (2.0 * h);
                    let err = (fd - jac[k]).abs().max_element();
                    assert!(err < 2e-3, "{name}: column {k}: {fd} vs {}", jac[k]);
                }
            }
        }
    }
}

#[test]
fn cartesian_torques_do_the_virtual_work_of_the_foot_force() {
    let mut rng = Rng::new(4);
    let (kp, kd, joint_kd, dt) = (
        Vec3::new(500.0, 400.0, 300.0),
        Vec3::new(10.0, 8.0, 6.0),
        0.5,
        0.001,
    );
    for name in SHIPPED {
        let robot = shipped(name);
        let m = &robot.model;
        let acts = Actuators {
            cartesian: Some(CartesianPd::new(m, kp, kd, joint_kd).unwrap()),
            ..robot.actuators()
        };
        let nj = m.num_joints();
        let legs = m.legs().unwrap();
        for _ in 0..10 {
            let q = random_q(m, &mut rng);
            let qd: Vec<f32> = (0..nj).map(|_| rng.range(-2.0, 2.0)).collect();
            // Targets 1-3 cm from the feet so no torque saturates.
            let mut target = vec![0.0; nj];
            for leg in &legs {
                let p = foot_at(m, leg, &q);
                for k in 0..3 {
                    target[leg.joints[k]] = p[k] + rng.range(-0.03, 0.03);
                }
            }
            let (mut tau, mut implicit) = (vec![0.0; nj], vec![0.0; nj]);
            acts.torques(m, &q, &qd, &target, 1.0, dt, &mut tau, &mut implicit);
            for leg in &legs {
                let p = foot_at(m, leg, &q);
                // The foot's velocity by a finite difference along q̇.
                let h = 1e-3;
                let (mut a, mut b) = (q.clone(), q.clone());
                for &j in &leg.joints {
                    a[j] += h * qd[j];
                    b[j] -= h * qd[j];
                }
                let v = (foot_at(m, leg, &a) - foot_at(m, leg, &b)) / (2.0 * h);
                let goal = Vec3::from_array(leg.joints.map(|j| target[j]));
                let force = kp * (goal - p) - kd * v;
                // Virtual work along a random small joint displacement.
                let dq: Vec<f32> = (0..nj).map(|_| rng.range(-1.0, 1.0) * 1e-3).collect();
                let mut moved = q.clone();
                for &j in &leg.joints {
                    moved[j] += dq[j];
                }
                let dp = foot_at(m, leg, &moved) - p;
                let work: f32 = leg
                    .joints
                    .iter()
                    .map(|&j| (tau[j] + (joint_kd + m.joints[j].damping) * qd[j]) * dq[j])
                    .sum();
                let expected = force.dot(dp);
                let scale = force.length() * dp.length() + 1e-6;
                assert!(
                    (work - expected).abs() < 0.02 * scale + 1e-5,
                    "{name}: τ·δq = {work}, F·δp = {expected}"
                );
                // The implicit diagonal: dt (Σ_r Kd_r J_rk² + k + damping).
                let (_, jac) = leg_foot(m, leg, &q);
                for (k, &j) in leg.joints.iter().enumerate() {
                    let want = dt
                        * ((kd * jac[k] * jac[k]).element_sum() + joint_kd + m.joints[j].damping);
                    assert!((implicit[j] - want).abs() < 1e-6 * (1.0 + want), "{name}");
                }
            }
        }
    }
}

/// A fixed-base robot in zero gravity, 10 m up, with Cartesian PD towards
/// `centre + half · a` (Bellegarda's ranges) and random `a ∈ [−½, ½]`.
fn hanging(name: &str) -> (CpuStepper, BatchState, Vec<f32>, Vec<Leg>) {
    let robot = shipped(name);
    let mut m = robot.model.clone();
    m.fixed_base = true;
    let cfg = CartesianConfig::default();
    let acts = Actuators {
        cartesian: Some(cfg.pd(&m).unwrap()),
        ..robot.actuators()
    };
    let (centre, half) = cfg.action_map(&m).unwrap();
    let mut rng = Rng::new(7);
    let target: Vec<f32> = centre
        .iter()
        .zip(&half)
        .map(|(c, h)| c + h * rng.range(-0.5, 0.5))
        .collect();
    let mut init = robot.standing_state(10.0);
    init.base_pos.z = 10.0;
    let sim = SimParams {
        dt: 0.001,
        decimation: 10,
        gravity: [0.0; 3],
        ..SimParams::default()
    };
    let legs = m.legs().unwrap();
    let batch = BatchState::new(&m, 1, &init);
    (
        CpuStepper::new(m, acts, Heightfield::flat(), sim),
        batch,
        target,
        legs,
    )
}

#[test]
fn hanging_feet_settle_on_their_cartesian_targets() {
    for name in SHIPPED {
        let (stepper, mut batch, target, legs) = hanging(name);
        let params = EnvParams::uniform(1, 1.0);
        for _ in 0..200 {
            stepper.step(&mut batch, &params, &target);
        }
        assert_eq!(batch.num_faulted(), 0, "{name}");
        let q = batch.env(0).q;
        let mut worst = 0.0f32;
        for leg in &legs {
            let p = foot_at(&stepper.model, leg, &q);
            let goal = Vec3::from_array(leg.joints.map(|j| target[j]));
            worst = worst.max((p - goal).length());
        }
        println!("{name}: largest foot error after 2 s {worst:.2e} m");
        assert!(worst < 1e-3, "{name}: feet {worst} m off their targets");
    }
}
