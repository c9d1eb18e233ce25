//! A run config's overrides of the robot's defaults (robots/<name>.toml):
//! PD gains and the standing pose by joint-name fragment, as legged_gym's
//! `control.stiffness` / `init_state.default_joint_angles` dicts, the
//! standing height, and the DC-motor curve. A paper's own robot values go
//! in its config this way without a second robot file.

use std::collections::BTreeMap;

use crate::model::Robot;
use crate::physics::{Actuators, MotorModel};
use crate::task::{ControlConfig, InitNoise};

/// The value for joint `name` of the longest key of `map` that `name`
/// contains (legged_gym matches dict keys as substrings of joint names),
/// if any.
pub fn by_fragment(map: &BTreeMap<String, f32>, name: &str) -> Option<f32> {
    map.iter()
        .filter(|(k, _)| name.contains(k.as_str()))
        .max_by_key(|(k, _)| k.len())
        .map(|(_, v)| *v)
}

/// Check that every key of `map` (config key `key`) names part of some
/// joint of `robot` and every value is finite (and at least `min`, if
/// given).
fn check_map(
    key: &str,
    map: &BTreeMap<String, f32>,
    robot: &Robot,
    min: Option<f32>,
) -> Result<(), String> {
    for (k, v) in map {
        if !robot
            .model
            .joints
            .iter()
            .any(|j| j.name.contains(k.as_str()))
        {
            return Err(format!(
                "key `{key}.{k}`: no joint of robot `{}` has `{k}` in its name",
                robot.model.name
            ));
        }
        match min {
            Some(m) if !(v.is_finite() && *v >= m) => {
                return Err(format!(
                    "key `{key}.{k}` must be finite and >= {m}, got {v}"
                ));
            }
            None if !v.is_finite() => {
                return Err(format!("key `{key}.{k}` must be finite, got {v}"));
            }
            _ => {}
        }
    }
    Ok(())
}

/// Apply `control`'s gain, effort and motor overrides to `acts`, the
/// actuators of `robot`.
pub fn apply_control(
    control: &ControlConfig,
    robot: &Robot,
    acts: &mut Actuators,
) -> Result<(), String> {
    check_map("control.stiffness", &control.stiffness, robot, Some(0.0))?;
    check_map("control.damping", &control.damping, robot, Some(0.0))?;
    for (j, joint) in robot.model.joints.iter().enumerate() {
        if let Some(kp) = by_fragment(&control.stiffness, &joint.name) {
            acts.kp[j] = kp;
        }
        if let Some(kd) = by_fragment(&control.damping, &joint.name) {
            acts.kd[j] = kd;
        }
    }
    if control.effort_limit > 0.0 {
        acts.effort_limit.fill(control.effort_limit);
    }
    if !control.dc_motor {
        acts.motor = MotorModel::Ideal;
    }
    Ok(())
}

/// Apply `init`'s standing pose and height overrides to `robot`'s
/// defaults (the pose the actions are offsets from and the envs start in).
pub fn apply_init(init: &InitNoise, robot: &mut Robot) -> Result<(), String> {
    check_map("init.joint_angles", &init.joint_angles, robot, None)?;
    for joint in &robot.model.joints {
        if let Some(q) = by_fragment(&init.joint_angles, &joint.name) {
            robot
                .defaults
                .stand
                .joint_angles
                .insert(joint.name.clone(), q);
        }
    }
    if init.base_height > 0.0 {
        robot.defaults.stand.base_height = init.base_height;
    }
    Ok(())
}
