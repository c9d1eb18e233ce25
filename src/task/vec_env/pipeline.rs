//! The env and its step pipeline: actions → targets, the physics step,
//! commands, pushes, episode ends, rewards and resets (its construction is
//! in [`super::setup`]).
//!
//! One [`VecEnv::step`] is the pipeline: actions → joint targets → physics
//! (one dispatch on wgpu) → state view → commands → pushes → episode ends →
//! rewards → reset of the finished envs → observations. Nothing in it reads
//! device data back to the host; [`VecEnv::take_episode_log`] does, once per
//! call (e.g. once per learner iteration).

use burn::tensor::{Bool, Device, Int, Tensor};

use super::log_sums::LogSums;
use crate::task::command_curriculum::CommandCurriculum;
use crate::task::gait_curriculum::{CurriculumMode, GaitCurriculum};
use crate::task::gait_schedule::desired_contact;
use crate::task::rewards::GaitInputs;
use crate::task::simulator::Simulator;
use crate::task::terrain_levels::TerrainLevels;
use crate::task::EnvConfig;
use crate::task::ReferenceGait;
use crate::task::{
    episode_ends, Commands, GaitState, HeightScan, PolicyLayout, RewardInputs, RewardSet,
    RewardTerm, StateView,
};

/// What one step returns; `N = num_envs`.
#[derive(Clone, Debug)]
pub struct StepResult {
    /// Policy observation (noisy), `[N, num_obs]`; after a reset, the new
    /// episode's first observation.
    pub obs: Tensor<2>,
    /// Critic observation (noise-free, privileged when configured),
    /// `[N, num_critic_obs]`.
    pub critic_obs: Tensor<2>,
    /// Reward of this step, `[N]`.
    pub rewards: Tensor<1>,
    /// The episode ended by failure (or a physics fault), `[N]`.
    pub terminated: Tensor<1, Bool>,
    /// The episode ran out of time (learners bootstrap these), `[N]`.
    pub timed_out: Tensor<1, Bool>,
    /// Each reward term's scaled value this step, `[N]`.
    pub reward_terms: Vec<(RewardTerm, Tensor<1>)>,
}

/// The batched locomotion environment.
pub struct VecEnv {
    /// The resolved configuration.
    pub cfg: EnvConfig,
    /// The physics.
    pub sim: Simulator,
    /// Envs.
    pub num_envs: usize,
    /// Policy observation width.
    pub num_obs: usize,
    /// Critic observation width.
    pub num_critic_obs: usize,
    /// Action width (joints).
    pub num_actions: usize,
    /// Device of every tensor.
    pub device: Device,
    /// Velocity commands.
    pub commands: Commands,
    /// Policy steps into each env's episode, `[N]`.
    pub episode_steps: Tensor<1, Int>,
    pub(super) rewards: RewardSet,
    pub(super) scan: Option<HeightScan>,
    /// The terrain on the device, for heights above the ground (the scan's
    /// when there is one).
    pub(super) ground: HeightScan,
    pub(super) levels: Option<TerrainLevels>,
    pub(super) dt: f32,
    pub(super) base_height: f32,
    pub(super) origins: Tensor<2>,
    pub(super) stand: Tensor<2>,
    pub(super) soft_limits: [Tensor<2>; 2],
    pub(super) noise: Tensor<2>,
    /// The last `history_length` policy frames, `[N, h · frame]` (with a
    /// history of 2 or more).
    pub(super) history: Option<Tensor<2>>,
    /// With `privileged_policy`: the env-parameter rows of `d_t` `[P]` and
    /// their range centres and inverse half-widths `[1, P]`.
    pub(super) privileged_policy: Option<(Tensor<1, Int>, Tensor<2>, Tensor<2>)>,
    /// The policy observation's layout.
    pub layout: PolicyLayout,
    pub(super) actions: Tensor<2>,
    /// The actions before `actions`, `[N, nj]`.
    pub(super) prev_actions: Tensor<2>,
    /// Each env's gait, with `[gait]` enabled.
    pub(super) gait: Option<GaitState>,
    pub(super) gait_curriculum: Option<GaitCurriculum>,
    /// A curriculum slot every env keeps (`play --gait`).
    pub(super) held_gait: Option<usize>,
    /// Joint targets the actions are residuals on (Wang's reference
    /// trajectory, set each step by the component that generates it),
    /// `[N, nj]`; the standing pose without one.
    pub(super) reference: Option<Tensor<2>>,
    /// The CPG + RBFN generator that sets `reference` every step, with
    /// `[reference]` enabled.
    pub reference_gait: Option<ReferenceGait>,
    /// Cartesian actions' `[centre, half_range]` (`[1, nj]` each, m).
    pub(super) cartesian_map: Option<[Tensor<2>; 2]>,
    /// Margolis' command curriculum and its weights' device copy.
    pub(super) command_curriculum: Option<(CommandCurriculum, Tensor<1>)>,
    /// Joint calibration offsets `δ`, `[N, nj]`.
    pub(super) joint_offset: Tensor<2>,
    pub(super) delayed: std::collections::VecDeque<Tensor<2>>,
    pub(super) last_joint_vel: Tensor<2>,
    pub(super) feet_air_time: Tensor<2>,
    /// Seconds since each foot's previous touch-down, `[N, feet]`.
    pub(super) stride_time: Tensor<2>,
    pub(super) last_contacts: Tensor<2>,
    pub(super) episode_return: Tensor<1>,
    pub(super) episode_terms: Vec<Tensor<1>>,
    pub(super) log: LogSums,
    pub(super) step_count: u64,
    pub(super) push_every: u64,
    pub(super) foot_z_cols: Tensor<1, Int>,
    pub(super) foot_cols: Tensor<1, Int>,
    pub(super) base_cols: Tensor<1, Int>,
    pub(super) knee_cols: Tensor<1, Int>,
}

impl VecEnv {
    /// Spread the envs' episode clocks uniformly over `[0, max_episode_steps)`
    /// so their time-outs do not all fall on one step (legged_gym's
    /// `init_at_random_ep_len`, used for training).
    pub fn randomize_episode_starts(&mut self) {
        let max = self.cfg.terminations.max_episode_steps as f64;
        self.episode_steps = Tensor::<1>::random(
            [self.num_envs],
            burn::tensor::Distribution::Uniform(0.0, max),
            &self.device,
        )
        .floor()
        .int();
        let t = self.episode_time();
        if let Some(g) = &mut self.reference_gait {
            let all = Tensor::<1, Bool>::full([self.num_envs], true, &self.device);
            g.reset(all, t);
        }
    }

    /// The command curriculum's sampling weight per bin (with one on).
    pub fn command_curriculum_weights(&self) -> Option<Vec<f32>> {
        self.command_curriculum
            .as_ref()
            .map(|(c, _)| c.weights.clone())
    }

    /// Set the command curriculum's weights (another env's, of the same
    /// grid) and redraw every env's (v_x, ω_z) command from them; an error
    /// without a curriculum or for another bin count.
    pub fn set_command_curriculum_weights(&mut self, weights: Vec<f32>) -> Result<(), String> {
        let Some((c, w)) = &mut self.command_curriculum else {
            return Err("this env has no command curriculum".into());
        };
        if weights.len() != c.weights.len() {
            return Err(format!(
                "a command curriculum of {} bins cannot take {} weights",
                c.weights.len(),
                weights.len()
            ));
        }
        *w = Tensor::<1>::from_data(
            burn::tensor::TensorData::new(weights.clone(), [weights.len()]),
            &self.device,
        );
        c.weights = weights;
        let (vx, wz) = c.draw(w, self.num_envs);
        self.commands.lin_vel_x = vx;
        self.commands.ang_vel_yaw = wz;
        Ok(())
    }

    /// Terrain level per env `[N]`, with the terrain curriculum on.
    pub fn terrain_levels(&self) -> Option<Tensor<1, Int>> {
        self.levels.as_ref().map(|l| l.levels.clone())
    }

    /// Reset every env; the first `(obs, critic_obs)`.
    pub fn reset(&mut self) -> (Tensor<2>, Tensor<2>) {
        let all = Tensor::<1, Bool>::full([self.num_envs], true, &self.device);
        self.reset_envs(all.clone());
        let (frame, critic) = self.frame_observations();
        (self.record(frame, all), critic)
    }

    /// Targets `[N, nj]` for actions `[N, nj]`. Joint actions: the
    /// reference (the standing pose without one) plus `action_scale · a`, in
    /// the encoders' frame, so the true target is off by the calibration
    /// offset. Cartesian actions: each leg's foot target `centre +
    /// half_range · clip(a, ±1)` (m, hip frame).
    fn targets(&self, actions: Tensor<2>) -> Tensor<2> {
        if let Some([centre, half]) = &self.cartesian_map {
            return actions.clamp(-1.0, 1.0) * half.clone() + centre.clone();
        }
        let base = self.reference.clone().unwrap_or_else(|| self.stand.clone());
        actions.mul_scalar(self.cfg.control.action_scale) + base - self.joint_offset.clone()
    }

    /// Make the actions residuals on `reference` `[N, nj]` (joint targets,
    /// rad): from the next step on, the targets are `reference +
    /// action_scale · a` (Wang et al.'s residual action space over a
    /// reference trajectory that another component supplies each step).
    pub fn set_reference(&mut self, reference: Tensor<2>) -> Result<(), String> {
        if self.cartesian_map.is_some() {
            return Err("reference joint targets need joint actions, not `control.action_space = \"cartesian\"`".into());
        }
        let want = [self.num_envs, self.num_actions];
        if reference.dims() != want {
            return Err(format!(
                "reference joint targets must be {want:?}, got {:?}",
                reference.dims()
            ));
        }
        self.reference = Some(reference);
        Ok(())
    }

    /// Back to actions around the standing pose.
    pub fn clear_reference(&mut self) {
        self.reference = None;
    }

    /// The reward terms of a step, in [`StepResult::reward_terms`]' order.
    pub fn reward_terms(&self) -> Vec<crate::task::rewards::RewardTerm> {
        self.rewards.terms.iter().map(|(t, _)| *t).collect()
    }

    /// Advance every env one policy step with `actions` `[N, num_actions]`.
    pub fn step(&mut self, actions: Tensor<2>) -> StepResult {
        let clip = self.cfg.control.clip_actions;
        let actions = actions.clamp(-clip, clip);
        let applied = match self.delayed.pop_front() {
            Some(old) => {
                self.delayed.push_back(actions.clone());
                old
            }
            None => actions.clone(),
        };
        if let Some(g) = &mut self.reference_gait {
            self.reference = Some(g.targets());
            g.advance(self.dt);
        }
        self.sim.step(self.targets(applied));
        self.step_count += 1;
        self.episode_steps = self.episode_steps.clone().add_scalar(1);
        let rand = &self.cfg.randomization;
        if let Some(p) = rand.redraw(&self.sim.tensors.env_params, self.step_count, self.dt) {
            self.sim.tensors.env_params = p;
        }
        if let Some(p) =
            rand.gravity_impulse(&self.sim.tensors.env_params, self.step_count, self.dt)
        {
            self.sim.tensors.env_params = p;
        }
        if self.push_every > 0 && self.step_count % self.push_every == 0 {
            let all = Tensor::<1, Bool>::full([self.num_envs], true, &self.device);
            let st = self.sim.tensors.state.clone();
            self.sim.tensors.state = self.cfg.randomization.push(st, &self.sim.layout, all);
        }
        let view = StateView::new(&self.sim.tensors.state, &self.sim.layout);
        let r = &self.cfg.commands;
        let (commands, due) = self.commands.clone().tick(r, self.dt, &self.device);
        self.commands = commands;
        self.scale_gait_commands(due);
        let r = &self.cfg.commands;
        self.commands = self.commands.clone().apply_heading(r, view.yaw());
        let forces = self.sim.contact_forces();
        let faulted = self.sim.faulted();
        let (terminated, timed_out) = episode_ends(
            &view,
            forces.clone().select(1, self.base_cols.clone()),
            self.episode_steps.clone(),
            &self.cfg.terminations,
        );
        let terminated = terminated.bool_or(faulted.clone());
        let timed_out = timed_out.bool_and(faulted.clone().bool_not());
        let (feet_air_time, first_contact, stride_time) = self.update_feet(&forces);
        let inputs = RewardInputs {
            state: &view,
            commands: &self.commands,
            torques: self.sim.torques(),
            actions: actions.clone(),
            last_actions: self.actions.clone(),
            collision_forces: forces.select(1, self.knee_cols.clone()),
            tracking_sigma: self.cfg.rewards.tracking_sigma,
            base_height_target: self.cfg.rewards.base_height_target,
            base_height: self.ground.height_above_terrain(view.base_pos.clone()),
            last_joint_vel: self.last_joint_vel.clone(),
            dt: self.dt,
            feet_air_time,
            first_contact,
            stride_time,
            soft_limits: self.soft_limits.clone(),
            terminated: terminated.clone().float(),
            foot_velocities: self
                .sim
                .sphere_velocities()
                .select(1, self.foot_cols.clone()),
            foot_contact: self.last_contacts.clone(),
            from_origin: view.base_pos.clone() - self.origins.clone(),
            prev_actions: self.prev_actions.clone(),
            gait: self.gait_inputs(&view),
        };
        let (rewards, reward_terms) = self.rewards.compute(&inputs);
        if let Some(f) = self.rewards.combination_factor(&reward_terms) {
            self.log.factor_steps += f.dims()[0];
            self.log.factor = self.log.factor.clone() + f.sum().reshape([1]);
        }
        self.prev_actions = std::mem::replace(&mut self.actions, actions);
        self.last_joint_vel = view.joint_vel;
        self.episode_return = self.episode_return.clone() + rewards.clone();
        for (sum, (_, v)) in self.episode_terms.iter_mut().zip(&reward_terms) {
            *sum = sum.clone() + v.clone();
        }
        let done = terminated.clone().bool_or(timed_out.clone());
        self.log_episodes(&done, &terminated, &faulted);
        if let Some(levels) = &mut self.levels {
            let c = &self.commands;
            let speed = (c.lin_vel_x.clone().square() + c.lin_vel_y.clone().square()).sqrt();
            levels.update(view.base_pos.clone().narrow(1, 0, 2), speed, done.clone());
            self.origins = levels.origins();
        }
        self.reset_envs(done.clone());
        let (frame, critic_obs) = self.frame_observations();
        let obs = self.record(frame, done);
        StepResult {
            obs,
            critic_obs,
            rewards,
            terminated,
            timed_out,
            reward_terms,
        }
    }

    /// The gait terms' inputs at the current episode times (with `[gait]`).
    pub(super) fn gait_inputs(&self, view: &StateView) -> Option<GaitInputs> {
        let g = self.gait.as_ref()?;
        let n = self.num_envs;
        let phases = g.phases(self.episode_time());
        let feet = self
            .sim
            .sphere_positions()
            .select(1, self.foot_cols.clone())
            .reshape([n, 4, 3]);
        let rel = feet - view.base_pos.clone().reshape([n, 1, 3]);
        let yaw = view.yaw().reshape([n, 1, 1]);
        let (c, s) = (yaw.clone().cos(), yaw.sin());
        let (x, y) = (rel.clone().narrow(2, 0, 1), rel.narrow(2, 1, 1));
        let feet_xy = Tensor::cat(
            vec![c.clone() * x.clone() + s.clone() * y.clone(), c * y - s * x],
            2,
        );
        let k = &self.cfg.gait;
        Some(GaitInputs {
            desired_contact: desired_contact(phases.clone(), k.duration, k.kappa),
            phases,
            frequency: g.frequency.clone(),
            feet_xy,
            stance: [k.stance_width, k.stance_length],
            gait_vel_sigma: self.cfg.rewards.gait_vel_sigma,
        })
    }

    /// 1 where a foot pressed on the ground with more than 1 N in the last
    /// step, `[N, feet]` (feet in the robot's order: FL, FR, RL, RR).
    pub fn foot_contacts(&self) -> Tensor<2> {
        self.last_contacts.clone()
    }

    /// Seconds into each env's episode, `[N]`.
    pub(super) fn episode_time(&self) -> Tensor<1> {
        self.episode_steps.clone().float().mul_scalar(self.dt)
    }

    /// legged_gym's foot bookkeeping: a foot is in contact with more than
    /// 1 N upwards, filtered with the previous step; returns the air time
    /// before this step, the touch-down mask and the time since each foot's
    /// previous touch-down, all `[N, feet]`, and advances both clocks.
    pub(super) fn update_feet(&mut self, forces: &Tensor<2>) -> (Tensor<2>, Tensor<2>, Tensor<2>) {
        let contact = forces
            .clone()
            .select(1, self.foot_z_cols.clone())
            .greater_elem(1.0)
            .float();
        let filt = (contact.clone() + self.last_contacts.clone()).clamp_max(1.0);
        self.last_contacts = contact;
        let air = self.feet_air_time.clone().add_scalar(self.dt);
        let first = self.feet_air_time.clone().greater_elem(0.0).float() * filt.clone();
        self.feet_air_time = air.clone() * filt.neg().add_scalar(1.0);
        let stride = self.stride_time.clone().add_scalar(self.dt);
        self.stride_time = stride.clone() * first.clone().neg().add_scalar(1.0);
        (air, first, stride)
    }

    /// Keep every env on gait `gait` from the next reset on (`play
    /// --gait`); an error when the config's curriculum does not have it.
    pub fn hold_gait(&mut self, gait: crate::task::Gait) -> Result<(), String> {
        let slot = self
            .cfg
            .gait
            .curriculum
            .iter()
            .position(|g| *g == gait)
            .filter(|_| self.gait.is_some())
            .ok_or_else(|| {
                format!(
                    "gait {gait:?} is not in this run's `gait.curriculum` {:?} (or `gait.enabled` is off)",
                    self.cfg.gait.curriculum
                )
            })?;
        self.held_gait = Some(slot);
        if let Some(g) = &mut self.gait {
            g.hold(slot);
        }
        Ok(())
    }

    /// Put the envs in `mask` (`[N]`) at a fresh start: state, parameters,
    /// commands and per-episode buffers.
    /// With the simultaneous gait curriculum, scale the velocity commands
    /// of the envs in `mask` (`[N]`, just drawn) by their gait's progress.
    fn scale_gait_commands(&mut self, mask: Tensor<1, Bool>) {
        let (Some(g), Some(c)) = (&self.gait, &self.gait_curriculum) else {
            return;
        };
        if c.mode() != CurriculumMode::Simultaneous {
            return;
        }
        let table = Tensor::<1>::from_floats(c.scales(), &self.device);
        let s = table.select(0, g.slot.clone().int());
        let cm = &mut self.commands;
        for v in [&mut cm.lin_vel_x, &mut cm.lin_vel_y, &mut cm.ang_vel_yaw] {
            *v = v.clone().mask_where(mask.clone(), v.clone() * s.clone());
        }
    }

    pub(super) fn reset_envs(&mut self, mask: Tensor<1, Bool>) {
        let n = self.num_envs;
        let state = self.cfg.init.sample(
            &self.sim.layout,
            self.origins.clone(),
            self.base_height,
            self.stand.clone(),
        );
        let nb = self.sim.layout.nb as usize;
        let params = self
            .cfg
            .randomization
            .sample_env_params(n, nb, &self.device);
        self.sim.set_envs(mask.clone(), state, params);
        if self.cfg.observations.preset.needs_feet() {
            // The foot state of the new episodes' first observation.
            self.sim.refresh_kinematics(mask.clone());
        }
        self.commands =
            self.commands
                .clone()
                .resample(&self.cfg.commands, mask.clone(), &self.device);
        if let Some((c, w)) = &self.command_curriculum {
            let (vx, wz) = c.draw(w, n);
            let cm = &mut self.commands;
            cm.lin_vel_x = cm.lin_vel_x.clone().mask_where(mask.clone(), vx);
            cm.ang_vel_yaw = cm.ang_vel_yaw.clone().mask_where(mask.clone(), wz);
        }
        let m2 = |w: usize| mask.clone().reshape([n, 1]).expand([n, w]);
        let nj = self.num_actions;
        let feet = self.feet_air_time.dims()[1];
        self.actions = self.actions.clone().mask_fill(m2(nj), 0.0);
        self.prev_actions = self.prev_actions.clone().mask_fill(m2(nj), 0.0);
        if let (Some(g), Some(c)) = (&mut self.gait, &self.gait_curriculum) {
            match self.held_gait {
                Some(slot) => g.hold(slot),
                None => g.resample(mask.clone(), c.available().len(), &self.cfg.gait),
            }
        }
        self.scale_gait_commands(mask.clone());
        // Calibration offsets are redrawn per episode only when they vary
        // (a fixed offset was set at start-up).
        let [lo, hi] = self.cfg.randomization.joint_offset;
        if lo < hi {
            let offsets = self
                .cfg
                .randomization
                .sample_joint_offsets(n, nj, &self.device);
            self.joint_offset = self.joint_offset.clone().mask_where(m2(nj), offsets);
        }
        for a in &mut self.delayed {
            *a = a.clone().mask_fill(m2(nj), 0.0);
        }
        self.last_joint_vel = self.last_joint_vel.clone().mask_fill(m2(nj), 0.0);
        self.feet_air_time = self.feet_air_time.clone().mask_fill(m2(feet), 0.0);
        self.stride_time = self.stride_time.clone().mask_fill(m2(feet), 0.0);
        self.last_contacts = self.last_contacts.clone().mask_fill(m2(feet), 0.0);
        self.episode_steps = self.episode_steps.clone().mask_fill(mask.clone(), 0);
        let t = self.episode_time();
        if let Some(g) = &mut self.reference_gait {
            g.reset(mask.clone(), t);
        }
        self.episode_return = self.episode_return.clone().mask_fill(mask.clone(), 0.0);
        for t in &mut self.episode_terms {
            *t = t.clone().mask_fill(mask.clone(), 0.0);
        }
    }
}
