//! The PPO loss of a feed-forward Gaussian policy with one agent and its
//! gradient written out (no autodiff graph): the same loss as the autodiff
//! path of [`super::ppo::Ppo::update`] (clipped surrogate, clipped value
//! loss, entropy bonus), differentiated by hand through the log-density and
//! then through the MLPs by [`Mlp::backward`](super::mlp::Mlp::backward).
//!
//! With `r = exp(log π(a) − log π_old(a))`, `z = (a − μ)/σ` and `σ = exp(s)`:
//! - `∂L/∂r = −A/B` where the unclipped term is the larger (or equal: inside
//!   the clip range both are), else 0;
//! - `∂ log π/∂μ = z/σ`, `∂ log π/∂s = z² − 1`, `∂H/∂s = 1` per dimension;
//! - `∂L_V/∂V = 2 c_V (V − R)/B` where the unclipped value error is the
//!   larger, else `2 c_V (V_clip − R)/B` inside the clip range and 0 outside;
//! - the entropy bonus adds `−c_H` to each `∂L/∂s` once.
//!
//! On the CPU a mini-batch is computed in row shards at once ([`shards_for`])
//! and the shards' gradients summed. A teacher's encoder
//! ([`LatentInput`](super::teacher_student::LatentInput)) gets its gradient
//! through the actor's input.

use burn::optim::GradientsParams;
use burn::tensor::{Device, Int, Tensor};

use super::actor_critic::ActorCritic;
use super::gaussian::{entropy_terms, kl, log_prob};
use super::mlp::LayerGrad;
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
    actor: Vec<LayerGrad>,
    encoder: Vec<LayerGrad>,
    critic: Vec<LayerGrad>,
    log_std: Tensor<1>,
    sums: Tensor<1>,
}

impl Shard {
    fn add(self, o: Shard) -> Shard {
        let zip = |a: Vec<LayerGrad>, b: Vec<LayerGrad>| {
            a.into_iter().zip(b).map(|(x, y)| x.add(y)).collect()
        };
        Shard {
            actor: zip(self.actor, o.actor),
            encoder: zip(self.encoder, o.encoder),
            critic: zip(self.critic, o.critic),
            log_std: self.log_std + o.log_std,
            sums: self.sums + o.sums,
        }
    }
}

/// Mask of `a >= b` as 0/1 floats.
fn at_least(a: Tensor<2>, b: Tensor<2>) -> Tensor<2> {
    a.greater_equal(b).float()
}

/// The PPO loss of `model` (feed-forward, one agent, no autodiff) on the
/// mini-batch made of `shards` (its rows in [`shards_for`] parts), its statistics
/// and its gradient with respect to every parameter, keyed by parameter
/// id. `old_log_std` `[1, k]` is the collecting policy's.
pub fn ppo_loss_gradients(
    model: &ActorCritic,
    shards: &[MiniBatch],
    old_log_std: &Tensor<2>,
    c: &PpoConfig,
) -> (GradientsParams, LossStats) {
    let b: usize = shards.iter().map(|s| s.obs.dims()[0]).sum();
    let total = shards_sum(model, shards, old_log_std, b as f32, c);
    let log_std = model.log_std_row();
    let mut grads = GradientsParams::new();
    model.actor.register(total.actor, &mut grads);
    if let Some(l) = &model.latent {
        l.encoder.register(total.encoder, &mut grads);
    }
    model.critic.register(total.critic, &mut grads);
    grads.register(model.log_std.id, total.log_std.sub_scalar(c.entropy_coef));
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
    shards: &[MiniBatch],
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

/// One shard's gradients (divided by the mini-batch's `b` rows) and sums.
fn shard(
    model: &ActorCritic,
    mb: &MiniBatch,
    old_log_std: &Tensor<2>,
    b: f32,
    c: &PpoConfig,
) -> Shard {
    let (input, tape_e) = match &model.latent {
        Some(l) => l.body_input_taped(mb.obs.clone()),
        None => (mb.obs.clone(), None),
    };
    let (mean, tape_a) = model.actor.forward_taped(input);
    let (value, tape_c) = model.critic.forward_taped(mb.critic_obs.clone());
    let log_std = model.log_std_row();
    let eps = c.clip_param;

    // Clipped surrogate and its gradient through log π.
    let lp = log_prob(mean.clone(), log_std.clone(), mb.actions.clone()).unsqueeze_dim::<2>(1);
    let ratio = (lp - mb.log_probs.clone()).exp(); // [B, 1]
    let adv = mb.advantages.clone();
    let unclipped = -adv.clone() * ratio.clone();
    let clipped = -adv.clone() * ratio.clone().clamp(1.0 - eps, 1.0 + eps);
    let surrogate = unclipped.clone().max_pair(clipped.clone()).sum();
    let d_lp = -adv * at_least(unclipped, clipped).div_scalar(b) * ratio; // [B, 1]
    let std = log_std.clone().exp();
    let z = (mb.actions.clone() - mean.clone()) / std.clone(); // [B, k]
    let d_mean = z.clone() / std * d_lp.clone();
    let d_log_std = (z.square().sub_scalar(1.0) * d_lp)
        .sum_dim(0)
        .squeeze_dim::<1>(0);

    // Value loss, clipped around the old values.
    let err = value.clone() - mb.returns.clone(); // [B, 1]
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
    let (actor, encoder) = match (tape_e, &model.latent) {
        (Some(tape_e), Some(l)) => {
            let (actor, d_input) = model.actor.backward_to_input(tape_a, d_mean);
            (actor, l.encoder_backward(tape_e, d_input))
        }
        _ => (model.actor.backward(tape_a, d_mean), Vec::new()),
    };
    Shard {
        actor,
        encoder,
        critic: model.critic.backward(tape_c, d_value),
        log_std: d_log_std,
        sums: Tensor::cat(vec![vloss, surrogate, kl_sum], 0),
    }
}
