//! rsl_rl's empirical observation normaliser: running mean and variance
//! over every observation seen (Chan et al.'s parallel update), applied as
//! `(x − μ) / (σ + 0.01)`.
//!
//! An observation wider than the statistics is read as consecutive rows of
//! their width: MAPPO's `[N, agents · k]` observation is normalised as
//! `[agents · N, k]`, one set of statistics shared by the agents as their
//! actor is. Per column of the wide observation, an agent's identifier
//! would be a constant column, and normalising it would erase it.

use burn::tensor::{Device, Tensor, TensorData};
use serde::{Deserialize, Serialize};

/// Running statistics of `[k]`-wide observations, on the device.
#[derive(Clone, Debug)]
pub struct Normalizer {
    mean: Tensor<2>,
    var: Tensor<2>,
    count: f64,
}

/// A normaliser's statistics on the host (for checkpoints).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct NormalizerState {
    /// Mean per column.
    pub mean: Vec<f32>,
    /// Variance per column.
    pub var: Vec<f32>,
    /// Rows seen.
    pub count: f64,
}

const EPS: f32 = 0.01;

impl Normalizer {
    /// Zero mean, unit variance, nothing seen.
    pub fn new(k: usize, device: &Device) -> Self {
        Self {
            mean: Tensor::zeros([1, k], device),
            var: Tensor::ones([1, k], device),
            count: 0.0,
        }
    }

    /// Width of the rows the statistics are over.
    pub fn width(&self) -> usize {
        self.mean.dims()[1]
    }

    /// `[B, g · k]` as `[g · B, k]` rows (k the statistics' width).
    fn rows(&self, x: Tensor<2>) -> Tensor<2> {
        let [b, w] = x.dims();
        let k = self.width();
        assert!(
            w % k == 0,
            "observation width {w} is not a multiple of the normaliser's {k}"
        );
        x.reshape([b * (w / k), k])
    }

    /// Fold a batch `[B, g · k]` into the statistics.
    pub fn update(&mut self, x: Tensor<2>) {
        let x = self.rows(x);
        let b = x.dims()[0] as f64;
        if b == 0.0 {
            return;
        }
        let bm = x.clone().mean_dim(0);
        let bv = (x - bm.clone()).square().mean_dim(0);
        let total = self.count + b;
        let delta = bm - self.mean.clone();
        let (wa, wb) = ((self.count / total) as f32, (b / total) as f32);
        self.mean = self.mean.clone() + delta.clone().mul_scalar(wb);
        self.var = self.var.clone().mul_scalar(wa)
            + bv.mul_scalar(wb)
            + delta.square().mul_scalar(wa * wb);
        self.count = total;
    }

    /// `(x − μ) / (σ + 0.01)` of each `k`-wide row, `[B, g · k]`.
    pub fn normalize(&self, x: Tensor<2>) -> Tensor<2> {
        let [b, w] = x.dims();
        let x = self.rows(x);
        let y = (x - self.mean.clone()) / self.var.clone().sqrt().add_scalar(EPS);
        y.reshape([b, w])
    }

    /// The statistics on the host.
    pub fn state(&self) -> NormalizerState {
        let v = |t: &Tensor<2>| {
            t.clone()
                .into_data()
                .convert::<f32>()
                .try_to_vec::<f32>()
                .expect("f32")
        };
        NormalizerState {
            mean: v(&self.mean),
            var: v(&self.var),
            count: self.count,
        }
    }

    /// Restore statistics (of the same width) on `device`.
    pub fn from_state(s: &NormalizerState, device: &Device) -> Self {
        let k = s.mean.len();
        let row = |v: &[f32]| Tensor::<2>::from_data(TensorData::new(v.to_vec(), [1, k]), device);
        Self {
            mean: row(&s.mean),
            var: row(&s.var),
            count: s.count,
        }
    }
}
