//! rsl_rl's PPO: clipped surrogate, clipped value loss, entropy bonus,
//! mini-batches over epochs, Adam with global-norm clipping and the
//! adaptive-KL learning-rate schedule; with several agents, MAPPO: each
//! agent's PPO loss (surrogate, value, entropy) summed over agents (MASQ
//! eq. 7), from per-agent ratios, values and advantages.

use burn::optim::{AdamConfig, GradientsParams, ModuleOptimizer};
use burn::tensor::{Device, Int, Tensor, TensorData};
use serde::{Deserialize, Serialize};

use super::actor_critic::{ActorCritic, Sequences};
use super::gaussian::kl;
use super::grad_clip::{clip_global_norm, clip_two_groups};
use super::network_gradient::has_written_out_gradient;
use super::ppo_config::{PpoConfig, Schedule};
use super::ppo_gradient::{ppo_loss_gradients, shards_for, LossStats, MiniBatch, ShardInput};
use super::rollout_storage::Batch;
use super::value_norm::ValueNorm;
use crate::rng::Rng;
use crate::task::PolicyLayout;

/// The per-sample clipped objective as a loss, `max(−A·r, −A·clip(r, 1±ε))`.
fn clipped_terms<const D: usize>(ratio: Tensor<D>, advantages: Tensor<D>, clip: f32) -> Tensor<D> {
    let unclipped = -advantages.clone() * ratio.clone();
    let clipped = -advantages * ratio.clamp(1.0 - clip, 1.0 + clip);
    unclipped.max_pair(clipped)
}

/// PPO's clipped surrogate loss `mean(max(−A·r, −A·clip(r, 1±ε)))` of
/// probability ratios `r` and advantages `A`, both `[B]`; `[1]`.
pub fn surrogate_loss(ratio: Tensor<1>, advantages: Tensor<1>, clip: f32) -> Tensor<1> {
    clipped_terms(ratio, advantages, clip).mean()
}

/// MAPPO's clipped objective summed over agents (MASQ eq. 7) as a loss:
/// `Σ_i mean_t max(−A·r, −A·clip(r, 1±ε))` of per-agent ratios and
/// advantages, both `[B, agents]`; `[1]`. With one agent, PPO's.
pub fn mappo_surrogate_loss(ratio: Tensor<2>, advantages: Tensor<2>, clip: f32) -> Tensor<1> {
    sum_of_agent_means(clipped_terms(ratio, advantages, clip))
}

/// `Σ_i mean_t x[t, i]` of `[B]` (one agent) or `[B, agents]`; `[1]`.
fn sum_of_agent_means<const D: usize>(x: Tensor<D>) -> Tensor<1> {
    x.mean_dim(0).sum()
}

/// The value loss: `mean(max((V − R)², (V_old + clip(V − V_old, ±ε) − R)²))`
/// when clipped, else `mean((V − R)²)`, over `[B]` or `[B, agents]`
/// (summed over agents, as the surrogate); result `[1]`.
pub fn value_loss<const D: usize>(
    values: Tensor<D>,
    old_values: Tensor<D>,
    returns: Tensor<D>,
    clip: Option<f32>,
) -> Tensor<1> {
    let plain = (values.clone() - returns.clone()).square();
    sum_of_agent_means(match clip {
        Some(c) => {
            let v_clip = old_values.clone() + (values - old_values).clamp(-c, c);
            plain.max_pair((v_clip - returns).square())
        }
        None => plain,
    })
}

/// Means over one update's mini-batches.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct UpdateStats {
    /// Value loss.
    pub value_loss: f32,
    /// Surrogate loss.
    pub surrogate_loss: f32,
    /// Policy entropy.
    pub entropy: f32,
    /// KL(old ‖ new).
    pub kl: f32,
    /// Learning rate after the update.
    pub learning_rate: f64,
    /// Mean action noise std.
    pub noise_std: f32,
    /// A student's adaptation loss `mean((ẑ − z)²)` (NaN for PPO).
    pub adaptation_loss: f32,
    /// SAC's entropy temperature α after the iteration's last update
    /// (NaN for PPO and MAPPO; checkpoints from before it read as NaN).
    #[serde(default = "nan")]
    pub alpha: f32,
}

fn nan() -> f32 {
    f32::NAN
}

/// The learner: networks (on the autodiff device), optimiser, schedule.
///
/// MAPPO's reference implementation has one Adam for the actor and one for
/// the critic, each clipping its own gradient norm. Adam's state is per
/// parameter and both run at the same learning rate, so one Adam over both
/// with the two gradients clipped apart ([`clip_two_groups`]) takes the
/// same steps; PPO clips them together, as rsl_rl.
pub struct Ppo {
    /// Hyper-parameters.
    pub cfg: PpoConfig,
    /// Networks, trainable.
    pub model: ActorCritic,
    /// Adam state.
    pub optim: ModuleOptimizer,
    /// Current learning rate.
    pub learning_rate: f64,
    /// Return statistics the critic learns in units of, with
    /// `value_normalization`.
    pub value_norm: Option<ValueNorm>,
}

fn scalar(t: Tensor<1>) -> f32 {
    t.into_data()
        .convert::<f32>()
        .try_to_vec::<f32>()
        .expect("f32")[0]
}

impl Ppo {
    /// Fresh networks for a policy observation laid out as `layout` and
    /// these sizes on `device` (made autodiff here).
    pub fn new(
        cfg: &PpoConfig,
        layout: PolicyLayout,
        num_critic_obs: usize,
        num_actions: usize,
        device: &Device,
    ) -> Self {
        let ad = device.clone().autodiff();
        let model = cfg.networks(layout, num_critic_obs, num_actions, &ad);
        Self {
            cfg: cfg.clone(),
            model,
            optim: AdamConfig::new().with_epsilon(1e-8).init(),
            learning_rate: cfg.learning_rate,
            value_norm: cfg.value_normalization.then(ValueNorm::default),
        }
    }

    /// Critic outputs `[B, A]` in return units (denormalised with value
    /// normalisation on).
    pub fn values_in_return_units(&self, values: Tensor<2>) -> Tensor<2> {
        match &self.value_norm {
            Some(vn) => vn.denormalize(values),
            None => values,
        }
    }

    /// Clip a mini-batch's gradients: MAPPO's actor and critic apart, PPO's
    /// together.
    fn clip(&self, grads: &mut GradientsParams) {
        let max = self.cfg.max_grad_norm;
        if self.model.mappo.is_some() {
            // The ids of the model as it is now: loading a checkpoint
            // replaces the parameters' ids with the saved ones.
            clip_two_groups(&self.model, grads, max, &self.model.critic_param_ids());
        } else {
            clip_global_norm(&self.model, grads, max);
        }
    }

    /// A copy of the networks without autodiff, for rollouts.
    pub fn inference(&self) -> ActorCritic {
        burn::module::Module::valid(&self.model)
    }

    /// Epochs of mini-batch updates on `batch`; `rng` orders the samples
    /// (a feed-forward policy) or the envs (a recurrent one, whose
    /// mini-batches are whole env sequences, as rsl_rl's). Every policy
    /// but an LSTM one takes the written-out gradient
    /// ([`ppo_loss_gradients`]; [`has_written_out_gradient`]), the others
    /// Burn's autodiff.
    pub fn update(&mut self, batch: &Batch, rng: &mut Rng) -> UpdateStats {
        let c = self.cfg.clone();
        let recurrent = self.model.is_recurrent();
        let written = has_written_out_gradient(&self.model);
        let b = batch.advantages.dims()[0];
        let n = b / batch.steps.max(1);
        let units = if recurrent { n } else { b };
        let mb = (units / c.num_mini_batches).max(1);
        let device = batch.advantages.device();
        let mut sums = [0.0f32; 4];
        let mut count = 0;
        // The noise std of the policy that collected the batch.
        let old_log_std = self.inference().log_std_row();
        let all = MiniBatch::whole(batch);
        for _ in 0..c.num_learning_epochs {
            let perm = permutation(units, rng);
            for k in 0..c.num_mini_batches {
                let part = &perm[(k * mb).min(units)..((k + 1) * mb).min(units)];
                if part.is_empty() {
                    continue;
                }
                let ints = |v: Vec<i64>| {
                    let len = v.len();
                    Tensor::<1, Int>::from_data(TensorData::new(v, [len]), &device)
                };
                let rows = if recurrent {
                    sequence_rows(part, batch.steps, n)
                } else {
                    part.to_vec()
                };
                // Value normalisation: fold the mini-batch's returns in,
                // then take targets and collected values in its units.
                if let Some(vn) = &mut self.value_norm {
                    vn.update(&all.returns.clone().select(0, ints(rows.clone())));
                }
                let vn = self.value_norm.clone();
                let pick = |rows: &[i64]| {
                    let mut m = all.select(ints(rows.to_vec()));
                    if let Some(vn) = &vn {
                        m.returns = vn.normalize(m.returns);
                        m.values = vn.normalize(m.values);
                    }
                    m
                };
                // A recurrent mini-batch's envs `envs` as sequences, time-major.
                let sequences = |envs: &[i64]| {
                    let rows = sequence_rows(envs, batch.steps, n);
                    let seq = Sequences {
                        steps: batch.steps,
                        hidden: batch.hidden.select(ints(envs.to_vec())),
                        dones: batch.dones.clone().select(0, ints(rows.clone())),
                    };
                    (pick(&rows), Some(seq))
                };
                let (mut grads, stats) = if written {
                    let size = part.len().div_ceil(shards_for(&device));
                    let shards: Vec<ShardInput> = part
                        .chunks(size)
                        .map(|p| match recurrent {
                            true => sequences(p),
                            false => (pick(p), None),
                        })
                        .collect();
                    ppo_loss_gradients(&self.inference(), &shards, &old_log_std, &c)
                } else if recurrent {
                    let (mb, seq) = sequences(part);
                    self.autodiff_loss_gradients(&mb, &old_log_std, seq.as_ref())
                } else {
                    self.autodiff_loss_gradients(&pick(&rows), &old_log_std, None)
                };
                let stats = stats
                    .into_data()
                    .convert::<f32>()
                    .try_to_vec::<f32>()
                    .expect("f32");
                let kl_mean = stats[3];
                if c.schedule == Schedule::Adaptive {
                    if kl_mean > 2.0 * c.desired_kl {
                        self.learning_rate = (self.learning_rate / 1.5).max(1e-5);
                    } else if kl_mean < 0.5 * c.desired_kl && kl_mean > 0.0 {
                        self.learning_rate = (self.learning_rate * 1.5).min(1e-2);
                    }
                }
                self.clip(&mut grads);
                self.model = self
                    .optim
                    .step(self.learning_rate, self.model.clone(), grads);
                for (sum, x) in sums.iter_mut().zip(stats) {
                    *sum += x;
                }
                count += 1;
            }
        }
        let n = count.max(1) as f32;
        let std = self.inference().log_std.val().exp().mean();
        UpdateStats {
            value_loss: sums[0] / n,
            surrogate_loss: sums[1] / n,
            entropy: sums[2] / n,
            kl: sums[3] / n,
            learning_rate: self.learning_rate,
            noise_std: scalar(std),
            adaptation_loss: f32::NAN,
            alpha: f32::NAN,
        }
    }

    /// A student's update: epochs of Adam steps over mini-batches of the
    /// rollout's policy observations `obs` `[B, width]` on the adaptation
    /// loss ([`LatentInput::adaptation_gradients`](super::LatentInput::adaptation_gradients));
    /// the body, encoder, critic and noise get no gradient, so they stay
    /// the teacher's. The learning rate is fixed.
    pub fn update_adaptation(&mut self, obs: &Tensor<2>, rng: &mut Rng) -> UpdateStats {
        let c = self.cfg.clone();
        let b = obs.dims()[0];
        let mb = (b / c.num_mini_batches).max(1);
        let device = obs.device();
        let (mut sum, mut count) = (0.0f32, 0);
        for _ in 0..c.num_learning_epochs {
            let perm = permutation(b, rng);
            for part in perm.chunks(mb) {
                let idx = Tensor::<1, Int>::from_data(
                    TensorData::new(part.to_vec(), [part.len()]),
                    &device,
                );
                let model = self.inference();
                let latent = model.latent.as_ref().expect("a student's modules");
                let (mut grads, loss) = latent.adaptation_gradients(&obs.clone().select(0, idx));
                clip_global_norm(&self.model, &mut grads, c.max_grad_norm);
                self.model = self
                    .optim
                    .step(self.learning_rate, self.model.clone(), grads);
                sum += scalar(loss);
                count += 1;
            }
        }
        let std = self.inference().log_std.val().exp().mean();
        UpdateStats {
            learning_rate: self.learning_rate,
            noise_std: scalar(std),
            adaptation_loss: sum / count.max(1) as f32,
            alpha: f32::NAN,
            ..UpdateStats::default()
        }
    }

    /// The loss of one mini-batch through Burn's autodiff (any policy; the
    /// fields of `mb` are `[B, A]` per agent), its gradient and statistics
    /// (as [`ppo_loss_gradients`]'); `old_log_std` `[1, num_actions]` is
    /// the collecting policy's.
    pub fn autodiff_loss_gradients(
        &self,
        mb: &MiniBatch,
        old_log_std: &Tensor<2>,
        seq: Option<&Sequences>,
    ) -> (GradientsParams, LossStats) {
        let c = &self.cfg;
        let ev = self.model.evaluate(
            mb.obs.clone(),
            mb.critic_obs.clone(),
            mb.actions.clone(),
            seq,
        );
        let mean = ev.mean.clone().detach().without_autodiff();
        let log_std = ev.log_std.clone().detach().without_autodiff();
        let kl_mean = kl(mb.means.clone(), old_log_std.clone(), mean, log_std).mean();
        let ratio = (ev.log_prob - mb.log_probs.clone()).exp();
        let surrogate = mappo_surrogate_loss(ratio, mb.advantages.clone(), c.clip_param);
        let vloss = value_loss(
            ev.value,
            mb.values.clone(),
            mb.returns.clone(),
            c.use_clipped_value_loss.then_some(c.clip_param),
        );
        // With agents, each agent's entropy is its `k` dimensions' and the
        // agents share one log std: the bonus's gradient on each shared
        // entry is `A · c_e`, against a surrogate gradient that sums the
        // agents' — per entry the same balance as PPO's one agent.
        let ent = sum_of_agent_means(ev.entropy);
        let loss = surrogate.clone() + vloss.clone().mul_scalar(c.value_loss_coef)
            - ent.clone().mul_scalar(c.entropy_coef);
        let grads = GradientsParams::from_grads(loss.backward(), &self.model);
        let losses = Tensor::cat(vec![vloss.detach(), surrogate.detach(), ent.detach()], 0)
            .without_autodiff();
        (grads, Tensor::cat(vec![losses, kl_mean], 0))
    }
}

/// The rows of envs `envs` in a time-major batch of `steps × n`, time-major
/// again (row `t·|envs| + m` is env `envs[m]` at step `t`).
pub fn sequence_rows(envs: &[i64], steps: usize, n: usize) -> Vec<i64> {
    (0..steps as i64)
        .flat_map(|t| envs.iter().map(move |e| t * n as i64 + e))
        .collect()
}

/// A uniformly random permutation of `0..n` (Fisher–Yates).
pub fn permutation(n: usize, rng: &mut Rng) -> Vec<i64> {
    let mut v: Vec<i64> = (0..n as i64).collect();
    for i in (1..n).rev() {
        let j = (rng.next_u64() % (i as u64 + 1)) as usize;
        v.swap(i, j);
    }
    v
}
