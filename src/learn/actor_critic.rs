//! Separate actor and critic networks and a learned, state-independent log
//! standard deviation: rsl_rl's `ActorCritic`, and with a recurrent memory
//! before each MLP its `ActorCriticRecurrent`.

use burn::module::{Module, Param};
use burn::tensor::{Device, Distribution, Int, Tensor};

use super::gaussian::{entropy, log_prob};
use super::memory::{keep_mask, Memory, RnnType};
use super::mlp::Mlp;

/// The recurrent layers of an [`ActorCritic`].
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct MemoryShape {
    /// Cell type (`None` for a feed-forward policy).
    pub kind: RnnType,
    /// Width of each layer.
    pub hidden: usize,
    /// Layers.
    pub layers: usize,
}

impl MemoryShape {
    /// A feed-forward policy.
    pub const NONE: MemoryShape = MemoryShape {
        kind: RnnType::None,
        hidden: 0,
        layers: 0,
    };
}

/// The policy and value networks.
#[derive(Module, Debug)]
pub struct ActorCritic {
    /// Observation (or actor memory output) `[B, ·]` → action mean `[B, num_actions]`.
    pub actor: Mlp,
    /// Critic observation (or critic memory output) `[B, ·]` → value `[B, 1]`.
    pub critic: Mlp,
    /// Log standard deviation per action, `[num_actions]`.
    pub log_std: Param<Tensor<1>>,
    /// Recurrent layers before the actor MLP.
    pub memory_a: Option<Memory>,
    /// Recurrent layers before the critic MLP.
    pub memory_c: Option<Memory>,
}

/// The recurrent states of a batch of envs, `[B, S]` for each memory the
/// networks have (`None` for a feed-forward one).
#[derive(Clone, Debug, Default)]
pub struct Hidden {
    /// Actor memory state.
    pub actor: Option<Tensor<2>>,
    /// Critic memory state.
    pub critic: Option<Tensor<2>>,
}

impl Hidden {
    /// Zero the rows of envs whose episode ended, `dones` `[B]` (1 = ended).
    pub fn reset(&mut self, dones: Tensor<1>) {
        let keep = keep_mask(dones);
        for s in [&mut self.actor, &mut self.critic].into_iter().flatten() {
            *s = s.clone() * keep.clone();
        }
    }

    /// The states present, actor first.
    pub fn tensors(&self) -> Vec<Tensor<2>> {
        [&self.actor, &self.critic]
            .into_iter()
            .flatten()
            .cloned()
            .collect()
    }

    /// Rows `idx` of every state.
    pub fn select(&self, idx: Tensor<1, Int>) -> Hidden {
        let pick = |s: &Option<Tensor<2>>| s.as_ref().map(|t| t.clone().select(0, idx.clone()));
        Hidden {
            actor: pick(&self.actor),
            critic: pick(&self.critic),
        }
    }
}

/// How stored transitions are laid out for a recurrent update: `B = T·M`
/// rows, time-major (row `t·M + m`), from states `hidden` `[M, S]` at the
/// rollout's start, with `dones` `[B]`.
pub struct Sequences {
    /// Steps `T`.
    pub steps: usize,
    /// States before the first step.
    pub hidden: Hidden,
    /// 1 after a step that ended an episode, `[B]`.
    pub dones: Tensor<1>,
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

/// One step of an optional memory: `x` `[B, D]` and its state → features.
fn remember(memory: &Option<Memory>, x: Tensor<2>, state: &mut Option<Tensor<2>>) -> Tensor<2> {
    match memory {
        None => x,
        Some(m) => {
            let b = x.dims()[0];
            let s = state.take().unwrap_or_else(|| m.zero_state(b, &x.device()));
            let (y, next) = m.step(x, s);
            *state = Some(next);
            y
        }
    }
}

/// An optional memory replayed over stored sequences: `x` `[T·M, D]` →
/// `[T·M, H]`.
fn replay(
    memory: &Option<Memory>,
    x: Tensor<2>,
    state: &Option<Tensor<2>>,
    seq: Option<&Sequences>,
) -> Tensor<2> {
    let Some(m) = memory else { return x };
    let seq = seq.expect("a recurrent policy is evaluated on sequences");
    let [rows, d] = x.dims();
    let (t, b) = (seq.steps, rows / seq.steps);
    let s = state
        .clone()
        .unwrap_or_else(|| m.zero_state(b, &x.device()));
    let dones = seq.dones.clone().reshape([t, b]);
    m.sequence(x.reshape([t, b, d]), s, dones)
        .reshape([rows, m.output_width()])
}

impl ActorCritic {
    /// Networks with the given hidden widths, initial noise std and memory.
    #[allow(clippy::too_many_arguments)]
    pub fn new(
        num_obs: usize,
        num_critic_obs: usize,
        num_actions: usize,
        actor_hidden: &[usize],
        critic_hidden: &[usize],
        init_noise_std: f32,
        memory: MemoryShape,
        device: &Device,
    ) -> Self {
        let mem = |input| Memory::new(memory.kind, input, memory.hidden, memory.layers, device);
        let (memory_a, memory_c) = (mem(num_obs), mem(num_critic_obs));
        let width = |m: &Option<Memory>, input| m.as_ref().map_or(input, |m| m.output_width());
        Self {
            actor: Mlp::new(width(&memory_a, num_obs), actor_hidden, num_actions, device),
            critic: Mlp::new(width(&memory_c, num_critic_obs), critic_hidden, 1, device),
            log_std: Param::from_tensor(Tensor::<1>::full(
                [num_actions],
                init_noise_std.ln(),
                device,
            )),
            memory_a,
            memory_c,
        }
    }

    /// Zero recurrent states for `b` envs (empty for a feed-forward policy).
    pub fn initial_hidden(&self, b: usize, device: &Device) -> Hidden {
        Hidden {
            actor: self.memory_a.as_ref().map(|m| m.zero_state(b, device)),
            critic: self.memory_c.as_ref().map(|m| m.zero_state(b, device)),
        }
    }

    /// Whether the networks carry state between steps.
    pub fn is_recurrent(&self) -> bool {
        self.memory_a.is_some() || self.memory_c.is_some()
    }

    /// `[1, A]` log standard deviations.
    pub fn log_std_row(&self) -> Tensor<2> {
        self.log_std.val().unsqueeze::<2>()
    }

    /// Values `[B]` of critic observations `[B, num_critic_obs]`; advances
    /// the critic's state in `h`.
    pub fn value(&self, critic_obs: Tensor<2>, h: &mut Hidden) -> Tensor<1> {
        let x = remember(&self.memory_c, critic_obs, &mut h.critic);
        self.critic.forward(x).squeeze_dim::<1>(1)
    }

    /// Sample actions `[B, A]` for observations `[B, num_obs]`; also
    /// returns their log-probabilities `[B]` and the means `[B, A]`.
    /// Advances the actor's state in `h`.
    pub fn act(&self, obs: Tensor<2>, h: &mut Hidden) -> (Tensor<2>, Tensor<1>, Tensor<2>) {
        let mean = self.act_inference(obs, h);
        let log_std = self.log_std_row();
        let eps = Tensor::<2>::random(mean.dims(), Distribution::Normal(0.0, 1.0), &mean.device());
        let actions = mean.clone() + eps * log_std.clone().exp();
        let lp = log_prob(mean.clone(), log_std, actions.clone());
        (actions, lp, mean)
    }

    /// The deterministic action (the mean), `[B, A]`; advances the actor's
    /// state in `h`.
    pub fn act_inference(&self, obs: Tensor<2>, h: &mut Hidden) -> Tensor<2> {
        let x = remember(&self.memory_a, obs, &mut h.actor);
        self.actor.forward(x)
    }

    /// Log-probabilities, entropy and values of stored transitions; a
    /// recurrent policy needs them as `seq`uences.
    pub fn evaluate(
        &self,
        obs: Tensor<2>,
        critic_obs: Tensor<2>,
        actions: Tensor<2>,
        seq: Option<&Sequences>,
    ) -> Evaluation {
        let none = Hidden::default();
        let h0 = seq.map_or(&none, |s| &s.hidden);
        let mean = self
            .actor
            .forward(replay(&self.memory_a, obs, &h0.actor, seq));
        let value = self
            .critic
            .forward(replay(&self.memory_c, critic_obs, &h0.critic, seq))
            .squeeze_dim::<1>(1);
        let log_std = self.log_std_row();
        let b = mean.dims()[0];
        Evaluation {
            log_prob: log_prob(mean.clone(), log_std.clone(), actions),
            entropy: entropy(log_std.clone()).expand([b]),
            value,
            mean,
            log_std,
        }
    }
}
