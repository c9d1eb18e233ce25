//! The PPO loss of a Gaussian policy and its gradient written out (no
//! autodiff graph): the same loss as the autodiff path of
//! [`super::ppo::Ppo::update`] (clipped surrogate, clipped value loss,
//! entropy bonus; with `A` agents MAPPO's, each summed over the agents),
//! differentiated by hand through the log-density and then through the
//! networks by [`network_gradient::backward`](super::network_gradient::backward)
//! (MLPs, layer norms, GRUs through time).
//!
//! With `r = exp(log π(a) − log π_old(a))` per agent, `z = (a − μ)/σ` and
//! `σ = exp(s)`:
//! - `∂L/∂r = −A/B` where the unclipped term is the larger (or equal: inside
//!   the clip range both are), else 0;
//! - `∂ log π/∂μ = z/σ`, `∂ log π/∂s = z² − 1`, `∂H/∂s = 1` per dimension;
//! - `∂L_V/∂V = 2 c_V (V − R)/B` where the unclipped value error is the
//!   larger, else `2 c_V (V_clip − R)/B` inside the clip range and 0 outside;
//! - the entropy bonus adds `−c_H` to each `∂L/∂s` once per agent (the
//!   agents share the log std).
//!
//! On the CPU a mini-batch is computed in shards at once ([`shards_for`]:
//! rows, or a recurrent policy's envs) and the shards' gradients summed. A
//! teacher's encoder ([`LatentInput`](super::teacher_student::LatentInput))
//! gets its gradient through the actor's input.

use burn::optim::GradientsParams;
use burn::tensor::{Device, Int, Tensor};

use super::actor_critic::{ActorCritic, Sequences};
use super::gaussian::{agent_sums, entropy_terms, kl, log_density};
use super::network_gradient::{backward, forward_taped};
use super::param_grads::ParamGrads;
use super::ppo_config::PpoConfig;
use super::rollout_storage::Batch;

/// Row shards a mini-batch is split into for [`ppo_loss_gradients`] on a
/// device: on the CPU (flex) two, whose gradients are computed at once on
/// two threads (rayon) and summed, since flex runs element-wise ops on one
/// thread and its GEMM gains little from a second at these sizes; on a GPU
/// one. Fixed per device, so a result does not depend on the machine's
/// thread count.
pub fn shards_for(device: &Device) -> usize {
    if *device == Device::flex() {
        2
    } else {
        1
    }
}

/// One mini-batch of stored transitions, `B` rows (per-agent columns
/// `[B, A]` on the autodiff path; one agent here).
pub struct MiniBatch {
    /// Policy observations `[B, num_obs]`.
    pub obs: Tensor<2>,
    /// Critic observations `[B, num_critic_obs]`.
    pub critic_obs: Tensor<2>,
    /// Sampled actions `[B, k]`.
    pub actions: Tensor<2>,
    /// Action means at collection time `[B, k]`.
    pub means: Tensor<2>,
    /// Log-probabilities at collection time `[B, A]`.
    pub log_probs: Tensor<2>,
    /// Values at collection time `[B, A]`.
    pub values: Tensor<2>,
    /// Value targets `[B, A]`.
    pub returns: Tensor<2>,
    /// Normalised advantages `[B, A]`.
    pub advantages: Tensor<2>,
}

impl MiniBatch {
    /// All `B = T·N` rows of a rollout batch.
    pub fn whole(b: &Batch) -> MiniBatch {
        MiniBatch {
            obs: b.obs.clone(),
            critic_obs: b.critic_obs.clone(),
            actions: b.actions.clone(),
            means: b.means.clone(),
            log_probs: b.log_probs.clone(),
            values: b.values.clone(),
            returns: b.returns.clone(),
            advantages: b.advantages.clone(),
        }
    }

    /// Each field through `f` (a row selection of the same rows for all).
    fn map(&self, f: impl Fn(Tensor<2>) -> Tensor<2>) -> MiniBatch {
        MiniBatch {
            obs: f(self.obs.clone()),
            critic_obs: f(self.critic_obs.clone()),
            actions: f(self.actions.clone()),
            means: f(self.means.clone()),
            log_probs: f(self.log_probs.clone()),
            values: f(self.values.clone()),
            returns: f(self.returns.clone()),
            advantages: f(self.advantages.clone()),
        }
    }

    /// Rows `idx` `[R]`, gathered (contiguous copies).
    pub fn select(&self, idx: Tensor<1, Int>) -> MiniBatch {
        self.map(|t| t.select(0, idx.clone()))
    }

    /// Rows `r`, as views.
    pub fn rows(&self, r: std::ops::Range<usize>) -> MiniBatch {
        self.map(|t| t.slice(r.clone()))
    }
}

/// Value loss, surrogate loss, entropy and `KL(old ‖ new)`, each a mean
/// over the mini-batch (the surrogate and value loss summed over agents),
/// `[4]`.
pub type LossStats = Tensor<1>;

/// One shard's share: gradients already divided by the whole mini-batch's
/// rows, and sums over its rows of the value loss, surrogate and KL.
struct Shard {
    networks: ParamGrads,
    log_std: Tensor<1>,
    sums: Tensor<1>,
}

impl Shard {
    fn add(self, o: Shard) -> Shard {
        Shard {
            networks: self.networks.add(o.networks),
            log_std: self.log_std + o.log_std,
            sums: self.sums + o.sums,
        }
    }
}

/// Mask of `a >= b` as 0/1 floats.
fn at_least(a: Tensor<2>, b: Tensor<2>) -> Tensor<2> {
    a.greater_equal(b).float()
}

/// One shard of a mini-batch: its transitions and, for a recurrent
/// policy, its envs' sequences (states at the rollout's start, dones).
pub type ShardInput = (MiniBatch, Option<Sequences>);

/// The PPO (or, with agents, MAPPO) loss of `model` (no autodiff; one that
/// [`has_written_out_gradient`](super::network_gradient::has_written_out_gradient)) on the mini-batch made of `shards` (its
/// rows, or for a recurrent policy its envs, in [`shards_for`] parts), its
/// statistics and its gradient with respect to every parameter, keyed by
/// parameter id. `old_log_std` `[1, A · k]` is the collecting policy's.
pub fn ppo_loss_gradients(
    model: &ActorCritic,
    shards: &[ShardInput],
    old_log_std: &Tensor<2>,
    c: &PpoConfig,
) -> (GradientsParams, LossStats) {
    let b: usize = shards.iter().map(|s| s.0.obs.dims()[0]).sum();
    let total = shards_sum(model, shards, old_log_std, b as f32, c);
    let log_std = model.log_std_row();
    let mut grads = GradientsParams::new();
    total.networks.register(&mut grads);
    // The entropy bonus: each agent's entropy holds every shared entry once.
    let entropy_grad = c.entropy_coef * model.agents as f32;
    grads.register(model.log_std.id, total.log_std.sub_scalar(entropy_grad));
    let means = total.sums.div_scalar(b as f32);
    let entropy = entropy_terms(log_std).sum();
    let stats = Tensor::cat(
        vec![means.clone().slice(0..2), entropy, means.slice(2..3)],
        0,
    );
    (grads, stats)
}

/// The shards' shares summed, the first computed beside the rest.
fn shards_sum(
    model: &ActorCritic,
    shards: &[ShardInput],
    old_log_std: &Tensor<2>,
    b: f32,
    c: &PpoConfig,
) -> Shard {
    match shards {
        [s] => shard(model, s, old_log_std, b, c),
        [s, rest @ ..] => {
            let (a, r) = rayon::join(
                || shard(model, s, old_log_std, b, c),
                || shards_sum(model, rest, old_log_std, b, c),
            );
            a.add(r)
        }
        [] => panic!("ppo_loss_gradients: a mini-batch without rows"),
    }
}

/// `[B, A]` → each agent's column repeated over its `k` actions, `[B, A · k]`.
fn per_action(x: Tensor<2>, k: usize) -> Tensor<2> {
    let [b, a] = x.dims();
    x.reshape([b, a, 1]).expand([b, a, k]).reshape([b, a * k])
}

/// One shard's gradients (divided by the mini-batch's `b` rows) and sums.
fn shard(
    model: &ActorCritic,
    (mb, seq): &ShardInput,
    old_log_std: &Tensor<2>,
    b: f32,
    c: &PpoConfig,
) -> Shard {
    let (mean, value, tape) =
        forward_taped(model, mb.obs.clone(), mb.critic_obs.clone(), seq.as_ref());
    let log_std = model.log_std_row();
    let (a, eps) = (model.agents, c.clip_param);
    let k = log_std.dims()[1] / a;

    // Clipped surrogate (per agent, summed over agents) and its gradient
    // through each agent's log π.
    let lp = agent_sums(
        log_density(mean.clone(), log_std.clone(), mb.actions.clone()),
        a,
    ); // [B, A]
    let ratio = (lp - mb.log_probs.clone()).exp();
    let adv = mb.advantages.clone();
    let unclipped = -adv.clone() * ratio.clone();
    let clipped = -adv.clone() * ratio.clone().clamp(1.0 - eps, 1.0 + eps);
    let surrogate = unclipped.clone().max_pair(clipped.clone()).sum();
    let d_lp = per_action(-adv * at_least(unclipped, clipped).div_scalar(b) * ratio, k);
    let std = log_std.clone().exp();
    let z = (mb.actions.clone() - mean.clone()) / std.clone(); // [B, A · k]
    let d_mean = z.clone() / std * d_lp.clone();
    let d_log_std = (z.square().sub_scalar(1.0) * d_lp)
        .sum_dim(0)
        .reshape([a, k])
        .sum_dim(0)
        .reshape([k]);

    // Value loss, clipped around the old values.
    let err = value.clone() - mb.returns.clone(); // [B, A]
    let (vloss, d_value) = if c.use_clipped_value_loss {
        let dv = value - mb.values.clone();
        let inside = dv.clone().abs().lower_equal_elem(eps).float();
        let err_clip = mb.values.clone() + dv.clamp(-eps, eps) - mb.returns.clone();
        let (sq, sq_clip) = (err.clone().square(), err_clip.clone().square());
        let plain = at_least(sq.clone(), sq_clip.clone());
        let clip_side = plain.clone().neg().add_scalar(1.0) * inside;
        (
            sq.max_pair(sq_clip).sum(),
            err * plain + err_clip * clip_side,
        )
    } else {
        (err.clone().square().sum(), err)
    };
    let d_value = d_value.mul_scalar(2.0 * c.value_loss_coef / b);
    let kl_sum = kl(mb.means.clone(), old_log_std.clone(), mean, log_std).sum();
    Shard {
        networks: backward(model, tape, d_mean, d_value),
        log_std: d_log_std,
        sums: Tensor::cat(vec![vloss, surrogate, kl_sum], 0),
    }
}
