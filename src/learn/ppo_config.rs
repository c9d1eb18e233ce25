//! PPO's and MAPPO's settings (`[ppo]` of a run config): the algorithm,
//! rollout length, epochs and mini-batches, losses' coefficients, the
//! learning-rate schedule, the networks' sizes and memory.

use burn::tensor::Device;
use serde::{Deserialize, Serialize};

use super::actor_critic::{ActorCritic, ActorInput, MemoryShape};
use super::memory::RnnType;
use super::teacher_student::{LatentInput, PolicyKind};
use crate::task::PolicyLayout;

/// Learning-rate schedules.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Schedule {
    /// Keep the learning rate.
    Fixed,
    /// Divide by 1.5 when the KL exceeds twice the target, multiply by 1.5
    /// when it is under half of it (within 1e-5 … 1e-2).
    Adaptive,
}

/// Which learner trains the policy.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Algorithm {
    /// One agent: rsl_rl's PPO.
    #[default]
    Ppo,
    /// `num_agents` agents sharing one actor with a centralised critic of
    /// one value per agent (MASQ's MAPPO: [`ActorCritic::mappo`]).
    Mappo,
    /// Soft actor-critic with a replay buffer (Wang et al.'s learner; its
    /// settings are `[sac]`, and `[ppo]`'s other keys are unused).
    Sac,
}

/// PPO hyper-parameters; rsl_rl's / legged_gym's defaults.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct PpoConfig {
    /// Env steps per env per iteration.
    pub num_steps_per_env: usize,
    /// Passes over each rollout.
    pub num_learning_epochs: usize,
    /// Mini-batches per pass.
    pub num_mini_batches: usize,
    /// Ratio clip ε.
    pub clip_param: f32,
    /// Discount γ.
    pub gamma: f32,
    /// GAE λ.
    pub lam: f32,
    /// Weight of the value loss.
    pub value_loss_coef: f32,
    /// Weight of the entropy bonus.
    pub entropy_coef: f32,
    /// Initial learning rate.
    pub learning_rate: f64,
    /// Learning-rate schedule.
    pub schedule: Schedule,
    /// KL target of the adaptive schedule.
    pub desired_kl: f32,
    /// Global gradient-norm clip.
    pub max_grad_norm: f32,
    /// Clip the value update around the old values.
    pub use_clipped_value_loss: bool,
    /// Initial action noise std.
    pub init_noise_std: f32,
    /// Actor hidden widths.
    pub actor_hidden_dims: Vec<usize>,
    /// Critic hidden widths.
    pub critic_hidden_dims: Vec<usize>,
    /// Normalise both observations by running statistics (rsl_rl's
    /// `empirical_normalization`), updated on every rollout step.
    pub empirical_normalization: bool,
    /// Recurrent layers before the actor and the critic MLPs (rsl_rl's
    /// `ActorCriticRecurrent`): `none`, `gru` or `lstm`.
    pub rnn_type: RnnType,
    /// Width of each recurrent layer.
    pub rnn_hidden_dim: usize,
    /// Recurrent layers.
    pub rnn_num_layers: usize,
    /// `ppo` or `mappo`.
    pub algorithm: Algorithm,
    /// MAPPO's agents (4: one per leg).
    pub num_agents: usize,
    /// MAPPO: what each agent's row of the shared actor reads,
    /// `all_agents` (MASQ's concatenated R¹⁴⁰, its own block first) or
    /// `own` (its 35 numbers).
    pub mappo_actor_input: ActorInput,
    /// Learn values in units of running return statistics (MAPPO's
    /// `ValueNorm`, on by default in its reference implementation; rsl_rl's
    /// PPO has none).
    pub value_normalization: bool,
    /// `plain`, `teacher` (Margolis et al.'s encoder of `d_t` before the
    /// actor; needs `observations.privileged_policy`) or `student` (set by
    /// `pronk train --student-of`, not by hand).
    pub policy: PolicyKind,
    /// Hidden widths of a teacher's encoder `g_d` (ELU).
    pub encoder_hidden_dims: Vec<usize>,
    /// Width of the latent `z_t` that the encoder and the adaptation
    /// module output.
    pub latent_dim: usize,
    /// Hidden widths of a student's adaptation module `h_a` (ELU).
    pub adaptation_hidden_dims: Vec<usize>,
    /// Frames before `x_t` that a student's adaptation module reads (the
    /// paper's h = 15).
    pub adaptation_history: usize,
}

impl Default for PpoConfig {
    fn default() -> Self {
        Self {
            num_steps_per_env: 24,
            num_learning_epochs: 5,
            num_mini_batches: 4,
            clip_param: 0.2,
            gamma: 0.99,
            lam: 0.95,
            value_loss_coef: 1.0,
            entropy_coef: 0.01,
            learning_rate: 1e-3,
            schedule: Schedule::Adaptive,
            desired_kl: 0.01,
            max_grad_norm: 1.0,
            use_clipped_value_loss: true,
            init_noise_std: 1.0,
            actor_hidden_dims: vec![512, 256, 128],
            critic_hidden_dims: vec![512, 256, 128],
            empirical_normalization: false,
            rnn_type: RnnType::None,
            rnn_hidden_dim: 256,
            rnn_num_layers: 1,
            algorithm: Algorithm::Ppo,
            num_agents: 4,
            mappo_actor_input: ActorInput::AllAgents,
            value_normalization: false,
            policy: PolicyKind::Plain,
            encoder_hidden_dims: vec![256, 128],
            latent_dim: 8,
            adaptation_hidden_dims: vec![256, 128],
            adaptation_history: 15,
        }
    }
}

impl PpoConfig {
    /// Reject values PPO cannot run with, naming the key.
    pub fn validate(&self) -> Result<(), String> {
        let counts = [
            ("num_steps_per_env", self.num_steps_per_env),
            ("num_learning_epochs", self.num_learning_epochs),
            ("num_mini_batches", self.num_mini_batches),
            ("rnn_hidden_dim", self.rnn_hidden_dim),
            ("rnn_num_layers", self.rnn_num_layers),
            ("num_agents", self.num_agents),
            ("latent_dim", self.latent_dim),
            ("adaptation_history", self.adaptation_history),
        ];
        for (k, v) in counts {
            if v == 0 {
                return Err(format!("key `ppo.{k}` must be at least 1"));
            }
        }
        let unit = [("gamma", self.gamma), ("lam", self.lam)];
        for (k, v) in unit {
            if !(0.0..=1.0).contains(&v) {
                return Err(format!("key `ppo.{k}` must be in [0, 1], got {v}"));
            }
        }
        let pos = [
            ("clip_param", self.clip_param),
            ("learning_rate", self.learning_rate as f32),
            ("desired_kl", self.desired_kl),
            ("max_grad_norm", self.max_grad_norm),
            ("init_noise_std", self.init_noise_std),
        ];
        for (k, v) in pos {
            if !(v.is_finite() && v > 0.0) {
                return Err(format!("key `ppo.{k}` must be positive, got {v}"));
            }
        }
        let nonneg = [
            ("value_loss_coef", self.value_loss_coef),
            ("entropy_coef", self.entropy_coef),
        ];
        for (k, v) in nonneg {
            if !(v.is_finite() && v >= 0.0) {
                return Err(format!("key `ppo.{k}` must be >= 0, got {v}"));
            }
        }
        if self.policy != PolicyKind::Plain
            && (self.algorithm != Algorithm::Ppo || self.rnn_type != RnnType::None)
        {
            return Err(format!(
                "key `ppo.policy = \"{}\"` needs `ppo.algorithm = \"ppo\"` and `ppo.rnn_type = \"none\"`",
                self.policy.name()
            ));
        }
        Ok(())
    }

    /// Agents sharing the actor: 1 for PPO.
    pub fn agents(&self) -> usize {
        match self.algorithm {
            Algorithm::Ppo | Algorithm::Sac => 1,
            Algorithm::Mappo => self.num_agents,
        }
    }

    /// The networks these settings ask for, for envs of these widths and
    /// this policy observation (checked first with [`check_agent_split`]
    /// for MAPPO and [`PolicyKind::check_layout`] for a teacher or student).
    pub fn networks(
        &self,
        layout: PolicyLayout,
        num_critic_obs: usize,
        num_actions: usize,
        device: &Device,
    ) -> ActorCritic {
        let (a, c) = (&self.actor_hidden_dims, &self.critic_hidden_dims);
        let num_obs = layout.width();
        let latent = match self.policy {
            PolicyKind::Plain => None,
            PolicyKind::Teacher => Some(None),
            PolicyKind::Student => Some(Some(&self.adaptation_hidden_dims[..])),
        }
        .map(|adapt| {
            LatentInput::new(
                &layout,
                &self.encoder_hidden_dims,
                self.latent_dim,
                adapt,
                device,
            )
        });
        let actor_input = match &latent {
            Some(_) => layout.frame + self.latent_dim,
            None => num_obs,
        };
        match self.algorithm {
            // SAC builds its own networks (`Sac::new`); an actor-critic of
            // these widths only stands in where one is asked for.
            Algorithm::Ppo | Algorithm::Sac => ActorCritic {
                latent,
                ..ActorCritic::new(
                    actor_input,
                    num_critic_obs,
                    num_actions,
                    a,
                    c,
                    self.init_noise_std,
                    self.memory(),
                    device,
                )
            },
            Algorithm::Mappo => ActorCritic::mappo(
                num_obs,
                num_critic_obs,
                num_actions,
                self.num_agents,
                self.mappo_actor_input,
                a,
                c,
                self.init_noise_std,
                self.memory(),
                device,
            ),
        }
    }

    /// The recurrent layers these settings ask for.
    pub fn memory(&self) -> MemoryShape {
        match self.rnn_type {
            RnnType::None => MemoryShape::NONE,
            kind => MemoryShape {
                kind,
                hidden: self.rnn_hidden_dim,
                layers: self.rnn_num_layers,
            },
        }
    }
}
