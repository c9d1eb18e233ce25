//! MAPPO's value normalisation (its reference implementation's
//! `ValueNorm`, on by default there): the critic predicts values in units
//! of a running mean and standard deviation of the returns, kept as
//! exponentially weighted moments with β = 0.99999 and a debiasing term.
//! Rollouts denormalise the critic's output before GAE; the update
//! normalises the value targets (and the collected values the clipped
//! value loss is taken around) with the statistics after folding in each
//! mini-batch's returns, as the reference does.

use burn::tensor::Tensor;
use serde::{Deserialize, Serialize};

/// Running moments of the returns (host scalars: one statistic shared by
/// every agent and env, as the reference's `ValueNorm(1)`).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ValueNorm {
    /// EMA of the returns' mean.
    #[serde(with = "crate::json_file::exact_f64")]
    pub running_mean: f64,
    /// EMA of the returns' mean square.
    #[serde(with = "crate::json_file::exact_f64")]
    pub running_mean_sq: f64,
    /// EMA of 1, which debiases the two above.
    #[serde(with = "crate::json_file::exact_f64")]
    pub debiasing_term: f64,
}

const BETA: f64 = 0.99999;
const EPS: f64 = 1e-5;
/// Smallest variance used (the reference clamps at 1e-2).
const MIN_VAR: f64 = 1e-2;

impl Default for ValueNorm {
    fn default() -> Self {
        Self {
            running_mean: 0.0,
            running_mean_sq: 0.0,
            debiasing_term: 0.0,
        }
    }
}

impl ValueNorm {
    /// Fold a batch of returns (any shape) into the moments; one host read.
    pub fn update(&mut self, returns: &Tensor<2>) {
        let x = returns.clone();
        let stats = Tensor::cat(vec![x.clone().mean(), x.square().mean()], 0)
            .into_data()
            .convert::<f32>()
            .try_to_vec::<f32>()
            .expect("f32");
        self.fold(stats[0] as f64, stats[1] as f64);
    }

    /// Fold a batch's mean and mean square.
    pub fn fold(&mut self, mean: f64, mean_sq: f64) {
        self.running_mean = BETA * self.running_mean + (1.0 - BETA) * mean;
        self.running_mean_sq = BETA * self.running_mean_sq + (1.0 - BETA) * mean_sq;
        self.debiasing_term = BETA * self.debiasing_term + (1.0 - BETA);
    }

    /// Debiased mean and standard deviation.
    pub fn mean_std(&self) -> (f32, f32) {
        let d = self.debiasing_term.max(EPS);
        let mean = self.running_mean / d;
        let var = (self.running_mean_sq / d - mean * mean).max(MIN_VAR);
        (mean as f32, var.sqrt() as f32)
    }

    /// `(x − μ) / σ`.
    pub fn normalize<const D: usize>(&self, x: Tensor<D>) -> Tensor<D> {
        let (m, s) = self.mean_std();
        x.sub_scalar(m).div_scalar(s)
    }

    /// `x σ + μ`.
    pub fn denormalize<const D: usize>(&self, x: Tensor<D>) -> Tensor<D> {
        let (m, s) = self.mean_std();
        x.mul_scalar(s).add_scalar(m)
    }
}
