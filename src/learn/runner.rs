//! The on-policy training loop (rsl_rl's `OnPolicyRunner`): collect a
//! rollout with the inference copy of the networks, bootstrap time-outs,
//! compute advantages, update, log; for a student, its rollouts and the
//! adaptation module's regression.

use std::time::Instant;

use burn::tensor::{Device, Tensor};
use serde::{Deserialize, Serialize};

use super::actor_critic::Hidden;
use super::checkpoint::CheckpointState;
use super::environment::Environment;
use super::normalizer::Normalizer;
use super::ppo::{Ppo, UpdateStats};
use super::ppo_config::PpoConfig;
use super::rollout_storage::{RolloutStorage, Transition};
use super::teacher_student::PolicyKind;
use crate::rng::Rng;
use crate::task::EpisodeLog;

/// Run length and checkpointing.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct RunnerConfig {
    /// Iterations to train.
    pub max_iterations: usize,
    /// Iterations between checkpoints (the last one is always saved).
    pub save_interval: usize,
}

impl Default for RunnerConfig {
    fn default() -> Self {
        Self {
            max_iterations: 1500,
            save_interval: 50,
        }
    }
}

/// What one iteration did.
#[derive(Clone, Debug, Serialize)]
pub struct IterationStats {
    /// Iterations completed, this one included.
    pub iteration: usize,
    /// Env steps of this iteration (`N · T`).
    pub env_steps: usize,
    /// Seconds collecting the rollout.
    pub sim_seconds: f64,
    /// Seconds in the update.
    pub learn_seconds: f64,
    /// The update's losses.
    pub update: UpdateStats,
    /// Episodes that ended during the rollout.
    pub episodes: EpisodeLog,
}

impl IterationStats {
    /// Env steps per second over the whole iteration.
    pub fn steps_per_s(&self) -> f64 {
        self.env_steps as f64 / (self.sim_seconds + self.learn_seconds)
    }
}

/// Seed `device` for iteration `iteration` of a run of seed `seed` and
/// return the host generator of that iteration: every draw of an iteration
/// follows from (seed, iteration).
pub fn seed_iteration(device: &Device, seed: u64, iteration: usize) -> Rng {
    let s = seed
        .wrapping_mul(0x9E37_79B9)
        .wrapping_add(iteration as u64);
    device.seed(s);
    Rng::new(s)
}

/// The learner and its environment.
pub struct Trainer<E: Environment> {
    /// The environment.
    pub env: E,
    /// The learner.
    pub ppo: Ppo,
    /// Iterations completed.
    pub iteration: usize,
    /// Seed of the run.
    pub seed: u64,
    /// Running statistics of the policy and critic observations, when
    /// `empirical_normalization` is on.
    pub normalizers: Option<[Normalizer; 2]>,
    /// Recurrent states of the envs' policies (empty for feed-forward).
    pub hidden: Hidden,
    obs: Tensor<2>,
    critic_obs: Tensor<2>,
}

impl<E: Environment> Trainer<E> {
    /// Fresh networks for `env`; resets the env.
    pub fn new(mut env: E, cfg: &PpoConfig, seed: u64) -> Self {
        let device = env.device();
        device.seed(seed);
        let ppo = Ppo::new(
            cfg,
            env.policy_layout(),
            env.num_critic_obs(),
            env.num_actions(),
            &device,
        );
        let (obs, critic_obs) = env.reset();
        // MAPPO's agents share the actor's statistics: rows of one agent's
        // width (see `Normalizer`).
        let normalizers = cfg.empirical_normalization.then(|| {
            [
                Normalizer::new(env.num_obs() / cfg.agents(), &device),
                Normalizer::new(env.num_critic_obs(), &device),
            ]
        });
        let hidden = ppo.inference().initial_hidden(env.num_envs(), &device);
        Self {
            env,
            ppo,
            normalizers,
            hidden,
            iteration: 0,
            seed,
            obs,
            critic_obs,
        }
    }

    /// The (obs, critic obs, action) widths.
    pub fn sizes(&self) -> [usize; 3] {
        [
            self.env.num_obs(),
            self.env.num_critic_obs(),
            self.env.num_actions(),
        ]
    }

    /// The current observations, normalised when that is on (and, with
    /// `update`, folded into the statistics first).
    fn normalized(&mut self, update: bool) -> (Tensor<2>, Tensor<2>) {
        let (o, c) = (self.obs.clone(), self.critic_obs.clone());
        match &mut self.normalizers {
            Some([no, nc]) => {
                if update {
                    no.update(o.clone());
                    nc.update(c.clone());
                }
                (no.normalize(o), nc.normalize(c))
            }
            None => (o, c),
        }
    }

    /// The env's snapshot followed by the current observations and the
    /// recurrent states.
    pub fn snapshot(&self) -> Vec<Tensor<2>> {
        let mut v = self.env.snapshot();
        v.push(self.obs.clone());
        v.push(self.critic_obs.clone());
        v.extend(self.hidden.tensors());
        v
    }

    /// Restore a [`Self::snapshot`].
    pub fn restore(&mut self, mut v: Vec<Tensor<2>>) -> Result<(), String> {
        let mut hidden = self.hidden.clone();
        for s in [&mut hidden.critic, &mut hidden.actor]
            .into_iter()
            .flatten()
        {
            match v.pop() {
                Some(t) if t.dims() == s.dims() => *s = t,
                _ => return Err("env snapshot has other recurrent state shapes".into()),
            }
        }
        let (Some(critic_obs), Some(obs)) = (v.pop(), v.pop()) else {
            return Err("env snapshot is empty".into());
        };
        if obs.dims() != self.obs.dims() || critic_obs.dims() != self.critic_obs.dims() {
            return Err("env snapshot has other observation shapes".into());
        }
        self.env.restore(v)?;
        self.obs = obs;
        self.critic_obs = critic_obs;
        self.hidden = hidden;
        Ok(())
    }

    /// What a checkpoint after the current iteration records.
    pub fn checkpoint_state(&self) -> CheckpointState {
        let [num_obs, num_critic_obs, num_actions] = self.sizes();
        CheckpointState {
            iteration: self.iteration,
            learning_rate: self.ppo.learning_rate,
            num_obs,
            num_critic_obs,
            num_actions,
            normalizers: self
                .normalizers
                .as_ref()
                .map(|n| n.clone().map(|x| x.state())),
            policy: self.ppo.model.policy_kind(),
            algorithm: self.ppo.cfg.algorithm,
            reference_genome: None,
            reference_next_update: None,
            value_norm: self.ppo.value_norm.clone(),
        }
    }

    /// Collect one rollout and update once: PPO, or for a student the
    /// adaptation module's regression ([`Self::iterate_student`]).
    pub fn iterate(&mut self) -> IterationStats {
        let device: Device = self.env.device();
        let mut rng = seed_iteration(&device, self.seed, self.iteration);
        if self.ppo.model.policy_kind() == PolicyKind::Student {
            return self.iterate_student(&mut rng);
        }
        let c = self.ppo.cfg.clone();
        let t0 = Instant::now();
        let policy = self.ppo.inference();
        let mut storage = RolloutStorage::default();
        let hidden0 = self.hidden.clone();
        for _ in 0..c.num_steps_per_env {
            let (obs, critic_obs) = self.normalized(true);
            let (actions, log_probs, means) = policy.act(obs.clone(), &mut self.hidden);
            let values = self
                .ppo
                .values_in_return_units(policy.value(critic_obs.clone(), &mut self.hidden));
            let r = self.env.step(actions.clone());
            let n = r.rewards.dims()[0];
            let timed_out = r.timed_out.clone().float().reshape([n, 1]);
            let rewards =
                r.rewards.reshape([n, 1]) + values.clone() * timed_out.mul_scalar(c.gamma);
            let dones = r.terminated.bool_or(r.timed_out).float();
            self.hidden.reset(dones.clone());
            self.obs = r.obs;
            self.critic_obs = r.critic_obs;
            storage.push(Transition {
                obs,
                critic_obs,
                actions,
                means,
                log_probs,
                values,
                rewards,
                dones,
            });
        }
        let last_values = policy.value(self.normalized(false).1, &mut self.hidden.clone());
        let last_values = self.ppo.values_in_return_units(last_values);
        let mut batch = storage.finish(last_values, c.gamma, c.lam);
        batch.hidden = hidden0;
        let _ = device.sync();
        let sim_seconds = t0.elapsed().as_secs_f64();
        let t1 = Instant::now();
        let update = self.ppo.update(&batch, &mut rng);
        self.finish_iteration(sim_seconds, t1, update)
    }

    /// A student's iteration (RMA's phase 2, on-policy): run the student's
    /// deterministic action (the body's mean on `[x_t, ẑ_t]`, as it is
    /// deployed) for `num_steps_per_env` steps, then regress the adaptation
    /// module to the encoder's `z_t` on the observations it met
    /// ([`Ppo::update_adaptation`]).
    fn iterate_student(&mut self, rng: &mut Rng) -> IterationStats {
        let t0 = Instant::now();
        let policy = self.ppo.inference();
        let mut seen = Vec::with_capacity(self.ppo.cfg.num_steps_per_env);
        for _ in 0..self.ppo.cfg.num_steps_per_env {
            let (obs, _) = self.normalized(true);
            let actions = policy.act_inference(obs.clone(), &mut self.hidden);
            let r = self.env.step(actions);
            self.obs = r.obs;
            self.critic_obs = r.critic_obs;
            seen.push(obs);
        }
        let batch = Tensor::cat(seen, 0);
        let _ = self.env.device().sync();
        let sim_seconds = t0.elapsed().as_secs_f64();
        let t1 = Instant::now();
        let update = self.ppo.update_adaptation(&batch, rng);
        self.finish_iteration(sim_seconds, t1, update)
    }

    fn finish_iteration(
        &mut self,
        sim_seconds: f64,
        learn_start: Instant,
        update: UpdateStats,
    ) -> IterationStats {
        let learn_seconds = learn_start.elapsed().as_secs_f64();
        self.iteration += 1;
        IterationStats {
            iteration: self.iteration,
            env_steps: self.env.num_envs() * self.ppo.cfg.num_steps_per_env,
            sim_seconds,
            learn_seconds,
            update,
            episodes: self.env.take_episode_log(),
        }
    }
}
