//! Velocity commands per env, sampled uniformly from configured ranges and
//! resampled on a period, as Burn tensors on the simulation's device
//! (legged_gym's `commands`): forward and lateral velocity, yaw rate and,
//! in heading mode, a target heading that a proportional controller turns
//! into the yaw-rate command.

use burn::tensor::{Bool, Device, Tensor};
use serde::{Deserialize, Serialize};

use super::randomization::uniform;

/// Command ranges; legged_gym's defaults.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct CommandRanges {
    /// Forward velocity, base frame (m/s).
    pub lin_vel_x: [f32; 2],
    /// Lateral velocity, base frame (m/s).
    pub lin_vel_y: [f32; 2],
    /// Yaw rate (rad/s), used when `heading_command` is off.
    pub ang_vel_yaw: [f32; 2],
    /// Target heading (rad), used when `heading_command` is on.
    pub heading: [f32; 2],
    /// Command a heading and derive the yaw rate from it.
    pub heading_command: bool,
    /// Seconds between resamples.
    pub resampling_time: f32,
    /// Planar commands slower than this are set to zero (m/s), so standing
    /// still is commanded too.
    pub min_speed: f32,
}

impl Default for CommandRanges {
    fn default() -> Self {
        Self {
            lin_vel_x: [-1.0, 1.0],
            lin_vel_y: [-1.0, 1.0],
            ang_vel_yaw: [-1.0, 1.0],
            heading: [-std::f32::consts::PI, std::f32::consts::PI],
            heading_command: true,
            resampling_time: 10.0,
            min_speed: 0.2,
        }
    }
}

impl CommandRanges {
    /// Reject empty or inverted ranges and non-positive periods, naming the key.
    pub fn validate(&self) -> Result<(), String> {
        for (key, [lo, hi]) in [
            ("lin_vel_x", self.lin_vel_x),
            ("lin_vel_y", self.lin_vel_y),
            ("ang_vel_yaw", self.ang_vel_yaw),
            ("heading", self.heading),
        ] {
            if !(lo.is_finite() && hi.is_finite() && lo <= hi) {
                return Err(format!(
                    "key `commands.{key}` must be [low, high] with low <= high, got [{lo}, {hi}]"
                ));
            }
        }
        if !(self.resampling_time > 0.0) {
            return Err(format!(
                "key `commands.resampling_time` must be positive, got {}",
                self.resampling_time
            ));
        }
        Ok(())
    }
}

/// The commands of all envs, each `[num_envs]`.
#[derive(Clone, Debug)]
pub struct Commands {
    /// Forward velocity (m/s).
    pub lin_vel_x: Tensor<1>,
    /// Lateral velocity (m/s).
    pub lin_vel_y: Tensor<1>,
    /// Yaw rate (rad/s).
    pub ang_vel_yaw: Tensor<1>,
    /// Target heading (rad; unused without heading mode).
    pub heading: Tensor<1>,
    /// Seconds until each env's next resample.
    pub time_left: Tensor<1>,
}

/// `x` wrapped into `[-π, π)`.
pub fn wrap_to_pi(x: Tensor<1>) -> Tensor<1> {
    let two_pi = 2.0 * std::f32::consts::PI;
    let k = x
        .clone()
        .add_scalar(std::f32::consts::PI)
        .div_scalar(two_pi)
        .floor();
    x - k.mul_scalar(two_pi)
}

impl Commands {
    /// Fresh commands for `n` envs.
    pub fn sample(r: &CommandRanges, n: usize, device: &Device) -> Self {
        let vx = uniform(r.lin_vel_x, n, device);
        let vy = uniform(r.lin_vel_y, n, device);
        // Zero the planar command where it is slower than `min_speed`.
        let keep = (vx.clone().square() + vy.clone().square())
            .sqrt()
            .greater_elem(r.min_speed)
            .float();
        Self {
            lin_vel_x: vx * keep.clone(),
            lin_vel_y: vy * keep,
            ang_vel_yaw: uniform(r.ang_vel_yaw, n, device),
            heading: uniform(r.heading, n, device),
            time_left: Tensor::<1>::zeros([n], device).add_scalar(r.resampling_time),
        }
    }

    /// Resample the envs in `mask` (`[num_envs]`), keeping the others.
    pub fn resample(self, r: &CommandRanges, mask: Tensor<1, Bool>, device: &Device) -> Self {
        let n = self.time_left.dims()[0];
        let fresh = Self::sample(r, n, device);
        Self {
            lin_vel_x: self.lin_vel_x.mask_where(mask.clone(), fresh.lin_vel_x),
            lin_vel_y: self.lin_vel_y.mask_where(mask.clone(), fresh.lin_vel_y),
            ang_vel_yaw: self.ang_vel_yaw.mask_where(mask.clone(), fresh.ang_vel_yaw),
            heading: self.heading.mask_where(mask.clone(), fresh.heading),
            time_left: self.time_left.mask_where(mask, fresh.time_left),
        }
    }

    /// Advance the timers by `dt` (s) and resample the envs whose period
    /// ran out; also returns which those were, `[N]`.
    pub fn tick(mut self, r: &CommandRanges, dt: f32, device: &Device) -> (Self, Tensor<1, Bool>) {
        self.time_left = self.time_left.sub_scalar(dt);
        let due = self.time_left.clone().lower_equal_elem(0.0);
        (self.resample(r, due.clone(), device), due)
    }

    /// In heading mode, set the yaw-rate command from the heading error:
    /// `clip(0.5 · wrap(heading − yaw), −1, 1)` (legged_gym's controller);
    /// `yaw` is each base's heading (rad), `[num_envs]`.
    pub fn apply_heading(mut self, r: &CommandRanges, yaw: Tensor<1>) -> Self {
        if r.heading_command {
            self.ang_vel_yaw = wrap_to_pi(self.heading.clone() - yaw)
                .mul_scalar(0.5)
                .clamp(-1.0, 1.0);
        }
        self
    }
}
