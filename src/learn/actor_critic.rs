//! Separate actor and critic networks and a learned, state-independent log
//! standard deviation: rsl_rl's `ActorCritic`, with a recurrent memory
//! before each MLP its `ActorCriticRecurrent`, and MASQ's multi-agent
//! networks ([`ActorCritic::mappo`]).
//!
//! With `A` agents sharing the actor (MAPPO; `A = 1` is PPO), an env's
//! policy observation `[A · D]` holds the agents' observations side by side
//! and its action `[A · k]` their actions; the actor runs on `[B · A, D]`
//! rows (row `b · A + i` is agent `i` of env `b`), the critic outputs one
//! value per agent, and log-probabilities and entropies are per agent,
//! `[B, A]`. MASQ's actor reads "a concatenated observation from four
//! agents" (`[A · D]`); with [`ActorInput::AllAgents`] agent `i`'s row is
//! the whole concatenation with agent `i`'s block first and the others in
//! agent order after it (each block carries its agent's identifier), with
//! [`ActorInput::Own`] only agent `i`'s block.

use std::collections::HashSet;

use burn::module::{Module, ModuleVisitor, Param, ParamId};
use burn::nn::{Initializer, LayerNorm, Linear, LinearConfig};
use burn::tensor::{Device, Distribution, Int, Tensor, TensorData};
use serde::{Deserialize, Serialize};

use super::gaussian::{agent_sums, entropy_terms, log_density};
use super::layer_norm_gradient::layer_norm;
use super::memory::{keep_mask, Memory, RnnType};
use super::mlp::{elu, Mlp};
use super::teacher_student::{LatentInput, PolicyKind};

/// What each agent's row of MAPPO's shared actor reads.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ActorInput {
    /// Every agent's observation (MASQ's R¹⁴⁰), its own block first.
    #[default]
    AllAgents,
    /// Its own observation only (R³⁵).
    Own,
}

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
    /// PPO: observation (or actor memory output) `[B, ·]` → action mean
    /// `[B, num_actions]`. MAPPO: the MLP base, agent observation
    /// `[B · A, D]` → features (ELU applied after it).
    pub actor: Mlp,
    /// Critic observation (or critic memory output) `[B, ·]` → values `[B, A]`.
    pub critic: Mlp,
    /// Log standard deviation per action of one agent, `[num_actions / A]`
    /// (MAPPO's `AddBias`).
    pub log_std: Param<Tensor<1>>,
    /// Recurrent layers: PPO before the actor MLP, MAPPO after it.
    pub memory_a: Option<Memory>,
    /// Recurrent layers: PPO before the critic MLP, MAPPO after its MLP
    /// base.
    pub memory_c: Option<Memory>,
    /// MAPPO's normalisations and output layer.
    pub mappo: Option<MappoLayers>,
    /// Agents sharing the actor.
    pub agents: usize,
    /// MAPPO: each agent's row reads every agent's observation
    /// ([`ActorInput::AllAgents`]) rather than its own.
    pub all_agents_input: bool,
    /// A teacher's encoder or a student's adaptation module, whose latent
    /// the actor reads beside `x_t` (PPO, feed-forward only).
    pub latent: Option<LatentInput>,
}

/// The layers MAPPO's networks add around the MLPs (its reference
/// implementation's `feature_norm`, the layer norm after the GRU, and the
/// action output layer).
#[derive(Module, Debug)]
pub struct MappoLayers {
    /// Layer norm of each agent's observation.
    pub actor_in: LayerNorm,
    /// Layer norm after the actor's memory (or MLP base).
    pub actor_out: LayerNorm,
    /// Features → one agent's action mean.
    pub head: Linear,
    /// Layer norm of the critic's observation.
    pub critic_in: LayerNorm,
    /// With a recurrent critic (MAPPO's `R_Critic`): the layer norm after
    /// its memory and the output layer, features → one value per agent.
    pub critic_out: Option<LayerNorm>,
    /// See `critic_out`.
    pub critic_head: Option<Linear>,
}

/// The recurrent states of a batch of envs, `[B, S]` for each memory the
/// networks have (`None` for a feed-forward one); with `A` agents the
/// actor's is `[B, A · S]`, the agents' states side by side.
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

/// What the update needs of one batch of `B` envs with `A` agents.
pub struct Evaluation {
    /// Action means `[B, num_actions]`.
    pub mean: Tensor<2>,
    /// Log standard deviations `[1, num_actions]`.
    pub log_std: Tensor<2>,
    /// Log-probability of each agent's part of the given actions `[B, A]`.
    pub log_prob: Tensor<2>,
    /// Entropy of each agent's policy `[B, A]`.
    pub entropy: Tensor<2>,
    /// Values `[B, A]`.
    pub value: Tensor<2>,
}

/// One step of an optional memory: `x` `[B · A, D]` and the state
/// `[B, A · S]` → features `[B · A, H]`.
fn remember(
    memory: &Option<Memory>,
    x: Tensor<2>,
    state: &mut Option<Tensor<2>>,
    agents: usize,
) -> Tensor<2> {
    match memory {
        None => x,
        Some(m) => {
            let rows = x.dims()[0];
            let s = match state.take() {
                Some(s) => s.reshape([rows, m.state_width()]),
                None => m.zero_state(rows, &x.device()),
            };
            let (y, next) = m.step(x, s);
            *state = Some(next.reshape([rows / agents, agents * m.state_width()]));
            y
        }
    }
}

/// An optional memory replayed over stored sequences of `M` envs: `x`
/// `[T·M·A, D]` (time-major, then env, then agent) from states
/// `[M, A · S]` → `[T·M·A, H]`.
fn replay(
    memory: &Option<Memory>,
    x: Tensor<2>,
    state: &Option<Tensor<2>>,
    seq: Option<&Sequences>,
    agents: usize,
) -> Tensor<2> {
    let Some(m) = memory else { return x };
    let seq = seq.expect("a recurrent policy is evaluated on sequences");
    let [rows, d] = x.dims();
    let (s, dones) = seq.replay_inputs(m, state, rows, agents, &x.device());
    m.sequence(x.reshape([seq.steps, rows / seq.steps, d]), s, dones)
        .reshape([rows, m.output_width()])
}

impl Sequences {
    /// What a replay of memory `m` over `rows = T·b` rows (`b = envs ·
    /// agents`) starts from: the states `[envs, agents · S]` as `[b, S]`
    /// (zero without stored ones) and each env's dones repeated over its
    /// agents, `[T, b]`.
    pub fn replay_inputs(
        &self,
        m: &Memory,
        state: &Option<Tensor<2>>,
        rows: usize,
        agents: usize,
        device: &Device,
    ) -> (Tensor<2>, Tensor<2>) {
        let (t, b) = (self.steps, rows / self.steps);
        let s = match state {
            Some(s) => s.clone().reshape([b, m.state_width()]),
            None => m.zero_state(b, device),
        };
        let envs = b / agents;
        let dones = self
            .dones
            .clone()
            .reshape([t, envs, 1])
            .expand([t, envs, agents])
            .reshape([t, b]);
        (s, dones)
    }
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
            log_std: log_std_param(num_actions, init_noise_std, device),
            memory_a,
            memory_c,
            mappo: None,
            agents: 1,
            all_agents_input: false,
            latent: None,
        }
    }

    /// MASQ's networks (MAPPO with its reference implementation's layers):
    /// one actor shared by `agents` agents, each row reading `num_obs`
    /// ([`ActorInput::AllAgents`]) or `num_obs / agents` numbers and
    /// choosing `num_actions / agents` actions, built as layer norm → MLP
    /// (`actor_hidden`, ELU) → optional recurrent `memory` → layer norm →
    /// linear output, with a learned log std; a centralised critic, layer
    /// norm → MLP (`critic_hidden`, ELU) → the same kind of memory → layer
    /// norm → one value per agent (without memory: layer norm → MLP).
    /// The widths must divide by `agents` (see [`check_agent_split`]).
    #[allow(clippy::too_many_arguments)]
    pub fn mappo(
        num_obs: usize,
        num_critic_obs: usize,
        num_actions: usize,
        agents: usize,
        input: ActorInput,
        actor_hidden: &[usize],
        critic_hidden: &[usize],
        init_noise_std: f32,
        memory: MemoryShape,
        device: &Device,
    ) -> Self {
        let k = num_actions / agents;
        let d = match input {
            ActorInput::AllAgents => num_obs,
            ActorInput::Own => num_obs / agents,
        };
        let split = |hidden: &[usize], input: usize| match hidden.split_last() {
            Some((last, base)) => (base.to_vec(), *last),
            None => (Vec::new(), input),
        };
        let (base, last) = split(actor_hidden, d);
        let mem = |input| Memory::new(memory.kind, input, memory.hidden, memory.layers, device);
        let memory_a = mem(last);
        let features = memory_a.as_ref().map_or(last, |m| m.output_width());
        let (cbase, clast) = split(critic_hidden, num_critic_obs);
        let memory_c = mem(clast);
        let (critic, critic_out, critic_head) = match &memory_c {
            Some(m) => (
                Mlp::new(num_critic_obs, &cbase, clast, device),
                Some(layer_norm(m.output_width(), device)),
                Some(LinearConfig::new(m.output_width(), agents).init(device)),
            ),
            None => (
                Mlp::new(num_critic_obs, critic_hidden, agents, device),
                None,
                None,
            ),
        };
        Self {
            actor: Mlp::new(d, &base, last, device),
            critic,
            log_std: log_std_param(k, init_noise_std, device),
            memory_a,
            memory_c,
            mappo: Some(MappoLayers {
                actor_in: layer_norm(d, device),
                actor_out: layer_norm(features, device),
                head: action_layer(features, k, device),
                critic_in: layer_norm(num_critic_obs, device),
                critic_out,
                critic_head,
            }),
            agents,
            all_agents_input: input == ActorInput::AllAgents,
            latent: None,
        }
    }

    /// The ids of the critic's parameters (its MLP, memory and MAPPO
    /// layers), for clipping its gradient apart from the actor's.
    pub fn critic_param_ids(&self) -> HashSet<ParamId> {
        let mut ids = Ids(HashSet::new());
        self.critic.visit(&mut ids);
        self.memory_c.visit(&mut ids);
        if let Some(l) = &self.mappo {
            l.critic_in.visit(&mut ids);
            l.critic_out.visit(&mut ids);
            l.critic_head.visit(&mut ids);
        }
        ids.0
    }

    /// MAPPO's critic on observations `[B, num_critic_obs]` → `[B, A]`,
    /// with `memory` its memory's step or replay.
    fn mappo_value(
        &self,
        l: &MappoLayers,
        critic_obs: Tensor<2>,
        memory: impl FnOnce(Tensor<2>) -> Tensor<2>,
    ) -> Tensor<2> {
        let x = l.critic_in.forward(critic_obs);
        match (&l.critic_out, &l.critic_head) {
            (Some(norm), Some(head)) => {
                head.forward(norm.forward(memory(elu(self.critic.forward(x)))))
            }
            _ => self.critic.forward(x),
        }
    }

    /// Zero recurrent states for `b` envs (empty for a feed-forward policy).
    pub fn initial_hidden(&self, b: usize, device: &Device) -> Hidden {
        let a = self.agents;
        Hidden {
            actor: self.memory_a.as_ref().map(|m| {
                m.zero_state(b * a, device)
                    .reshape([b, a * m.state_width()])
            }),
            critic: self.memory_c.as_ref().map(|m| m.zero_state(b, device)),
        }
    }

    /// Whether the networks carry state between steps.
    pub fn is_recurrent(&self) -> bool {
        self.memory_a.is_some() || self.memory_c.is_some()
    }

    /// `[1, num_actions]` log standard deviations (each agent's repeated).
    pub fn log_std_row(&self) -> Tensor<2> {
        self.log_std
            .val()
            .unsqueeze::<2>()
            .repeat_dim(1, self.agents)
    }

    /// Values `[B, A]` of critic observations `[B, num_critic_obs]`;
    /// advances the critic's state in `h`.
    pub fn value(&self, critic_obs: Tensor<2>, h: &mut Hidden) -> Tensor<2> {
        let mut step = |x| remember(&self.memory_c, x, &mut h.critic, 1);
        match &self.mappo {
            Some(l) => self.mappo_value(l, critic_obs, step),
            None => {
                let x = step(critic_obs);
                self.critic.forward(x)
            }
        }
    }

    /// Sample actions `[B, num_actions]` for observations `[B, num_obs]`;
    /// also returns each agent's log-probability `[B, A]` and the means
    /// `[B, num_actions]`. Advances the actor's state in `h`.
    pub fn act(&self, obs: Tensor<2>, h: &mut Hidden) -> (Tensor<2>, Tensor<2>, Tensor<2>) {
        let mean = self.act_inference(obs, h);
        let log_std = self.log_std_row();
        let eps = Tensor::<2>::random(mean.dims(), Distribution::Normal(0.0, 1.0), &mean.device());
        let actions = mean.clone() + eps * log_std.clone().exp();
        let lp = agent_sums(
            log_density(mean.clone(), log_std, actions.clone()),
            self.agents,
        );
        (actions, lp, mean)
    }

    /// The deterministic action (the mean), `[B, num_actions]`; advances
    /// the actor's state in `h`.
    pub fn act_inference(&self, obs: Tensor<2>, h: &mut Hidden) -> Tensor<2> {
        let b = obs.dims()[0];
        let x = self.split_agents(obs);
        let a = self.agents;
        let y = self.actor_rows(x, |x| remember(&self.memory_a, x, &mut h.actor, a));
        y.reshape([b, self.log_std.dims()[0] * a])
    }

    /// The actor on agent rows `[B · A, D]` → action means `[B · A, k]`,
    /// with `memory` the actor memory's step or replay: PPO runs it before
    /// the MLP, MAPPO between its MLP base and its output layers.
    fn actor_rows(&self, x: Tensor<2>, memory: impl FnOnce(Tensor<2>) -> Tensor<2>) -> Tensor<2> {
        match &self.mappo {
            Some(l) => {
                let f = memory(elu(self.actor.forward(l.actor_in.forward(x))));
                l.head.forward(l.actor_out.forward(f))
            }
            None => self.actor.forward(memory(self.body_input(x))),
        }
    }

    /// What the PPO actor's MLP reads of observations `[B, num_obs]`: the
    /// observation itself, or `[x_t, latent]` for a teacher or a student.
    pub fn body_input(&self, obs: Tensor<2>) -> Tensor<2> {
        match &self.latent {
            Some(l) => l.body_input(obs),
            None => obs,
        }
    }

    /// Plain, teacher or student.
    pub fn policy_kind(&self) -> PolicyKind {
        self.latent.as_ref().map_or(PolicyKind::Plain, |l| l.kind())
    }

    /// `[B, A · D]` → each agent's row: `[B · A, D]`, its own observation,
    /// or with every agent's input `[B · A, A · D]`, row `b · A + i` agent
    /// `i`'s block followed by the others' in agent order.
    pub fn split_agents(&self, obs: Tensor<2>) -> Tensor<2> {
        let [b, w] = obs.dims();
        let a = self.agents;
        if !self.all_agents_input {
            return obs.reshape([b * a, w / a]);
        }
        let d = w / a;
        let cols: Vec<i64> = (0..a)
            .flat_map(|i| std::iter::once(i).chain((0..a).filter(move |j| *j != i)))
            .flat_map(|blk| (blk * d..(blk + 1) * d).map(|c| c as i64))
            .collect();
        let idx = Tensor::<1, Int>::from_data(TensorData::new(cols, [a * w]), &obs.device());
        obs.select(1, idx).reshape([b * a, w])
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
        let (b, a) = (obs.dims()[0], self.agents);
        let x = self.split_agents(obs);
        let mean = self.actor_rows(x, |x| replay(&self.memory_a, x, &h0.actor, seq, a));
        let replay_c = |x| replay(&self.memory_c, x, &h0.critic, seq, 1);
        let value = match &self.mappo {
            Some(l) => self.mappo_value(l, critic_obs, replay_c),
            None => self.critic.forward(replay_c(critic_obs)),
        };
        let mean = mean.reshape([b, self.log_std.dims()[0] * a]);
        let log_std = self.log_std_row();
        Evaluation {
            log_prob: agent_sums(log_density(mean.clone(), log_std.clone(), actions), a),
            entropy: agent_sums(entropy_terms(log_std.clone()), a).expand([b, a]),
            value,
            mean,
            log_std,
        }
    }
}

/// Collects the ids of the parameters it visits.
struct Ids(HashSet<ParamId>);

impl ModuleVisitor for Ids {
    fn visit_float<const D: usize>(&mut self, p: &Param<Tensor<D>>) {
        self.0.insert(p.id);
    }
}

/// MAPPO's action layer: orthogonal weights with gain 0.01 and a zero
/// bias, so the first actions stay near the standing pose.
fn action_layer(features: usize, k: usize, device: &Device) -> Linear {
    let mut head = LinearConfig::new(features, k).init(device);
    head.weight = Initializer::Orthogonal { gain: 0.01 }.init([features, k], device);
    head.bias = Some(Initializer::Zeros.init([k], device));
    head
}

/// A learned log std of `k` actions starting at `ln(init_noise_std)`.
fn log_std_param(k: usize, init_noise_std: f32, device: &Device) -> Param<Tensor<1>> {
    Param::from_tensor(Tensor::<1>::full([k], init_noise_std.ln(), device))
}

/// Whether `agents` agents can share an actor over these widths: each must
/// divide evenly (an error names the width that does not).
pub fn check_agent_split(num_obs: usize, num_actions: usize, agents: usize) -> Result<(), String> {
    if agents == 0 {
        return Err("key `ppo.num_agents` must be at least 1".into());
    }
    for (what, w) in [("observation", num_obs), ("action", num_actions)] {
        if w % agents != 0 {
            return Err(format!(
                "MAPPO with `ppo.num_agents = {agents}` needs a policy {what} width divisible \
                 by it, but the env's is {w} (use `observations.preset = \"masq\"`)"
            ));
        }
    }
    Ok(())
}
