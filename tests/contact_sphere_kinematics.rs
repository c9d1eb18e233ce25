//! The contact-sphere centres and velocities the stepper reports after each
//! step (world frame; the inputs of foot-based rewards and observations):
//!
//! * A1 standing on flat ground for 1 s from its kinematic standing pose:
//!   after every step, each foot that carries a ground force sits with its
//!   centre one radius above the ground within 5 mm (the soft contact lets
//!   a foot sink about a millimetre; the solver acts on spheres up to 1 cm
//!   away), all four feet carry the robot at the end, and they are still
//!   (< 5 cm/s).
//! * Free flight (no gravity, far above the ground) from random base and
//!   joint velocities, one substep per step: the reported velocity is the
//!   rate of the reported position. The integrator is semi-implicit Euler
//!   (coordinates advance with the new velocities), so `|Δp/Δ − v(t+Δ)|`
//!   is first order in Δ: it must fall below 2 cm/s at Δ = 1.25 ms and
//!   shrink at least 2.5× from Δ = 5 ms. A velocity in the wrong frame or
//!   of the wrong point would leave a mismatch of order |v| (m/s) that
//!   does not shrink.

mod common;

use common::*;
use glam::Vec3;
use pronk::model::ContactKind;
use pronk::physics::{BatchState, CpuStepper, EnvParams, SimParams};
use pronk::rng::Rng;
use pronk::spatial::Motion;
use pronk::terrain::Heightfield;

#[test]
fn loaded_feet_sit_one_radius_above_the_ground() {
    let robot = shipped("a1");
    let m = &robot.model;
    let h = robot.defaults.stand.base_height;
    let mut s = BatchState::new(m, 1, &robot.standing_state(h));
    let cpu = CpuStepper::new(
        m.clone(),
        robot.actuators(),
        Heightfield::flat(),
        SimParams::default(),
    );
    let (mut worst, mut loaded) = (0.0f32, 0);
    for _ in 0..50 {
        cpu.step(
            &mut s,
            &EnvParams::uniform(1, 1.0),
            &robot.standing_joint_angles(),
        );
        loaded = 0;
        for (c, sphere) in m.feet() {
            if s.contact_force[c * 3 + 2] > 1.0 {
                loaded += 1;
                worst = worst.max((s.sphere_pos[c * 3 + 2] - sphere.radius).abs());
            }
        }
    }
    println!("loaded feet: centre height off one radius by at most {worst:.4} m; {loaded} feet loaded after 1 s");
    assert_eq!(loaded, 4, "a standing A1 stands on four feet");
    assert!(
        worst < 5e-3,
        "a loaded foot's centre is {worst} m off one radius"
    );
    // Standing still after a second: the feet hardly move.
    for (c, sphere) in m.feet() {
        let v = Vec3::from_slice(&s.sphere_vel[c * 3..c * 3 + 3]).length();
        assert!(v < 0.05, "{}: speed {v}", sphere.name);
    }
    // The base sphere is near the base origin.
    let (b, _) = m
        .contacts
        .iter()
        .enumerate()
        .find(|(_, c)| c.kind == ContactKind::Base)
        .unwrap();
    let d = Vec3::from_slice(&s.sphere_pos[b * 3..b * 3 + 3]) - Vec3::from_slice(&s.base_pos[0..3]);
    assert!(d.length() < 0.05, "base sphere {d} from the base origin");
}

/// Largest `|p(t+Δ) − p(t) − Δ · v(t+Δ)| / Δ` (m/s) over 0.1 s of free
/// flight with one substep of `dt` per step, and the largest displacement.
fn velocity_mismatch(dt: f32) -> (f32, f32) {
    let robot = shipped("a1");
    let m = &robot.model;
    let n = 8;
    let mut rng = Rng::new(4);
    let mut s = BatchState::new(m, n, &robot.standing_state(1.0));
    for e in 0..n {
        let mut st = robot.standing_state(1.0);
        st.base_vel = Motion::new(
            Vec3::new(
                rng.range(-1.0, 1.0),
                rng.range(-1.0, 1.0),
                rng.range(-1.0, 1.0),
            ),
            Vec3::new(
                rng.range(-0.5, 0.5),
                rng.range(-0.5, 0.5),
                rng.range(-0.5, 0.5),
            ),
        );
        for qd in st.qd.iter_mut() {
            *qd = rng.range(-2.0, 2.0);
        }
        s.set_env(e, &st);
    }
    let sim = SimParams {
        gravity: [0.0; 3],
        dt,
        decimation: 1,
        ..SimParams::default()
    };
    let cpu = CpuStepper::new(m.clone(), robot.actuators(), Heightfield::flat(), sim);
    let targets: Vec<f32> = (0..n).flat_map(|_| robot.standing_joint_angles()).collect();
    let params = EnvParams::uniform(n, 1.0);
    cpu.step(&mut s, &params, &targets);
    let (mut worst, mut moved) = (0.0f32, 0.0f32);
    for _ in 0..(0.1 / dt).round() as usize {
        let p0 = s.sphere_pos.clone();
        cpu.step(&mut s, &params, &targets);
        for (i, p) in p0.iter().enumerate() {
            let dp = s.sphere_pos[i] - p;
            moved = moved.max(dp.abs());
            worst = worst.max((dp - dt * s.sphere_vel[i]).abs() / dt);
        }
    }
    assert_eq!(s.num_faulted(), 0);
    (worst, moved)
}

#[test]
fn reported_velocities_are_the_rate_of_the_reported_positions() {
    let (coarse, moved) = velocity_mismatch(0.005);
    let (fine, _) = velocity_mismatch(0.00125);
    println!(
        "|Δp/Δ − v|: {coarse:.4} m/s at 5 ms, {fine:.4} m/s at 1.25 ms (largest step {moved:.4} m)"
    );
    assert!(moved > 3e-3, "the spheres should move: {moved}");
    assert!(
        fine < 0.02,
        "velocities are not the rate of the positions: {fine} m/s"
    );
    assert!(
        fine < coarse / 2.5,
        "the mismatch should shrink with the step: {coarse} -> {fine}"
    );
}
