//! Separate actor and critic MLPs and a learned, state-independent log
//! standard deviation: rsl_rl's `ActorCritic`.

use burn::module::{Module, Param};
use burn::tensor::{Device, Distribution, Tensor};

use super::gaussian::{entropy, log_prob};
use super::mlp::Mlp;

/// The policy and value networks.
#[derive(Module, Debug)]
pub struct ActorCritic {
    /// Observation `[B, num_obs]` → action mean `[B, num_actions]`.
    pub actor: Mlp,
    /// Critic observation `[B, num_critic_obs]` → value `[B, 1]`.
    pub critic: Mlp,
    /// Log standard deviation per action, `[num_actions]`.
    pub log_std: Param<Tensor<1>>,
}

/// What the update needs of one batch, each `[B]` or `[B, A]`.
pub struct Evaluation {
    /// Action means `[B, A]`.
    pub mean: Tensor<2>,
    /// Log standard deviations `[1, A]`.
    pub log_std: Tensor<2>,
    /// Log-probability of the given actions `[B]`.
    pub log_prob: Tensor<1>,
    /// Entropy `[B]`.
    pub entropy: Tensor<1>,
    /// Values `[B]`.
    pub value: Tensor<1>,
}

impl ActorCritic {
    /// Networks with the given hidden widths and initial noise std.
    pub fn new(
        num_obs: usize,
        num_critic_obs: usize,
        num_actions: usize,
        actor_hidden: &[usize],
        critic_hidden: &[usize],
        init_noise_std: f32,
        device: &Device,
    ) -> Self {
        Self {
            actor: Mlp::new(num_obs, actor_hidden, num_actions, device),
            critic: Mlp::new(num_critic_obs, critic_hidden, 1, device),
            log_std: Param::from_tensor(Tensor::<1>::full(
                [num_actions],
                init_noise_std.ln(),
                device,
            )),
        }
    }

    /// `[1, A]` log standard deviations.
    pub fn log_std_row(&self) -> Tensor<2> {
        self.log_std.val().unsqueeze::<2>()
    }

    /// Values `[B]` of critic observations `[B, num_critic_obs]`.
    pub fn value(&self, critic_obs: Tensor<2>) -> Tensor<1> {
        self.critic.forward(critic_obs).squeeze_dim::<1>(1)
    }

    /// Sample actions `[B, A]` for observations `[B, num_obs]`; also
    /// returns their log-probabilities `[B]` and the means `[B, A]`.
    pub fn act(&self, obs: Tensor<2>) -> (Tensor<2>, Tensor<1>, Tensor<2>) {
        let mean = self.actor.forward(obs);
        let log_std = self.log_std_row();
        let eps = Tensor::<2>::random(mean.dims(), Distribution::Normal(0.0, 1.0), &mean.device());
        let actions = mean.clone() + eps * log_std.clone().exp();
        let lp = log_prob(mean.clone(), log_std, actions.clone());
        (actions, lp, mean)
    }

    /// The deterministic action (the mean), `[B, A]`.
    pub fn act_inference(&self, obs: Tensor<2>) -> Tensor<2> {
        self.actor.forward(obs)
    }

    /// Log-probabilities, entropy and values of stored transitions.
    pub fn evaluate(
        &self,
        obs: Tensor<2>,
        critic_obs: Tensor<2>,
        actions: Tensor<2>,
    ) -> Evaluation {
        let mean = self.actor.forward(obs);
        let log_std = self.log_std_row();
        let b = mean.dims()[0];
        Evaluation {
            log_prob: log_prob(mean.clone(), log_std.clone(), actions),
            entropy: entropy(log_std.clone()).expand([b]),
            value: self.value(critic_obs),
            mean,
            log_std,
        }
    }
}
