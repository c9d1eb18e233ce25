//! The diagonal Gaussian policy's log-density, entropy and KL divergence,
//! written out (Burn has no distributions). Shapes: means and actions
//! `[B, A]`, log standard deviations `[1, A]` (broadcast) or `[B, A]`;
//! results `[B]`.

use burn::tensor::Tensor;

const LN_SQRT_2PI: f32 = 0.918_938_5;

/// `log N(a; μ, σ²)` of each action dimension, `[B, A]`.
pub fn log_density(mean: Tensor<2>, log_std: Tensor<2>, actions: Tensor<2>) -> Tensor<2> {
    let z = (actions - mean) / log_std.clone().exp();
    (z.square().mul_scalar(-0.5) - log_std).sub_scalar(LN_SQRT_2PI)
}

/// `log N(a; μ, σ²)` summed over the action dimensions, `[B]`.
pub fn log_prob(mean: Tensor<2>, log_std: Tensor<2>, actions: Tensor<2>) -> Tensor<1> {
    log_density(mean, log_std, actions)
        .sum_dim(1)
        .squeeze_dim::<1>(1)
}

/// Entropy of each action dimension, `½ + ln √(2π) + ln σ`, shaped as
/// `log_std`.
pub fn entropy_terms(log_std: Tensor<2>) -> Tensor<2> {
    log_std.add_scalar(0.5 + LN_SQRT_2PI)
}

/// Entropy `Σ (½ + ln √(2π) + ln σ)`, `[B]` for `B` rows of `log_std`.
pub fn entropy(log_std: Tensor<2>) -> Tensor<1> {
    entropy_terms(log_std).sum_dim(1).squeeze_dim::<1>(1)
}

/// Per-dimension terms `[B, agents · k]` summed over each agent's `k`
/// dimensions, `[B, agents]` (the agents' log-probabilities or entropies).
pub fn agent_sums(x: Tensor<2>, agents: usize) -> Tensor<2> {
    let [b, w] = x.dims();
    x.reshape([b, agents, w / agents])
        .sum_dim(2)
        .reshape([b, agents])
}

/// `KL(old ‖ new)` of two diagonal Gaussians, summed over actions, `[B]`.
pub fn kl(
    old_mean: Tensor<2>,
    old_log_std: Tensor<2>,
    mean: Tensor<2>,
    log_std: Tensor<2>,
) -> Tensor<1> {
    let var_old = old_log_std.clone().mul_scalar(2.0).exp();
    let var = log_std.clone().mul_scalar(2.0).exp();
    let d = (old_mean - mean).square();
    ((log_std - old_log_std) + (var_old + d) / var.mul_scalar(2.0))
        .sub_scalar(0.5)
        .sum_dim(1)
        .squeeze_dim::<1>(1)
}
