//! A GRU layer replayed over stored sequences with a hand-written
//! backward pass through time (for the written-out recurrent and MAPPO
//! updates); the same function as Burn's [`Gru`] with `reset_after`:
//!
//! ```text
//! u = σ(x W_xu + b_xu + h W_hu + b_hu)        update gate
//! r = σ(x W_xr + b_xr + h W_hr + b_hr)        reset gate
//! n = tanh(x W_xn + b_xn + r ⊙ (h W_hn + b_hn))
//! h' = (1 − u) ⊙ n + u ⊙ h
//! ```
//!
//! where `h` is the previous step's state with the rows of ended episodes
//! zeroed ([`Memory::sequence`](super::memory::Memory::sequence)). The
//! input products of all `T` steps are one `[T·b, D] × [D, 3H]` product
//! before the loop, and the weight gradients and the input's gradient are
//! one product each after it; only `h W_h` and its transpose stay in the
//! loop over steps.

use burn::nn::{Gru, Linear};
use burn::tensor::activation::sigmoid;
use burn::tensor::Tensor;

use super::mlp::LayerGrad;
use super::param_grads::ParamGrads;

/// The three gates' transforms side by side (update, reset, new):
/// input `[D, 3H]`, hidden `[H, 3H]`, their biases `[3H]`.
struct Gates {
    w_x: Tensor<2>,
    b_x: Option<Tensor<1>>,
    w_h: Tensor<2>,
    b_h: Option<Tensor<1>>,
}

fn gates(cell: &Gru) -> Gates {
    let g = [&cell.update_gate, &cell.reset_gate, &cell.new_gate];
    let weights = |f: fn(&burn::nn::GateController) -> &Linear| {
        Tensor::cat(g.iter().map(|c| f(c).weight.val()).collect(), 1)
    };
    let biases = |f: fn(&burn::nn::GateController) -> &Linear| {
        let b: Option<Vec<Tensor<1>>> = g
            .iter()
            .map(|c| f(c).bias.as_ref().map(|b| b.val()))
            .collect();
        b.map(|b| Tensor::cat(b, 0))
    };
    Gates {
        w_x: weights(|c| &c.input_transform),
        b_x: biases(|c| &c.input_transform),
        w_h: weights(|c| &c.hidden_transform),
        b_h: biases(|c| &c.hidden_transform),
    }
}

fn plus_bias(x: Tensor<2>, b: &Option<Tensor<1>>) -> Tensor<2> {
    match b {
        Some(b) => {
            let w = b.dims()[0];
            x + b.clone().reshape([1, w])
        }
        None => x,
    }
}

/// What [`gru_backward`] needs of a replay: the inputs `[T·b, D]`, and per
/// step the state it read (masked) `[b, H]`, the gates `u`, `r`, the
/// candidate `n` and the hidden part of the new gate `h W_hn + b_hn`, each
/// `[b, H]`, and the masks `[b, 1]` applied before steps `1..T`.
pub struct GruTape {
    x: Tensor<2>,
    h_in: Vec<Tensor<2>>,
    u: Vec<Tensor<2>>,
    r: Vec<Tensor<2>>,
    n: Vec<Tensor<2>>,
    hn: Vec<Tensor<2>>,
    keep: Vec<Tensor<2>>,
}

/// Replay `cell` over `T = keep.len() + 1` steps of `b` rows: inputs `x`
/// `[T·b, D]` (time-major, row `t·b + j`), state `s0` `[b, H]` before the
/// first step, `keep[k − 1]` `[b, 1]` the mask (1 − done) applied to the
/// state before step `k`; outputs `[T·b, H]` (each step's new state) and
/// the tape.
pub fn gru_sequence_taped(
    cell: &Gru,
    x: Tensor<2>,
    s0: Tensor<2>,
    keep: Vec<Tensor<2>>,
) -> (Tensor<2>, GruTape) {
    let g = gates(cell);
    let h = cell.d_hidden;
    let t = keep.len() + 1;
    let b = x.dims()[0] / t;
    let x_part = plus_bias(x.clone().matmul(g.w_x.clone()), &g.b_x); // [T·b, 3H]
    let mut tape = GruTape {
        x,
        h_in: Vec::with_capacity(t),
        u: Vec::with_capacity(t),
        r: Vec::with_capacity(t),
        n: Vec::with_capacity(t),
        hn: Vec::with_capacity(t),
        keep,
    };
    let mut state = s0;
    let mut out = Vec::with_capacity(t);
    for k in 0..t {
        if k > 0 {
            state = state * tape.keep[k - 1].clone();
        }
        let xs = x_part.clone().narrow(0, k * b, b);
        let hs = plus_bias(state.clone().matmul(g.w_h.clone()), &g.b_h);
        let ur = sigmoid(xs.clone().narrow(1, 0, 2 * h) + hs.clone().narrow(1, 0, 2 * h));
        let (u, r) = (ur.clone().narrow(1, 0, h), ur.narrow(1, h, h));
        let hn = hs.narrow(1, 2 * h, h);
        let n = (xs.narrow(1, 2 * h, h) + r.clone() * hn.clone()).tanh();
        let next = n.clone() + u.clone() * (state.clone() - n.clone());
        out.push(next.clone());
        tape.h_in.push(state);
        tape.u.push(u);
        tape.r.push(r);
        tape.n.push(n);
        tape.hn.push(hn);
        state = next;
    }
    (Tensor::cat(out, 0), tape)
}

/// The gradients of `cell`'s parameters, and with `to_input` of the
/// inputs `[T·b, D]`, from `d_out` `[T·b, H]`, the loss's gradient with
/// respect to the outputs of the replay that made `tape`. The stored
/// first state gets none (it is data).
pub fn gru_backward(
    cell: &Gru,
    tape: GruTape,
    d_out: Tensor<2>,
    to_input: bool,
    into: &mut ParamGrads,
) -> Option<Tensor<2>> {
    let g = gates(cell);
    let h = cell.d_hidden;
    let t = tape.u.len();
    let b = d_out.dims()[0] / t;
    let w_h_t = g.w_h.clone().transpose();
    let mut d_x_part = Vec::with_capacity(t); // per step [b, 3H], input side
    let mut d_h_part = Vec::with_capacity(t); // per step [b, 3H], hidden side
    let mut carry: Option<Tensor<2>> = None;
    for k in (0..t).rev() {
        let mut dh = d_out.clone().narrow(0, k * b, b);
        if let Some(c) = carry.take() {
            dh = dh + c;
        }
        let (u, r, n, hn) = (&tape.u[k], &tape.r[k], &tape.n[k], &tape.hn[k]);
        let one_minus = |v: &Tensor<2>| v.clone().neg().add_scalar(1.0);
        let d_n_pre = dh.clone() * one_minus(u) * one_minus(&n.clone().square());
        let d_u_pre = dh.clone() * (tape.h_in[k].clone() - n.clone()) * u.clone() * one_minus(u);
        let d_r_pre = d_n_pre.clone() * hn.clone() * r.clone() * one_minus(r);
        let d_hn = d_n_pre.clone() * r.clone();
        let gh = Tensor::cat(vec![d_u_pre.clone(), d_r_pre.clone(), d_hn], 1);
        let d_h_in = dh * u.clone() + gh.clone().matmul(w_h_t.clone());
        if k > 0 {
            carry = Some(d_h_in * tape.keep[k - 1].clone());
        }
        d_x_part.push(Tensor::cat(vec![d_u_pre, d_r_pre, d_n_pre], 1));
        d_h_part.push(gh);
    }
    d_x_part.reverse();
    d_h_part.reverse();
    let (gx, gh) = (Tensor::cat(d_x_part, 0), Tensor::cat(d_h_part, 0)); // [T·b, 3H]
    let h_in = Tensor::cat(tape.h_in, 0); // [T·b, H]
    let column_sum = |t: &Tensor<2>| t.clone().sum_dim(0).squeeze_dim::<1>(0);
    let (dw_x, db_x) = (
        tape.x.clone().transpose().matmul(gx.clone()),
        column_sum(&gx),
    );
    let (dw_h, db_h) = (h_in.transpose().matmul(gh.clone()), column_sum(&gh));
    let gates = [&cell.update_gate, &cell.reset_gate, &cell.new_gate];
    for (i, gate) in gates.iter().enumerate() {
        let part = |w: &Tensor<2>, bias: &Tensor<1>| LayerGrad {
            weight: w.clone().narrow(1, i * h, h),
            bias: Some(bias.clone().narrow(0, i * h, h)),
        };
        into.linear(&gate.input_transform, part(&dw_x, &db_x));
        into.linear(&gate.hidden_transform, part(&dw_h, &db_h));
    }
    to_input.then(|| gx.matmul(g.w_x.transpose()))
}
