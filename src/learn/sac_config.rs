//! SAC's settings (`[sac]` of a run config, used with `ppo.algorithm =
//! "sac"`): Wang et al.'s Table 4 where it gives a value, Stable-Baselines3's
//! and CleanRL's defaults where it does not.

use serde::{Deserialize, Serialize};

/// SAC hyper-parameters.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct SacConfig {
    /// Transitions per gradient step (Table 4: 256).
    pub batch_size: usize,
    /// Env steps (all envs together) of uniform random actions before the
    /// first update (Table 4's "initial steps": 10,000).
    pub learning_starts: usize,
    /// Replay buffer capacity in transitions (Table 4: 10⁶).
    pub buffer_size: usize,
    /// Adam learning rate of the actor, the critics and α (Table 4: 3e-4).
    pub learning_rate: f64,
    /// Entropy temperature α (Table 4: 0.2), the initial one with `autotune`.
    pub alpha: f32,
    /// Learn α towards the entropy target `−num_actions` (SB3's
    /// `ent_coef = "auto"`; the paper keeps 0.2).
    pub autotune: bool,
    /// Discount γ (Table 4: 0.99).
    pub gamma: f32,
    /// Polyak rate of the target critics (SB3: 0.005; not in the paper).
    pub tau: f32,
    /// Hidden widths of the actor and of each critic (Table 4: 2 × 256).
    pub hidden_dims: Vec<usize>,
    /// Vectorised env steps per iteration (one log line and metrics row).
    pub num_steps_per_env: usize,
    /// Gradient steps per vectorised env step (SB3's `gradient_steps` with
    /// `train_freq = 1`; with N envs, N transitions arrive per step).
    pub updates_per_step: usize,
}

impl Default for SacConfig {
    fn default() -> Self {
        Self {
            batch_size: 256,
            learning_starts: 10_000,
            buffer_size: 1_000_000,
            learning_rate: 3e-4,
            alpha: 0.2,
            autotune: false,
            gamma: 0.99,
            tau: 0.005,
            hidden_dims: vec![256, 256],
            num_steps_per_env: 24,
            updates_per_step: 1,
        }
    }
}

impl SacConfig {
    /// Reject values SAC cannot run with, naming the key.
    pub fn validate(&self) -> Result<(), String> {
        let counts = [
            ("batch_size", self.batch_size),
            ("buffer_size", self.buffer_size),
            ("num_steps_per_env", self.num_steps_per_env),
            ("updates_per_step", self.updates_per_step),
        ];
        for (k, v) in counts {
            if v == 0 {
                return Err(format!("key `sac.{k}` must be at least 1"));
            }
        }
        if self.hidden_dims.is_empty() || self.hidden_dims.contains(&0) {
            return Err("key `sac.hidden_dims` must list widths of at least 1".into());
        }
        let pos = [
            ("learning_rate", self.learning_rate as f32),
            ("alpha", self.alpha),
        ];
        for (k, v) in pos {
            if !(v.is_finite() && v > 0.0) {
                return Err(format!("key `sac.{k}` must be positive, got {v}"));
            }
        }
        for (k, v) in [("gamma", self.gamma), ("tau", self.tau)] {
            if !(v.is_finite() && (0.0..=1.0).contains(&v)) {
                return Err(format!("key `sac.{k}` must be in [0, 1], got {v}"));
            }
        }
        Ok(())
    }
}
