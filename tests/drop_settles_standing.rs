//! An A1 dropped with its base at 0.4 m onto flat ground, holding the
//! standing pose under joint PD, lands, settles within 1 cm of its
//! kinematic standing height (front feet touching, base level) and stays
//! put: horizontal drift below 1 mm/s over the next 10 s, feet penetrating
//! less than 5 mm.
//!
//! Default physics step (5 ms, 4 substeps). Position-hold gains kp = 100
//! N·m/rad, kd = 2.5 N·m·s/rad: with legged_gym's kp = 20 (robots/a1.toml,
//! meant for a policy that offsets the sag) the knees give 3.3 cm under the
//! robot's weight, which the 1 cm bound would not separate from a fault.

mod common;

use common::*;
use pronk::model::ContactKind;
use pronk::physics::{BatchState, CpuStepper, EnvParams, Kinematics, SimParams};
use pronk::terrain::Heightfield;

#[test]
fn a1_drop_settles_at_standing_height_and_stays_put() {
    let robot = shipped("a1");
    let model = robot.model.clone();
    // Kinematic standing height: base at the origin, lowest foot sphere point.
    let stand = robot.standing_state(0.0);
    let mut kin = Kinematics::new(&model);
    kin.update(&model, &stand);
    let lowest = model
        .feet()
        .map(|(_, c)| kin.point_world(c.body, c.center).z - c.radius)
        .fold(f32::INFINITY, f32::min);
    let standing_height = -lowest;
    let sim = SimParams::default();
    let policy_dt = sim.dt * sim.decimation as f32;
    let mut acts = robot.actuators();
    acts.kp.iter_mut().for_each(|k| *k = 100.0);
    acts.kd.iter_mut().for_each(|k| *k = 2.5);
    let stepper = CpuStepper::new(model.clone(), acts, Heightfield::flat(), sim);
    let mut state = BatchState::new(&model, 1, &robot.standing_state(0.4));
    let params = EnvParams::uniform(1, 1.0);
    let targets = robot.standing_joint_angles();
    let steps = |s: f32| (s / policy_dt).round() as usize;
    for _ in 0..steps(3.0) {
        stepper.step(&mut state, &params, &targets);
    }
    let settled = state.env(0);
    let mut worst_pen = 0.0f32;
    for _ in 0..steps(10.0) {
        stepper.step(&mut state, &params, &targets);
        kin.update(&model, &state.env(0));
        for (_, c) in model.feet() {
            worst_pen = worst_pen.max(c.radius - kin.point_world(c.body, c.center).z);
        }
    }
    assert_eq!(state.num_faulted(), 0);
    let end = state.env(0);
    let drift = (end.base_pos - settled.base_pos).truncate().length() / 10.0;
    let dz = settled.base_pos.z - standing_height;
    println!(
        "standing height {standing_height:.4} m, settled {:.4} m (Δ {dz:+.4}), drift {:.3} mm/s, max foot penetration {:.2} mm",
        settled.base_pos.z,
        drift * 1000.0,
        worst_pen * 1000.0
    );
    assert!(dz.abs() < 0.01, "settled {dz} m from the standing height");
    assert!(drift < 1e-3, "horizontal drift {drift} m/s");
    assert!(worst_pen < 5e-3, "foot penetration {worst_pen} m");
    assert!(model.contacts.iter().any(|c| c.kind == ContactKind::Base));
    let base_force = state.contact_force[(model.contacts.len() - 1) * 3 + 2];
    assert_eq!(base_force, 0.0, "the base does not touch the ground");
    let feet_fz: f32 = model
        .feet()
        .map(|(i, _)| state.contact_force[i * 3 + 2])
        .sum();
    let weight = model.total_mass() * 9.81;
    assert!(
        (feet_fz - weight).abs() < 0.02 * weight,
        "feet carry the weight: {feet_fz} N vs {weight} N"
    );
}

/// Per-env mass randomisation reaches the dynamics: with every link 20 %
/// heavier and a 3 kg payload off-centre on the base, the feet of a settled
/// A1 carry `(1.2 M + 3 kg) g`.
#[test]
fn feet_carry_the_randomised_mass() {
    let robot = shipped("a1");
    let model = robot.model.clone();
    let mut acts = robot.actuators();
    acts.kp.iter_mut().for_each(|k| *k = 100.0);
    acts.kd.iter_mut().for_each(|k| *k = 2.5);
    let stepper = CpuStepper::new(
        model.clone(),
        acts,
        Heightfield::flat(),
        SimParams::default(),
    );
    let mut state = BatchState::new(&model, 2, &robot.standing_state(0.35));
    let mut params = EnvParams::uniform(2, 1.0);
    params.mass_scale[1] = 1.2;
    params.payload[4..8].copy_from_slice(&[3.0, 0.05, -0.02, 0.03]);
    let targets = [robot.standing_joint_angles(), robot.standing_joint_angles()].concat();
    for _ in 0..150 {
        stepper.step(&mut state, &params, &targets);
    }
    let nc = model.contacts.len();
    for (e, mass) in [(0, model.total_mass()), (1, 1.2 * model.total_mass() + 3.0)] {
        let fz: f32 = model
            .feet()
            .map(|(i, _)| state.contact_force[(e * nc + i) * 3 + 2])
            .sum();
        println!("env {e}: feet carry {fz:.1} N, weight {:.1} N", mass * 9.81);
        assert!(
            (fz - mass * 9.81).abs() < 0.02 * mass * 9.81,
            "env {e}: {fz} N vs {} N",
            mass * 9.81
        );
    }
}
