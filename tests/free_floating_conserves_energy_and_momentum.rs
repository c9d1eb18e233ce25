//! A free-floating robot with no gravity, damping, torque, joint limits or
//! contact keeps
//! its kinetic energy `½ νᵀ M(q) ν` and its total spatial momentum (linear,
//! and angular about the world origin) over 1 s.
//!
//! Semi-implicit Euler is not exactly conservative on this non-separable
//! system: the drift is a first-order discretisation error. At a 1 ms step
//! over 1 s (random joint rates up to 2 rad/s) we measured about 0.4 %
//! (energy) and 0.2 % (momentum) on the A1; the bounds are 1 % and 0.5 %, and
//! halving the step must shrink both drifts (to under 0.7×), which a
//! modelling error would not do.

mod common;

use common::*;
use glam::Vec3;
use pronk::physics::{
    crba, Actuators, BatchState, CpuStepper, EnvParams, MotorModel, RobotState, SimParams,
};
use pronk::rng::Rng;
use pronk::spatial::Force;
use pronk::terrain::Heightfield;

fn energy_and_momentum(model: &pronk::model::RobotModel, s: &RobotState) -> (f32, [f32; 6]) {
    let n = model.num_dofs();
    let m = crba(model, s);
    let v = s.velocity_vector(false);
    let mv: Vec<f32> = (0..n)
        .map(|r| (0..n).map(|c| m[r * n + c] * v[c]).sum())
        .collect();
    let ke = 0.5 * v.iter().zip(&mv).map(|(a, b)| a * b).sum::<f32>();
    let h_base = Force::new(
        Vec3::new(mv[0], mv[1], mv[2]),
        Vec3::new(mv[3], mv[4], mv[5]),
    );
    (ke, s.base_pose().force_to_parent(&h_base).to_array())
}

/// Relative (energy, momentum) drift over 1 s of free flight at step `dt`.
fn drift(name: &str, dt: f32) -> (f32, f32) {
    let robot = shipped(name);
    let model = robot.model.clone();
    let nj = model.num_joints();
    let acts = Actuators {
        kp: vec![0.0; nj],
        kd: vec![0.0; nj],
        effort_limit: vec![f32::INFINITY; nj],
        damping: vec![0.0; nj],
        motor: MotorModel::Ideal,
        cartesian: None,
    };
    let sim = SimParams {
        dt,
        decimation: 1,
        gravity: [0.0; 3],
        ..SimParams::default()
    };
    let mut rng = Rng::new(21);
    let mut init = random_state(&model, &mut rng);
    init.base_pos.z += 50.0; // far above the ground: no contact
    let (e0, h0) = energy_and_momentum(&model, &init);
    let stepper = CpuStepper::new(model.clone(), acts, Heightfield::flat(), sim);
    let mut state = BatchState::new(&model, 1, &init);
    let params = EnvParams::uniform(1, 1.0);
    let targets = vec![0.0; nj];
    for _ in 0..(1.0 / dt).round() as usize {
        stepper.step(&mut state, &params, &targets);
    }
    assert_eq!(state.num_faulted(), 0);
    let (e1, h1) = energy_and_momentum(&model, &state.env(0));
    let de = (e1 - e0).abs() / e0;
    let hn = h0.iter().map(|x| x * x).sum::<f32>().sqrt();
    let dh = h0
        .iter()
        .zip(&h1)
        .map(|(a, b)| (a - b).powi(2))
        .sum::<f32>()
        .sqrt()
        / hn;
    (de, dh)
}

#[test]
fn energy_and_momentum_are_conserved_in_free_flight() {
    for name in SHIPPED {
        let (de, dh) = drift(name, 0.001);
        let (de2, dh2) = drift(name, 0.0005);
        println!("{name}: relative drift over 1 s: energy {de:.2e} (dt 1 ms) {de2:.2e} (0.5 ms), momentum {dh:.2e} / {dh2:.2e}");
        assert!(de < 1e-2, "{name}: energy drift {de}");
        assert!(dh < 5e-3, "{name}: momentum drift {dh}");
        assert!(
            de2 < 0.7 * de + 1e-5,
            "{name}: energy drift does not shrink with dt"
        );
        assert!(
            dh2 < 0.7 * dh + 1e-5,
            "{name}: momentum drift does not shrink with dt"
        );
    }
}
