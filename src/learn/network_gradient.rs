//! The forward pass of an [`ActorCritic`]'s networks on stored transitions
//! with a tape, and its hand-written backward pass, for every network the
//! written-out PPO/MAPPO update takes ([`has_written_out_gradient`]):
//! feed-forward PPO (with a teacher's encoder), recurrent PPO (GRU layers
//! before each MLP) and MAPPO (layer norm → MLP → ELU → optional GRU →
//! layer norm → output layer; the critic likewise or a plain MLP). LSTM
//! policies and a latent with memory take Burn's autodiff.
//!
//! Shapes: `B` rows of transitions (a recurrent batch time-major, `B = T·M`
//! for `M` envs), `A` agents, `k` actions per agent; the actor's rows are
//! `[B · A, ·]` (row `b · A + i` is agent `i`).

use burn::nn::{LayerNorm, Linear};
use burn::tensor::Tensor;

use super::actor_critic::{ActorCritic, Sequences};
use super::gru_gradient::{gru_backward, gru_sequence_taped, GruTape};
use super::layer_norm_gradient::{layer_norm_backward, layer_norm_taped, LayerNormTape};
use super::memory::{keep_mask, Memory};
use super::mlp::{elu_with_derivative, LayerGrad, Mlp, MlpTape};
use super::param_grads::ParamGrads;

/// Whether [`forward_taped`] and [`backward`] cover `model`: no LSTM, and
/// no latent input together with memory.
pub fn has_written_out_gradient(model: &ActorCritic) -> bool {
    let lstm = [&model.memory_a, &model.memory_c]
        .into_iter()
        .flatten()
        .any(Memory::is_lstm);
    !lstm && !(model.latent.is_some() && model.is_recurrent())
}

/// What [`backward`] needs of [`forward_taped`]'s pass.
pub struct NetworkTape {
    actor: ActorTape,
    critic: CriticTape,
}

enum ActorTape {
    /// PPO: optional memory, optional encoder, then the MLP.
    Ppo {
        memory: Vec<GruTape>,
        encoder: Option<MlpTape>,
        mlp: MlpTape,
    },
    /// MAPPO's shared actor.
    Mappo(StackTape),
}

enum CriticTape {
    /// PPO's, and MAPPO's without memory (after its layer norm).
    Plain {
        norm_in: Option<LayerNormTape>,
        memory: Vec<GruTape>,
        mlp: MlpTape,
    },
    /// MAPPO's recurrent critic.
    Mappo(StackTape),
}

/// MAPPO's layer norm → MLP → ELU → optional memory → layer norm → linear
/// output: its shared actor, and its critic with memory.
struct Stack<'a> {
    norm_in: &'a LayerNorm,
    mlp: &'a Mlp,
    memory: &'a Option<Memory>,
    norm_out: &'a LayerNorm,
    head: &'a Linear,
}

/// What [`Stack::backward`] needs of [`Stack::forward_taped`].
struct StackTape {
    norm_in: LayerNormTape,
    mlp: MlpTape,
    elu: Tensor<2>,
    memory: Vec<GruTape>,
    norm_out: LayerNormTape,
    features: Tensor<2>,
}

impl Stack<'_> {
    /// The actor's: layer norms, base MLP, memory and output layer.
    fn actor(model: &ActorCritic) -> Option<Stack<'_>> {
        let l = model.mappo.as_ref()?;
        Some(Stack {
            norm_in: &l.actor_in,
            mlp: &model.actor,
            memory: &model.memory_a,
            norm_out: &l.actor_out,
            head: &l.head,
        })
    }

    /// The critic's, where it has memory (else it is a plain MLP).
    fn critic(model: &ActorCritic) -> Option<Stack<'_>> {
        let l = model.mappo.as_ref()?;
        Some(Stack {
            norm_in: &l.critic_in,
            mlp: &model.critic,
            memory: &model.memory_c,
            norm_out: l.critic_out.as_ref()?,
            head: l.critic_head.as_ref()?,
        })
    }

    /// Rows `x` `[R, D]` → outputs `[R, out]` and the tape; the memory
    /// replays from `state` over `seq` with `agents` rows per env.
    fn forward_taped(
        &self,
        x: Tensor<2>,
        state: &Option<Tensor<2>>,
        seq: Option<&Sequences>,
        agents: usize,
    ) -> (Tensor<2>, StackTape) {
        let (x, norm_in) = layer_norm_taped(self.norm_in, x);
        let (pre, mlp) = self.mlp.forward_taped(x);
        let (y, elu) = elu_with_derivative(pre);
        let (f, memory) = replay_taped(self.memory, y, state, seq, agents);
        let (features, norm_out) = layer_norm_taped(self.norm_out, f);
        let out = self.head.forward(features.clone());
        let tape = StackTape {
            norm_in,
            mlp,
            elu,
            memory,
            norm_out,
            features,
        };
        (out, tape)
    }

    /// Every parameter's gradient from `d` `[R, out]`, the loss's gradient
    /// with respect to the outputs of the pass that made `tape`.
    fn backward(&self, tape: StackTape, d: Tensor<2>, g: &mut ParamGrads) {
        let d = linear_backward(self.head, tape.features, d, g);
        let (dg, db, d) = layer_norm_backward(self.norm_out, tape.norm_out, d, true);
        g.layer_norm(self.norm_out, dg, db);
        let d = match self.memory {
            Some(m) => memory_backward(m, tape.memory, d.expect("asked"), true, g),
            None => d,
        };
        let (layers, d) = self
            .mlp
            .backward_to_input(tape.mlp, d.expect("asked") * tape.elu);
        push_mlp(self.mlp.layers(), layers, g);
        let (dg, db, _) = layer_norm_backward(self.norm_in, tape.norm_in, d, false);
        g.layer_norm(self.norm_in, dg, db);
    }
}

/// Memory layers replayed one after another over `x` `[T·b, D]` from
/// states `[b, S]`, with masks `keep` `[b, 1]` before steps `1..T`.
fn memory_taped(
    m: &Memory,
    mut x: Tensor<2>,
    state: Tensor<2>,
    keep: &[Tensor<2>],
) -> (Tensor<2>, Vec<GruTape>) {
    let h = m.output_width();
    let mut tapes = Vec::new();
    for (l, cell) in m.gru_layers().iter().enumerate() {
        let s0 = state.clone().narrow(1, l * h, h);
        let (y, tape) = gru_sequence_taped(cell, x, s0, keep.to_vec());
        tapes.push(tape);
        x = y;
    }
    (x, tapes)
}

fn memory_backward(
    m: &Memory,
    tapes: Vec<GruTape>,
    mut d: Tensor<2>,
    to_input: bool,
    into: &mut ParamGrads,
) -> Option<Tensor<2>> {
    for (l, (cell, tape)) in m.gru_layers().iter().zip(tapes).enumerate().rev() {
        d = gru_backward(cell, tape, d, to_input || l > 0, into)?;
    }
    Some(d)
}

/// An optional memory on rows `x` `[T·b, D]` of a sequence batch: the
/// states `[envs, agents · S]` become `[b, S]` and each env's done masks
/// its agents' rows.
fn replay_taped(
    memory: &Option<Memory>,
    x: Tensor<2>,
    state: &Option<Tensor<2>>,
    seq: Option<&Sequences>,
    agents: usize,
) -> (Tensor<2>, Vec<GruTape>) {
    let Some(m) = memory else {
        return (x, Vec::new());
    };
    let seq = seq.expect("a recurrent policy is evaluated on sequences");
    let (t, rows) = (seq.steps, x.dims()[0]);
    let b = rows / t;
    let (s, dones) = seq.replay_inputs(m, state, rows, agents, &x.device());
    let keep: Vec<Tensor<2>> = (1..t)
        .map(|k| keep_mask(dones.clone().narrow(0, k - 1, 1).reshape([b])))
        .collect();
    memory_taped(m, x, s, &keep)
}

/// The output layer's gradients from `d` `[R, out]` at input `x` `[R, in]`;
/// returns the input's gradient.
fn linear_backward(layer: &Linear, x: Tensor<2>, d: Tensor<2>, into: &mut ParamGrads) -> Tensor<2> {
    let d_x = d.clone().matmul(layer.weight.val().transpose());
    into.linear(
        layer,
        LayerGrad {
            weight: x.transpose().matmul(d.clone()),
            bias: layer
                .bias
                .as_ref()
                .map(|_| d.sum_dim(0).squeeze_dim::<1>(0)),
        },
    );
    d_x
}

/// The action means `[B, A · k]` and values `[B, A]` of policy and critic
/// observations `[B, ·]` (as [`ActorCritic::evaluate`]'s), and the tape.
pub fn forward_taped(
    model: &ActorCritic,
    obs: Tensor<2>,
    critic_obs: Tensor<2>,
    seq: Option<&Sequences>,
) -> (Tensor<2>, Tensor<2>, NetworkTape) {
    let (b, a) = (obs.dims()[0], model.agents);
    let h0 = seq.map(|s| &s.hidden);
    let actor_state = h0.and_then(|h| h.actor.clone());
    let critic_state = h0.and_then(|h| h.critic.clone());
    let (mean, actor) = match Stack::actor(model) {
        Some(st) => {
            let (mean, tape) = st.forward_taped(model.split_agents(obs), &actor_state, seq, a);
            (mean, ActorTape::Mappo(tape))
        }
        None => {
            let (x, encoder) = match &model.latent {
                Some(l) => l.body_input_taped(obs),
                None => (obs, None),
            };
            let (x, memory) = replay_taped(&model.memory_a, x, &actor_state, seq, 1);
            let (mean, mlp) = model.actor.forward_taped(x);
            let tape = ActorTape::Ppo {
                memory,
                encoder,
                mlp,
            };
            (mean, tape)
        }
    };
    let (value, critic) = match Stack::critic(model) {
        Some(st) => {
            let (value, tape) = st.forward_taped(critic_obs, &critic_state, seq, 1);
            (value, CriticTape::Mappo(tape))
        }
        None => {
            let (x, norm_in) = match &model.mappo {
                Some(l) => {
                    let (x, t) = layer_norm_taped(&l.critic_in, critic_obs);
                    (x, Some(t))
                }
                None => (critic_obs, None),
            };
            let (x, memory) = replay_taped(&model.memory_c, x, &critic_state, seq, 1);
            let (value, mlp) = model.critic.forward_taped(x);
            let tape = CriticTape::Plain {
                norm_in,
                memory,
                mlp,
            };
            (value, tape)
        }
    };
    let mean = mean.reshape([b, model.log_std.dims()[0] * a]);
    (mean, value, NetworkTape { actor, critic })
}

/// The gradients of every network parameter but the log std, given the
/// loss's gradients `d_mean` `[B, A · k]` and `d_value` `[B, A]` with
/// respect to [`forward_taped`]'s outputs.
pub fn backward(
    model: &ActorCritic,
    tape: NetworkTape,
    d_mean: Tensor<2>,
    d_value: Tensor<2>,
) -> ParamGrads {
    let mut g = ParamGrads::default();
    actor_backward(model, tape.actor, d_mean, &mut g);
    critic_backward(model, tape.critic, d_value, &mut g);
    g
}

fn actor_backward(model: &ActorCritic, tape: ActorTape, d_mean: Tensor<2>, g: &mut ParamGrads) {
    match tape {
        ActorTape::Mappo(tape) => {
            let [b, w] = d_mean.dims();
            let d = d_mean.reshape([b * model.agents, w / model.agents]);
            Stack::actor(model)
                .expect("a MAPPO tape")
                .backward(tape, d, g);
        }
        ActorTape::Ppo {
            memory,
            encoder,
            mlp,
        } => {
            let needs_input = encoder.is_some() || model.memory_a.is_some();
            let (layers, d) = if needs_input {
                let (layers, d) = model.actor.backward_to_input(mlp, d_mean);
                (layers, Some(d))
            } else {
                (model.actor.backward(mlp, d_mean), None)
            };
            push_mlp(model.actor.layers(), layers, g);
            let d = match &model.memory_a {
                Some(m) => memory_backward(m, memory, d.expect("asked"), encoder.is_some(), g),
                None => d,
            };
            if let (Some(t), Some(l)) = (encoder, &model.latent) {
                let enc = l.encoder_backward(t, d.expect("asked"));
                push_mlp(l.encoder.layers(), enc, g);
            }
        }
    }
}

fn critic_backward(model: &ActorCritic, tape: CriticTape, d_value: Tensor<2>, g: &mut ParamGrads) {
    match tape {
        CriticTape::Mappo(tape) => {
            let st = Stack::critic(model).expect("a recurrent MAPPO critic");
            st.backward(tape, d_value, g);
        }
        CriticTape::Plain {
            norm_in,
            memory,
            mlp,
        } => {
            let needs_input = norm_in.is_some() || model.memory_c.is_some();
            let (layers, d) = if needs_input {
                let (layers, d) = model.critic.backward_to_input(mlp, d_value);
                (layers, Some(d))
            } else {
                (model.critic.backward(mlp, d_value), None)
            };
            push_mlp(model.critic.layers(), layers, g);
            let d = match &model.memory_c {
                Some(m) => memory_backward(m, memory, d.expect("asked"), norm_in.is_some(), g),
                None => d,
            };
            if let (Some(t), Some(l)) = (norm_in, &model.mappo) {
                let (dg, db, _) = layer_norm_backward(&l.critic_in, t, d.expect("asked"), false);
                g.layer_norm(&l.critic_in, dg, db);
            }
        }
    }
}

/// An MLP's layer gradients (last layer first, as [`Mlp::backward`](super::mlp::Mlp::backward)
/// gives them) under their layers' ids.
fn push_mlp(layers: &[Linear], grads: Vec<LayerGrad>, g: &mut ParamGrads) {
    for (layer, lg) in layers.iter().rev().zip(grads) {
        g.linear(layer, lg);
    }
}
