//! One rollout of `T` steps of `N` envs, kept as device tensors, and its
//! flattening into a `[T·N, …]` training batch with advantages. Values,
//! log-probabilities, rewards, advantages and returns are per agent,
//! `[·, A]` (`A = 1` for PPO; MAPPO's agents share the env's reward).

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
    log_probs: Vec<Tensor<2>>,
    values: Vec<Tensor<2>>,
    rewards: Vec<Tensor<2>>,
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
    /// `[B, agents]`.
    pub log_probs: Tensor<2>,
    /// Values at collection time, `[B, agents]`.
    pub values: Tensor<2>,
    /// Advantages normalised over the whole batch, `[B, agents]`.
    pub advantages: Tensor<2>,
    /// Value targets, `[B, agents]`.
    pub returns: Tensor<2>,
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
    /// Log-probability of each agent's action, `[N, A]`.
    pub log_probs: Tensor<2>,
    /// Value of the state for each agent, `[N, A]`.
    pub values: Tensor<2>,
    /// Reward, time-outs bootstrapped (`r + γ V(s) · timed_out`), `[N, A]`.
    pub rewards: Tensor<2>,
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

    /// Advantages by GAE (each agent's from its own values) from the values
    /// after the last step `[N, A]`, then flatten and clear.
    pub fn finish(&mut self, last_values: Tensor<2>, gamma: f32, lambda: f32) -> Batch {
        let s = std::mem::take(self);
        let steps = s.rewards.len();
        let [n, a] = last_values.dims();
        let dones = Tensor::stack::<2>(s.dones, 0);
        let per_agent = |v: Vec<Tensor<2>>| Tensor::stack::<3>(v, 0).reshape([steps, n * a]);
        let values = per_agent(s.values);
        let agent_dones = dones
            .clone()
            .reshape([steps, n, 1])
            .expand([steps, n, a])
            .reshape([steps, n * a]);
        let (adv, ret) = gae(
            per_agent(s.rewards),
            values.clone(),
            agent_dones,
            last_values.reshape([n * a]),
            gamma,
            lambda,
        );
        let b = steps * n;
        let adv = adv.reshape([b, a]);
        let mean = adv.clone().mean().reshape([1, 1]);
        let std = (adv.clone() - mean.clone())
            .square()
            .mean()
            .sqrt()
            .add_scalar(1e-8)
            .reshape([1, 1]);
        Batch {
            steps,
            hidden: Hidden::default(),
            dones: dones.reshape([b]),
            obs: flat2(s.obs),
            critic_obs: flat2(s.critic_obs),
            actions: flat2(s.actions),
            means: flat2(s.means),
            log_probs: flat2(s.log_probs),
            values: values.reshape([b, a]),
            advantages: (adv - mean) / std,
            returns: ret.reshape([b, a]),
        }
    }
}
