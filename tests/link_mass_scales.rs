//! Per-body mass scales (Bellegarda's per-link mass randomisation) in the
//! CPU stepper: scaling every body by `s` is exactly the one-scale
//! randomisation `mass_scale = s`, and a standing robot whose base alone is
//! made twice as heavy is carried by the ground with its new weight
//! (vertical contact forces within 2 % of `(m + m_base) g`: the soft
//! contact settles to static support in the 2 s allowed). WGSL parity with
//! random per-body scales is in `wgsl_matches_cpu.rs`.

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
