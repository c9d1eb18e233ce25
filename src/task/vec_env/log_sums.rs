//! The device-side running sums behind [`super::EpisodeLog`], added to by
//! the step pipeline and read once per [`super::VecEnv::take_episode_log`].

use burn::tensor::{Device, Tensor};

/// Device-side running sums behind [`super::EpisodeLog`].
pub(super) struct LogSums {
    /// Episodes that ended, `[1]`; terminated, faulted, returns, lengths
    /// and each term's sum alike.
    pub(super) episodes: Tensor<1>,
    pub(super) terminated: Tensor<1>,
    pub(super) faulted: Tensor<1>,
    pub(super) returns: Tensor<1>,
    pub(super) lengths: Tensor<1>,
    pub(super) terms: Vec<Tensor<1>>,
    /// Per curriculum gait: summed tracking scores and episode counts.
    pub(super) gait_scores: Tensor<1>,
    pub(super) gait_counts: Tensor<1>,
    /// Per command-curriculum bin: successful episodes.
    pub(super) bin_successes: Tensor<1>,
    /// Sum over env-steps of the reward combination's factor `exp(M/σ)`,
    /// `[1]`, and the env-steps summed.
    pub(super) factor: Tensor<1>,
    pub(super) factor_steps: usize,
}

impl LogSums {
    pub(super) fn zeros(k: usize, gaits: usize, bins: usize, d: &Device) -> Self {
        let z = || Tensor::<1>::zeros([1], d);
        Self {
            episodes: z(),
            terminated: z(),
            faulted: z(),
            returns: z(),
            lengths: z(),
            terms: (0..k).map(|_| z()).collect(),
            gait_scores: Tensor::zeros([gaits], d),
            gait_counts: Tensor::zeros([gaits], d),
            bin_successes: Tensor::zeros([bins], d),
            factor: z(),
            factor_steps: 0,
        }
    }
}
