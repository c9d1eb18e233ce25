//! legged_gym's 48-dim and Margolis' 42-dim observations on a crafted state
//! (every slot holds the right scaled value), and episode ends: contact, tilt and height end an
//! episode as terminations, the step limit as a time-out, and an env that
//! does both counts as terminated only.

mod common;

use burn::tensor::{Device, Int, Tensor, TensorData};
use common::*;
use glam::{Quat, Vec3};
use pronk::gpu::GpuLayout;
use pronk::physics::BatchState;
use pronk::spatial::Motion;
use pronk::task::observations::margolis_obs;
use pronk::task::{
    episode_ends, legged_gym_obs, Commands, ObsScales, StateView, TerminationLimits,
};

fn t1(v: Vec<f32>, dev: &Device) -> Tensor<1> {
    let n = v.len();
    Tensor::<1>::from_data(TensorData::new(v, [n]), dev)
}

fn view(batch: &BatchState, layout: &GpuLayout, dev: &Device) -> StateView {
    let state = Tensor::<2>::from_data(
        TensorData::new(
            layout.pack_state(batch),
            [layout.state_width() as usize, batch.num_envs],
        ),
        dev,
    );
    StateView::new(&state, layout)
}

/// A1 standing at 0.3 m, moving (0.4, 0, −0.8) m/s and turning (1, −0.5, 0)
/// rad/s, joint 2 bent 0.1 rad off the pose, joint 5 at 10 rad/s; command
/// (1.5, 0, −1); last action 0.7 on joint 11.
fn crafted(dev: &Device) -> (StateView, Commands, Tensor<2>, Tensor<2>) {
    let dev = dev.clone();
    let robot = shipped("a1");
    let layout = GpuLayout::new(&robot.model);
    let mut s = robot.standing_state(0.3);
    s.base_vel = Motion::new(Vec3::new(0.4, 0.0, -0.8), Vec3::new(1.0, -0.5, 0.0));
    s.q[2] += 0.1;
    s.qd[5] = 10.0;
    let batch = BatchState::new(&robot.model, 1, &s);
    let v = view(&batch, &layout, &dev);
    let c = Commands {
        lin_vel_x: t1(vec![1.5], &dev),
        lin_vel_y: t1(vec![0.0], &dev),
        ang_vel_yaw: t1(vec![-1.0], &dev),
        heading: t1(vec![0.0], &dev),
        time_left: t1(vec![1.0], &dev),
    };
    let stand: Vec<f32> = robot.standing_joint_angles();
    let default_pos = Tensor::<2>::from_data(TensorData::new(stand, [1, 12]), &dev);
    let mut last = vec![0.0f32; 12];
    last[11] = 0.7;
    let last = Tensor::<2>::from_data(TensorData::new(last, [1, 12]), &dev);
    (v, c, default_pos, last)
}

fn host(t: Tensor<2>) -> Vec<f32> {
    t.into_data().convert::<f32>().try_to_vec().unwrap()
}

#[test]
fn legged_gym_observation_slots() {
    let dev = Device::flex();
    let (v, c, default_pos, last) = crafted(&dev);
    let o = host(legged_gym_obs(
        &v,
        &c,
        default_pos,
        last,
        &ObsScales::default(),
    ));
    assert_eq!(o.len(), 48);
    let want_head = [
        2.0, -1.0, 0.0, 0.1, 0.0, -0.2, 0.0, 0.0, -1.0, 3.0, 0.0, -0.25,
    ];
    for (k, w) in want_head.iter().enumerate() {
        assert!((o[k] - w).abs() < 1e-5, "slot {k}: {} vs {w}", o[k]);
    }
    assert!((o[12 + 2] - 0.1).abs() < 1e-5, "joint angle offset");
    assert!((o[24 + 5] - 0.5).abs() < 1e-5, "joint rate × 0.05");
    assert!((o[47] - 0.7).abs() < 1e-6, "last action");
}

#[test]
fn margolis_observation_slots() {
    let dev = Device::flex();
    let (v, c, default_pos, last) = crafted(&dev);
    let k = ObsScales::default();
    let m = host(margolis_obs(&v, &c, default_pos.clone(), last.clone(), &k));
    let lg = host(legged_gym_obs(&v, &c, default_pos, last, &k));
    assert_eq!(m.len(), 42);
    assert!((m[2] - 0.1).abs() < 1e-5, "joint angle offset");
    assert!((m[12 + 5] - 0.5).abs() < 1e-5, "joint rate × 0.05");
    assert!((m[26] + 1.0).abs() < 1e-5, "gravity z");
    assert!((m[38] - 0.7).abs() < 1e-6, "last action");
    assert_eq!(&m[39..42], &[3.0, 0.0, -0.25], "command");
    // The same quantities as legged_gym's, without the base velocities.
    for (ms, ls, len) in [
        (0, 12, 12),
        (12, 24, 12),
        (24, 6, 3),
        (27, 36, 12),
        (39, 9, 3),
    ] {
        assert_eq!(
            &m[ms..ms + len],
            &lg[ls..ls + len],
            "margolis {ms}.. vs legged_gym {ls}.."
        );
    }
}

#[test]
fn terminations_and_timeouts_are_separate() {
    let dev = Device::flex();
    let robot = shipped("a1");
    let layout = GpuLayout::new(&robot.model);
    let n = 6;
    let mut batch = BatchState::new(&robot.model, n, &robot.standing_state(0.3));
    let mut tilted = robot.standing_state(0.3);
    tilted.base_quat = Quat::from_rotation_y(1.0); // sin 1.0 = 0.84 > 0.8
    batch.set_env(2, &tilted);
    let mut low = robot.standing_state(0.3);
    low.base_pos.z = -0.1;
    batch.set_env(3, &low);
    let v = view(&batch, &layout, &dev);
    // One terminating sphere per env (the base); env 1 and env 5 touch.
    let mut f = vec![0.0f32; n * 3];
    f[1 * 3 + 2] = 50.0;
    f[5 * 3 + 2] = 50.0;
    let forces = Tensor::<2>::from_data(TensorData::new(f, [n, 3]), &dev);
    let steps =
        Tensor::<1, Int>::from_data(TensorData::new(vec![5i32, 5, 5, 5, 1000, 1000], [n]), &dev);
    let (term, timeout) = episode_ends(&v, forces, steps, &TerminationLimits::default());
    let b = |t: Tensor<1, burn::tensor::Bool>| -> Vec<bool> {
        t.into_data().convert::<bool>().try_to_vec().unwrap()
    };
    assert_eq!(b(term), vec![false, true, true, true, false, true]);
    assert_eq!(b(timeout), vec![false, false, false, false, true, false]);
}
