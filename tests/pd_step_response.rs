//! A fixed-base single-joint leg under joint PD follows the analytic
//! second-order step response `I θ̈ = kp (θ* − θ) − kd θ̇`: natural frequency
//! `ωn = √(kp/I)`, damping ratio `ζ = kd / (2√(kp I))`.
//!
//! Tolerance: 2 % of the step, from the 1 ms step's O(dt) phase error and
//! the implicit treatment of kd (which adds dt·kd to I).

use std::path::PathBuf;

use pronk::model::{load_urdf_str, LoadOptions};
use pronk::physics::{
    Actuators, BatchState, CpuStepper, EnvParams, MotorModel, RobotState, SimParams,
};
use pronk::terrain::Heightfield;

const LEG: &str = r#"<robot name="leg">
  <link name="base"><inertial><mass value="5"/><inertia ixx="0.1" iyy="0.1" izz="0.1" ixy="0" ixz="0" iyz="0"/></inertial></link>
  <link name="shank"><inertial><origin xyz="0.3 0 0" rpy="0 0 0"/><mass value="1"/>
    <inertia ixx="0.001" iyy="0.001" izz="0.001" ixy="0" ixz="0" iyz="0"/></inertial></link>
  <link name="foot"/>
  <joint name="knee" type="revolute"><origin xyz="0 0 0" rpy="0 0 0"/><parent link="base"/><child link="shank"/>
    <axis xyz="0 1 0"/><limit lower="-3" upper="3" effort="100" velocity="100"/></joint>
  <joint name="tip" type="fixed"><origin xyz="0.3 0 0" rpy="0 0 0"/><parent link="shank"/><child link="foot"/></joint>
</robot>"#;

/// The leg `urdf` (fixed base, 10 m up, no gravity) under PD gains `kp`, `kd`.
fn leg(urdf: &str, kp: f32, kd: f32, sim: SimParams) -> (CpuStepper, BatchState) {
    let opts = LoadOptions {
        fixed_base: true,
        ..LoadOptions::default()
    };
    let model = load_urdf_str(urdf, &PathBuf::from("leg.urdf"), &opts).unwrap();
    let acts = Actuators {
        kp: vec![kp],
        kd: vec![kd],
        effort_limit: vec![100.0],
        damping: vec![0.0],
        motor: MotorModel::Ideal,
        cartesian: None,
    };
    let mut init = RobotState::zeros(&model);
    init.base_pos.z = 10.0;
    let state = BatchState::new(&model, 1, &init);
    let sim = SimParams {
        gravity: [0.0; 3],
        ..sim
    };
    (
        CpuStepper::new(model, acts, Heightfield::flat(), sim),
        state,
    )
}

#[test]
fn pd_leg_matches_second_order_step_response() {
    let inertia = 0.001 + 1.0 * 0.3 * 0.3; // about the joint axis (kg·m²)
    let (kp, zeta) = (10.0f32, 0.3f32);
    let kd = 2.0 * zeta * (kp * inertia).sqrt();
    let sim = SimParams {
        dt: 0.001,
        decimation: 1,
        ..SimParams::default()
    };
    let (stepper, mut state) = leg(LEG, kp, kd, sim);
    let params = EnvParams::uniform(1, 1.0);
    let target = 0.5f32;
    let wn = (kp / inertia).sqrt();
    let wd = wn * (1.0 - zeta * zeta).sqrt();
    let mut worst = 0.0f32;
    let mut peak = 0.0f32;
    for k in 1..=2000 {
        stepper.step(&mut state, &params, &[target]);
        let t = k as f32 * 0.001;
        let analytic = target
            * (1.0
                - (-zeta * wn * t).exp()
                    * ((wd * t).cos() + zeta / (1.0 - zeta * zeta).sqrt() * (wd * t).sin()));
        let q = state.joint_pos[0];
        worst = worst.max((q - analytic).abs());
        peak = peak.max(q);
    }
    let overshoot = peak / target - 1.0;
    let expected = (-zeta * std::f32::consts::PI / (1.0 - zeta * zeta).sqrt()).exp();
    println!("max |θ − θ_analytic| = {worst:.2e} rad; overshoot {overshoot:.4} vs {expected:.4}");
    assert!(worst < 0.02 * target, "trajectory error {worst}");
    assert!(
        (overshoot - expected).abs() < 0.02,
        "overshoot {overshoot} vs {expected}"
    );
    assert!(
        (state.joint_pos[0] - target).abs() < 0.01,
        "settles at the target"
    );
}

/// A PD target beyond the joint's upper limit: the limit constraint stops the
/// joint at the limit (within 10 mrad of soft-constraint give) instead.
#[test]
fn joint_limit_stops_the_leg() {
    let limited = LEG.replace(r#"lower="-3" upper="3""#, r#"lower="-0.3" upper="0.3""#);
    let (stepper, mut state) = leg(&limited, 10.0, 0.5, SimParams::default());
    let params = EnvParams::uniform(1, 1.0);
    let mut peak = 0.0f32;
    for _ in 0..100 {
        stepper.step(&mut state, &params, &[1.0]);
        peak = peak.max(state.joint_pos[0]);
    }
    println!(
        "target 1.0 rad, upper limit 0.3 rad: peak {peak:.4}, final {:.4}",
        state.joint_pos[0]
    );
    assert!(peak < 0.31, "overshoot past the limit: {peak}");
    assert!(
        (state.joint_pos[0] - 0.3).abs() < 0.01,
        "rests at the limit: {}",
        state.joint_pos[0]
    );
}
