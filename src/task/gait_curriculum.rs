//! MASQ's multi-gait curriculum (Liu et al., Section IV-D): "the quadruped
//! robot learns these four gaits simultaneously, and the progress is
//! updated based on evaluating whether the gaits' rewards meet specific
//! thresholds". The paper does not spell out the rule; pronk has two
//! readings ([`CurriculumMode`]), both scored per gait by the caller (e.g.
//! an episode's tracking reward per second as a fraction of its maximum):
//!
//! - `simultaneous` (walk-these-ways' reading, whose curriculum MASQ cites:
//!   one curriculum per gait category, all categories trained from the
//!   start): every gait is drawn from the start, and each gait has its own
//!   progress, the fraction of the configured velocity-command ranges its
//!   envs are commanded; it starts at `scales[0]` and rises by `step` (up
//!   to `scales[1]`) whenever the episodes that ended on that gait score at
//!   least `threshold` on average.
//! - `sequential`: gaits are unlocked in order (pace, trot, bound, pronk by
//!   default), envs draw their gait uniformly from the unlocked ones at each
//!   reset, and the next gait is unlocked once the episodes that ended on
//!   the newest unlocked gait score at least `threshold`; commands are never
//!   scaled.

use serde::{Deserialize, Serialize};

use super::gait::Gait;

/// How the gaits of the curriculum progress.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum CurriculumMode {
    /// All gaits from the start, each with its own command-range progress.
    Simultaneous,
    /// Gaits unlocked one after another (the default: one gait, as the
    /// Wang configs use, is then never scaled).
    #[default]
    Sequential,
}

/// The curriculum's state (a handful of numbers, kept on the host).
#[derive(Clone, Debug, PartialEq)]
pub struct GaitCurriculum {
    order: Vec<Gait>,
    mode: CurriculumMode,
    unlocked: usize,
    threshold: f32,
    /// Per gait (in `order`), the fraction of the command ranges commanded.
    scales: Vec<f32>,
    /// `[start, end]` of the scales and the rise per passing update.
    range: [f32; 2],
    step: f32,
}

impl GaitCurriculum {
    /// Gaits in `order` (the unlocking order when sequential); the
    /// simultaneous mode's command scales go from `range[0]` to `range[1]`
    /// in rises of `step`.
    pub fn new(
        order: Vec<Gait>,
        mode: CurriculumMode,
        threshold: f32,
        range: [f32; 2],
        step: f32,
    ) -> Result<Self, String> {
        if order.is_empty() {
            return Err("the gait curriculum needs at least one gait".into());
        }
        if !threshold.is_finite() {
            return Err(format!(
                "gait curriculum threshold must be finite, got {threshold}"
            ));
        }
        let [lo, hi] = range;
        if !(lo.is_finite() && hi.is_finite() && 0.0 < lo && lo <= hi)
            || !(step.is_finite() && step > 0.0)
        {
            return Err(format!(
                "gait curriculum scales must be [start, end] with 0 < start <= end and a positive step, \
                 got [{lo}, {hi}] and {step}"
            ));
        }
        let (unlocked, start) = match mode {
            CurriculumMode::Simultaneous => (order.len(), lo),
            CurriculumMode::Sequential => (1, 1.0),
        };
        Ok(Self {
            scales: vec![start; order.len()],
            order,
            mode,
            unlocked,
            threshold,
            range,
            step,
        })
    }

    /// The mode.
    pub fn mode(&self) -> CurriculumMode {
        self.mode
    }

    /// The gaits envs may be given now (all of them when simultaneous).
    pub fn available(&self) -> &[Gait] {
        &self.order[..self.unlocked]
    }

    /// Per gait of the order, the fraction of the configured command ranges
    /// its envs are commanded (all 1 when sequential).
    pub fn scales(&self) -> &[f32] {
        &self.scales
    }

    /// Fold in the episodes that just ended, `(gait, score)` each (one
    /// entry per gait whose episodes ended: their mean score). Sequential:
    /// unlock the next gait when the newest unlocked one scores at least
    /// the threshold. Simultaneous: raise the scale of each gait that
    /// does. Returns whether anything changed.
    pub fn update(&mut self, ended: &[(Gait, f32)]) -> bool {
        let mean_of = |gait: Gait| {
            let s: Vec<f32> = ended
                .iter()
                .filter(|(g, _)| *g == gait)
                .map(|(_, s)| *s)
                .collect();
            (!s.is_empty()).then(|| s.iter().sum::<f32>() / s.len() as f32)
        };
        match self.mode {
            CurriculumMode::Sequential => {
                let newest = self.order[self.unlocked - 1];
                if self.unlocked == self.order.len() {
                    return false;
                }
                let passed = mean_of(newest).is_some_and(|m| m >= self.threshold);
                self.unlocked += passed as usize;
                passed
            }
            CurriculumMode::Simultaneous => {
                let mut changed = false;
                for (k, g) in self.order.iter().enumerate() {
                    if mean_of(*g).is_some_and(|m| m >= self.threshold)
                        && self.scales[k] < self.range[1]
                    {
                        self.scales[k] = (self.scales[k] + self.step).min(self.range[1]);
                        changed = true;
                    }
                }
                changed
            }
        }
    }

    /// Put back a count of unlocked gaits and the scales (from a checkpoint).
    pub fn set_state(&mut self, unlocked: usize, scales: &[f32]) -> Result<(), String> {
        if unlocked == 0 || unlocked > self.order.len() || scales.len() != self.order.len() {
            return Err(format!(
                "snapshot has {unlocked} unlocked gaits and {} scales, the curriculum has {} gaits",
                scales.len(),
                self.order.len()
            ));
        }
        if let Some(s) = scales.iter().find(|s| !(s.is_finite() && **s > 0.0)) {
            return Err(format!("snapshot has a gait command scale of {s}"));
        }
        self.unlocked = unlocked;
        self.scales = scales.to_vec();
        Ok(())
    }

    /// A gait for each env from uniform draws `u` in `[0, 1)`.
    pub fn assign(&self, u: &[f32]) -> Vec<Gait> {
        let open = self.available();
        u.iter()
            .map(|x| open[((x * open.len() as f32) as usize).min(open.len() - 1)])
            .collect()
    }
}
