//! MASQ's gait director `T_i(t) = sin(2π(k t + Δ_i))` (Liu et al., eq. 11):
//! one phase signal per leg; the phase offsets `Δ_i` define the gait. The
//! paper does not list its offsets; these are the usual ones (as in
//! walk-these-ways): pronk all legs together, trot diagonal pairs, pace
//! lateral pairs, bound front and rear pairs, half a cycle apart.
//! Legs in the robots' order: FL, FR, RL, RR.

use burn::tensor::{Device, Tensor, TensorData};

/// A gait of the multi-gait curriculum.
#[derive(
    Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum, serde::Serialize, serde::Deserialize,
)]
#[serde(rename_all = "snake_case")]
pub enum Gait {
    /// Left legs together, right legs half a cycle later.
    Pace,
    /// Diagonal pairs (FL+RR, FR+RL).
    Trot,
    /// Front legs together, rear legs half a cycle later.
    Bound,
    /// All four legs together.
    Pronk,
}

impl Gait {
    /// The curriculum's gaits, in order.
    pub const ALL: [Gait; 4] = [Gait::Pace, Gait::Trot, Gait::Bound, Gait::Pronk];

    /// Phase offsets `Δ_i` (cycles) for FL, FR, RL, RR.
    pub fn offsets(self) -> [f32; 4] {
        match self {
            Gait::Pace => [0.0, 0.5, 0.0, 0.5],
            Gait::Trot => [0.0, 0.5, 0.5, 0.0],
            Gait::Bound => [0.0, 0.0, 0.5, 0.5],
            Gait::Pronk => [0.0, 0.0, 0.0, 0.0],
        }
    }
}

/// Per-env phase offsets `[num_envs, 4]` for the given gaits.
pub fn offsets_tensor(gaits: &[Gait], device: &Device) -> Tensor<2> {
    let v: Vec<f32> = gaits.iter().flat_map(|g| g.offsets()).collect();
    Tensor::<2>::from_data(TensorData::new(v, [gaits.len(), 4]), device)
}

/// `sin(2π(k t + Δ))`, `[num_envs, 4]`, for episode times `t` (s,
/// `[num_envs]`), gait frequencies `k` (Hz, `[num_envs]`) and offsets
/// `[num_envs, 4]`.
pub fn gait_director(t: Tensor<1>, k: Tensor<1>, offsets: Tensor<2>) -> Tensor<2> {
    let phase = (k * t).unsqueeze_dim::<2>(1); // [num_envs, 1]
    (phase + offsets)
        .mul_scalar(2.0 * std::f32::consts::PI)
        .sin()
}
