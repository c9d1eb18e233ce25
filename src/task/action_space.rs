//! How actions become the actuators' targets: joint-position targets around
//! the standing pose (legged_gym), or Bellegarda et al.'s Cartesian foot
//! positions in each hip frame, tracked by the Cartesian PD of
//! [`crate::physics::CartesianPd`].

use glam::Vec3;
use serde::{Deserialize, Serialize};

use crate::model::RobotModel;
use crate::physics::kinematics::leg_foot;
use crate::physics::CartesianPd;

/// The action space (`control.action_space`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ActionSpace {
    /// Joint targets `q_stand + action_scale · a` (rad), joint PD.
    #[default]
    Joint,
    /// Foot targets per leg `centre + half_range · clip(a, ±1)` (m), in the
    /// order of the leg's joints (x, y, z for hip, thigh, calf), Cartesian
    /// PD (`[control.cartesian]`).
    Cartesian,
}

/// Bellegarda et al.'s foot-position ranges and Cartesian PD gains
/// (Section III-A): positions relative to each hip, base-frame axes.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct CartesianConfig {
    /// Foot x range, forward of the hip (m).
    pub x: [f32; 2],
    /// Foot y range (m), about the foot's lateral offset from the hip with
    /// every leg joint at zero (the thigh's offset: y = 0 is the leg
    /// straight under its thigh).
    pub y: [f32; 2],
    /// Foot z range, above the hip (m; negative is below).
    pub z: [f32; 2],
    /// Position gain per axis (N/m).
    pub kp: [f32; 3],
    /// Velocity gain per axis (N·s/m).
    pub kd: [f32; 3],
    /// Damping gain on each leg joint (N·m·s/rad).
    pub joint_kd: f32,
}

impl Default for CartesianConfig {
    /// The paper's ranges and gains (`Kp = 500 I`, `Kd = 10 I`); the joint
    /// damping is pronk's choice (see `joint_kd` in the Bellegarda config).
    fn default() -> Self {
        Self {
            x: [-0.2, 0.2],
            y: [-0.05, 0.05],
            z: [-0.33, -0.15],
            kp: [500.0; 3],
            kd: [10.0; 3],
            joint_kd: 0.5,
        }
    }
}

impl CartesianConfig {
    /// Ranges increasing and finite, gains non-negative.
    pub fn validate(&self) -> Result<(), String> {
        for (key, [lo, hi]) in [("x", self.x), ("y", self.y), ("z", self.z)] {
            if !(lo.is_finite() && hi.is_finite() && lo < hi) {
                return Err(format!(
                    "key `control.cartesian.{key}` must be a finite range [lo, hi] with lo < hi, got [{lo}, {hi}]"
                ));
            }
        }
        let gains = [("kp", &self.kp[..]), ("kd", &self.kd[..])];
        for (key, g) in gains
            .into_iter()
            .chain([("joint_kd", &[self.joint_kd][..])])
        {
            if g.iter().any(|v| !(v.is_finite() && *v >= 0.0)) {
                return Err(format!(
                    "key `control.cartesian.{key}` must be finite and >= 0, got {g:?}"
                ));
            }
        }
        Ok(())
    }

    /// The Cartesian PD on every leg of `model`.
    pub fn pd(&self, model: &RobotModel) -> Result<CartesianPd, String> {
        CartesianPd::new(
            model,
            Vec3::from_array(self.kp),
            Vec3::from_array(self.kd),
            self.joint_kd,
        )
    }

    /// The affine map of actions to foot targets, `(centre, half_range)`,
    /// each `[nj]` in joint-slot order (leg `l`'s axis `k` in the slot of
    /// its joint `k`).
    pub fn action_map(&self, model: &RobotModel) -> Result<(Vec<f32>, Vec<f32>), String> {
        let nj = model.num_joints();
        let (mut centre, mut half) = (vec![0.0; nj], vec![0.0; nj]);
        let zeros = vec![0.0; nj];
        for leg in model.legs()? {
            let lateral = leg_foot(model, &leg, &zeros).0.y;
            for (k, [lo, hi]) in [self.x, self.y, self.z].into_iter().enumerate() {
                let j = leg.joints[k];
                centre[j] = 0.5 * (lo + hi) + if k == 1 { lateral } else { 0.0 };
                half[j] = 0.5 * (hi - lo);
            }
        }
        Ok((centre, half))
    }
}
