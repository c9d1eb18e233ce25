//! The fitness of reference paths for Wang et al.'s optimiser, measured in
//! one batched rollout: candidate `c` drives envs `c·m … c·m + m − 1` of an
//! evaluation env of its own (`m = reference.envs_per_candidate`), the
//! frozen policy acts (sampled, Algorithm 2's `π(s) + ε`), and a
//! candidate's fitness is the mean over its envs of the reward summed until
//! each env's first episode end (or `reference.eval_steps`). Every
//! transition of the rollout can go into SAC's replay buffer (the paper's
//! shared buffer).

use burn::tensor::{Bool, Tensor};

use super::reference_search::{search, SearchResult, SearchSize};
use super::replay_buffer::Transitions;
use super::sac::SacActor;
use crate::gpu::Selected;
use crate::rng::Rng;
use crate::task::{EnvConfig, ReferenceConfig, VecEnv};

/// The optimiser's schedule, evaluation env and current best genome.
pub struct ReferenceSearch {
    cfg: ReferenceConfig,
    env: VecEnv,
    /// The genome in use (`2k` marker offsets, m).
    pub genome: Vec<f32>,
    /// Env steps of training at which the next search runs.
    pub next_update: usize,
}

/// What one search did, for the run's log.
#[derive(Clone, Debug, PartialEq)]
pub struct SearchReport {
    /// Training env steps when it ran.
    pub env_steps: usize,
    /// The search's best genome and fitness.
    pub result: SearchResult,
    /// The previous genome's fitness in the same search (generation 0).
    pub incumbent_fitness: f32,
    /// Env steps the evaluations took.
    pub eval_env_steps: usize,
}

impl ReferenceSearch {
    /// The optimiser of `env_cfg.reference` (whose `search` is not `none`)
    /// on `device`, starting from the initial path.
    pub fn new(env_cfg: &EnvConfig, device: &Selected) -> Result<Self, String> {
        let cfg = env_cfg.reference.clone();
        let mut e = env_cfg.clone();
        e.num_envs = cfg.population * cfg.envs_per_candidate;
        let env = VecEnv::new(&e, device)?;
        Ok(Self {
            genome: vec![0.0; 2 * cfg.markers],
            next_update: cfg.first_update,
            cfg,
            env,
        })
    }

    /// Continue a run from its checkpoint: the genome in use and the time
    /// of the next search. An error if the genome does not fit this config
    /// (another marker count, or a path out of a leg's reach).
    pub fn resume(&mut self, genome: Vec<f32>, next_update: usize) -> Result<(), String> {
        if genome.len() != 2 * self.cfg.markers {
            return Err(format!(
                "the checkpoint's reference genome has {} offsets but `reference.markers = {}` needs {}",
                genome.len(),
                self.cfg.markers,
                2 * self.cfg.markers
            ));
        }
        let gen = self.env.reference_gait.as_ref().expect("a reference env");
        gen.fit(&pairs(&genome))
            .map_err(|e| format!("the checkpoint's reference genome: {e}"))?;
        self.genome = genome;
        self.next_update = next_update;
        Ok(())
    }

    /// Whether a search is due at `env_steps`.
    pub fn due(&self, env_steps: usize) -> bool {
        env_steps >= self.next_update
    }

    /// Run one search from the current genome under `actor`; the genome
    /// becomes the best found. Returns the report and the evaluation
    /// rollouts' transitions.
    pub fn run(
        &mut self,
        actor: &SacActor,
        env_steps: usize,
        rng: &mut Rng,
    ) -> (SearchReport, Vec<Transitions>) {
        let size = SearchSize {
            population: self.cfg.population,
            generations: self.cfg.generations,
            sigma: self.cfg.sigma,
            max_offset: self.cfg.max_offset,
        };
        let mut transitions = Vec::new();
        let mut incumbent_fitness = f32::NAN;
        let incumbent = self.genome.clone();
        let method = self.cfg.search;
        let mut evaluate = |pop: &[Vec<f32>]| {
            let fit = self.evaluate(actor, pop, &mut transitions);
            if incumbent_fitness.is_nan() {
                incumbent_fitness = fit[0];
            }
            fit
        };
        let result = search(method, size, &incumbent, &mut evaluate, rng);
        self.genome = result.genome.clone();
        self.next_update += self.cfg.update_interval.max(1);
        let eval_env_steps = result.evaluations * self.cfg.envs_per_candidate * self.cfg.eval_steps;
        let report = SearchReport {
            env_steps,
            result,
            incumbent_fitness,
            eval_env_steps,
        };
        (report, transitions)
    }

    /// Fitness of each genome of `pop`; appends the rollout's transitions
    /// (when `share_replay`). A genome whose path a leg cannot reach scores
    /// −∞ (its envs run the first genome's path).
    fn evaluate(
        &mut self,
        actor: &SacActor,
        pop: &[Vec<f32>],
        transitions: &mut Vec<Transitions>,
    ) -> Vec<f32> {
        let m = self.cfg.envs_per_candidate;
        let gen = self.env.reference_gait.as_ref().expect("a reference env");
        let fits: Vec<Option<Vec<f32>>> = pop.iter().map(|g| gen.fit(&pairs(g)).ok()).collect();
        let fallback = fits.iter().flatten().next().cloned().unwrap_or_else(|| {
            gen.fit(&pairs(&self.genome))
                .expect("the incumbent path was fitted before")
        });
        let per_env: Vec<&[f32]> = (0..pop.len() * m)
            .map(|e| fits[e / m].as_deref().unwrap_or(&fallback))
            .collect();
        self.env
            .reference_gait
            .as_mut()
            .expect("a reference env")
            .set_weights(&per_env);
        let n = self.env.num_envs;
        let device = self.env.device.clone();
        let (mut obs, _) = self.env.reset();
        let mut ret = Tensor::<1>::zeros([n], &device);
        let mut ended = Tensor::<1, Bool>::full([n], false, &device);
        for _ in 0..self.cfg.eval_steps {
            let actions = actor.sample(obs.clone()).0;
            let r = self.env.step(actions.clone());
            // Only until an env's first episode end (masked, not
            // multiplied, so a later non-finite reward cannot leak in).
            ret = ret
                .clone()
                .mask_where(ended.clone().bool_not(), ret + r.rewards.clone());
            let done = r.terminated.clone().bool_or(r.timed_out.clone());
            ended = ended.bool_or(done);
            if self.cfg.share_replay {
                let w = self.env.num_obs;
                let timed_out = r.timed_out.clone().reshape([n, 1]).expand([n, w]);
                transitions.push(Transitions {
                    obs: obs.clone(),
                    actions,
                    rewards: r.rewards.clone().reshape([n, 1]),
                    next_obs: r.obs.clone().mask_where(timed_out, obs.clone()),
                    terminated: r.terminated.clone().float().reshape([n, 1]),
                });
            }
            obs = r.obs;
        }
        let ret: Vec<f32> = ret
            .into_data()
            .convert::<f32>()
            .try_to_vec::<f32>()
            .expect("f32");
        (0..pop.len())
            .map(|c| match fits[c] {
                Some(_) => ret[c * m..(c + 1) * m].iter().sum::<f32>() / m as f32,
                None => f32::NEG_INFINITY,
            })
            .map(|f| if f.is_finite() { f } else { f32::NEG_INFINITY })
            .collect()
    }
}

/// A genome `[dx₀, dz₀, dx₁, …]` as marker offsets.
pub fn pairs(genome: &[f32]) -> Vec<[f32; 2]> {
    genome.chunks_exact(2).map(|c| [c[0], c[1]]).collect()
}
