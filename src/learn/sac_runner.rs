//! The off-policy training loop (SAC): every vectorised env step's `N`
//! transitions go into the replay buffer; after `learning_starts` env steps
//! of uniform random actions, `updates_per_step` gradient steps follow each
//! vectorised step. An iteration is `num_steps_per_env` vectorised steps.

use std::time::Instant;

use burn::tensor::{Device, Distribution, Tensor};

use super::checkpoint::CheckpointState;
use super::environment::Environment;
use super::ppo::UpdateStats;
use super::ppo_config::Algorithm;
use super::reference_evaluation::{ReferenceSearch, SearchReport};
use super::replay_buffer::{ReplayBuffer, Transitions};
use super::sac::{Sac, SacStats};
use super::sac_config::SacConfig;
use super::teacher_student::PolicyKind;
use crate::rng::Rng;

/// SAC and its environment.
pub struct SacTrainer<E: Environment> {
    /// The environment.
    pub env: E,
    /// The learner.
    pub sac: Sac,
    /// Transitions collected (on the env's device).
    pub buffer: ReplayBuffer,
    /// Iterations completed.
    pub iteration: usize,
    /// Seed of the run.
    pub seed: u64,
    /// Act at random until this many env steps have been run (0 after a
    /// resume: the restored policy collects).
    pub random_steps: usize,
    /// Wang et al.'s reference optimiser, with `reference.search` on.
    pub search: Option<ReferenceSearch>,
    /// The searches run since the last [`Self::take_searches`].
    pub searches: Vec<SearchReport>,
    obs: Tensor<2>,
}

impl<E: Environment> SacTrainer<E> {
    /// Fresh networks and an empty buffer for `env`; resets the env.
    pub fn new(mut env: E, cfg: &SacConfig, seed: u64) -> Self {
        let device = env.device();
        device.seed(seed);
        let sac = Sac::new(cfg, env.num_obs(), env.num_actions(), &device);
        let buffer = ReplayBuffer::new(cfg.buffer_size, env.num_obs(), env.num_actions(), &device);
        let (obs, _) = env.reset();
        Self {
            env,
            sac,
            buffer,
            iteration: 0,
            seed,
            random_steps: cfg.learning_starts,
            search: None,
            searches: Vec::new(),
            obs,
        }
    }

    /// The env's snapshot followed by the current observations.
    pub fn snapshot(&self) -> Vec<Tensor<2>> {
        let mut v = self.env.snapshot();
        v.push(self.obs.clone());
        v
    }

    /// Restore a [`Self::snapshot`].
    pub fn restore(&mut self, mut v: Vec<Tensor<2>>) -> Result<(), String> {
        match v.pop() {
            Some(obs) if obs.dims() == self.obs.dims() => {
                self.env.restore(v)?;
                self.obs = obs;
                Ok(())
            }
            _ => Err("env snapshot has other observation shapes".into()),
        }
    }

    /// Env steps run so far (all envs together).
    pub fn env_steps(&self) -> usize {
        self.iteration * self.env.num_envs() * self.sac.cfg.num_steps_per_env
    }

    /// Whether the buffer holds enough to learn from:
    /// `max(learning_starts, batch_size)` transitions (or a full buffer).
    pub fn ready(&self) -> bool {
        let c = &self.sac.cfg;
        self.buffer.len() >= c.learning_starts.max(c.batch_size).min(c.buffer_size)
    }

    /// Actions `[N, A]` for the current observations: uniform in [−1, 1]
    /// during the random phase, else sampled from the policy.
    fn actions(&self, steps: usize) -> Tensor<2> {
        let n = self.env.num_envs();
        if steps < self.random_steps {
            let d = self.env.device();
            return Tensor::random(
                [n, self.env.num_actions()],
                Distribution::Uniform(-1.0, 1.0),
                &d,
            );
        }
        self.sac.inference().sample(self.obs.clone()).0
    }

    /// One vectorised env step into the buffer. A time-out's next
    /// observation is the current one (the env has already reset it), so
    /// its target bootstraps `V(s)`: rsl_rl's time-out bootstrap.
    fn collect(&mut self, steps: usize) {
        let actions = self.actions(steps);
        let r = self.env.step(actions.clone());
        let n = self.env.num_envs();
        let w = self.env.num_obs();
        let timed_out = r.timed_out.reshape([n, 1]).expand([n, w]);
        let next_obs = r.obs.clone().mask_where(timed_out, self.obs.clone());
        self.buffer.push(&Transitions {
            obs: self.obs.clone(),
            actions,
            rewards: r.rewards.reshape([n, 1]),
            next_obs,
            terminated: r.terminated.float().reshape([n, 1]),
        });
        self.obs = r.obs;
    }

    /// `num_steps_per_env` vectorised steps, each followed (once the
    /// buffer is ready) by `updates_per_step` gradient steps.
    pub fn iterate(&mut self) -> super::runner::IterationStats {
        let device: Device = self.env.device();
        let mut rng = super::runner::seed_iteration(&device, self.seed, self.iteration);
        let c = self.sac.cfg.clone();
        let (mut sim, mut learn) = (0.0, 0.0);
        let t0 = Instant::now();
        self.search_if_due(&mut rng);
        sim += t0.elapsed().as_secs_f64();
        let mut sum = SacStats::default();
        let mut updates = 0usize;
        for t in 0..c.num_steps_per_env {
            let t0 = Instant::now();
            self.collect(self.env_steps() + t * self.env.num_envs());
            sim += t0.elapsed().as_secs_f64();
            if !self.ready() {
                continue;
            }
            let t1 = Instant::now();
            for _ in 0..c.updates_per_step {
                let s = self.sac.update(&self.buffer.sample(c.batch_size, &mut rng));
                sum = SacStats {
                    critic_loss: sum.critic_loss + s.critic_loss,
                    actor_loss: sum.actor_loss + s.actor_loss,
                    entropy: sum.entropy + s.entropy,
                    alpha: s.alpha,
                    std: sum.std + s.std,
                };
                updates += 1;
            }
            learn += t1.elapsed().as_secs_f64();
        }
        let k = updates.max(1) as f32;
        let nan = |v: f32| if updates == 0 { f32::NAN } else { v / k };
        self.iteration += 1;
        super::runner::IterationStats {
            iteration: self.iteration,
            env_steps: self.env.num_envs() * c.num_steps_per_env,
            sim_seconds: sim,
            learn_seconds: learn,
            update: UpdateStats {
                value_loss: nan(sum.critic_loss),
                surrogate_loss: nan(sum.actor_loss),
                entropy: nan(sum.entropy),
                kl: f32::NAN,
                learning_rate: c.learning_rate,
                noise_std: nan(sum.std),
                adaptation_loss: f32::NAN,
                alpha: if updates == 0 { f32::NAN } else { sum.alpha },
            },
            episodes: self.env.take_episode_log(),
        }
    }

    /// Run the reference search if one is due: the frozen policy scores
    /// the candidates, their rollouts go into the buffer, and every env
    /// takes the best path.
    fn search_if_due(&mut self, rng: &mut Rng) {
        let steps = self.env_steps();
        let Some(s) = self.search.as_mut().filter(|s| s.due(steps)) else {
            return;
        };
        let (report, transitions) = s.run(&self.sac.inference(), steps, rng);
        for t in &transitions {
            self.buffer.push(t);
        }
        // The best genome scored a finite fitness, so its path was fitted
        // (an unreachable one scores −∞, and the incumbent was checked at
        // start or resume).
        self.env
            .set_reference_markers(&report.result.genome)
            .expect("the search's best path was fitted in its evaluation");
        self.searches.push(report);
    }

    /// The searches run since the last call.
    pub fn take_searches(&mut self) -> Vec<SearchReport> {
        std::mem::take(&mut self.searches)
    }

    /// The scalars of a checkpoint of this run.
    pub fn checkpoint_state(&self) -> CheckpointState {
        CheckpointState {
            iteration: self.iteration,
            learning_rate: self.sac.cfg.learning_rate,
            num_obs: self.env.num_obs(),
            num_critic_obs: self.env.num_critic_obs(),
            num_actions: self.env.num_actions(),
            normalizers: None,
            policy: PolicyKind::Plain,
            algorithm: Algorithm::Sac,
            reference_genome: self.search.as_ref().map(|s| s.genome.clone()),
            reference_next_update: self.search.as_ref().map(|s| s.next_update),
            value_norm: None,
        }
    }
}
