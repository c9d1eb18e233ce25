//! Recurrent memory in front of an MLP (rsl_rl's `Memory` of
//! `ActorCriticRecurrent`): stacked GRU or LSTM layers stepped one policy
//! step at a time in rollouts and replayed over a rollout's sequences, with
//! the state zeroed where an episode ended, in the update.

use burn::module::Module;
use burn::nn::{Gru, GruConfig, Lstm, LstmConfig, LstmState};
use burn::tensor::{Device, Tensor};
use serde::{Deserialize, Serialize};

/// Which recurrent cell, if any, sits before the actor and critic MLPs.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum RnnType {
    /// Feed-forward policy.
    #[default]
    None,
    /// Gated recurrent unit.
    Gru,
    /// Long short-term memory.
    Lstm,
}

/// Stacked recurrent layers of one width.
///
/// The state of a batch is one `[B, S]` tensor: per layer its hidden state
/// (GRU, `S = L·H`) or its cell then hidden state (LSTM, `S = 2·L·H`).
#[derive(Module, Debug)]
pub struct Memory {
    gru: Vec<Gru>,
    lstm: Vec<Lstm>,
    hidden: usize,
}

impl Memory {
    /// `layers` layers of `kind` taking `input`-wide rows to `hidden`-wide
    /// ones; `None` for [`RnnType::None`].
    pub fn new(
        kind: RnnType,
        input: usize,
        hidden: usize,
        layers: usize,
        device: &Device,
    ) -> Option<Self> {
        let width = |l: usize| if l == 0 { input } else { hidden };
        let (gru, lstm) = match kind {
            RnnType::None => return None,
            RnnType::Gru => (
                (0..layers)
                    .map(|l| GruConfig::new(width(l), hidden, true).init(device))
                    .collect(),
                Vec::new(),
            ),
            RnnType::Lstm => (
                Vec::new(),
                (0..layers)
                    .map(|l| LstmConfig::new(width(l), hidden, true).init(device))
                    .collect(),
            ),
        };
        Some(Self { gru, lstm, hidden })
    }

    /// The GRU layers, input first (empty for an LSTM).
    pub fn gru_layers(&self) -> &[Gru] {
        &self.gru
    }

    /// The LSTM layers, input first (empty for a GRU).
    pub fn lstm_layers(&self) -> &[Lstm] {
        &self.lstm
    }

    /// Whether the layers are LSTMs.
    pub fn is_lstm(&self) -> bool {
        !self.lstm.is_empty()
    }

    /// Output width `H`.
    pub fn output_width(&self) -> usize {
        self.hidden
    }

    /// State width `S`.
    pub fn state_width(&self) -> usize {
        self.hidden * (self.gru.len() + 2 * self.lstm.len())
    }

    /// The zero state of `b` rows, `[b, S]`.
    pub fn zero_state(&self, b: usize, device: &Device) -> Tensor<2> {
        Tensor::zeros([b, self.state_width()], device)
    }

    /// One step: input `[B, D]` and state `[B, S]` → output `[B, H]` and the
    /// next state `[B, S]`.
    pub fn step(&self, x: Tensor<2>, state: Tensor<2>) -> (Tensor<2>, Tensor<2>) {
        let [b, _] = x.dims();
        let h = self.hidden;
        let mut x = x;
        let mut next = Vec::new();
        for (l, cell) in self.gru.iter().enumerate() {
            let s = state.clone().narrow(1, l * h, h);
            x = cell
                .forward(x.unsqueeze_dim::<3>(1), Some(s))
                .reshape([b, h]);
            next.push(x.clone());
        }
        for (l, cell) in self.lstm.iter().enumerate() {
            let c = state.clone().narrow(1, 2 * l * h, h);
            let s = state.clone().narrow(1, (2 * l + 1) * h, h);
            let (y, st) = cell.forward(x.unsqueeze_dim::<3>(1), Some(LstmState::new(c, s)));
            x = y.reshape([b, h]);
            next.push(st.cell);
            next.push(st.hidden);
        }
        (x, Tensor::cat(next, 1))
    }

    /// Replay `T` steps: inputs `[T, B, D]` from `state` `[B, S]`, where
    /// `dones` `[T, B]` is 1 after a step that ended an episode (the state
    /// is zeroed before the next one); outputs `[T, B, H]`.
    pub fn sequence(&self, x: Tensor<3>, state: Tensor<2>, dones: Tensor<2>) -> Tensor<3> {
        let [t, b, d] = x.dims();
        let mut s = state;
        let mut out = Vec::with_capacity(t);
        for k in 0..t {
            if k > 0 {
                s = s * keep_mask(dones.clone().narrow(0, k - 1, 1).reshape([b]));
            }
            let (y, next) = self.step(x.clone().narrow(0, k, 1).reshape([b, d]), s);
            s = next;
            out.push(y);
        }
        Tensor::stack(out, 0)
    }
}

/// `1 − done` as a `[B, 1]` column, to zero the states of ended episodes.
pub fn keep_mask(dones: Tensor<1>) -> Tensor<2> {
    let b = dones.dims()[0];
    dones.neg().add_scalar(1.0).reshape([b, 1])
}
