//! Margolis et al.'s adaptive command curricula over (forward velocity, yaw
//! rate) on a discrete grid of 0.5 m/s × 0.5 rad/s bins (Rapid Locomotion,
//! eqs. 1–2). A bin is sampled with probability proportional to its weight,
//! then a command uniformly inside it. When an episode ends with both
//! tracking rewards at or above their thresholds γ, the neighbours of its bin
//! get weight 1: in the grid rule the 4-connected neighbours in the joint
//! grid, in the box rule the neighbours along each marginal independently.
//!
//! The curricula hold a few hundred weights, so they live on the CPU; the
//! env keeps a device copy of the weights to draw the reset envs' commands
//! from ([`CommandCurriculum::draw`]), counts the successful episodes per
//! bin on the device, and applies the rule once per iteration.

use burn::tensor::{Device, Distribution, Tensor, TensorData};
use serde::{Deserialize, Serialize};

use crate::rng::Rng;

/// `[command_curriculum]`: Margolis' adaptive curriculum over (v_x, ω_z).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct CommandCurriculumConfig {
    /// Draw each episode's (v_x, ω_z) from the curriculum (needs
    /// `commands.heading_command = false` and a resampling period no
    /// shorter than the episode).
    pub enabled: bool,
    /// `box` or `grid` (the paper's best).
    pub rule: CurriculumRule,
    /// The whole v_x domain (m/s).
    pub vx_range: [f32; 2],
    /// The whole ω_z domain (rad/s).
    pub wz_range: [f32; 2],
    /// Bin size (the paper's 0.5 m/s × 0.5 rad/s).
    pub resolution: f32,
    /// Bins open at the start (their centres inside these ranges).
    pub initial_vx: [f32; 2],
    /// See `initial_vx`.
    pub initial_wz: [f32; 2],
    /// γ: an episode succeeds when both tracking terms averaged at least
    /// this fraction of their maximum (the paper gives no value).
    pub threshold: f32,
    /// γ for the yaw-rate term alone, when it differs from `threshold`
    /// (rapid-locomotion-rl, the authors' code: 0.8 for v_x, 0.5 for ω_z).
    pub yaw_threshold: Option<f32>,
}

impl Default for CommandCurriculumConfig {
    fn default() -> Self {
        Self {
            enabled: false,
            rule: CurriculumRule::Grid,
            vx_range: [-1.0, 4.0],
            wz_range: [-2.0, 2.0],
            resolution: 0.5,
            initial_vx: [-0.5, 0.5],
            initial_wz: [-0.5, 0.5],
            threshold: 0.8,
            yaw_threshold: None,
        }
    }
}

impl CommandCurriculumConfig {
    /// The curriculum these settings describe (errors name the section).
    pub fn build(&self) -> Result<CommandCurriculum, String> {
        for (k, [lo, hi]) in [
            ("vx_range", self.vx_range),
            ("wz_range", self.wz_range),
            ("initial_vx", self.initial_vx),
            ("initial_wz", self.initial_wz),
        ] {
            if !(lo.is_finite() && hi.is_finite() && lo < hi) {
                return Err(format!(
                    "key `command_curriculum.{k}` must be [low, high] with low < high, got [{lo}, {hi}]"
                ));
            }
        }
        if !self.threshold.is_finite() {
            return Err("key `command_curriculum.threshold` must be finite".into());
        }
        let yaw_threshold = self.yaw_threshold.unwrap_or(self.threshold);
        if !yaw_threshold.is_finite() {
            return Err("key `command_curriculum.yaw_threshold` must be finite".into());
        }
        CommandCurriculum::new(
            self.rule,
            self.vx_range,
            self.wz_range,
            self.resolution,
            self.initial_vx,
            self.initial_wz,
            [self.threshold, yaw_threshold],
        )
        .map_err(|e| format!("section `command_curriculum`: {e}"))
    }
}

/// Which update rule.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum CurriculumRule {
    /// Independent marginals over vx and ωz (eq. 1).
    Box,
    /// Joint grid over (vx, ωz), 4-connected neighbours (eq. 2).
    Grid,
}

/// The curriculum state.
#[derive(Clone, Debug, PartialEq)]
pub struct CommandCurriculum {
    /// Update rule.
    pub rule: CurriculumRule,
    /// Lower edge of the vx and ωz domains.
    pub low: [f32; 2],
    /// Bin size (m/s, rad/s).
    pub resolution: f32,
    /// Bins along vx and ωz.
    pub bins: [usize; 2],
    /// Reward thresholds γ of the v_x and the ω_z tracking terms.
    pub thresholds: [f32; 2],
    /// Grid rule: weight per bin, `[bins_vx × bins_wz]` (vx-major).
    /// Box rule: the vx marginal then the ωz marginal.
    pub weights: Vec<f32>,
}

impl CommandCurriculum {
    /// A curriculum over `vx_range × wz_range` whose bins inside
    /// `initial_vx × initial_wz` start with weight 1.
    pub fn new(
        rule: CurriculumRule,
        vx_range: [f32; 2],
        wz_range: [f32; 2],
        resolution: f32,
        initial_vx: [f32; 2],
        initial_wz: [f32; 2],
        thresholds: [f32; 2],
    ) -> Result<Self, String> {
        if !(resolution > 0.0) {
            return Err(format!(
                "curriculum resolution must be positive, got {resolution}"
            ));
        }
        let count = |[lo, hi]: [f32; 2]| ((hi - lo) / resolution).round().max(1.0) as usize;
        let bins = [count(vx_range), count(wz_range)];
        let low = [vx_range[0], wz_range[0]];
        let inside = |k: usize, axis: usize, [lo, hi]: [f32; 2]| {
            let c = low[axis] + (k as f32 + 0.5) * resolution;
            c >= lo && c <= hi
        };
        let weights: Vec<f32> = match rule {
            CurriculumRule::Grid => (0..bins[0] * bins[1])
                .map(|b| {
                    (inside(b / bins[1], 0, initial_vx) && inside(b % bins[1], 1, initial_wz)) as u8
                        as f32
                })
                .collect(),
            CurriculumRule::Box => (0..bins[0])
                .map(|i| inside(i, 0, initial_vx) as u8 as f32)
                .chain((0..bins[1]).map(|j| inside(j, 1, initial_wz) as u8 as f32))
                .collect(),
        };
        if weights.iter().all(|w| *w == 0.0) {
            return Err("the initial command region covers no bin of the curriculum".into());
        }
        Ok(Self {
            rule,
            low,
            resolution,
            bins,
            thresholds,
            weights,
        })
    }

    /// The weights as a device tensor `[weights.len()]`.
    pub fn weights_tensor(&self, device: &Device) -> Tensor<1> {
        let w = self.weights.clone();
        let n = w.len();
        Tensor::from_data(TensorData::new(w, [n]), device)
    }

    /// Draw `n` commands `(v_x, ω_z)`, each `[n]`, on the device from the
    /// weights' device copy `weights` (as [`Self::weights_tensor`]).
    pub fn draw(&self, weights: &Tensor<1>, n: usize) -> (Tensor<1>, Tensor<1>) {
        let [nv, nw] = self.bins;
        let (i, j) = match self.rule {
            CurriculumRule::Grid => {
                let k = draw_bins(weights.clone(), n);
                let i = k.clone().div_scalar(nw as f32).floor();
                (i.clone(), k - i.mul_scalar(nw as f32))
            }
            CurriculumRule::Box => (
                draw_bins(weights.clone().narrow(0, 0, nv), n),
                draw_bins(weights.clone().narrow(0, nv, nw), n),
            ),
        };
        let d = weights.device();
        let inside = || Tensor::<1>::random([n], Distribution::Uniform(0.0, 1.0), &d);
        let r = self.resolution;
        (
            (i + inside()).mul_scalar(r).add_scalar(self.low[0]),
            (j + inside()).mul_scalar(r).add_scalar(self.low[1]),
        )
    }

    /// Index `i · bins_wz + j` of the joint-grid bin of each command, `[n]`.
    pub fn joint_bin(&self, vx: Tensor<1>, wz: Tensor<1>) -> Tensor<1> {
        let idx = |x: Tensor<1>, axis: usize| {
            x.sub_scalar(self.low[axis])
                .div_scalar(self.resolution)
                .floor()
                .clamp(0.0, (self.bins[axis] - 1) as f32)
        };
        idx(vx, 0).mul_scalar(self.bins[1] as f32) + idx(wz, 1)
    }

    /// Open the neighbours of each joint-grid bin `k` with a success
    /// (`successes[k] > 0`), by the rule.
    pub fn open_around(&mut self, successes: &[f32]) {
        let nw = self.bins[1];
        for (k, s) in successes.iter().enumerate() {
            if *s > 0.0 {
                let c = |b: usize, axis: usize| self.low[axis] + (b as f32 + 0.5) * self.resolution;
                let (vx, wz) = (c(k / nw, 0), c(k % nw, 1));
                self.update(&[vx], &[wz], &[f32::INFINITY], &[f32::INFINITY]);
            }
        }
    }

    /// Fraction of the command domain open (grid: bins with weight; box:
    /// the product of the marginals' open fractions).
    pub fn open_fraction(&self) -> f32 {
        let open = |w: &[f32]| w.iter().filter(|x| **x > 0.0).count() as f32 / w.len() as f32;
        match self.rule {
            CurriculumRule::Grid => open(&self.weights),
            CurriculumRule::Box => {
                let nv = self.bins[0];
                open(&self.weights[..nv]) * open(&self.weights[nv..])
            }
        }
    }

    fn bin(&self, axis: usize, x: f32) -> usize {
        (((x - self.low[axis]) / self.resolution).floor().max(0.0) as usize)
            .min(self.bins[axis] - 1)
    }

    /// Apply the rule for ended episodes: commanded `(vx, ωz)` and the
    /// tracking rewards they earned (same length each).
    pub fn update(&mut self, vx: &[f32], wz: &[f32], reward_vx: &[f32], reward_wz: &[f32]) {
        let [nv, nw] = self.bins;
        for k in 0..vx.len() {
            if reward_vx[k] < self.thresholds[0] || reward_wz[k] < self.thresholds[1] {
                continue;
            }
            let (i, j) = (self.bin(0, vx[k]) as isize, self.bin(1, wz[k]) as isize);
            match self.rule {
                CurriculumRule::Grid => {
                    for (di, dj) in [(0, 0), (-1, 0), (1, 0), (0, -1), (0, 1)] {
                        let (a, b) = (i + di, j + dj);
                        if a >= 0 && b >= 0 && (a as usize) < nv && (b as usize) < nw {
                            self.weights[a as usize * nw + b as usize] = 1.0;
                        }
                    }
                }
                CurriculumRule::Box => {
                    for d in [-1, 0, 1] {
                        if (0..nv as isize).contains(&(i + d)) {
                            self.weights[(i + d) as usize] = 1.0;
                        }
                        if (0..nw as isize).contains(&(j + d)) {
                            self.weights[nv + (j + d) as usize] = 1.0;
                        }
                    }
                }
            }
        }
    }

    /// Draw `n` commands `(vx, ωz)`.
    pub fn sample(&self, rng: &mut Rng, n: usize) -> Vec<[f32; 2]> {
        let [nv, nw] = self.bins;
        let pick = |rng: &mut Rng, w: &[f32]| {
            let total: f32 = w.iter().sum();
            let mut u = rng.uniform() * total;
            for (k, x) in w.iter().enumerate() {
                if u < *x {
                    return k;
                }
                u -= x;
            }
            w.iter().rposition(|x| *x > 0.0).unwrap_or(0)
        };
        (0..n)
            .map(|_| {
                let (i, j) = match self.rule {
                    CurriculumRule::Grid => {
                        let b = pick(rng, &self.weights);
                        (b / nw, b % nw)
                    }
                    CurriculumRule::Box => (
                        pick(rng, &self.weights[..nv]),
                        pick(rng, &self.weights[nv..]),
                    ),
                };
                [
                    self.low[0] + (i as f32 + rng.uniform()) * self.resolution,
                    self.low[1] + (j as f32 + rng.uniform()) * self.resolution,
                ]
            })
            .collect()
    }
}

/// Bins drawn in proportion to `weights` `[B]` for `n` envs, as float
/// indices `[n]`: the number of cumulative weights at or below `u · total`.
pub fn draw_bins(weights: Tensor<1>, n: usize) -> Tensor<1> {
    let b = weights.dims()[0];
    let cum = weights.cumsum(0);
    let total = cum.clone().narrow(0, b - 1, 1);
    let u = Tensor::<1>::random([n], Distribution::Uniform(0.0, 1.0), &cum.device()) * total;
    let below = cum
        .reshape([1, b])
        .expand([n, b])
        .lower_equal(u.reshape([n, 1]).expand([n, b]));
    below
        .float()
        .sum_dim(1)
        .reshape([n])
        .clamp_max((b - 1) as f32)
}
