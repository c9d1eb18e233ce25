//! legged_gym's standard reward terms on crafted states with hand-computed
//! values; zero scales are dropped and the total is the sum of the scaled
//! terms (scales multiplied by the policy step).

mod common;

use burn::tensor::{Device, Tensor, TensorData};
use common::*;
use glam::{Quat, Vec3};
use pronk::gpu::GpuLayout;
use pronk::physics::BatchState;
use pronk::spatial::Motion;
use pronk::task::rewards::GaitInputs;
use pronk::task::{Commands, RewardInputs, RewardSet, RewardTerm, StateView};

fn t1(v: Vec<f32>, dev: &Device) -> Tensor<1> {
    let n = v.len();
    Tensor::<1>::from_data(TensorData::new(v, [n]), dev)
}

fn t2(v: Vec<f32>, cols: usize, dev: &Device) -> Tensor<2> {
    let n = v.len() / cols;
    Tensor::<2>::from_data(TensorData::new(v, [n, cols]), dev)
}

fn vals(t: Tensor<1>) -> Vec<f32> {
    t.into_data().convert::<f32>().try_to_vec().unwrap()
}

#[test]
fn terms_match_hand_computed_values() {
    let dev = Device::flex();
    let robot = shipped("a1");
    let layout = GpuLayout::new(&robot.model);
    let nj = 12;
    let mut batch = BatchState::new(&robot.model, 2, &robot.standing_state(0.3));
    // Env 0: level, moving 0.8 m/s forward, 0.1 m/s up, spinning 0.3 rad/s, at 0.28 m.
    let mut s0 = robot.standing_state(0.28);
    s0.base_vel = Motion::new(Vec3::new(0.2, -0.1, 0.3), Vec3::new(0.8, 0.0, 0.1));
    s0.qd = vec![0.5; nj];
    // Env 1: rolled by 0.3 rad, still.
    let mut s1 = robot.standing_state(0.3);
    s1.base_quat = Quat::from_rotation_x(0.3);
    batch.set_env(0, &s0);
    batch.set_env(1, &s1);
    let state = Tensor::<2>::from_data(
        TensorData::new(
            layout.pack_state(&batch),
            [layout.state_width() as usize, 2],
        ),
        &dev,
    );
    let view = StateView::new(&state, &layout);
    let commands = Commands {
        lin_vel_x: t1(vec![1.0, 0.0], &dev),
        lin_vel_y: t1(vec![0.0, 0.0], &dev),
        ang_vel_yaw: t1(vec![0.5, 0.0], &dev),
        heading: t1(vec![0.0, 0.0], &dev),
        time_left: t1(vec![10.0, 10.0], &dev),
    };
    let mut torques = vec![0.0f32; 2 * nj];
    torques[0] = 3.0;
    torques[1] = -4.0;
    let mut actions = vec![0.0f32; 2 * nj];
    actions[nj] = 0.5;
    // Collision spheres: two per env; env 1's first presses with 5 N.
    let forces = vec![0.0, 0.0, 0.05, 0.0, 0.0, 0.0, 3.0, 0.0, 4.0, 0.0, 0.0, 0.0];
    let x = RewardInputs {
        state: &view,
        commands: &commands,
        torques: t2(torques, nj, &dev),
        actions: t2(actions, nj, &dev),
        last_actions: t2(vec![0.0; 2 * nj], nj, &dev),
        collision_forces: t2(forces, 6, &dev),
        tracking_sigma: 0.25,
        base_height_target: 0.3,
        // Above flat ground at 0: the bases' world heights.
        base_height: t1(vec![0.28, 0.3], &dev),
        last_joint_vel: t2(vec![0.0; 2 * nj], nj, &dev),
        dt: 0.02,
        // Env 0: feet 0 and 1 touch down after 0.7 s and 0.2 s in the air;
        // env 1: foot 0 after 0.9 s, but env 1 is commanded to stand.
        feet_air_time: t2(vec![0.7, 0.2, 0.0, 0.0, 0.9, 0.0, 0.0, 0.0], 4, &dev),
        first_contact: t2(vec![1.0, 1.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0], 4, &dev),
        // Since the previous touch-downs: 0.7 s and 0.2 s for env 0's landing
        // feet, 0.5 s for env 1's (the others do not land).
        stride_time: t2(vec![0.7, 0.2, 0.1, 0.1, 0.5, 3.0, 3.0, 3.0], 4, &dev),
        // Joint 2's soft upper limit 0.1 rad below the standing angle.
        soft_limits: [t2(vec![-10.0; nj], nj, &dev), {
            let mut up = vec![10.0; nj];
            up[2] = robot.standing_joint_angles()[2] - 0.1;
            t2(up, nj, &dev)
        }],
        terminated: t1(vec![0.0, 1.0], &dev),
        // Env 0: foot 0 slides at (0.3, 0.4) m/s while touching, foot 1
        // moves in the air; env 1: foot 2 slides at 0.2 m/s sideways.
        foot_velocities: t2(
            [
                [0.3, 0.4, 1.0, 1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0],
                [0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.2, 0.0, 0.0, 0.0, 0.0],
            ]
            .concat(),
            12,
            &dev,
        ),
        foot_contact: t2(vec![1.0, 0.0, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0], 4, &dev),
        // Env 0 drifted 0.4 m to the left of its origin, env 1 0.1 m right.
        from_origin: t2(vec![2.0, 0.4, 0.28, 0.0, -0.1, 0.3], 3, &dev),
        // a_{t−2}: joint 0 at 0.2 (env 0) and 0.1 (env 1).
        prev_actions: t2(
            (0..2 * nj)
                .map(|i| match i {
                    0 => 0.2,
                    i if i == nj => 0.1,
                    _ => 0.0,
                })
                .collect(),
            nj,
            &dev,
        ),
        // Env 0: phases 0, ¼, ½, ¾ at 2 Hz, feet on the nominal stance
        // (0.4 m long, 0.3 m wide); env 1: every foot at phase 0.1, 4 Hz,
        // foot 0 0.1 m ahead of its nominal place.
        gait: Some(GaitInputs {
            phases: t2(vec![0.0, 0.25, 0.5, 0.75, 0.1, 0.1, 0.1, 0.1], 4, &dev),
            desired_contact: t2(vec![1.0, 0.0, 0.5, 0.0, 1.0, 1.0, 1.0, 1.0], 4, &dev),
            frequency: t1(vec![2.0, 4.0], &dev),
            feet_xy: Tensor::<1>::from_data(
                TensorData::new(
                    vec![
                        0.2, 0.15, 0.2, -0.15, -0.2, 0.15, -0.2, -0.15, //
                        0.3, 0.15, 0.2, -0.15, -0.2, 0.15, -0.2, -0.15,
                    ],
                    [16],
                ),
                &dev,
            )
            .reshape([2, 4, 2]),
            stance: [0.3, 0.4],
            gait_vel_sigma: 0.5,
        }),
    };
    let close = |got: Vec<f32>, want: [f32; 2], what: &str| {
        for k in 0..2 {
            assert!(
                (got[k] - want[k]).abs() < 1e-5,
                "{what}[{k}]: {} vs {}",
                got[k],
                want[k]
            );
        }
    };
    close(
        vals(RewardTerm::TrackingLinVel.compute(&x)),
        [(-0.04f32 / 0.25).exp(), 1.0],
        "tracking_lin_vel",
    );
    close(
        vals(RewardTerm::TrackingAngVel.compute(&x)),
        [(-0.04f32 / 0.25).exp(), 1.0],
        "tracking_ang_vel",
    );
    close(
        vals(RewardTerm::LinVelZ.compute(&x)),
        [0.01, 0.0],
        "lin_vel_z",
    );
    close(
        vals(RewardTerm::AngVelXy.compute(&x)),
        [0.05, 0.0],
        "ang_vel_xy",
    );
    close(
        vals(RewardTerm::Orientation.compute(&x)),
        [0.0, 0.3f32.sin().powi(2)],
        "orientation",
    );
    close(
        vals(RewardTerm::BaseHeight.compute(&x)),
        [0.0004, 0.0],
        "base_height",
    );
    close(
        vals(RewardTerm::Torques.compute(&x)),
        [25.0, 0.0],
        "torques",
    );
    close(
        vals(RewardTerm::DofVel.compute(&x)),
        [12.0 * 0.25, 0.0],
        "dof_vel",
    );
    close(
        vals(RewardTerm::ActionRate.compute(&x)),
        [0.0, 0.25],
        "action_rate",
    );
    close(
        vals(RewardTerm::Collision.compute(&x)),
        [0.0, 1.0],
        "collision",
    );
    close(
        vals(RewardTerm::DofAcc.compute(&x)),
        [12.0 * (0.5f32 / 0.02).powi(2), 0.0],
        "dof_acc",
    );
    close(
        vals(RewardTerm::FeetAirTime.compute(&x)),
        [(0.7 - 0.5) + (0.2 - 0.5), 0.0],
        "feet_air_time",
    );
    close(
        vals(RewardTerm::DofPosLimits.compute(&x)),
        [0.1, 0.1],
        "dof_pos_limits",
    );
    close(
        vals(RewardTerm::Termination.compute(&x)),
        [0.0, 1.0],
        "termination",
    );
    close(vals(RewardTerm::Alive.compute(&x)), [1.0, 0.0], "alive");
    close(
        vals(RewardTerm::FeetSlip.compute(&x)),
        [0.09 + 0.16, 0.04],
        "feet_slip",
    );
    // |τ · q̇|: env 0 has τ = 3, −4 on joints 0, 1, all joints at 0.5 rad/s.
    close(
        vals(RewardTerm::Energy.compute(&x)),
        [1.5 + 2.0, 0.0],
        "energy",
    );
    // Bellegarda's Table I: env 0 runs 0.8 m/s for 1.0 commanded, env 1
    // stands for 0.
    close(
        vals(RewardTerm::ForwardVelocity.compute(&x)),
        [0.8, 1.0],
        "forward_velocity",
    );
    // Env 1 rolled 0.3 rad: q = (sin 0.15, 0, 0, cos 0.15).
    let roll = (0.15f32.sin().powi(2) + (1.0 - 0.15f32.cos()).powi(2)).sqrt();
    close(
        vals(RewardTerm::QuatDeviation.compute(&x)),
        [0.0, roll],
        "quat_deviation",
    );
    close(
        vals(RewardTerm::LateralDrift.compute(&x)),
        [0.4, 0.1],
        "lateral_drift",
    );
    close(
        vals(RewardTerm::BaseHeightAbs.compute(&x)),
        [0.02, 0.0],
        "base_height_abs",
    );
    close(
        vals(RewardTerm::FeetSwing.compute(&x)),
        [(0.7 - 0.5) + (0.2 - 0.5), 0.0],
        "feet_swing",
    );
    // MASQ's gait terms. Smoothness 2: (a_t − 2 a_{t−1} + a_{t−2})².
    close(
        vals(RewardTerm::ActionSmoothness2.compute(&x)),
        [0.04, 0.36],
        "action_smoothness_2",
    );
    // Raibert: env 0 commanded 1 m/s and 0.5 rad/s, half period 0.25 s;
    // foot phases give (|1 − 2φ| − ½) = ½, 0, −½, 0: FL should be 0.125 m
    // ahead and 0.0125 m out (ω·l/2 = 0.1 m/s sideways), RL 0.125 m back
    // and 0.0125 m out (mirrored); env 1 stands, so only foot 0's 0.1 m.
    close(
        vals(RewardTerm::RaibertHeuristic.compute(&x)),
        [2.0 * (0.125f32.powi(2) + 0.0125f32.powi(2)), 0.01],
        "raibert_heuristic",
    );
    // Stance feet moving, a mean over the 4 feet: env 0's foot 0 at
    // |v|² = 1.25 with c_d = 1 (foot 1 moves but is in swing); env 1's
    // foot 2 at 0.04.
    close(
        vals(RewardTerm::TrackingContactsShapedVel.compute(&x)),
        [
            -(1.0 - (-2.5f32).exp()) / 4.0,
            -(1.0 - (-0.08f32).exp()) / 4.0,
        ],
        "tracking_contacts_shaped_vel",
    );
    // Wang et al.'s Table 1. Env 0 runs 0.8 m/s for 1.0 commanded: the
    // curriculum factor is 1 − tanh(4.5 · 0.2²); env 1 stands as told: 1.
    let ck = 1.0 - (4.5f32 * 0.04).tanh();
    close(
        vals(RewardTerm::WangVelocity.compute(&x)),
        [0.8, 0.0],
        "wang_velocity",
    );
    close(
        vals(RewardTerm::WangEnergy.compute(&x)),
        // |3 · 0.5| + |−4 · 0.5|: braking costs too.
        [ck * 3.5, 0.0],
        "wang_energy",
    );
    close(
        vals(RewardTerm::WangBaseMotion.compute(&x)),
        [ck * (1.0 - (4.0f32 * 0.05).tanh()), 1.0],
        "wang_base_motion",
    );
    // Feet on the ground: env 0's foot 0 at |v| = √1.25 (foot 1 is in the
    // air), env 1's foot 2 at 0.2 m/s.
    close(
        vals(RewardTerm::WangFootVelocity.compute(&x)),
        [2.5 * 1.25f32.sqrt(), 2.5 * 0.2],
        "wang_foot_velocity",
    );
    // Env 0: 3 feet down where the gait wants 1 (c_d > ½); env 1: all 4 as wanted.
    close(
        vals(RewardTerm::WangTouchdown.compute(&x)),
        [2.0, 0.0],
        "wang_touchdown",
    );
    // only_positive clips the total at zero before the termination term.
    let clipped = RewardSet::new(
        &[
            (RewardTerm::Torques, -1.0),
            (RewardTerm::Termination, -10.0),
        ],
        0.02,
        true,
    );
    close(vals(clipped.compute(&x).0), [0.0, -0.2], "clipped total");
    // Walk-these-ways' combination: (positive parts) · exp((negative
    // parts) / σ), the termination term added after.
    let ji22 = RewardSet::new(
        &[
            (RewardTerm::TrackingLinVel, 1.0),
            (RewardTerm::Torques, -1e-4),
            (RewardTerm::Termination, -10.0),
        ],
        0.02,
        true,
    )
    .with_exp_negative(0.02);
    let pos0 = 0.02 * (-0.16f32).exp();
    let neg0: f32 = -0.02 * 1e-4 * 25.0;
    close(
        vals(ji22.compute(&x).0),
        [pos0 * (neg0 / 0.02).exp(), 0.02 - 0.2],
        "exp-negative total",
    );
    // The factor the penalties applied, termination aside; none without
    // the combination.
    let (_, parts) = ji22.compute(&x);
    let factor = ji22.combination_factor(&parts).unwrap();
    close(
        vals(factor),
        [(neg0 / 0.02).exp(), 1.0],
        "combination factor",
    );
    assert!(clipped.combination_factor(&parts).is_none());
    // The set: zero scales dropped, scales × dt, total = Σ parts.
    let set = RewardSet::new(
        &[
            (RewardTerm::TrackingLinVel, 1.0),
            (RewardTerm::Torques, -1e-4),
            (RewardTerm::DofVel, 0.0),
        ],
        0.02,
        false,
    );
    assert_eq!(set.terms.len(), 2);
    let (total, parts) = set.compute(&x);
    let want0 = 0.02 * (-0.16f32).exp() - 0.02 * 1e-4 * 25.0;
    close(vals(total), [want0, 0.02], "total");
    assert_eq!(parts.len(), 2);
}
