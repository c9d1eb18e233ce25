//! A GRU step's element-wise gate math, forward and backward, in one pass
//! over host memory for the CPU (flex) backend (whose `exp` and `tanh` are
//! scalar libm and whose every op is a fresh tensor): the sigmoid and tanh
//! of [`super::activation_kernel`] so the loops vectorise (AVX2 + FMA where the
//! CPU has them). [`super::gru_gradient`] runs the products around it.
//!
//! Layout: `b` rows of `H` columns; the gate blocks `[b, 3H]` hold the
//! update, reset and new gates side by side in each row.

use super::activation_kernel::{has_avx2, sigmoid, tanh};

/// One forward step's rows: input parts `x` and hidden parts `hs` of the
/// gate pre-activations (`[b, 3H]`, biases in), the state read `h_in`
/// `[b, H]`; outputs the gates `u`, `r`, the candidate `n`, the hidden part
/// of the new gate `hn` and the new state `next`, each `[b, H]`.
pub struct ForwardStep<'a> {
    /// `x W_x + b_x` of the step, `[b, 3H]`.
    pub x: &'a [f32],
    /// `h W_h + b_h` of the step, `[b, 3H]`.
    pub hs: &'a [f32],
    /// State read, `[b, H]`.
    pub h_in: &'a [f32],
    /// Update gate out.
    pub u: &'a mut [f32],
    /// Reset gate out.
    pub r: &'a mut [f32],
    /// Candidate out.
    pub n: &'a mut [f32],
    /// `h W_hn + b_hn` out.
    pub hn: &'a mut [f32],
    /// New state out.
    pub next: &'a mut [f32],
}

#[inline(always)]
fn forward_loop(h: usize, s: ForwardStep) {
    let rows = s.h_in.len() / h;
    for j in 0..rows {
        let (g, o) = (j * 3 * h, j * h);
        let x = &s.x[g..g + 3 * h];
        let hs = &s.hs[g..g + 3 * h];
        for c in 0..h {
            let u = sigmoid(x[c] + hs[c]);
            let r = sigmoid(x[h + c] + hs[h + c]);
            let hn = hs[2 * h + c];
            let n = tanh(x[2 * h + c] + r * hn);
            let h_in = s.h_in[o + c];
            s.u[o + c] = u;
            s.r[o + c] = r;
            s.n[o + c] = n;
            s.hn[o + c] = hn;
            s.next[o + c] = n + u * (h_in - n);
        }
    }
}

/// One backward step's rows: the gradient `dh` `[b, H]` of the loss with
/// respect to the step's new state and the step's tape (`u`, `r`, `n`,
/// `hn`, `h_in`); outputs the gradients of the pre-activations, input side
/// `gx` `[b, 3H]` (update, reset, new gate) and hidden side `gh` `[b, 3H]`
/// (update, reset, and `h W_hn + b_hn`), and `dh ⊙ u` `[b, H]`, the direct
/// part of the gradient of the state read.
pub struct BackwardStep<'a> {
    /// Gradient of the new state.
    pub dh: &'a [f32],
    /// Update gate.
    pub u: &'a [f32],
    /// Reset gate.
    pub r: &'a [f32],
    /// Candidate.
    pub n: &'a [f32],
    /// `h W_hn + b_hn`.
    pub hn: &'a [f32],
    /// State read.
    pub h_in: &'a [f32],
    /// Input-side pre-activation gradients out.
    pub gx: &'a mut [f32],
    /// Hidden-side pre-activation gradients out.
    pub gh: &'a mut [f32],
    /// `dh ⊙ u` out.
    pub dh_u: &'a mut [f32],
}

#[inline(always)]
fn backward_loop(h: usize, s: BackwardStep) {
    let rows = s.dh.len() / h;
    for j in 0..rows {
        let (g, o) = (j * 3 * h, j * h);
        for c in 0..h {
            let (dh, u, r, n) = (s.dh[o + c], s.u[o + c], s.r[o + c], s.n[o + c]);
            let d_n = dh * (1.0 - u) * (1.0 - n * n);
            let d_u = dh * (s.h_in[o + c] - n) * u * (1.0 - u);
            let d_r = d_n * s.hn[o + c] * r * (1.0 - r);
            s.gx[g + c] = d_u;
            s.gx[g + h + c] = d_r;
            s.gx[g + 2 * h + c] = d_n;
            s.gh[g + c] = d_u;
            s.gh[g + h + c] = d_r;
            s.gh[g + 2 * h + c] = d_n * r;
            s.dh_u[o + c] = dh * u;
        }
    }
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma")]
unsafe fn forward_loop_avx2(h: usize, s: ForwardStep) {
    forward_loop(h, s)
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma")]
unsafe fn backward_loop_avx2(h: usize, s: BackwardStep) {
    backward_loop(h, s)
}

/// The forward gate math of one step of width `h`.
pub fn forward_step(h: usize, s: ForwardStep) {
    #[cfg(target_arch = "x86_64")]
    if has_avx2() {
        // SAFETY: the CPU has the features the function is compiled for.
        return unsafe { forward_loop_avx2(h, s) };
    }
    forward_loop(h, s)
}

/// The backward gate math of one step of width `h`.
pub fn backward_step(h: usize, s: BackwardStep) {
    #[cfg(target_arch = "x86_64")]
    if has_avx2() {
        // SAFETY: the CPU has the features the function is compiled for.
        return unsafe { backward_loop_avx2(h, s) };
    }
    backward_loop(h, s)
}
