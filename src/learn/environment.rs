//! What a learner needs of an environment: batched tensors in, batched
//! tensors out ([`crate::task::VecEnv`] is one; tests use small ones).

use burn::tensor::{Device, Tensor};

use crate::task::{EpisodeLog, PolicyLayout, StepResult, VecEnv};

/// A batch of `num_envs` environments stepping together on one device.
pub trait Environment {
    /// Parallel envs `N`.
    fn num_envs(&self) -> usize;
    /// Policy observation width.
    fn num_obs(&self) -> usize;
    /// Critic observation width.
    fn num_critic_obs(&self) -> usize;
    /// Action width.
    fn num_actions(&self) -> usize;
    /// How the policy observation is laid out (history, current frame,
    /// privileged `d_t`); default: one frame.
    fn policy_layout(&self) -> PolicyLayout {
        PolicyLayout::plain(self.num_obs())
    }
    /// Device of the returned tensors.
    fn device(&self) -> Device;
    /// Reset every env: `(obs [N, num_obs], critic_obs [N, num_critic_obs])`.
    fn reset(&mut self) -> (Tensor<2>, Tensor<2>);
    /// One step with actions `[N, num_actions]`.
    fn step(&mut self, actions: Tensor<2>) -> StepResult;
    /// Statistics of the episodes that ended since the last call.
    fn take_episode_log(&mut self) -> EpisodeLog;
    /// The evolving state as `[N, k]` tensors (for checkpoints).
    fn snapshot(&self) -> Vec<Tensor<2>>;
    /// Put a [`Environment::snapshot`] back.
    fn restore(&mut self, tensors: Vec<Tensor<2>>) -> Result<(), String>;
    /// Move every env's reference path to the initial markers plus
    /// `genome` (`2k` offsets, m); an error for an env without one.
    fn set_reference_markers(&mut self, _genome: &[f32]) -> Result<(), String> {
        Err("this environment has no reference trajectory".into())
    }
}

impl Environment for VecEnv {
    fn num_envs(&self) -> usize {
        self.num_envs
    }
    fn num_obs(&self) -> usize {
        self.num_obs
    }
    fn num_critic_obs(&self) -> usize {
        self.num_critic_obs
    }
    fn num_actions(&self) -> usize {
        self.num_actions
    }
    fn policy_layout(&self) -> PolicyLayout {
        self.layout
    }
    fn device(&self) -> Device {
        self.device.clone()
    }
    fn reset(&mut self) -> (Tensor<2>, Tensor<2>) {
        VecEnv::reset(self)
    }
    fn step(&mut self, actions: Tensor<2>) -> StepResult {
        VecEnv::step(self, actions)
    }
    fn take_episode_log(&mut self) -> EpisodeLog {
        VecEnv::take_episode_log(self)
    }
    fn snapshot(&self) -> Vec<Tensor<2>> {
        VecEnv::snapshot(self)
    }
    fn restore(&mut self, tensors: Vec<Tensor<2>>) -> Result<(), String> {
        VecEnv::restore(self, tensors)
    }
    fn set_reference_markers(&mut self, genome: &[f32]) -> Result<(), String> {
        let n = self.num_envs;
        let g = self
            .reference_gait
            .as_mut()
            .ok_or("this env has no `[reference]`")?;
        if genome.len() != 2 * g.num_markers() {
            return Err(format!(
                "a reference genome of {} offsets for {} markers (needs {})",
                genome.len(),
                g.num_markers(),
                2 * g.num_markers()
            ));
        }
        let w = g.fit(&super::reference_evaluation::pairs(genome))?;
        g.set_weights(&vec![w.as_slice(); n]);
        Ok(())
    }
}
