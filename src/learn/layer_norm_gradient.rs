//! Layer norm over the last axis with a hand-written backward pass (for
//! the written-out MAPPO update): `y = x̂ · γ + β`, `x̂ = (x − μ) / √(σ² + ε)`
//! with the row's mean `μ` and biased variance `σ²` (Burn's `layer_norm`).
//!
//! With `g = ∂L/∂y ⊙ γ`: `∂L/∂x = (g − mean(g) − x̂ · mean(g ⊙ x̂)) / √(σ² + ε)`
//! per row, `∂L/∂γ = Σ_rows ∂L/∂y ⊙ x̂`, `∂L/∂β = Σ_rows ∂L/∂y`.

use burn::nn::{LayerNorm, LayerNormConfig};
use burn::tensor::{Device, Tensor};

/// The `ε` of every layer norm pronk builds (Burn's default), which the
/// written-out pass must use too: [`LayerNorm`] does not expose its own.
pub const LAYER_NORM_EPSILON: f64 = 1e-5;

/// A layer norm of width `d` with [`LAYER_NORM_EPSILON`].
pub fn layer_norm(d: usize, device: &Device) -> LayerNorm {
    LayerNormConfig::new(d)
        .with_epsilon(LAYER_NORM_EPSILON)
        .init(device)
}

/// What [`layer_norm_backward`] needs: `x̂` `[B, d]` and `1/√(σ² + ε)` `[B, 1]`.
pub struct LayerNormTape {
    normalized: Tensor<2>,
    inv_std: Tensor<2>,
}

/// `ln` on `x` `[B, d]` → `[B, d]` (its forward to rounding) and the tape.
pub fn layer_norm_taped(ln: &LayerNorm, x: Tensor<2>) -> (Tensor<2>, LayerNormTape) {
    let d = x.dims()[1];
    let centered = x.clone() - x.mean_dim(1);
    let var = centered.clone().square().mean_dim(1);
    let inv_std = var.add_scalar(LAYER_NORM_EPSILON).sqrt().recip();
    let normalized = centered * inv_std.clone();
    let mut y = normalized.clone() * ln.gamma.val().reshape([1, d]);
    if let Some(b) = &ln.beta {
        y = y + b.val().reshape([1, d]);
    }
    (
        y,
        LayerNormTape {
            normalized,
            inv_std,
        },
    )
}

/// The gradients of the scale `[d]` and shift `[d]`, and with `to_input`
/// the input's `[B, d]`, from `dy` `[B, d]`.
pub fn layer_norm_backward(
    ln: &LayerNorm,
    tape: LayerNormTape,
    dy: Tensor<2>,
    to_input: bool,
) -> (Tensor<1>, Tensor<1>, Option<Tensor<2>>) {
    let d = dy.dims()[1];
    let column_sum = |t: Tensor<2>| t.sum_dim(0).squeeze_dim::<1>(0);
    let d_gamma = column_sum(dy.clone() * tape.normalized.clone());
    let d_beta = column_sum(dy.clone());
    let d_x = to_input.then(|| {
        let g = dy * ln.gamma.val().reshape([1, d]);
        let proj = (g.clone() * tape.normalized.clone()).mean_dim(1);
        (g.clone() - g.mean_dim(1) - tape.normalized * proj) * tape.inv_std
    });
    (d_gamma, d_beta, d_x)
}
