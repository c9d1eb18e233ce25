//! A run config's overrides of the robot's defaults: PD gains and standing
//! angles by joint-name fragment (the longest matching key wins), the
//! standing height, the DC-motor switch; keys no joint matches are errors.

mod common;

use std::collections::BTreeMap;

use common::shipped;
use pronk::physics::MotorModel;
use pronk::task::robot_overrides::{apply_control, apply_init, by_fragment};
use pronk::task::{ControlConfig, InitNoise};

fn map(v: &[(&str, f32)]) -> BTreeMap<String, f32> {
    v.iter().map(|(k, x)| (k.to_string(), *x)).collect()
}

#[test]
fn wang_table_2_gains_and_pose_reach_every_go1_joint() {
    let mut robot = shipped("go1");
    let control = ControlConfig {
        stiffness: map(&[("hip", 80.0), ("thigh", 120.0), ("calf", 90.0)]),
        damping: map(&[("hip", 2.0), ("thigh", 4.0), ("calf", 3.0)]),
        effort_limit: 33.5,
        dc_motor: false,
        ..ControlConfig::default()
    };
    let mut acts = robot.actuators();
    assert!(matches!(acts.motor, MotorModel::DcMotor { .. }));
    apply_control(&control, &robot, &mut acts).unwrap();
    for (j, joint) in robot.model.joints.iter().enumerate() {
        let (kp, kd) = match &joint.name {
            n if n.contains("hip") => (80.0, 2.0),
            n if n.contains("thigh") => (120.0, 4.0),
            _ => (90.0, 3.0),
        };
        assert_eq!((acts.kp[j], acts.kd[j]), (kp, kd), "{}", joint.name);
        assert_eq!(acts.effort_limit[j], 33.5);
    }
    assert_eq!(acts.motor, MotorModel::Ideal);
    let init = InitNoise {
        joint_angles: map(&[("hip", 0.0), ("thigh", 0.9), ("calf", -1.8)]),
        base_height: 0.285,
        ..InitNoise::default()
    };
    apply_init(&init, &mut robot).unwrap();
    let stand = robot.standing_joint_angles();
    for (j, joint) in robot.model.joints.iter().enumerate() {
        let want = [("hip", 0.0), ("thigh", 0.9), ("calf", -1.8)]
            .iter()
            .find(|(k, _)| joint.name.contains(k))
            .unwrap()
            .1;
        assert_eq!(stand[j], want, "{}", joint.name);
    }
    assert_eq!(robot.defaults.stand.base_height, 0.285);
}

#[test]
fn the_longest_fragment_wins_and_unknown_fragments_are_errors() {
    let m = map(&[("joint", 20.0), ("FL_calf", 50.0), ("calf_joint", 30.0)]);
    assert_eq!(by_fragment(&m, "FL_calf_joint"), Some(30.0));
    assert_eq!(by_fragment(&m, "FL_calf_rotor"), Some(50.0));
    assert_eq!(by_fragment(&m, "FR_hip_joint"), Some(20.0));
    assert_eq!(by_fragment(&m, "base"), None);
    let robot = shipped("go1");
    let mut acts = robot.actuators();
    let bad = ControlConfig {
        stiffness: map(&[("knee", 90.0)]),
        ..ControlConfig::default()
    };
    let e = apply_control(&bad, &robot, &mut acts).unwrap_err();
    assert!(e.contains("control.stiffness.knee"), "{e}");
    let negative = ControlConfig {
        damping: map(&[("calf", -1.0)]),
        ..ControlConfig::default()
    };
    let e = apply_control(&negative, &robot, &mut acts).unwrap_err();
    assert!(e.contains("control.damping.calf"), "{e}");
    let mut robot = shipped("go1");
    let nan = InitNoise {
        joint_angles: map(&[("thigh", f32::NAN)]),
        ..InitNoise::default()
    };
    let e = apply_init(&nan, &mut robot).unwrap_err();
    assert!(e.contains("init.joint_angles.thigh"), "{e}");
}
