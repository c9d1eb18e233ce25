//! A GRU layer replayed over stored sequences with a hand-written
//! backward pass through time (for the written-out recurrent and MAPPO
//! updates); the same function as Burn's [`Gru`] with `reset_after` and its
//! default sigmoid and tanh, no state clipping (as [`Memory`](super::memory::Memory)
//! builds them):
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
//! loop over steps. On the CPU (flex) each step's gate math is one pass over
//! host memory ([`super::gru_kernel`]); elsewhere it is Burn's ops.

use burn::nn::{Gru, Linear};
use burn::tensor::activation::sigmoid;
use burn::tensor::{Device, Tensor, TensorData};

use super::gru_kernel::{backward_step, forward_step, BackwardStep, ForwardStep};
use super::mlp::{on_host, LayerGrad};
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
/// step the state it read (masked), the gates `u`, `r`, the candidate `n`
/// and the hidden part of the new gate `h W_hn + b_hn`, each `[b, H]`, and
/// the masks applied before steps `1..T`.
pub struct GruTape {
    x: Tensor<2>,
    steps: Steps,
}

enum Steps {
    /// Burn tensors per step (masks `[b, 1]`).
    Tensors {
        h_in: Vec<Tensor<2>>,
        u: Vec<Tensor<2>>,
        r: Vec<Tensor<2>>,
        n: Vec<Tensor<2>>,
        hn: Vec<Tensor<2>>,
        keep: Vec<Tensor<2>>,
    },
    /// Host memory, all steps in one buffer each (`[T·b·H]`, time-major;
    /// masks `[(T − 1)·b]`).
    Host {
        steps: usize,
        h_in: Vec<f32>,
        u: Vec<f32>,
        r: Vec<f32>,
        n: Vec<f32>,
        hn: Vec<f32>,
        keep: Vec<f32>,
    },
}

fn host(t: Tensor<2>) -> Vec<f32> {
    t.into_data().try_into_vec::<f32>().expect("f32 data")
}

fn tensor(v: Vec<f32>, shape: [usize; 2], device: &Device) -> Tensor<2> {
    Tensor::from_data(TensorData::new(v, shape), device)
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
    let math = if on_host(&x) {
        GateMath::Host
    } else {
        GateMath::Tensors
    };
    gru_sequence_taped_with(cell, x, s0, keep, math)
}

/// Where a step's element-wise gate math runs.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum GateMath {
    /// One pass over host memory (flex tensors only).
    Host,
    /// Burn's ops (any device).
    Tensors,
}

/// [`gru_sequence_taped`] with the gate math chosen (tests compare both).
pub fn gru_sequence_taped_with(
    cell: &Gru,
    x: Tensor<2>,
    s0: Tensor<2>,
    keep: Vec<Tensor<2>>,
    math: GateMath,
) -> (Tensor<2>, GruTape) {
    let g = gates(cell);
    let t = keep.len() + 1;
    let x_part = plus_bias(x.clone().matmul(g.w_x.clone()), &g.b_x); // [T·b, 3H]
    let (out, steps) = match math {
        GateMath::Host => sequence_host(cell.d_hidden, &g, x_part, s0, keep, t),
        GateMath::Tensors => sequence_tensors(cell.d_hidden, &g, x_part, s0, keep, t),
    };
    (out, GruTape { x, steps })
}

fn sequence_tensors(
    h: usize,
    g: &Gates,
    x_part: Tensor<2>,
    s0: Tensor<2>,
    keep: Vec<Tensor<2>>,
    t: usize,
) -> (Tensor<2>, Steps) {
    let b = x_part.dims()[0] / t;
    let (mut h_in, mut us, mut rs, mut ns, mut hns) = (vec![], vec![], vec![], vec![], vec![]);
    let mut state = s0;
    let mut out = Vec::with_capacity(t);
    for k in 0..t {
        if k > 0 {
            state = state * keep[k - 1].clone();
        }
        let xs = x_part.clone().narrow(0, k * b, b);
        let hs = plus_bias(state.clone().matmul(g.w_h.clone()), &g.b_h);
        let ur = sigmoid(xs.clone().narrow(1, 0, 2 * h) + hs.clone().narrow(1, 0, 2 * h));
        let (u, r) = (ur.clone().narrow(1, 0, h), ur.narrow(1, h, h));
        let hn = hs.narrow(1, 2 * h, h);
        let n = (xs.narrow(1, 2 * h, h) + r.clone() * hn.clone()).tanh();
        let next = n.clone() + u.clone() * (state.clone() - n.clone());
        out.push(next.clone());
        h_in.push(state);
        us.push(u);
        rs.push(r);
        ns.push(n);
        hns.push(hn);
        state = next;
    }
    let steps = Steps::Tensors {
        h_in,
        u: us,
        r: rs,
        n: ns,
        hn: hns,
        keep,
    };
    (Tensor::cat(out, 0), steps)
}

fn sequence_host(
    h: usize,
    g: &Gates,
    x_part: Tensor<2>,
    s0: Tensor<2>,
    keep: Vec<Tensor<2>>,
    t: usize,
) -> (Tensor<2>, Steps) {
    let device = x_part.device();
    let b = x_part.dims()[0] / t;
    let x_part = host(x_part);
    let keep: Vec<f32> = keep.into_iter().flat_map(host).collect();
    let len = t * b * h;
    let (mut h_in, mut u, mut r) = (vec![0.0; len], vec![0.0; len], vec![0.0; len]);
    let (mut n, mut hn, mut out) = (vec![0.0; len], vec![0.0; len], vec![0.0; len]);
    let mut state = host(s0);
    for k in 0..t {
        if k > 0 {
            for (row, m) in state.chunks_mut(h).zip(&keep[(k - 1) * b..k * b]) {
                row.iter_mut().for_each(|v| *v *= m);
            }
        }
        let hs = host(plus_bias(
            tensor(state.clone(), [b, h], &device).matmul(g.w_h.clone()),
            &g.b_h,
        ));
        let at = k * b * h..(k + 1) * b * h;
        h_in[at.clone()].copy_from_slice(&state);
        forward_step(
            h,
            ForwardStep {
                x: &x_part[3 * at.start..3 * at.end],
                hs: &hs,
                h_in: &state,
                u: &mut u[at.clone()],
                r: &mut r[at.clone()],
                n: &mut n[at.clone()],
                hn: &mut hn[at.clone()],
                next: &mut out[at.clone()],
            },
        );
        state.copy_from_slice(&out[at]);
    }
    let steps = Steps::Host {
        steps: t,
        h_in,
        u,
        r,
        n,
        hn,
        keep,
    };
    (tensor(out, [t * b, h], &device), steps)
}

/// Per-step pre-activation gradients (input side `gx`, hidden side `gh`,
/// each `[T·b, 3H]` time-major) and the states read `[T·b, H]`.
struct StepGradients {
    gx: Tensor<2>,
    gh: Tensor<2>,
    h_in: Tensor<2>,
}

fn backward_tensors(w_h_t: Tensor<2>, steps: Steps, d_out: Tensor<2>) -> StepGradients {
    let Steps::Tensors {
        h_in,
        u,
        r,
        n,
        hn,
        keep,
    } = steps
    else {
        unreachable!("a tensor tape")
    };
    let t = u.len();
    let b = d_out.dims()[0] / t;
    let mut d_x_part = Vec::with_capacity(t);
    let mut d_h_part = Vec::with_capacity(t);
    let mut carry: Option<Tensor<2>> = None;
    let one_minus = |v: &Tensor<2>| v.clone().neg().add_scalar(1.0);
    for k in (0..t).rev() {
        let mut dh = d_out.clone().narrow(0, k * b, b);
        if let Some(c) = carry.take() {
            dh = dh + c;
        }
        let (u, r, n, hn) = (&u[k], &r[k], &n[k], &hn[k]);
        let d_n_pre = dh.clone() * one_minus(u) * one_minus(&n.clone().square());
        let d_u_pre = dh.clone() * (h_in[k].clone() - n.clone()) * u.clone() * one_minus(u);
        let d_r_pre = d_n_pre.clone() * hn.clone() * r.clone() * one_minus(r);
        let d_hn = d_n_pre.clone() * r.clone();
        let gh = Tensor::cat(vec![d_u_pre.clone(), d_r_pre.clone(), d_hn], 1);
        if k > 0 {
            let d_h_in = dh * u.clone() + gh.clone().matmul(w_h_t.clone());
            carry = Some(d_h_in * keep[k - 1].clone());
        }
        d_x_part.push(Tensor::cat(vec![d_u_pre, d_r_pre, d_n_pre], 1));
        d_h_part.push(gh);
    }
    d_x_part.reverse();
    d_h_part.reverse();
    StepGradients {
        gx: Tensor::cat(d_x_part, 0),
        gh: Tensor::cat(d_h_part, 0),
        h_in: Tensor::cat(h_in, 0),
    }
}

fn backward_host(h: usize, w_h_t: Tensor<2>, steps: Steps, d_out: Tensor<2>) -> StepGradients {
    let Steps::Host {
        steps: t,
        h_in,
        u,
        r,
        n,
        hn,
        keep,
    } = steps
    else {
        unreachable!("a host tape")
    };
    let device = d_out.device();
    let b = d_out.dims()[0] / t;
    let d_out = host(d_out);
    let (mut gx, mut gh) = (vec![0.0; 3 * t * b * h], vec![0.0; 3 * t * b * h]);
    let (mut dh, mut dh_u, mut carry) = (vec![0.0; b * h], vec![0.0; b * h], vec![0.0; b * h]);
    for k in (0..t).rev() {
        let at = k * b * h..(k + 1) * b * h;
        for ((d, o), c) in dh.iter_mut().zip(&d_out[at.clone()]).zip(&carry) {
            *d = o + c;
        }
        let g3 = 3 * at.start..3 * at.end;
        backward_step(
            h,
            BackwardStep {
                dh: &dh,
                u: &u[at.clone()],
                r: &r[at.clone()],
                n: &n[at.clone()],
                hn: &hn[at.clone()],
                h_in: &h_in[at.clone()],
                gx: &mut gx[g3.clone()],
                gh: &mut gh[g3.clone()],
                dh_u: &mut dh_u,
            },
        );
        if k > 0 {
            let through = host(tensor(gh[g3].to_vec(), [b, 3 * h], &device).matmul(w_h_t.clone()));
            let keep = &keep[(k - 1) * b..k * b];
            for (j, m) in keep.iter().enumerate() {
                for c in j * h..(j + 1) * h {
                    carry[c] = (dh_u[c] + through[c]) * m;
                }
            }
        }
    }
    StepGradients {
        gx: tensor(gx, [t * b, 3 * h], &device),
        gh: tensor(gh, [t * b, 3 * h], &device),
        h_in: tensor(h_in, [t * b, h], &device),
    }
}

/// The gradients of `cell`'s parameters (into `into`), and with `to_input`
/// of the inputs `[T·b, D]`, from `d_out` `[T·b, H]`, the loss's gradient
/// with respect to the outputs of the replay that made `tape`. The stored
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
    let w_h_t = g.w_h.clone().transpose();
    let sg = match tape.steps {
        steps @ Steps::Host { .. } => backward_host(h, w_h_t, steps, d_out),
        steps => backward_tensors(w_h_t, steps, d_out),
    };
    let column_sum = |t: &Tensor<2>| t.clone().sum_dim(0).squeeze_dim::<1>(0);
    let (dw_x, db_x) = (tape.x.transpose().matmul(sg.gx.clone()), column_sum(&sg.gx));
    let (dw_h, db_h) = (
        sg.h_in.transpose().matmul(sg.gh.clone()),
        column_sum(&sg.gh),
    );
    let gates = [&cell.update_gate, &cell.reset_gate, &cell.new_gate];
    for (i, gate) in gates.iter().enumerate() {
        let part = |w: &Tensor<2>, bias: &Tensor<1>| LayerGrad {
            weight: w.clone().narrow(1, i * h, h),
            bias: Some(bias.clone().narrow(0, i * h, h)),
        };
        into.linear(&gate.input_transform, part(&dw_x, &db_x));
        into.linear(&gate.hidden_transform, part(&dw_h, &db_h));
    }
    to_input.then(|| sg.gx.matmul(g.w_x.transpose()))
}
