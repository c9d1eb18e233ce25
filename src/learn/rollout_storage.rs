//! One rollout of `T` steps of `N` envs, kept as device tensors, and its
//! flattening into a `[T·N, …]` training batch with advantages.

use burn::tensor::Tensor;

use super::actor_critic::Hidden;
use super::gae::gae;

/// Per-step tensors of a rollout (each entry `[N]` or `[N, k]`).
#[derive(Default)]
pub struct RolloutStorage {
    obs: Vec<Tensor<2>>,
    critic_obs: Vec<Tensor<2>>,
    actions: Vec<Tensor<2>>,
    means: Vec<Tensor<2>>,
    log_probs: Vec<Tensor<1>>,
    values: Vec<Tensor<1>>,
    rewards: Vec<Tensor<1>>,
    dones: Vec<Tensor<1>>,
}

/// A flattened rollout, `B = T·N` rows, time-major (row `t·N + e`).
pub struct Batch {
    /// Steps per env `T`.
    pub steps: usize,
    /// Recurrent states before the first step, `[N, S]` (empty for a
    /// feed-forward policy; the runner sets them).
    pub hidden: Hidden,
    /// 1 after a step that ended an episode, `[B]`.
    pub dones: Tensor<1>,
    /// `[B, num_obs]`.
    pub obs: Tensor<2>,
    /// `[B, num_critic_obs]`.
    pub critic_obs: Tensor<2>,
    /// `[B, A]`.
    pub actions: Tensor<2>,
    /// Action means at collection time, `[B, A]`.
    pub means: Tensor<2>,
    /// `[B]`.
    pub log_probs: Tensor<1>,
    /// Values at collection time, `[B]`.
    pub values: Tensor<1>,
    /// Normalised advantages, `[B]`.
    pub advantages: Tensor<1>,
    /// Value targets, `[B]`.
    pub returns: Tensor<1>,
}

/// One transition, all on the env's device.
pub struct Transition {
    /// Observation the action was taken from.
    pub obs: Tensor<2>,
    /// Critic observation of the same state.
    pub critic_obs: Tensor<2>,
    /// Sampled action.
    pub actions: Tensor<2>,
    /// Policy mean.
    pub means: Tensor<2>,
    /// Log-probability of the action.
    pub log_probs: Tensor<1>,
    /// Value of the state.
    pub values: Tensor<1>,
    /// Reward, time-outs bootstrapped (`r + γ V(s) · timed_out`).
    pub rewards: Tensor<1>,
    /// 1 where the episode ended (terminated or timed out).
    pub dones: Tensor<1>,
}

fn flat2(v: Vec<Tensor<2>>) -> Tensor<2> {
    let t = Tensor::stack::<3>(v, 0);
    let [a, b, c] = t.dims();
    t.reshape([a * b, c])
}

impl RolloutStorage {
    /// Steps stored so far.
    pub fn len(&self) -> usize {
        self.rewards.len()
    }

    /// Whether nothing is stored.
    pub fn is_empty(&self) -> bool {
        self.rewards.is_empty()
    }

    /// Store one step.
    pub fn push(&mut self, t: Transition) {
        self.obs.push(t.obs);
        self.critic_obs.push(t.critic_obs);
        self.actions.push(t.actions);
        self.means.push(t.means);
        self.log_probs.push(t.log_probs);
        self.values.push(t.values);
        self.rewards.push(t.rewards);
        self.dones.push(t.dones);
    }

    /// Advantages by GAE from the values after the last step `[N]`, then
    /// flatten and clear.
    pub fn finish(&mut self, last_values: Tensor<1>, gamma: f32, lambda: f32) -> Batch {
        let s = std::mem::take(self);
        let steps = s.rewards.len();
        let dones = Tensor::stack::<2>(s.dones, 0);
        let values = Tensor::stack::<2>(s.values, 0);
        let (adv, ret) = gae(
            Tensor::stack::<2>(s.rewards, 0),
            values.clone(),
            dones.clone(),
            last_values,
            gamma,
            lambda,
        );
        let b = adv.dims()[0] * adv.dims()[1];
        let adv = adv.reshape([b]);
        let mean = adv.clone().mean();
        let std = (adv.clone() - mean.clone())
            .square()
            .mean()
            .sqrt()
            .add_scalar(1e-8);
        Batch {
            steps,
            hidden: Hidden::default(),
            dones: dones.reshape([b]),
            obs: flat2(s.obs),
            critic_obs: flat2(s.critic_obs),
            actions: flat2(s.actions),
            means: flat2(s.means),
            log_probs: Tensor::stack::<2>(s.log_probs, 0).reshape([b]),
            values: values.reshape([b]),
            advantages: (adv - mean) / std,
            returns: ret.reshape([b]),
        }
    }
}
