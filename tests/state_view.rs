//! The task layer's view of the physics state: the `[N, k]` tensors equal the
//! batch's fields; projected gravity is `q⁻¹ · (0, 0, −1)` and yaw the
//! heading, checked against glam on random orientations; on flex and on
//! lavapipe (where the view is of the WGSL stepper's own state tensor).

mod common;

use burn::tensor::{Device, Tensor, TensorData};
use common::*;
use glam::{EulerRot, Quat, Vec3};
use pronk::gpu::{GpuLayout, GpuStepper};
use pronk::physics::{BatchState, EnvParams, SimParams};
use pronk::rng::Rng;
use pronk::task::StateView;
use pronk::terrain::Heightfield;

fn rows(t: Tensor<2>) -> Vec<f32> {
    t.into_data().convert::<f32>().try_to_vec().unwrap()
}

#[test]
fn view_fields_gravity_and_yaw_match_the_batch() {
    let _guard = gpu_lock();
    let robot = shipped("a1");
    let layout = GpuLayout::new(&robot.model);
    let n = 16;
    let mut rng = Rng::new(4);
    let mut batch = BatchState::new(&robot.model, n, &robot.standing_state(0.3));
    for e in 0..n {
        let mut s = random_state(&robot.model, &mut rng);
        s.base_quat = Quat::from_euler(
            EulerRot::ZYX,
            rng.range(-3.0, 3.0),
            rng.range(-0.5, 0.5),
            rng.range(-0.5, 0.5),
        );
        batch.set_env(e, &s);
    }
    let mut devices = vec![Device::flex()];
    devices.extend(lavapipe_or_skip());
    for dev in devices {
        let sw = layout.state_width() as usize;
        let state =
            Tensor::<2>::from_data(TensorData::new(layout.pack_state(&batch), [sw, n]), &dev);
        let view = StateView::new(&state, &layout);
        assert_eq!(rows(view.base_quat.clone()), batch.base_quat);
        assert_eq!(rows(view.joint_vel.clone()), batch.joint_vel);
        assert_eq!(rows(view.base_lin_vel.clone()), batch.base_lin_vel);
        let g = rows(view.projected_gravity());
        let yaw: Vec<f32> = view
            .yaw()
            .into_data()
            .convert::<f32>()
            .try_to_vec()
            .unwrap();
        for e in 0..n {
            let q = batch.env(e).base_quat;
            let want = q.inverse() * Vec3::new(0.0, 0.0, -1.0);
            assert!(
                (Vec3::from_slice(&g[e * 3..]) - want).length() < 1e-5,
                "env {e}: gravity"
            );
            let (want_yaw, _, _) = q.to_euler(EulerRot::ZYX);
            assert!(
                (yaw[e] - want_yaw).abs() < 1e-4,
                "env {e}: yaw {} vs {want_yaw}",
                yaw[e]
            );
        }
    }
}

/// A WGSL stepper with `n` envs of `robot` standing 0.35 m up, and
/// standing-pose targets.
fn standing(
    robot: &pronk::model::Robot,
    n: usize,
    dev: &Device,
) -> (GpuStepper, pronk::gpu::GpuState, Tensor<2>) {
    let stepper = GpuStepper::new(
        &robot.model,
        &robot.actuators(),
        &Heightfield::flat(),
        &SimParams::default(),
        n,
        dev,
    )
    .unwrap();
    let batch = BatchState::new(&robot.model, n, &robot.standing_state(0.35));
    let gs = stepper.upload(&batch, &EnvParams::uniform(n, 0.8));
    let t = stepper.targets(&vec![robot.standing_joint_angles(); n].concat());
    (stepper, gs, t)
}

#[test]
fn view_of_the_wgsl_state_matches_the_download() {
    let _guard = gpu_lock();
    let Some(dev) = lavapipe_or_skip() else {
        return;
    };
    let robot = shipped("go2");
    let n = 8;
    let (stepper, mut gs, t) = standing(&robot, n, &dev);
    let mut batch = BatchState::new(&robot.model, n, &robot.standing_state(0.35));
    for _ in 0..5 {
        stepper.step(&mut gs, &t);
    }
    stepper.download(&gs, &mut batch).unwrap();
    let view = StateView::new(&gs.state, &stepper.layout);
    assert_eq!(rows(view.base_pos), batch.base_pos);
    assert_eq!(rows(view.joint_pos), batch.joint_pos);
}

/// The kernel writes a step into fresh buffers: a view of the state or a
/// clone of the outputs taken before the step (the task layer keeps last
/// joint velocities, and outputs to restore after a reset) keeps its values.
#[test]
fn tensors_taken_before_a_wgsl_step_keep_their_values() {
    let _guard = gpu_lock();
    let Some(dev) = lavapipe_or_skip() else {
        return;
    };
    let robot = shipped("a1");
    let n = 4;
    let (stepper, mut gs, t) = standing(&robot, n, &dev);
    stepper.step(&mut gs, &t);
    let joint_vel = StateView::new(&gs.state, &stepper.layout).joint_vel;
    let (before_qd, before_out) = (rows(joint_vel.clone()), rows(gs.out.clone()));
    let out = gs.out.clone();
    stepper.step(&mut gs, &t);
    stepper.kinematics(&mut gs);
    assert_eq!(rows(joint_vel), before_qd, "a view of the state changed");
    assert_eq!(rows(out), before_out, "a clone of the outputs changed");
    assert_ne!(rows(gs.out.clone()), before_out, "the step wrote nothing");
}

/// The kernel writes buffers of its own, and a step reuses those nothing
/// holds any more: four allocations however many steps run, one more
/// where a tensor of an older step is kept (it keeps its values).
#[test]
fn wgsl_steps_reuse_the_buffers_nothing_holds() {
    let _guard = gpu_lock();
    let Some(dev) = lavapipe_or_skip() else {
        return;
    };
    let robot = shipped("a1");
    let (stepper, mut gs, t) = standing(&robot, 4, &dev);
    for _ in 0..6 {
        stepper.step(&mut gs, &t);
    }
    assert_eq!(stepper.output_allocations(), 4, "a step allocated");
    let kept = gs.state.clone();
    let before = rows(kept.clone());
    for _ in 0..4 {
        stepper.step(&mut gs, &t);
    }
    assert_eq!(stepper.output_allocations(), 5);
    assert_eq!(rows(kept.clone()), before, "a held state changed");
    drop(kept);
    for _ in 0..4 {
        stepper.step(&mut gs, &t);
    }
    assert_eq!(stepper.output_allocations(), 5, "a step allocated");
}

/// Roll-pitch-yaw against glam's intrinsic z-y-x angles, and their rates
/// against a finite difference of the angles under the base-frame angular
/// velocity (`q' = q · exp(ω dt)`).
#[test]
fn euler_angles_and_rates_match_glam_and_a_finite_difference() {
    let robot = shipped("a1");
    let layout = GpuLayout::new(&robot.model);
    let n = 8;
    let dt = 1e-3;
    let mut rng = Rng::new(9);
    let mut now = BatchState::new(&robot.model, n, &robot.standing_state(0.3));
    let mut later = now.clone();
    let mut want = Vec::new();
    for e in 0..n {
        let mut s = robot.standing_state(0.3);
        let (y, p, r) = (
            rng.range(-3.0, 3.0),
            rng.range(-1.0, 1.0),
            rng.range(-1.0, 1.0),
        );
        s.base_quat = Quat::from_euler(EulerRot::ZYX, y, p, r);
        let w = Vec3::new(
            rng.range(-2.0, 2.0),
            rng.range(-2.0, 2.0),
            rng.range(-2.0, 2.0),
        );
        s.base_vel = pronk::spatial::Motion::new(w, Vec3::ZERO);
        now.set_env(e, &s);
        want.extend([r, p, y]);
        s.base_quat = (s.base_quat * Quat::from_scaled_axis(w * dt)).normalize();
        later.set_env(e, &s);
    }
    let d = Device::flex();
    let view = |b: &BatchState| {
        let st = Tensor::<2>::from_data(
            TensorData::new(layout.pack_state(b), [layout.state_width() as usize, n]),
            &d,
        );
        StateView::new(&st, &layout)
    };
    let (a, b) = (view(&now), view(&later));
    let e0 = rows(a.euler());
    for (g, w) in e0.iter().zip(&want) {
        assert!((g - w).abs() < 1e-4, "euler {e0:?} vs {want:?}");
    }
    let e1 = rows(b.euler());
    let rates = rows(a.euler_rates());
    for k in 0..3 * n {
        let fd = (e1[k] - e0[k]) / dt;
        assert!(
            (rates[k] - fd).abs() < 2e-2,
            "rate {k}: {} vs finite difference {fd}",
            rates[k]
        );
    }
}
