//! Generalised advantage estimation over a rollout, `[T, N]` tensors.

use burn::tensor::Tensor;

/// `(advantages, returns)`, each `[T, N]`, from rewards, values and episode
/// ends `[T, N]` (1 where the episode ended after step `t`; time-outs are
/// already bootstrapped into the rewards) and the values after the last
/// step `[N]`:
/// `δ_t = r_t + γ V_{t+1} (1 − d_t) − V_t`,
/// `A_t = δ_t + γ λ (1 − d_t) A_{t+1}`, `R_t = A_t + V_t`.
pub fn gae(
    rewards: Tensor<2>,
    values: Tensor<2>,
    dones: Tensor<2>,
    last_values: Tensor<1>,
    gamma: f32,
    lambda: f32,
) -> (Tensor<2>, Tensor<2>) {
    let [t_len, n] = rewards.dims();
    let row = |t: &Tensor<2>, i: usize| t.clone().narrow(0, i, 1).reshape([n]);
    let mut next_value = last_values;
    let mut next_adv = Tensor::<1>::zeros([n], &rewards.device());
    let mut advs = Vec::with_capacity(t_len);
    for i in (0..t_len).rev() {
        let not_done = row(&dones, i).neg().add_scalar(1.0);
        let v = row(&values, i);
        let delta = row(&rewards, i) + next_value * not_done.clone().mul_scalar(gamma) - v.clone();
        next_adv = delta + next_adv * not_done.mul_scalar(gamma * lambda);
        advs.push(next_adv.clone());
        next_value = v;
    }
    advs.reverse();
    let adv = Tensor::stack::<2>(advs, 0);
    (adv.clone(), adv + values)
}
