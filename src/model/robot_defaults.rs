//! Per-robot defaults kept beside each URDF in `robots/<name>.toml`:
//! contact sphere sizes, the standing pose, PD gains and the motor model.

use std::collections::BTreeMap;

use serde::{Deserialize, Serialize};

/// Contact sphere sizes (m).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ContactDefaults {
    /// Foot sphere radius where the foot link has no collision sphere (m).
    pub foot_radius: f32,
    /// Knee sphere radius (m).
    pub knee_radius: f32,
    /// Base sphere radius (m); absent = from the base collision box.
    pub base_radius: Option<f32>,
}

impl Default for ContactDefaults {
    fn default() -> Self {
        Self {
            foot_radius: 0.02,
            knee_radius: 0.02,
            base_radius: None,
        }
    }
}

/// The standing pose.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct StandDefaults {
    /// Nominal base height above flat ground when standing (m).
    pub base_height: f32,
    /// Joint angles (rad) by URDF joint name; joints not listed are 0.
    pub joint_angles: BTreeMap<String, f32>,
}

/// Joint PD gains, shared by all joints.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct PdDefaults {
    /// Position gain (N·m/rad).
    pub kp: f32,
    /// Velocity gain (N·m·s/rad).
    pub kd: f32,
    /// Reflected rotor inertia per joint (kg·m²).
    pub armature: f32,
}

impl Default for PdDefaults {
    /// legged_gym's A1 gains.
    fn default() -> Self {
        Self {
            kp: 20.0,
            kd: 0.5,
            armature: 0.0,
        }
    }
}

/// DC-motor torque–speed limit.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MotorDefaults {
    /// Stall torque (N·m).
    pub saturation_effort: f32,
    /// No-load speed (rad/s).
    pub velocity_limit: f32,
}

/// Everything in `robots/<name>.toml`.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RobotDefaults {
    /// URDF file, relative to the TOML file.
    #[serde(default)]
    pub urdf: String,
    /// Contact sphere sizes.
    #[serde(default)]
    pub contact: ContactDefaults,
    /// Standing pose.
    #[serde(default)]
    pub stand: StandDefaults,
    /// PD gains.
    #[serde(default)]
    pub pd: PdDefaults,
    /// Optional DC-motor model.
    #[serde(default)]
    pub motor: Option<MotorDefaults>,
}

impl RobotDefaults {
    /// Parse TOML text; errors name the key and the problem on one line.
    pub fn parse(text: &str) -> Result<Self, String> {
        let d: RobotDefaults = toml::from_str(text).map_err(|e| one_line(&e.to_string()))?;
        d.validate()?;
        Ok(d)
    }

    /// Reject values that are out of range.
    pub fn validate(&self) -> Result<(), String> {
        let positive = |key: &str, v: f32| {
            if v.is_finite() && v > 0.0 {
                Ok(())
            } else {
                Err(format!("key `{key}` must be positive, got {v}"))
            }
        };
        let non_negative = |key: &str, v: f32| {
            if v.is_finite() && v >= 0.0 {
                Ok(())
            } else {
                Err(format!("key `{key}` must be zero or positive, got {v}"))
            }
        };
        positive("contact.foot_radius", self.contact.foot_radius)?;
        positive("contact.knee_radius", self.contact.knee_radius)?;
        if let Some(r) = self.contact.base_radius {
            positive("contact.base_radius", r)?;
        }
        non_negative("stand.base_height", self.stand.base_height)?;
        non_negative("pd.kp", self.pd.kp)?;
        non_negative("pd.kd", self.pd.kd)?;
        non_negative("pd.armature", self.pd.armature)?;
        if let Some(m) = &self.motor {
            positive("motor.saturation_effort", m.saturation_effort)?;
            positive("motor.velocity_limit", m.velocity_limit)?;
        }
        for (k, v) in &self.stand.joint_angles {
            if !v.is_finite() {
                return Err(format!("key `stand.joint_angles.{k}` is not finite"));
            }
        }
        Ok(())
    }
}

fn one_line(s: &str) -> String {
    s.split_whitespace().collect::<Vec<_>>().join(" ")
}
