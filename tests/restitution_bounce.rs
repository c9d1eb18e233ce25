//! Restitution: a flat stool dropped onto flat ground leaves it at `e` times
//! its impact speed (Newton's impact law), and with `e = 0` it does not
//! bounce. Tolerance 10 % of the impact speed (one substep of gravity and
//! the soft normal constraint blur the instant of impact).

use std::path::PathBuf;

use glam::Vec3;
use pronk::model::{load_urdf_str, LoadOptions};
use pronk::physics::{
    Actuators, BatchState, CpuStepper, EnvParams, MotorModel, RobotState, SimParams,
};
use pronk::terrain::Heightfield;

const STOOL: &str = r#"<robot name="stool"><link name="base"><inertial><mass value="5"/>
  <inertia ixx="0.07" iyy="0.07" izz="0.13" ixy="0" ixz="0" iyz="0"/></inertial></link>
  <link name="foot0"/><link name="foot1"/><link name="foot2"/><link name="foot3"/>
  <joint name="l0" type="fixed"><origin xyz="0.15 0.15 -0.05"/><parent link="base"/><child link="foot0"/></joint>
  <joint name="l1" type="fixed"><origin xyz="0.15 -0.15 -0.05"/><parent link="base"/><child link="foot1"/></joint>
  <joint name="l2" type="fixed"><origin xyz="-0.15 0.15 -0.05"/><parent link="base"/><child link="foot2"/></joint>
  <joint name="l3" type="fixed"><origin xyz="-0.15 -0.15 -0.05"/><parent link="base"/><child link="foot3"/></joint>
</robot>"#;

/// Largest upward speed after the first impact, and the impact speed.
fn bounce(e: f32) -> (f32, f32) {
    let opts = LoadOptions {
        foot_radius: 0.02,
        base_radius: Some(0.02),
        ..LoadOptions::default()
    };
    let model = load_urdf_str(STOOL, &PathBuf::from("stool.urdf"), &opts).unwrap();
    let acts = Actuators {
        kp: vec![],
        kd: vec![],
        effort_limit: vec![],
        damping: vec![],
        motor: MotorModel::Ideal,
        cartesian: None,
    };
    let sim = SimParams {
        decimation: 1,
        ..SimParams::default()
    };
    let init = RobotState {
        base_pos: Vec3::new(0.0, 0.0, 0.37),
        ..RobotState::zeros(&model)
    };
    let stepper = CpuStepper::new(model.clone(), acts, Heightfield::flat(), sim);
    let mut state = BatchState::new(&model, 1, &init);
    let mut params = EnvParams::uniform(1, 0.5);
    params.restitution[0] = e;
    let (mut impact, mut up) = (0.0f32, 0.0f32);
    for _ in 0..200 {
        let vz = state.env(0).base_lin_vel_world().z;
        impact = impact.max(-vz);
        stepper.step(&mut state, &params, &[]);
        if impact > 0.0 {
            up = up.max(state.env(0).base_lin_vel_world().z);
        }
    }
    (up, impact)
}

#[test]
fn rebound_speed_is_restitution_times_impact_speed() {
    for e in [0.0f32, 0.5, 0.8] {
        let (up, impact) = bounce(e);
        println!("e = {e}: impact {impact:.3} m/s, rebound {up:.3} m/s");
        assert!(impact > 2.0, "the stool falls 0.3 m first");
        assert!(
            (up - e * impact).abs() < 0.1 * impact,
            "e = {e}: rebound {up} for impact {impact}"
        );
    }
}
