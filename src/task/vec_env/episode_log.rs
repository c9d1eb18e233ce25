//! Episode statistics summed on the device and read once per call, and the
//! curricula that advance on them (MASQ's gaits, Margolis' commands).

use burn::tensor::{Bool, Int, Tensor};

use super::log_sums::LogSums;
use super::pipeline::VecEnv;
use crate::task::RewardTerm;

/// Means over the episodes that ended since the last
/// [`VecEnv::take_episode_log`].
#[derive(Clone, Debug, Default, PartialEq, serde::Serialize)]
pub struct EpisodeLog {
    /// Episodes that ended.
    pub episodes: usize,
    /// Of those, ended by termination.
    pub terminated: usize,
    /// Envs that faulted in the physics (counted among the terminated).
    pub faulted: usize,
    /// Mean return (sum of rewards); NaN when no episode ended.
    pub mean_return: f32,
    /// Mean length (policy steps); NaN when no episode ended.
    pub mean_length: f32,
    /// Mean terrain level now (NaN without the terrain curriculum).
    pub terrain_level: f32,
    /// Mean episode sum of each term, per second of episode (legged_gym's
    /// `rew_*` logs); NaN when no episode ended.
    pub terms: Vec<(String, f32)>,
    /// Gaits the curriculum has unlocked (0 without `[gait]`).
    pub gaits_unlocked: usize,
    /// Mean tracking score of the episodes that ended on each gait of the
    /// curriculum (NaN where none did).
    pub gait_scores: Vec<(String, f32)>,
    /// Each gait's command scale after the update (same order; all 1 with
    /// the sequential curriculum).
    pub gait_scales: Vec<f32>,
    /// Fraction of the command curriculum's domain open, with
    /// `[command_curriculum]`.
    pub command_area: Option<f32>,
    /// With walk-these-ways' reward combination, the mean over the
    /// iteration's env-steps of `exp(M/σ)`, the factor the step's penalties
    /// scaled its positive terms by (`None` without it).
    pub reward_factor: Option<f32>,
}

/// Per bin, the sum of `weight` (`[N]`) over the envs whose (float) bin
/// index `bin` (`[N]`) it is, `[bins]`.
fn bin_sums(bin: Tensor<1>, weight: Tensor<1>, bins: usize) -> Tensor<1> {
    let n = bin.dims()[0];
    let ids = Tensor::<1, Int>::arange(0..bins as i64, &bin.device())
        .float()
        .reshape([1, bins]);
    let onehot = bin.reshape([n, 1]).equal(ids).float() * weight.reshape([n, 1]);
    onehot.sum_dim(0).reshape([bins])
}

fn sum1(t: Tensor<1>) -> Tensor<1> {
    t.sum().reshape([1])
}

impl VecEnv {
    /// Add the envs ending now to the running episode sums.
    pub(super) fn log_episodes(
        &mut self,
        done: &Tensor<1, Bool>,
        terminated: &Tensor<1, Bool>,
        faulted: &Tensor<1, Bool>,
    ) {
        let d = done.clone().float();
        let secs = self
            .episode_steps
            .clone()
            .float()
            .mul_scalar(self.dt)
            .clamp_min(self.dt);
        let score = self.term_score(RewardTerm::TrackingLinVel, &secs);
        let successes = self.command_successes(&d, &secs);
        let l = &mut self.log;
        if let Some(s) = successes {
            l.bin_successes = l.bin_successes.clone() + s;
        }
        l.episodes = l.episodes.clone() + sum1(d.clone());
        l.terminated = l.terminated.clone() + sum1(terminated.clone().float());
        l.faulted = l.faulted.clone() + sum1(faulted.clone().float());
        l.returns = l.returns.clone() + sum1(self.episode_return.clone() * d.clone());
        l.lengths = l.lengths.clone() + sum1(self.episode_steps.clone().float() * d.clone());
        for (acc, ep) in l.terms.iter_mut().zip(&self.episode_terms) {
            *acc = acc.clone() + sum1(ep.clone() * d.clone() / secs.clone());
        }
        if let (Some(g), Some(score)) = (&self.gait, score) {
            let slots = l.gait_counts.dims()[0];
            l.gait_scores =
                l.gait_scores.clone() + bin_sums(g.slot.clone(), score * d.clone(), slots);
            l.gait_counts = l.gait_counts.clone() + bin_sums(g.slot.clone(), d, slots);
        }
    }

    /// Per joint-grid bin of the command curriculum, the episodes ending
    /// now (`done` `[N]`, lengths `secs`) whose two tracking scores reached
    /// γ, `[bins]`.
    fn command_successes(&self, done: &Tensor<1>, secs: &Tensor<1>) -> Option<Tensor<1>> {
        let (c, _) = self.command_curriculum.as_ref()?;
        let lin = self.term_score(RewardTerm::TrackingLinVel, secs)?;
        let ang = self.term_score(RewardTerm::TrackingAngVel, secs)?;
        let ok = lin.greater_equal_elem(c.thresholds[0]).float()
            * ang.greater_equal_elem(c.thresholds[1]).float()
            * done.clone();
        let k = c.joint_bin(
            self.commands.lin_vel_x.clone(),
            self.commands.ang_vel_yaw.clone(),
        );
        Some(bin_sums(k, ok, c.bins[0] * c.bins[1]))
    }

    /// Each episode's mean `term` as a fraction of its maximum, `[N]` (the
    /// curricula's scores), from the episodes' lengths `secs` `[N]`; `None`
    /// without that term.
    fn term_score(&self, term: RewardTerm, secs: &Tensor<1>) -> Option<Tensor<1>> {
        let i = self.rewards.terms.iter().position(|(t, _)| *t == term)?;
        let scale = self.rewards.terms[i].1 / self.dt;
        Some(self.episode_terms[i].clone() / secs.clone().mul_scalar(scale))
    }

    /// Read and clear the episode statistics (one device→host copy).
    pub fn take_episode_log(&mut self) -> EpisodeLog {
        let slots = self.log.gait_counts.dims()[0];
        let bins = self.log.bin_successes.dims()[0];
        let l = std::mem::replace(
            &mut self.log,
            LogSums::zeros(self.episode_terms.len(), slots, bins, &self.device),
        );
        let level = match &self.levels {
            Some(t) => t.mean_level(),
            None => Tensor::<1>::full([1], f32::NAN, &self.device),
        };
        let mut all = vec![
            l.episodes,
            l.terminated,
            l.faulted,
            l.returns,
            l.lengths,
            level,
        ];
        let k = l.terms.len();
        all.extend(l.terms);
        all.push(l.gait_scores);
        all.push(l.gait_counts);
        all.push(l.bin_successes);
        all.push(l.factor);
        let v: Vec<f32> = Tensor::cat(all, 0)
            .into_data()
            .convert::<f32>()
            .try_to_vec()
            .expect("f32 data");
        let eps = v[0];
        let per = |x: f32| if eps > 0.0 { x / eps } else { f32::NAN };
        let mut log = EpisodeLog {
            episodes: eps as usize,
            terminated: v[1] as usize,
            faulted: v[2] as usize,
            mean_return: per(v[3]),
            mean_length: per(v[4]),
            terrain_level: v[5],
            terms: self
                .rewards
                .terms
                .iter()
                .zip(&v[6..])
                .map(|((t, _), x)| (t.name().to_string(), per(*x)))
                .collect(),
            gaits_unlocked: 0,
            gait_scores: Vec::new(),
            gait_scales: Vec::new(),
            command_area: None,
            reward_factor: (l.factor_steps > 0).then(|| v[v.len() - 1] / l.factor_steps as f32),
        };
        let (sums, rest) = v[6 + k..].split_at(slots);
        let (counts, rest) = rest.split_at(slots);
        let successes = &rest[..bins];
        if let Some((c, w)) = &mut self.command_curriculum {
            c.open_around(successes);
            *w = c.weights_tensor(&self.device);
            log.command_area = Some(c.open_fraction());
        }
        if let Some(c) = &mut self.gait_curriculum {
            let order = &self.cfg.gait.curriculum;
            let means: Vec<f32> = sums
                .iter()
                .zip(counts)
                .map(|(s, n)| if *n > 0.0 { s / n } else { f32::NAN })
                .collect();
            let ended: Vec<_> = order
                .iter()
                .zip(&means)
                .filter(|(_, m)| m.is_finite())
                .map(|(g, m)| (*g, *m))
                .collect();
            c.update(&ended);
            log.gaits_unlocked = c.available().len();
            log.gait_scales = c.scales().to_vec();
            log.gait_scores = order
                .iter()
                .zip(means)
                .map(|(g, m)| (format!("{g:?}").to_lowercase(), m))
                .collect();
        }
        log
    }
}
