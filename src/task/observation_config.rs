//! What the policy and the critic observe, as a run config sets it
//! (`[observations]`): the preset, scales, noise, privileged parameters,
//! height scan and history length.

use serde::{Deserialize, Serialize};

use super::height_scan::HeightScanConfig;
use super::observations::ObsScales;

/// Observation presets.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ObsPreset {
    /// legged_gym's 48-dim proprioception (for 12 joints).
    LeggedGym,
    /// Margolis et al.'s `[q, q̇, g, a_{t−1}, v_cmd]`, 42 dims (for 12
    /// joints); with `history_length = 15` their policy input.
    Margolis,
    /// MASQ: the four legs' 35-dim agent observations side by side (140)
    /// for the policy, the 73-dim global observation for the critic; needs
    /// `[gait]` and 12 joints.
    Masq,
    /// MASQ with a 4-way one-hot agent identifier instead of the scalar
    /// `l / 3`: 38 per agent (152) for the policy, the same critic.
    MasqOneHot,
    /// MASQ's 73-dim global observation for both policy and critic (the
    /// single-agent PPO baseline on the MASQ task).
    MasqGlobal,
    /// Bellegarda et al.'s command, body, joint and foot state (60 dims for
    /// 12 joints and 4 feet).
    Bellegarda,
    /// Wang et al.'s full observation (49 dims): body velocity, joint
    /// rates, roll-pitch-yaw and their rates, foot contacts, contact forces
    /// and foot positions relative to the body.
    Wang,
    /// Wang et al.'s partial observation (37 dims): the full one without
    /// the foot positions.
    WangPartial,
}

impl ObsPreset {
    /// Whether the first observation of an episode needs the contact
    /// spheres recomputed after the reset (the foot-state presets).
    pub fn needs_feet(self) -> bool {
        matches!(self, ObsPreset::Bellegarda | ObsPreset::Wang)
    }

    /// Whether this is one of MASQ's observations.
    pub fn is_masq(self) -> bool {
        matches!(
            self,
            ObsPreset::Masq | ObsPreset::MasqOneHot | ObsPreset::MasqGlobal
        )
    }

    /// How a MASQ agent observation identifies its leg, for the per-agent
    /// presets.
    pub fn agent_id(self) -> Option<AgentId> {
        match self {
            ObsPreset::Masq => Some(AgentId::Scalar),
            ObsPreset::MasqOneHot => Some(AgentId::OneHot),
            _ => None,
        }
    }
}

/// How each MASQ agent's observation says which leg it is.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum AgentId {
    /// One number, `l / 3` for leg `l` (the paper's "one-hot encoding in
    /// R¹" read as a scalar).
    Scalar,
    /// Four numbers, 1 at leg `l` and 0 elsewhere.
    OneHot,
}

/// Uniform observation noise, `±scale · level` per quantity, before the
/// observation scales (legged_gym's `noise_scales`), and optional Gaussian
/// noise on every slot (Bellegarda et al.).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ObsNoise {
    /// Add noise to the policy's observation (never to the critic's).
    pub enabled: bool,
    /// Multiplier on every scale.
    pub level: f32,
    /// Base linear velocity (m/s).
    pub lin_vel: f32,
    /// Base angular velocity (rad/s).
    pub ang_vel: f32,
    /// Projected gravity.
    pub gravity: f32,
    /// Joint angles (rad).
    pub dof_pos: f32,
    /// Joint rates (rad/s).
    pub dof_vel: f32,
    /// Standard deviation of Gaussian noise added to every slot of the
    /// policy observation as it is fed (Bellegarda: 0.05); 0 = none.
    pub gaussian_std: f32,
}

impl Default for ObsNoise {
    fn default() -> Self {
        Self {
            enabled: true,
            level: 1.0,
            lin_vel: 0.1,
            ang_vel: 0.2,
            gravity: 0.05,
            dof_pos: 0.01,
            dof_vel: 1.5,
            gaussian_std: 0.0,
        }
    }
}

/// Observations of the policy and the critic.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ObsConfig {
    /// Which observation.
    pub preset: ObsPreset,
    /// Scales per quantity.
    pub scales: ObsScales,
    /// Noise on the policy's observation.
    pub noise: ObsNoise,
    /// Append the env's physical parameters (friction, restitution, motor
    /// strength, mass scale, payload mass and offset: 8 values) to the
    /// critic's noise-free observation.
    pub privileged: bool,
    /// Append the privileged `d_t` (see
    /// [`Randomization::privileged_policy_fields`](super::randomization::Randomization::privileged_policy_fields):
    /// 11 values, each scaled to `[−1, 1]` over its randomisation range,
    /// noise-free) to the policy's observation, after its history: what a
    /// teacher's encoder (`ppo.policy = "teacher"`) reads, and a student's
    /// regression target.
    pub privileged_policy: bool,
    /// Terrain heights around the base, appended to both observations.
    pub height_scan: HeightScanConfig,
    /// The policy sees its last this many observations side by side,
    /// oldest first (Isaac Lab's `history_length`; 0 or 1: the current one
    /// only). A reset env's history is filled with its first observation.
    /// The critic sees the current observation.
    pub history_length: usize,
}

impl Default for ObsConfig {
    fn default() -> Self {
        Self {
            preset: ObsPreset::LeggedGym,
            scales: ObsScales::default(),
            noise: ObsNoise::default(),
            privileged: false,
            privileged_policy: false,
            height_scan: HeightScanConfig::default(),
            history_length: 0,
        }
    }
}

/// How a policy observation `[N, history + frame + privileged]` is laid
/// out: the previous frames (oldest first), the current frame `x_t`, then
/// the privileged `d_t` when `privileged_policy` is on.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default, Serialize, Deserialize)]
pub struct PolicyLayout {
    /// Columns of the frames before the current one (`(h − 1) · frame`).
    pub history: usize,
    /// Columns of the current frame.
    pub frame: usize,
    /// Columns of `d_t` at the end (0 without `privileged_policy`).
    pub privileged: usize,
}

impl PolicyLayout {
    /// A policy observation of one frame and nothing else.
    pub fn plain(width: usize) -> Self {
        Self {
            history: 0,
            frame: width,
            privileged: 0,
        }
    }

    /// The whole width.
    pub fn width(&self) -> usize {
        self.history + self.frame + self.privileged
    }
}
