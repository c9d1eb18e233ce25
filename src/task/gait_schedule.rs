//! Each env's gait during training (MASQ, Section IV-B/D, with
//! walk-these-ways' reading of its 15 commands): the gait of the episode
//! (drawn at reset from the curriculum's unlocked gaits), its frequency
//! `k`, the legs' phases `φ_i = (k t + Δ_i) mod 1` (stance for
//! `φ < duration`), the director `sin(2π φ_i)`, the desired contact states
//! (the stance indicator smoothed by a normal CDF of width κ), and the
//! gait part of the 15-dim command.

use burn::tensor::{Bool, Device, Distribution, Int, Tensor};
use serde::{Deserialize, Serialize};

use super::gait::{gait_director, offsets_tensor, Gait};
use super::gait_curriculum::CurriculumMode;
use super::randomization::uniform;

/// `[gait]`: the gait commands and their curriculum.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct GaitConfig {
    /// Give every env a gait (needed by the MASQ observations and the gait
    /// rewards).
    pub enabled: bool,
    /// Range of the gait frequency `k` (Hz), drawn per episode.
    pub frequency: [f32; 2],
    /// Stance fraction of a cycle.
    pub duration: f32,
    /// Width κ of the smoothing of the desired contact states (cycles;
    /// walk-these-ways: 0.07).
    pub kappa: f32,
    /// Commanded swing height (m), an entry of the command.
    pub footswing_height: f32,
    /// Nominal lateral distance between left and right feet (m), for the
    /// Raibert heuristic (walk-these-ways' default 0.3).
    pub stance_width: f32,
    /// Nominal distance between front and rear feet (m) (walk-these-ways'
    /// default 0.45).
    pub stance_length: f32,
    /// Gaits in unlocking order (MASQ: pace, trot, bound, pronk).
    pub curriculum: Vec<Gait>,
    /// Mean tracking score (the `tracking_lin_vel` term over an episode as
    /// a fraction of its maximum) at which the next gait unlocks
    /// (sequential) or a gait's command scale rises (simultaneous).
    pub curriculum_threshold: f32,
    /// `sequential` (unlock in order) or `simultaneous` (all gaits at once,
    /// each with its own command-range progress): [`CurriculumMode`].
    pub curriculum_mode: CurriculumMode,
    /// Simultaneous mode: `[start, end]` fraction of the `[commands]`
    /// velocity ranges each gait's envs are commanded.
    pub curriculum_scales: [f32; 2],
    /// Simultaneous mode: rise of a gait's scale per passing update.
    pub curriculum_step: f32,
}

impl Default for GaitConfig {
    fn default() -> Self {
        Self {
            enabled: false,
            frequency: [3.0, 3.0],
            duration: 0.5,
            kappa: 0.07,
            footswing_height: 0.08,
            stance_width: 0.3,
            stance_length: 0.45,
            curriculum: Gait::ALL.to_vec(),
            curriculum_threshold: 0.8,
            curriculum_mode: CurriculumMode::Sequential,
            curriculum_scales: [0.5, 1.0],
            curriculum_step: 0.1,
        }
    }
}

impl GaitConfig {
    /// Reject values that cannot work, naming the key.
    pub fn validate(&self) -> Result<(), String> {
        let [lo, hi] = self.frequency;
        if !(lo.is_finite() && hi.is_finite() && lo > 0.0 && lo <= hi) {
            return Err(format!(
                "key `gait.frequency` must be [low, high] with 0 < low <= high, got [{lo}, {hi}]"
            ));
        }
        if !(self.duration > 0.0 && self.duration < 1.0) {
            return Err(format!(
                "key `gait.duration` must be in (0, 1), got {}",
                self.duration
            ));
        }
        let positive = [
            ("kappa", self.kappa),
            ("stance_width", self.stance_width),
            ("stance_length", self.stance_length),
        ];
        for (k, v) in positive {
            if !(v.is_finite() && v > 0.0) {
                return Err(format!("key `gait.{k}` must be positive, got {v}"));
            }
        }
        if !self.footswing_height.is_finite() || !self.curriculum_threshold.is_finite() {
            return Err(
                "keys `gait.footswing_height` and `gait.curriculum_threshold` must be finite"
                    .into(),
            );
        }
        if self.curriculum.is_empty() {
            return Err("key `gait.curriculum` needs at least one gait".into());
        }
        let [lo, hi] = self.curriculum_scales;
        if !(lo.is_finite() && hi.is_finite() && 0.0 < lo && lo <= hi) {
            return Err(format!(
                "key `gait.curriculum_scales` must be [start, end] with 0 < start <= end, got [{lo}, {hi}]"
            ));
        }
        let step = self.curriculum_step;
        if !(step.is_finite() && step > 0.0) {
            return Err(format!(
                "key `gait.curriculum_step` must be positive, got {step}"
            ));
        }
        Ok(())
    }
}

/// The gaits of `N` envs, on the device.
#[derive(Clone, Debug)]
pub struct GaitState {
    /// Each env's gait as its slot in the curriculum order, `[N]`.
    pub slot: Tensor<1>,
    /// Phase offsets `Δ_i` (cycles) for FL, FR, RL, RR, `[N, 4]`.
    pub offsets: Tensor<2>,
    /// Gait frequency `k` (Hz), `[N]`.
    pub frequency: Tensor<1>,
    /// Offsets of each curriculum slot, `[slots, 4]`.
    table: Tensor<2>,
}

impl GaitState {
    /// Every env on the first gait of `cfg.curriculum` at the lowest
    /// frequency (a reset draws them properly).
    pub fn new(cfg: &GaitConfig, n: usize, d: &Device) -> Self {
        let table = offsets_tensor(&cfg.curriculum, d);
        Self {
            slot: Tensor::zeros([n], d),
            offsets: table.clone().narrow(0, 0, 1).repeat_dim(0, n),
            frequency: Tensor::full([n], cfg.frequency[0], d),
            table,
        }
    }

    /// Draw a gait among the first `unlocked` slots and a frequency for
    /// the envs in `mask` `[N]`.
    pub fn resample(&mut self, mask: Tensor<1, Bool>, unlocked: usize, cfg: &GaitConfig) {
        let n = self.slot.dims()[0];
        let d = self.slot.device();
        let u = Tensor::<1>::random([n], Distribution::Uniform(0.0, 1.0), &d);
        let slot = u
            .mul_scalar(unlocked as f32)
            .floor()
            .clamp_max((unlocked - 1) as f32);
        let freq = uniform(cfg.frequency, n, &d);
        let offsets = self.table.clone().select(0, slot.clone().int());
        let m4 = mask.clone().reshape([n, 1]).expand([n, 4]);
        self.offsets = self.offsets.clone().mask_where(m4, offsets);
        self.slot = self.slot.clone().mask_where(mask.clone(), slot);
        self.frequency = self.frequency.clone().mask_where(mask, freq);
    }

    /// Every env on curriculum slot `slot`.
    pub fn hold(&mut self, slot: usize) {
        let n = self.slot.dims()[0];
        let idx = Tensor::<1, Int>::full([n], slot as i64, &self.slot.device());
        self.offsets = self.table.clone().select(0, idx);
        self.slot = Tensor::full([n], slot as f32, &self.slot.device());
    }

    /// Put back slots `[N]` and frequencies `[N]` (from a checkpoint).
    pub fn restore(&mut self, slot: Tensor<1>, frequency: Tensor<1>) {
        self.offsets = self.table.clone().select(0, slot.clone().int());
        self.slot = slot;
        self.frequency = frequency;
    }

    /// The director `sin(2π(k t + Δ_i))`, `[N, 4]`, at episode times `t`
    /// (s, `[N]`).
    pub fn director(&self, t: Tensor<1>) -> Tensor<2> {
        gait_director(t, self.frequency.clone(), self.offsets.clone())
    }

    /// The legs' phases `φ = (k t + Δ) mod 1`, `[N, 4]`, at episode times
    /// `t` (s, `[N]`).
    pub fn phases(&self, t: Tensor<1>) -> Tensor<2> {
        let n = t.dims()[0];
        let x = (self.frequency.clone() * t).reshape([n, 1]) + self.offsets.clone();
        x.clone() - x.floor()
    }

    /// The gait part of the 15-dim command, `[N, 12]`: body height offset
    /// (0), frequency, walk-these-ways' phase, offset and bound (the RR, FR
    /// and RL offsets; FL's is their sum), duration, swing height, pitch
    /// and roll (0), stance width and length, and the auxiliary reward
    /// weight (0).
    pub fn command(&self, cfg: &GaitConfig) -> Tensor<2> {
        let n = self.slot.dims()[0];
        let d = self.slot.device();
        let full = |v: f32| Tensor::<2>::full([n, 1], v, &d);
        let off = |leg: usize| self.offsets.clone().narrow(1, leg, 1);
        Tensor::cat(
            vec![
                full(0.0),
                self.frequency.clone().reshape([n, 1]),
                off(3),
                off(1),
                off(2),
                full(cfg.duration),
                full(cfg.footswing_height),
                full(0.0),
                full(0.0),
                full(cfg.stance_width),
                full(cfg.stance_length),
                full(0.0),
            ],
            1,
        )
    }
}

/// Desired contact states `[N, 4]` of phases `[N, 4]`: the indicator of
/// `φ ∈ [0, duration)` smoothed by `Φ_κ`, the normal CDF of width `κ`:
/// `Φ(φ)(1 − Φ(φ − d)) + Φ(φ − 1)(1 − Φ(φ − 1 − d))` (walk-these-ways).
pub fn desired_contact(phases: Tensor<2>, duration: f32, kappa: f32) -> Tensor<2> {
    let cdf = |x: Tensor<2>| {
        x.div_scalar(kappa * std::f32::consts::SQRT_2)
            .erf()
            .add_scalar(1.0)
            .mul_scalar(0.5)
    };
    let not = |x: Tensor<2>| x.neg().add_scalar(1.0);
    let p = phases;
    cdf(p.clone()) * not(cdf(p.clone().sub_scalar(duration)))
        + cdf(p.clone().sub_scalar(1.0)) * not(cdf(p.sub_scalar(1.0 + duration)))
}
