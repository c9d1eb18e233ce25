//! MASQ's multi-gait curriculum (Liu et al., Section IV-D): the four gaits
//! are learned together, and progress follows from whether the gaits'
//! rewards pass a threshold. The paper does not spell out the rule; pronk's
//! reading: gaits are unlocked in order (pace, trot, bound, pronk by
//! default), envs draw their gait uniformly from the unlocked ones at each
//! reset, and the next gait is unlocked once the episodes that ended on the
//! newest unlocked gait score at least `threshold` on average (the score is
//! the caller's: e.g. an episode's tracking reward per second as a
//! fraction of its maximum).

use super::gait::Gait;

/// The curriculum's state (a handful of numbers, kept on the host).
#[derive(Clone, Debug, PartialEq)]
pub struct GaitCurriculum {
    order: Vec<Gait>,
    unlocked: usize,
    threshold: f32,
}

impl GaitCurriculum {
    /// Gaits in unlocking order; the first is open from the start.
    pub fn new(order: Vec<Gait>, threshold: f32) -> Result<Self, String> {
        if order.is_empty() {
            return Err("the gait curriculum needs at least one gait".into());
        }
        if !threshold.is_finite() {
            return Err(format!(
                "gait curriculum threshold must be finite, got {threshold}"
            ));
        }
        Ok(Self {
            order,
            unlocked: 1,
            threshold,
        })
    }

    /// The gaits envs may be given now.
    pub fn available(&self) -> &[Gait] {
        &self.order[..self.unlocked]
    }

    /// Fold in the episodes that just ended, `(gait, score)` each; unlock
    /// the next gait when those on the newest unlocked one average at least
    /// the threshold. Returns whether a gait was unlocked.
    pub fn update(&mut self, ended: &[(Gait, f32)]) -> bool {
        let newest = self.order[self.unlocked - 1];
        let scores: Vec<f32> = ended
            .iter()
            .filter(|(g, _)| *g == newest)
            .map(|(_, s)| *s)
            .collect();
        if scores.is_empty() || self.unlocked == self.order.len() {
            return false;
        }
        let mean = scores.iter().sum::<f32>() / scores.len() as f32;
        if mean >= self.threshold {
            self.unlocked += 1;
            return true;
        }
        false
    }

    /// Put back a count of unlocked gaits (from a checkpoint).
    pub fn set_unlocked(&mut self, unlocked: usize) -> Result<(), String> {
        if unlocked == 0 || unlocked > self.order.len() {
            return Err(format!(
                "snapshot has {unlocked} unlocked gaits, the curriculum has {}",
                self.order.len()
            ));
        }
        self.unlocked = unlocked;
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
