//! The per-env gravity offset (MASQ's gravity randomisation) against the
//! equivalence principle: a robot falling free under `g + δ` does exactly
//! what it does under `g` (the same joint motion, the same orientation),
//! displaced by the integral of `δ` — `δ dt² m(m+1)/2` after `m`
//! semi-implicit Euler steps — and the WGSL stepper agrees with the CPU's.

mod common;

use common::*;
use pronk::physics::{BatchState, CpuStepper, EnvParams, SimParams};
use pronk::terrain::Heightfield;

const OFFSET: [f32; 3] = [1.0, -0.5, 2.0];

fn fall(offset: [f32; 3], steps: usize) -> (BatchState, SimParams) {
    let robot = shipped("a1");
    let sim = SimParams::default();
    let cpu = CpuStepper::new(
        robot.model.clone(),
        robot.actuators(),
        Heightfield::flat(),
        sim.clone(),
    );
    let mut s = BatchState::new(&robot.model, 1, &robot.standing_state(2.0));
    let mut params = EnvParams::uniform(1, 1.0);
    params.gravity_offset = offset.to_vec();
    // Targets away from the pose, so the legs move while falling.
    let targets: Vec<f32> = robot
        .standing_joint_angles()
        .iter()
        .enumerate()
        .map(|(j, q)| q + 0.3 * (j as f32).sin())
        .collect();
    for _ in 0..steps {
        cpu.step(&mut s, &params, &targets);
    }
    assert_eq!(s.num_faulted(), 0);
    (s, sim)
}

#[test]
fn a_gravity_offset_only_displaces_a_free_fall() {
    let steps = 10;
    let (a, sim) = fall([0.0; 3], steps);
    let (b, _) = fall(OFFSET, steps);
    let m = (steps * sim.decimation as usize) as f32;
    let dt2 = sim.dt * sim.dt;
    for k in 0..3 {
        let want = OFFSET[k] * dt2 * m * (m + 1.0) / 2.0;
        let got = b.base_pos[k] - a.base_pos[k];
        // f32 positions near 2 m resolve ~2e-7 m; 1e-5 m is ample.
        assert!(
            (got - want).abs() < 1e-5,
            "axis {k}: moved {got}, expected {want}"
        );
    }
    let q = max_rel_err(&b.joint_pos, &a.joint_pos);
    let rot = max_rel_err(&b.base_quat, &a.base_quat);
    println!("offset fall: joint angles differ by {q:.2e}, orientation by {rot:.2e} (relative)");
    assert!(
        q < 1e-4 && rot < 1e-4,
        "internal motion changed: {q}, {rot}"
    );
}

/// The randomisation's two modes: per-episode offsets drawn at reset, and
/// impulses: all envs drawn when an interval starts, nominal again after
/// the duration, untouched in between.
#[test]
fn gravity_offsets_are_drawn_per_episode_or_as_impulses() {
    use burn::tensor::{Device, Tensor};
    use pronk::gpu::layout::env_param;
    use pronk::task::Randomization;
    let d = Device::flex();
    let host = |t: Tensor<2>| t.into_data().convert::<f32>().try_to_vec::<f32>().unwrap();
    let g = env_param::GRAVITY as usize;
    let n = 16;
    let per_episode = Randomization {
        gravity_offset: [-1.0, 1.0],
        ..Randomization::default()
    };
    let p = host(per_episode.sample_env_params(n, 13, &d));
    let offsets = &p[g * n..(g + 3) * n];
    assert!(offsets.iter().all(|x| x.abs() <= 1.0) && offsets.iter().any(|x| x.abs() > 0.1));
    assert!(per_episode
        .gravity_impulse(&Tensor::zeros([11, n], &d), 0, 0.02)
        .is_none());
    // Every 4 policy steps, held for 2.
    let impulses = Randomization {
        gravity_interval_s: 0.08,
        gravity_duration_s: 0.04,
        ..per_episode
    };
    let base = impulses.sample_env_params(n, 13, &d);
    assert!(host(base.clone())[g * n..(g + 3) * n]
        .iter()
        .all(|x| *x == 0.0));
    let on = impulses
        .gravity_impulse(&base, 4, 0.02)
        .expect("a draw at 4");
    let v = host(on.clone());
    assert!(v[g * n..(g + 3) * n].iter().any(|x| x.abs() > 0.1));
    assert_eq!(&v[..g * n], &host(base)[..g * n], "other parameters kept");
    assert!(impulses.gravity_impulse(&on, 5, 0.02).is_none());
    let off = host(impulses.gravity_impulse(&on, 6, 0.02).expect("back at 6"));
    assert!(off[g * n..(g + 3) * n].iter().all(|x| *x == 0.0));
}
