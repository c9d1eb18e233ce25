//! What the policy and the critic observe: the configured preset's frame
//! (legged_gym, Margolis, MASQ, Bellegarda, Wang), noise, the privileged
//! tail, and the observation history.

use burn::tensor::{Bool, Tensor};

use super::pipeline::VecEnv;
use crate::task::masq_observations::{masq_agent_obs, masq_global_obs, MasqInputs};
use crate::task::observations::{
    bellegarda_obs, feet_in_base_frame, preset_obs, scaled_command, wang_obs,
};
use crate::task::ObsPreset;
use crate::task::StateView;

impl VecEnv {
    /// `(obs, critic_obs)` of the current state: with a history, the
    /// recorded frames (the newest is this state's) and the critic's
    /// observation of this state.
    pub fn observations(&self) -> (Tensor<2>, Tensor<2>) {
        let (frame, critic) = self.frame_observations();
        let frames = self.history.clone().unwrap_or(frame);
        (self.with_privileged(frames), critic)
    }

    /// The policy observation of `frames` `[N, h · frame]`: with
    /// `privileged_policy`, followed by the scaled `d_t` `[N, P]`.
    fn with_privileged(&self, frames: Tensor<2>) -> Tensor<2> {
        match &self.privileged_policy {
            Some((rows, centre, inv)) => {
                let p = self.sim.tensors.env_params.clone().select(0, rows.clone());
                let d = (p.transpose() - centre.clone()) * inv.clone();
                Tensor::cat(vec![frames, d], 1)
            }
            None => frames,
        }
    }

    /// Append the policy `frame` `[N, k]` to the history and return the
    /// policy observation; envs in `fresh` (`[N]`) start theirs over, every
    /// slot holding the frame. Without a history, the frame itself (either
    /// followed by `d_t` with `privileged_policy`).
    pub(super) fn record(&mut self, frame: Tensor<2>, fresh: Tensor<1, Bool>) -> Tensor<2> {
        let h = self.cfg.observations.history_length;
        if h <= 1 {
            return self.with_privileged(frame);
        }
        let [n, k] = frame.dims();
        let full = Tensor::cat(vec![frame.clone(); h], 1);
        let next = match &self.history {
            Some(old) => {
                let shifted = Tensor::cat(vec![old.clone().narrow(1, k, (h - 1) * k), frame], 1);
                shifted.mask_where(fresh.reshape([n, 1]).expand([n, h * k]), full)
            }
            None => full,
        };
        self.history = Some(next.clone());
        self.with_privileged(next)
    }

    /// This state's policy frame (noisy) and critic observation.
    pub(super) fn frame_observations(&self) -> (Tensor<2>, Tensor<2>) {
        let mut view = StateView::new(&self.sim.tensors.state, &self.sim.layout);
        if self.cfg.randomization.joint_offset != [0.0, 0.0] {
            view.joint_pos = view.joint_pos + self.joint_offset.clone();
        }
        let k = &self.cfg.observations;
        let (mut clean, global) = match (k.preset, self.masq_inputs(&view)) {
            (ObsPreset::Masq | ObsPreset::MasqOneHot, Some(i)) => {
                let id = k.preset.agent_id().expect("a per-agent preset");
                (masq_agent_obs(&i, id), Some(masq_global_obs(&i)))
            }
            (ObsPreset::MasqGlobal, Some(i)) => (masq_global_obs(&i), None),
            (ObsPreset::Bellegarda, _) => {
                let pick = |t: Tensor<2>| t.select(1, self.foot_cols.clone());
                let feet = feet_in_base_frame(
                    &view,
                    pick(self.sim.sphere_positions()),
                    pick(self.sim.sphere_velocities()),
                );
                (
                    bellegarda_obs(&view, &self.commands, self.stand.clone(), feet, &k.scales),
                    None,
                )
            }
            (p @ (ObsPreset::Wang | ObsPreset::WangPartial), _) => {
                let pick = |t: Tensor<2>| t.select(1, self.foot_cols.clone());
                let feet = (p == ObsPreset::Wang).then(|| {
                    let v = self.sim.sphere_velocities();
                    feet_in_base_frame(&view, pick(self.sim.sphere_positions()), pick(v)).0
                });
                let forces = pick(self.sim.contact_forces());
                (
                    wang_obs(&view, self.last_contacts.clone(), forces, feet, &k.scales),
                    None,
                )
            }
            (p, _) => (
                preset_obs(
                    p,
                    &view,
                    &self.commands,
                    self.stand.clone(),
                    self.actions.clone(),
                    &k.scales,
                ),
                None,
            ),
        };
        if let Some(scan) = &self.scan {
            let heights = scan.observe(view.base_pos.clone(), view.yaw());
            clean = Tensor::cat(vec![clean, heights], 1);
        }
        let obs = if k.noise.enabled {
            let u = Tensor::<2>::random(
                clean.dims(),
                burn::tensor::Distribution::Uniform(-1.0, 1.0),
                &self.device,
            );
            let noisy = clean.clone() + u * self.noise.clone();
            let std = k.noise.gaussian_std as f64;
            if std > 0.0 {
                let g = burn::tensor::Distribution::Normal(0.0, std);
                noisy + Tensor::<2>::random(clean.dims(), g, &self.device)
            } else {
                noisy
            }
        } else {
            clean.clone()
        };
        let clean = global.unwrap_or(clean);
        let critic = if k.privileged {
            Tensor::cat(
                vec![clean, self.sim.tensors.env_params.clone().transpose()],
                1,
            )
        } else {
            clean
        };
        (obs, critic)
    }

    /// What the MASQ observations are built from (with a MASQ preset and
    /// `[gait]`), scaled as legged_gym's and clipped.
    fn masq_inputs(&self, view: &StateView) -> Option<MasqInputs> {
        let g = self.gait.as_ref()?;
        if !self.cfg.observations.preset.is_masq() {
            return None;
        }
        let k = &self.cfg.observations.scales;
        let clip = |t: Tensor<2>| t.clamp(-k.clip, k.clip);
        let command = Tensor::cat(
            vec![scaled_command(&self.commands, k), g.command(&self.cfg.gait)],
            1,
        );
        Some(MasqInputs {
            joint_pos: clip((view.joint_pos.clone() - self.stand.clone()).mul_scalar(k.dof_pos)),
            joint_vel: clip(view.joint_vel.clone().mul_scalar(k.dof_vel)),
            prev_actions: clip(self.prev_actions.clone()),
            actions: clip(self.actions.clone()),
            director: g.director(self.episode_time()),
            gravity: view.projected_gravity(),
            command: clip(command),
            body_vel: clip(view.base_lin_vel.clone().mul_scalar(k.lin_vel)),
        })
    }
}
