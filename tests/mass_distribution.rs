//! The randomised mass distribution in the CPU stepper. Per-body mass scales
//! (Bellegarda's per-link randomisation): scaling every body by `s` is
//! exactly the one-scale randomisation `mass_scale = s`, and a standing
//! robot whose base alone is made twice as heavy is carried by the ground
//! with its new weight (vertical contact forces within 2 % of `(m + m_base)
//! g`: the soft contact settles to static support in the 2 s allowed). The
//! base's centre-of-mass offset: standing still, the ground's centre of
//! pressure follows the whole robot's centre of mass, which moves by `m_base
//! δ / m` (within 10 %: the legs sag a little differently under the shifted
//! load). WGSL parity with random scales and offsets is in
//! `wgsl_matches_cpu.rs`.

mod common;

use common::*;
use pronk::physics::{BatchState, CpuStepper, EnvParams, SimParams};
use pronk::terrain::Heightfield;

fn stand(params: &EnvParams, steps: usize) -> BatchState {
    let robot = shipped("a1");
    let mut acts = robot.actuators();
    // Stiff enough to hold the heavier robot up (as in drop_settles_standing).
    acts.kp.iter_mut().for_each(|k| *k = 100.0);
    acts.kd.iter_mut().for_each(|k| *k = 2.5);
    let cpu = CpuStepper::new(
        robot.model.clone(),
        acts,
        Heightfield::flat(),
        SimParams::default(),
    );
    let h = robot.defaults.stand.base_height;
    let mut s = BatchState::new(
        &robot.model,
        params.friction.len(),
        &robot.standing_state(h),
    );
    let targets: Vec<f32> = (0..params.friction.len())
        .flat_map(|_| robot.standing_joint_angles())
        .collect();
    for _ in 0..steps {
        cpu.step(&mut s, params, &targets);
    }
    assert_eq!(s.num_faulted(), 0);
    s
}

#[test]
fn scaling_every_body_equals_the_single_mass_scale() {
    let nb = shipped("a1").model.num_bodies();
    let mut a = EnvParams::uniform(2, 0.8);
    a.mass_scale = vec![1.15, 0.85];
    let mut b = EnvParams::uniform(2, 0.8);
    b.link_mass_scale = [vec![1.15; nb], vec![0.85; nb]].concat();
    let (sa, sb) = (stand(&a, 20), stand(&b, 20));
    assert_eq!(sa.joint_pos, sb.joint_pos);
    assert_eq!(sa.base_pos, sb.base_pos);
}

#[test]
fn a_heavier_base_is_carried_with_its_weight() {
    let robot = shipped("a1");
    let m = &robot.model;
    let nb = m.num_bodies();
    let mut p = EnvParams::uniform(1, 0.8);
    p.link_mass_scale = vec![1.0; nb];
    p.link_mass_scale[0] = 2.0;
    let s = stand(&p, 100);
    let g = 9.81;
    let want = (m.total_mass() + m.bodies[0].mass) * g;
    let fz: f32 = s.contact_force.chunks(3).map(|f| f[2]).sum();
    println!("ground carries {fz:.2} N, weight {want:.2} N");
    assert!((fz - want).abs() < 0.02 * want, "{fz} vs {want}");
}

/// Centre of pressure (x, y) of the vertical contact forces, world frame.
fn centre_of_pressure(s: &BatchState) -> (f32, f32) {
    let (mut fz, mut x, mut y) = (0.0, 0.0, 0.0);
    for (f, p) in s.contact_force.chunks(3).zip(s.sphere_pos.chunks(3)) {
        fz += f[2];
        x += f[2] * p[0];
        y += f[2] * p[1];
    }
    (x / fz, y / fz)
}

#[test]
fn a_shifted_base_centre_of_mass_moves_the_centre_of_pressure() {
    let m = shipped("a1").model;
    let delta = [0.05f32, -0.03, 0.0];
    let nominal = stand(&EnvParams::uniform(1, 0.8), 100);
    let mut p = EnvParams::uniform(1, 0.8);
    p.com_offset = delta.to_vec();
    let shifted = stand(&p, 100);
    let (a, b) = (centre_of_pressure(&nominal), centre_of_pressure(&shifted));
    let k = m.bodies[0].mass / m.total_mass();
    let moved = (b.0 - a.0, b.1 - a.1);
    println!(
        "centre of pressure moved {moved:?}, expected {:?}",
        (k * delta[0], k * delta[1])
    );
    assert!(
        (moved.0 - k * delta[0]).abs() < 0.1 * k * delta[0].abs(),
        "x {moved:?}"
    );
    assert!(
        (moved.1 - k * delta[1]).abs() < 0.1 * k * delta[1].abs(),
        "y {moved:?}"
    );
}
