//! The task's configuration: everything a [`VecEnv`](crate::task::VecEnv)
//! is built from (robot, envs, terrain, physics, control, initial states,
//! commands and their curriculum, gaits, observations, rewards, episode
//! ends, domain randomisation). The run's `Config` composes it with the
//! learner's settings; in a TOML file its keys are the top-level keys
//! beside `[ppo]` and `[runner]`.

use std::collections::BTreeMap;

use serde::{Deserialize, Deserializer, Serialize};

use crate::physics::SimParams;
use crate::task::command_curriculum::CommandCurriculumConfig;
use crate::task::reference_gait::ReferenceConfig;
use crate::task::terrain_levels::TerrainLevelsConfig;
use crate::task::{
    ActionSpace, CartesianConfig, CommandRanges, GaitConfig, InitNoise, ObsConfig, Randomization,
    RewardTerm, TerminationLimits,
};
use crate::terrain::TerrainPreset;

/// What the task layer is built from (a run config's top-level keys but
/// `ppo` and `runner`).
#[derive(Clone, Debug, PartialEq)]
pub struct EnvConfig {
    /// Robot name in robots/ or a URDF path.
    pub robot: String,
    /// Parallel envs.
    pub num_envs: usize,
    /// Seed of every random draw of the run.
    pub seed: u64,
    /// Ground under the envs.
    pub terrain: TerrainPreset,
    /// legged_gym's terrain curriculum over the grid's levels.
    pub terrain_curriculum: TerrainLevelsConfig,
    /// Physics step, substeps per policy step, gravity, contact model.
    pub sim: SimParams,
    /// How actions become joint targets.
    pub control: ControlConfig,
    /// Randomness of the initial states.
    pub init: InitNoise,
    /// Velocity command ranges.
    pub commands: CommandRanges,
    /// Margolis' adaptive curriculum over the (v_x, ω_z) commands.
    pub command_curriculum: CommandCurriculumConfig,
    /// Gait commands (MASQ's director) and their curriculum.
    pub gait: GaitConfig,
    /// Wang et al.'s CPG + RBFN reference the joint actions are residuals on.
    pub reference: ReferenceConfig,
    /// Observation preset, scales and noise.
    pub observations: ObsConfig,
    /// Reward terms and their constants.
    pub rewards: RewardConfig,
    /// Episode ends.
    pub terminations: TerminationLimits,
    /// Domain randomisation.
    pub randomization: Randomization,
}

impl Default for EnvConfig {
    fn default() -> Self {
        Self {
            robot: "a1".into(),
            num_envs: 4096,
            seed: 1,
            terrain: TerrainPreset::Flat,
            terrain_curriculum: TerrainLevelsConfig::default(),
            sim: SimParams::default(),
            control: ControlConfig::default(),
            init: InitNoise::default(),
            commands: CommandRanges::default(),
            command_curriculum: CommandCurriculumConfig::default(),
            gait: GaitConfig::default(),
            reference: ReferenceConfig::default(),
            observations: ObsConfig::default(),
            rewards: RewardConfig::default(),
            terminations: TerminationLimits::default(),
            randomization: Randomization::default(),
        }
    }
}

impl EnvConfig {
    /// Check what serde cannot: ranges, positivity, finiteness, and the
    /// combinations the task layer cannot run (errors name the key).
    pub fn validate(&self) -> Result<(), String> {
        let positive = positive_f32;
        if self.num_envs == 0 {
            return Err("key `num_envs` must be at least 1".into());
        }
        self.sim.validate()?;
        positive("control.action_scale", self.control.action_scale)?;
        positive("control.clip_actions", self.control.clip_actions)?;
        let e = self.control.effort_limit;
        if !(e.is_finite() && e >= 0.0) {
            return Err(format!(
                "key `control.effort_limit` must be a torque >= 0 N·m (0: the URDF's), got {e}"
            ));
        }
        self.control.cartesian.validate()?;
        if self.control.action_space == ActionSpace::Cartesian
            && self.randomization.joint_offset != [0.0, 0.0]
        {
            return Err(
                "key `randomization.joint_offset` (encoder calibration offsets) works with joint actions only; \
                 `control.action_space = \"cartesian\"` needs it [0, 0]"
                    .into(),
            );
        }
        positive("rewards.tracking_sigma", self.rewards.tracking_sigma)?;
        positive(
            "rewards.soft_dof_pos_limit",
            self.rewards.soft_dof_pos_limit,
        )?;
        positive("observations.scales.clip", self.observations.scales.clip)?;
        let g = self.observations.noise.gaussian_std;
        if !(g.is_finite() && g >= 0.0) {
            return Err(format!(
                "key `observations.noise.gaussian_std` must be finite and >= 0, got {g}"
            ));
        }
        for (term, s) in &self.rewards.scales {
            if !s.is_finite() {
                return Err(format!(
                    "key `rewards.scales.{}` must be finite",
                    term.name()
                ));
            }
        }
        if self.terminations.max_episode_steps < 1 {
            return Err("key `terminations.max_episode_steps` must be at least 1".into());
        }
        if self.terrain_curriculum.enabled && self.terrain.grid_shape().is_none() {
            return Err(format!(
                "key `terrain_curriculum.enabled` needs terrain = \"grid\", got {:?}",
                self.terrain
            ));
        }
        self.observations.height_scan.validate()?;
        if self.observations.history_length > 100 {
            return Err(format!(
                "key `observations.history_length` must be at most 100, got {}",
                self.observations.history_length
            ));
        }
        self.commands.validate()?;
        self.validate_gait()?;
        self.validate_reference()?;
        self.validate_command_curriculum()?;
        self.init.validate()?;
        self.randomization.validate()
    }

    /// The reference generator and what it needs: joint actions, and a
    /// `[gait]` (whose desired contacts the touch-down terms read) in step
    /// with it.
    fn validate_reference(&self) -> Result<(), String> {
        let r = &self.reference;
        r.validate()?;
        if !r.enabled {
            return Ok(());
        }
        let dt = self.policy_dt();
        if r.period < 4.0 * dt {
            return Err(format!(
                "key `reference.period` ({} s) must be at least 4 policy steps ({} s)",
                r.period,
                4.0 * dt
            ));
        }
        // Explicit Euler on the oscillator's radius is stable for α h < 1
        // (h = dt / 10); half of it keeps the approach monotone.
        if r.convergence * dt / 10.0 > 0.5 {
            return Err(format!(
                "key `reference.convergence` ({} 1/s) is too fast for the policy step: at most {} 1/s",
                r.convergence,
                5.0 / dt
            ));
        }
        if self.control.action_space != ActionSpace::Joint {
            return Err("key `reference.enabled` needs `control.action_space = \"joint\"`".into());
        }
        let g = &self.gait;
        let f = 1.0 / r.period;
        let agrees = g.curriculum == [r.gait]
            && g.frequency.iter().all(|k| (k - f).abs() <= 1e-4 * f)
            && (g.duration - r.duty).abs() <= 1e-6;
        if g.enabled && !agrees {
            return Err(format!(
                "keys `[gait]` and `[reference]` disagree: with both on, `gait.curriculum` must be [\"{}\"], \
                 `gait.frequency` [{f}, {f}] (1 / reference.period) and `gait.duration` {} (reference.duty)",
                format!("{:?}", r.gait).to_lowercase(),
                r.duty
            ));
        }
        Ok(())
    }

    /// The command curriculum and what it needs.
    fn validate_command_curriculum(&self) -> Result<(), String> {
        let c = &self.command_curriculum;
        if !c.enabled {
            return Ok(());
        }
        c.build()?;
        if self.commands.heading_command {
            return Err(
                "key `command_curriculum.enabled` commands ω_z directly: set `commands.heading_command = false`"
                    .into(),
            );
        }
        let episode = self.terminations.max_episode_steps as f32 * self.policy_dt();
        if self.commands.resampling_time < episode {
            return Err(format!(
                "key `command_curriculum.enabled` draws one command per episode: `commands.resampling_time` \
                 ({} s) must be at least the episode ({episode} s)",
                self.commands.resampling_time
            ));
        }
        for t in [RewardTerm::TrackingLinVel, RewardTerm::TrackingAngVel] {
            if self.rewards.scales.get(&t).is_none_or(|s| *s <= 0.0) {
                return Err(format!(
                    "key `command_curriculum.enabled` scores episodes by `rewards.scales.{}`, which must be positive",
                    t.name()
                ));
            }
        }
        Ok(())
    }

    /// The gait section and what needs it.
    fn validate_gait(&self) -> Result<(), String> {
        self.gait.validate()?;
        positive_f32("rewards.gait_vel_sigma", self.rewards.gait_vel_sigma)?;
        let s = self.rewards.exp_negative_sigma;
        if !(s.is_finite() && s >= 0.0) {
            return Err(format!(
                "key `rewards.exp_negative_sigma` must be >= 0 (0 = off), got {s}"
            ));
        }
        let obs = &self.observations;
        let needs_gait = [
            RewardTerm::RaibertHeuristic,
            RewardTerm::TrackingContactsShapedVel,
            RewardTerm::WangTouchdown,
        ];
        if !self.gait.enabled {
            if obs.preset.is_masq() {
                return Err(format!(
                    "key `observations.preset = {:?}` needs `gait.enabled = true` (the gait director)",
                    obs.preset
                ));
            }
            for t in needs_gait {
                if self.rewards.scales.get(&t).is_some_and(|s| *s != 0.0) {
                    return Err(format!(
                        "key `rewards.scales.{}` needs `gait.enabled = true`",
                        t.name()
                    ));
                }
            }
        }
        if obs.preset.is_masq() && (obs.height_scan.enabled || obs.history_length > 1) {
            return Err(
                "the MASQ observations take no `observations.height_scan` and no `history_length` > 1"
                    .into(),
            );
        }
        Ok(())
    }

    /// Policy step (s): physics step × substeps.
    pub fn policy_dt(&self) -> f32 {
        self.sim.dt * self.sim.decimation as f32
    }
}

/// How actions become targets: joint positions `q* = q_stand + action_scale
/// · clip(a, ±clip_actions)` under joint PD, or Cartesian foot positions
/// under Cartesian PD (`action_space = "cartesian"`).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ControlConfig {
    /// Joint or Cartesian foot-position actions.
    pub action_space: ActionSpace,
    /// Radians per unit action (legged_gym: 0.25; joint actions).
    pub action_scale: f32,
    /// Actions are clipped to ± this (Cartesian actions then to ±1).
    pub clip_actions: f32,
    /// Policy steps between an action and its use by the actuators (0 =
    /// applied at once); a latency randomisation for sim-to-real.
    pub action_delay_steps: usize,
    /// Foot ranges and gains of the Cartesian action space.
    pub cartesian: CartesianConfig,
    /// Every joint's effort limit (N·m) in place of the URDF's, e.g. a
    /// paper's motor limit; 0 keeps the URDF's.
    pub effort_limit: f32,
    /// Joint PD position gains (N·m/rad) by joint-name fragment, as
    /// legged_gym's `control.stiffness`: a joint takes the value of the
    /// longest key its URDF name contains; others keep the robot's `kp`.
    pub stiffness: BTreeMap<String, f32>,
    /// Joint PD velocity gains (N·m·s/rad) by joint-name fragment, as
    /// `stiffness`; others keep the robot's `kd`.
    pub damping: BTreeMap<String, f32>,
    /// Keep the robot's DC-motor torque–speed curve (its TOML's `[motor]`);
    /// false leaves only the effort limit (a paper's ideal motor).
    pub dc_motor: bool,
}

impl Default for ControlConfig {
    fn default() -> Self {
        Self {
            action_space: ActionSpace::Joint,
            action_scale: 0.25,
            clip_actions: 100.0,
            action_delay_steps: 0,
            cartesian: CartesianConfig::default(),
            effort_limit: 0.0,
            stiffness: BTreeMap::new(),
            damping: BTreeMap::new(),
            dc_motor: true,
        }
    }
}

/// Reward terms (scales per second of policy time: multiplied by the policy
/// step) and their constants.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct RewardConfig {
    /// Scale per term; a file's table is merged over the defaults, so
    /// `torques = 0.0` switches a default term off.
    #[serde(deserialize_with = "merge_scales")]
    pub scales: BTreeMap<RewardTerm, f32>,
    /// Width of the tracking kernels (legged_gym: 0.25).
    pub tracking_sigma: f32,
    /// Target base height above the terrain under the base for
    /// `base_height` and `base_height_abs` (m).
    pub base_height_target: f32,
    /// Soft joint limits as a fraction of the URDF range, about its middle.
    pub soft_dof_pos_limit: f32,
    /// Clip the total (termination excepted) at zero.
    pub only_positive_rewards: bool,
    /// When positive, the total (termination excepted) is the positive
    /// terms' sum times `exp(negative terms' sum / σ)` (walk-these-ways'
    /// `only_positive_rewards_ji22_style`, σ = 0.02 there; sums of the
    /// dt-scaled values); 0 = off. Replaces `only_positive_rewards`.
    pub exp_negative_sigma: f32,
    /// Width σ_gv of `tracking_contacts_shaped_vel` ((m/s)²; walk-these-ways: 0.5).
    pub gait_vel_sigma: f32,
}

/// legged_gym's A1 reward scales (`LeggedRobotCfg` with `A1RoughCfg`'s
/// overrides).
fn default_scales() -> BTreeMap<RewardTerm, f32> {
    use RewardTerm::*;
    BTreeMap::from([
        (TrackingLinVel, 1.0),
        (TrackingAngVel, 0.5),
        (LinVelZ, -2.0),
        (AngVelXy, -0.05),
        (Torques, -0.0002),
        (DofAcc, -2.5e-7),
        (FeetAirTime, 1.0),
        (Collision, -1.0),
        (ActionRate, -0.01),
        (DofPosLimits, -10.0),
    ])
}

fn merge_scales<'de, D: Deserializer<'de>>(d: D) -> Result<BTreeMap<RewardTerm, f32>, D::Error> {
    let mut scales = default_scales();
    scales.extend(BTreeMap::<RewardTerm, f32>::deserialize(d)?);
    Ok(scales)
}

impl Default for RewardConfig {
    fn default() -> Self {
        Self {
            scales: default_scales(),
            tracking_sigma: 0.25,
            base_height_target: 0.25,
            soft_dof_pos_limit: 0.9,
            only_positive_rewards: true,
            exp_negative_sigma: 0.0,
            gait_vel_sigma: 0.5,
        }
    }
}

fn positive_f32(key: &str, v: f32) -> Result<(), String> {
    if v.is_finite() && v > 0.0 {
        Ok(())
    } else {
        Err(format!("key `{key}` must be a positive number, got {v}"))
    }
}
