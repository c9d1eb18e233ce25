//! Coulomb friction on an incline: a four-footed stool resting on a slope of
//! angle θ sticks when tan θ < μ and slides when tan θ > μ, with the
//! acceleration `g (sin θ − μ cos θ)` along the slope.
//!
//! Tolerances: sticking = under 1 mm of travel in 1 s; sliding acceleration
//! within 10 % (the soft normal constraint and PGS iterations leave a small
//! error in the normal force).

use std::path::PathBuf;

use glam::{Quat, Vec3};
use pronk::model::{load_urdf_str, LoadOptions};
use pronk::physics::{
    Actuators, BatchState, CpuStepper, EnvParams, MotorModel, RobotState, SimParams,
};
use pronk::terrain::Heightfield;

fn stool() -> String {
    let mut s = String::from(
        r#"<robot name="stool"><link name="base"><inertial><mass value="5"/>
        <inertia ixx="0.07" iyy="0.07" izz="0.13" ixy="0" ixz="0" iyz="0"/></inertial>
        <collision><geometry><box size="0.4 0.4 0.1"/></geometry></collision></link>"#,
    );
    for (i, (x, y)) in [(0.15, 0.15), (0.15, -0.15), (-0.15, 0.15), (-0.15, -0.15)]
        .iter()
        .enumerate()
    {
        s += &format!(
            r#"<link name="foot{i}"><collision><geometry><sphere radius="0.02"/></geometry></collision></link>
            <joint name="leg{i}" type="fixed"><origin xyz="{x} {y} -0.05" rpy="0 0 0"/><parent link="base"/><child link="foot{i}"/></joint>"#
        );
    }
    s + "</robot>"
}

/// Distance travelled down the slope in 1 s after 0.2 s of settling.
fn slide(tan_theta: f32, mu: f32) -> f32 {
    let model = load_urdf_str(
        &stool(),
        &PathBuf::from("stool.urdf"),
        &LoadOptions::default(),
    )
    .unwrap();
    let theta = tan_theta.atan();
    let terrain = Heightfield::incline_x(theta, 20.0);
    let acts = Actuators {
        kp: vec![],
        kd: vec![],
        effort_limit: vec![],
        damping: vec![],
        motor: MotorModel::Ideal,
        cartesian: None,
    };
    let sim = SimParams::default();
    let normal = Vec3::new(-theta.sin(), 0.0, theta.cos());
    let init = RobotState {
        base_pos: normal * 0.07,
        base_quat: Quat::from_rotation_y(-theta),
        ..RobotState::zeros(&model)
    };
    let stepper = CpuStepper::new(model.clone(), acts, terrain, sim.clone());
    let mut state = BatchState::new(&model, 1, &init);
    let params = EnvParams::uniform(1, mu);
    let policy_dt = sim.dt * sim.decimation as f32;
    for _ in 0..(0.2 / policy_dt) as usize {
        stepper.step(&mut state, &params, &[]);
    }
    let start = state.env(0).base_pos;
    for _ in 0..(1.0 / policy_dt) as usize {
        stepper.step(&mut state, &params, &[]);
    }
    assert_eq!(state.num_faulted(), 0);
    let down = Vec3::new(-theta.cos(), 0.0, -theta.sin());
    (state.env(0).base_pos - start).dot(down)
}

#[test]
fn sticks_when_tan_theta_below_mu() {
    let d = slide(0.4, 0.5);
    println!(
        "tan θ = 0.4, μ = 0.5: travelled {:.3} mm in 1 s",
        d * 1000.0
    );
    assert!(d.abs() < 1e-3, "creep {d} m");
}

#[test]
fn slides_when_tan_theta_above_mu() {
    let (t, mu) = (0.6f32, 0.5f32);
    let theta = t.atan();
    let a_expected = 9.81 * (theta.sin() - mu * theta.cos());
    let d = slide(t, mu);
    // Already moving at the start of the measured second: d = v0 + a/2 with v0 = 0.2 a.
    let a_measured = d / (0.2 + 0.5);
    println!("tan θ = 0.6, μ = 0.5: acceleration {a_measured:.3} m/s² vs {a_expected:.3}");
    assert!((a_measured - a_expected).abs() < 0.1 * a_expected);
}
