//! Episode ends, kept apart as terminations (the robot failed: base or knee
//! contact, tilt or height out of bounds) and time-outs (the episode ran out:
//! learners bootstrap those), both `[N]` booleans.

use burn::tensor::{Bool, Tensor};

use super::StateView;

/// Termination limits.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct TerminationLimits {
    /// A listed contact sphere pressing with more than this ends the episode (N).
    pub contact_force: f32,
    /// Largest tilt: `|g_xy|` of the projected gravity (sin of the tilt angle).
    pub max_tilt_sin: f32,
    /// Lowest base height (m).
    pub min_base_height: f32,
    /// Episode length in policy steps.
    pub max_episode_steps: i64,
}

impl Default for TerminationLimits {
    fn default() -> Self {
        Self {
            contact_force: 1.0,
            max_tilt_sin: 0.8,
            min_base_height: 0.0,
            max_episode_steps: 1000,
        }
    }
}

/// `(terminated, timed_out)` for `[N, 3 k]` forces on the terminating
/// spheres (base, and knees where wanted) and episode step counts `[N]`.
/// An env that both fails and runs out counts as terminated only.
pub fn episode_ends(
    s: &StateView,
    forces: Tensor<2>,
    steps: Tensor<1, burn::tensor::Int>,
    l: &TerminationLimits,
) -> (Tensor<1, Bool>, Tensor<1, Bool>) {
    let [n, w] = forces.dims();
    let k = w / 3;
    let touching = forces
        .reshape([n, k, 3])
        .square()
        .sum_dim(2)
        .sqrt()
        .reshape([n, k])
        .greater_elem(l.contact_force)
        .int()
        .sum_dim(1)
        .squeeze_dim::<1>(1)
        .greater_elem(0);
    let g = s.projected_gravity().narrow(1, 0, 2);
    let tilted = g
        .square()
        .sum_dim(1)
        .sqrt()
        .squeeze_dim::<1>(1)
        .greater_elem(l.max_tilt_sin);
    let low = s
        .base_pos
        .clone()
        .narrow(1, 2, 1)
        .squeeze_dim::<1>(1)
        .lower_elem(l.min_base_height);
    let terminated = touching.bool_or(tilted).bool_or(low);
    let timed_out = steps
        .greater_equal_elem(l.max_episode_steps)
        .bool_and(terminated.clone().bool_not());
    (terminated, timed_out)
}
