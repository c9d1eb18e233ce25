//! Margolis et al.'s adaptive command curricula over (forward velocity, yaw
//! rate) on a discrete grid of 0.5 m/s × 0.5 rad/s bins (Rapid Locomotion,
//! eqs. 1–2). A bin is sampled with probability proportional to its weight,
//! then a command uniformly inside it. When an episode ends with both
//! tracking rewards at or above the threshold γ, the neighbours of its bin
//! get weight 1: in the grid rule the 4-connected neighbours in the joint
//! grid, in the box rule the neighbours along each marginal independently.
//!
//! The curricula hold a few hundred weights and are updated once per ended
//! episode, so they live on the CPU; their samples go to the device with the
//! resets.

use crate::rng::Rng;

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
    /// Reward threshold γ.
    pub threshold: f32,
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
        threshold: f32,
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
            threshold,
            weights,
        })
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
            if reward_vx[k] < self.threshold || reward_wz[k] < self.threshold {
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
