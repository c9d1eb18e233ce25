//! ABA on the real ANYmal C URDF agrees with Pinocchio 4.1.0's ABA
//! (`../shared/reference/anymal_c_aba_pinocchio.json`): free fall, torques
//! only, and random orientations, velocities and torques.
//!
//! The reference is convention-free: world-frame velocities of the root-link
//! origin in, classical world-frame accelerations of that origin out. We
//! convert to pronk's base-frame twist and back.
//!
//! Tolerance: |Δ| ≤ 1e-3 · (1 + |reference|) per component: f32 through 13
//! bodies with inertias spanning 1e-4…1 kg·m²; observed errors are listed on
//! failure.

mod common;

use common::*;
use glam::{Quat, Vec3};
use pronk::model::Robot;
use pronk::physics::{aba, AbaWorkspace, RobotState};
use pronk::spatial::Motion;
use serde_json::Value;

fn v3(v: &Value) -> Vec3 {
    let a: Vec<f32> = v
        .as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_f64().unwrap() as f32)
        .collect();
    Vec3::new(a[0], a[1], a[2])
}

#[test]
fn anymal_c_aba_matches_pinocchio() {
    let Some(shared) = shared_dir() else { return };
    let text =
        std::fs::read_to_string(shared.join("reference/anymal_c_aba_pinocchio.json")).unwrap();
    let refs: Value = serde_json::from_str(&text).unwrap();
    let robot = Robot::load(
        shared
            .join("robots/legged_gym_anymal_c/anymal_c.urdf")
            .to_str()
            .unwrap(),
    )
    .unwrap();
    let m = &robot.model;
    let total = refs["total_mass"].as_f64().unwrap() as f32;
    assert!(
        (m.total_mass() - total).abs() < 1e-3,
        "mass {} vs {}",
        m.total_mass(),
        total
    );
    let mut ws = AbaWorkspace::new(m);
    let mut worst = 0.0f32;
    for (ci, case) in refs["cases"].as_array().unwrap().iter().enumerate() {
        let q4: Vec<f32> = case["base_quat_xyzw"]
            .as_array()
            .unwrap()
            .iter()
            .map(|x| x.as_f64().unwrap() as f32)
            .collect();
        let quat = Quat::from_xyzw(q4[0], q4[1], q4[2], q4[3]).normalize();
        let joint = |key: &str| -> Vec<f32> {
            m.joints
                .iter()
                .map(|j| {
                    case[key][j.name.as_str()]
                        .as_f64()
                        .unwrap_or_else(|| panic!("{key}.{}", j.name)) as f32
                })
                .collect()
        };
        let state = RobotState {
            base_pos: v3(&case["base_pos"]),
            base_quat: quat,
            base_vel: Motion::new(
                quat.inverse() * v3(&case["base_ang_vel_world"]),
                quat.inverse() * v3(&case["base_lin_vel_world"]),
            ),
            q: joint("joint_pos"),
            qd: joint("joint_vel"),
        };
        let tau = joint("joint_torque");
        assert!(aba(
            m,
            &state,
            &tau,
            &[],
            &[],
            Vec3::new(0.0, 0.0, -9.81),
            &mut ws
        ));
        let res = &case["result"];
        let a = ws.base_acc;
        let v = state.base_vel;
        let lin_world = quat * (a.lin + v.ang.cross(v.lin));
        let ang_world = quat * a.ang;
        let mut check = |what: String, got: f32, want: f32| {
            let err = (got - want).abs() / (1.0 + want.abs());
            worst = worst.max(err);
            assert!(
                err < 1e-3,
                "case {ci} {what}: pronk {got} vs pinocchio {want}"
            );
        };
        let want_lin = v3(&res["base_lin_acc_world"]);
        let want_ang = v3(&res["base_ang_acc_world"]);
        for k in 0..3 {
            check(
                format!("base_lin_acc_world[{k}]"),
                lin_world[k],
                want_lin[k],
            );
            check(
                format!("base_ang_acc_world[{k}]"),
                ang_world[k],
                want_ang[k],
            );
        }
        for (j, jt) in m.joints.iter().enumerate() {
            let want = res["joint_acc"][jt.name.as_str()].as_f64().unwrap() as f32;
            check(format!("joint_acc {}", jt.name), ws.qdd[j], want);
        }
    }
    println!("worst relative error vs Pinocchio: {worst:.2e}");
}
