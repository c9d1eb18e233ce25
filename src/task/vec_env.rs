//! The locomotion task as a batched, `VecEnv`-style environment over Burn
//! tensors on the simulation's device (legged_gym's `LeggedRobot`).
//!
//! One [`VecEnv::step`] is the pipeline: actions → joint targets → physics
//! (one dispatch on wgpu) → state view → commands → pushes → episode ends →
//! rewards → reset of the finished envs → observations. Nothing in it reads
//! device data back to the host; [`VecEnv::take_episode_log`] does, once per
//! call (e.g. once per learner iteration).

use burn::tensor::{Bool, Device, Int, Tensor, TensorData};

use super::command_curriculum::CommandCurriculum;
use super::gait_curriculum::GaitCurriculum;
use super::gait_schedule::desired_contact;
use super::masq_observations::{masq_agent_obs, masq_global_obs, MasqInputs, GLOBAL_OBS};
use super::rewards::GaitInputs;
use super::simulator::Simulator;
use super::terrain_levels::TerrainLevels;
use super::{
    episode_ends,
    observations::{
        bellegarda_obs, feet_in_base_frame, obs_width, preset_noise, preset_obs, scaled_command,
        wang_obs,
    },
    Commands, GaitState, HeightScan, RewardInputs, RewardSet, RewardTerm, StateView,
};
use crate::cli::device::Selected;
use crate::config::Config;
use crate::config::ObsPreset;
use crate::model::{ContactKind, Robot};
use crate::terrain::TerrainCurriculum;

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
    /// Fraction of the command curriculum's domain open, with
    /// `[command_curriculum]`.
    pub command_area: Option<f32>,
}

/// Device-side running sums behind [`EpisodeLog`].
struct LogSums {
    episodes: Tensor<1>,
    terminated: Tensor<1>,
    faulted: Tensor<1>,
    returns: Tensor<1>,
    lengths: Tensor<1>,
    terms: Vec<Tensor<1>>,
    /// Per curriculum gait: summed tracking scores and episode counts.
    gait_scores: Tensor<1>,
    gait_counts: Tensor<1>,
    /// Per command-curriculum bin: successful episodes.
    bin_successes: Tensor<1>,
}

impl LogSums {
    fn zeros(k: usize, gaits: usize, bins: usize, d: &Device) -> Self {
        let z = || Tensor::<1>::zeros([1], d);
        Self {
            episodes: z(),
            terminated: z(),
            faulted: z(),
            returns: z(),
            lengths: z(),
            terms: (0..k).map(|_| z()).collect(),
            gait_scores: Tensor::zeros([gaits], d),
            gait_counts: Tensor::zeros([gaits], d),
            bin_successes: Tensor::zeros([bins], d),
        }
    }
}

/// The batched locomotion environment.
pub struct VecEnv {
    /// The resolved configuration.
    pub cfg: Config,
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
    rewards: RewardSet,
    scan: Option<HeightScan>,
    levels: Option<TerrainLevels>,
    dt: f32,
    base_height: f32,
    origins: Tensor<2>,
    stand: Tensor<2>,
    soft_limits: [Tensor<2>; 2],
    noise: Tensor<2>,
    /// The last `history_length` policy frames, `[N, h · frame]` (with a
    /// history of 2 or more).
    history: Option<Tensor<2>>,
    actions: Tensor<2>,
    /// The actions before `actions`, `[N, nj]`.
    prev_actions: Tensor<2>,
    /// Each env's gait, with `[gait]` enabled.
    gait: Option<GaitState>,
    gait_curriculum: Option<GaitCurriculum>,
    /// A curriculum slot every env keeps (`play --gait`).
    held_gait: Option<usize>,
    /// Joint targets the actions are residuals on (Wang's reference
    /// trajectory, set each step by the component that generates it),
    /// `[N, nj]`; the standing pose without one.
    reference: Option<Tensor<2>>,
    /// Margolis' command curriculum and its weights' device copy.
    command_curriculum: Option<(CommandCurriculum, Tensor<1>)>,
    /// Joint calibration offsets `δ`, `[N, nj]`.
    joint_offset: Tensor<2>,
    delayed: std::collections::VecDeque<Tensor<2>>,
    last_joint_vel: Tensor<2>,
    feet_air_time: Tensor<2>,
    /// Seconds since each foot's previous touch-down, `[N, feet]`.
    stride_time: Tensor<2>,
    last_contacts: Tensor<2>,
    episode_return: Tensor<1>,
    episode_terms: Vec<Tensor<1>>,
    log: LogSums,
    step_count: u64,
    push_every: u64,
    foot_z_cols: Tensor<1, Int>,
    foot_cols: Tensor<1, Int>,
    base_cols: Tensor<1, Int>,
    knee_cols: Tensor<1, Int>,
}

fn cols(idx: &[usize], d: &Device) -> Tensor<1, Int> {
    let v: Vec<i64> = idx.iter().map(|i| *i as i64).collect();
    Tensor::<1, Int>::from_data(TensorData::new(v, [idx.len()]), d)
}

fn row(v: Vec<f32>, d: &Device) -> Tensor<2> {
    let n = v.len();
    Tensor::<2>::from_data(TensorData::new(v, [1, n]), d)
}

fn sum1(t: Tensor<1>) -> Tensor<1> {
    t.sum().reshape([1])
}

/// Entry `[0, 0]` of a snapshot tensor, on the host.
fn first_value(t: Tensor<2>) -> Result<f32, String> {
    let v = t
        .narrow(0, 0, 1)
        .narrow(1, 0, 1)
        .into_data()
        .convert::<f32>()
        .try_to_vec::<f32>();
    Ok(v.map_err(|e| format!("{e:?}"))?[0])
}

/// Soft joint limits `[lower, upper]`, each `[1, nj]`: the URDF range
/// shrunk to `soft` of its width about its middle (unlimited joints: ±∞).
fn soft_limits(m: &crate::model::RobotModel, soft: f32, d: &Device) -> [Tensor<2>; 2] {
    let side = |sign: f32| {
        let v = m
            .joints
            .iter()
            .map(|j| {
                if j.lower < j.upper {
                    0.5 * (j.lower + j.upper) + sign * 0.5 * soft * (j.upper - j.lower)
                } else {
                    sign * f32::MAX
                }
            })
            .collect();
        row(v, d)
    };
    [side(-1.0), side(1.0)]
}

/// Half-width of the uniform noise on each policy-observation slot.
fn noise_scales(k: &crate::config::ObsConfig, nj: usize) -> Vec<f32> {
    let mut v = preset_noise(k.preset, nj, &k.noise, &k.scales);
    let hs = &k.height_scan;
    let level = if k.noise.enabled { k.noise.level } else { 0.0 };
    v.extend(std::iter::repeat_n(
        hs.noise * hs.scale * level,
        hs.num_points(),
    ));
    v
}

impl VecEnv {
    /// Build the terrain, robot and physics of `cfg` on `device` and reset
    /// every env.
    pub fn new(cfg: &Config, device: &Selected) -> Result<Self, String> {
        cfg.validate()?;
        let robot = Robot::load(&cfg.robot).map_err(|e| e.to_string())?;
        let n = cfg.num_envs;
        let (terrain, spawn) = cfg.terrain.build(cfg.seed);
        let sim = Simulator::new(&robot, &terrain, &cfg.sim, n, device)?;
        let d = sim.device.clone();
        d.seed(cfg.seed);
        let m = &robot.model;
        let nj = m.num_joints();
        if cfg.gait.enabled && (nj != 12 || m.feet().count() != 4) {
            return Err(format!(
                "key `gait.enabled` (and the MASQ observations) need a quadruped with 12 joints \
                 and 4 feet; robot `{}` has {nj} joints and {} feet",
                cfg.robot,
                m.feet().count()
            ));
        }
        let foot_obs = matches!(
            cfg.observations.preset,
            ObsPreset::Bellegarda | ObsPreset::Wang | ObsPreset::WangPartial
        );
        if foot_obs && 3 * m.feet().count() != nj {
            return Err(format!(
                "key `observations.preset = {:?}` needs three joints per foot; robot `{}` has {nj} joints and {} feet",
                cfg.observations.preset,
                cfg.robot,
                m.feet().count()
            ));
        }
        let origins: Vec<f32> = (0..n)
            .flat_map(|e| {
                let [x, y] = spawn[e % spawn.len()];
                [x, y, terrain.height_and_normal(x, y).0]
            })
            .collect();
        let sphere_cols = |kind: ContactKind, axes: &[usize]| {
            let idx: Vec<usize> = m
                .contacts
                .iter()
                .enumerate()
                .filter(|(_, c)| c.kind == kind)
                .flat_map(|(i, _)| axes.iter().map(move |a| 3 * i + a))
                .collect();
            cols(&idx, &d)
        };
        let levels = match cfg.terrain.grid_shape() {
            Some((rows, cols, tile)) if cfg.terrain_curriculum.enabled => {
                let rule = TerrainCurriculum {
                    num_levels: rows as i64,
                    tile_size: tile,
                    episode_seconds: cfg.terminations.max_episode_steps as f32 * cfg.policy_dt(),
                };
                let centres = spawn
                    .iter()
                    .flat_map(|[x, y]| [*x, *y, terrain.height_and_normal(*x, *y).0])
                    .collect();
                Some(TerrainLevels::new(
                    &cfg.terrain_curriculum,
                    rule,
                    cols,
                    centres,
                    n,
                    &d,
                ))
            }
            _ => None,
        };
        let limits = soft_limits(m, cfg.rewards.soft_dof_pos_limit, &d);
        let scales: Vec<(RewardTerm, f32)> =
            cfg.rewards.scales.iter().map(|(t, s)| (*t, *s)).collect();
        let mut rewards =
            RewardSet::new(&scales, cfg.policy_dt(), cfg.rewards.only_positive_rewards);
        if cfg.rewards.exp_negative_sigma > 0.0 {
            rewards = rewards.with_exp_negative(cfg.rewards.exp_negative_sigma);
        }
        let k = rewards.terms.len();
        let obs_k = &cfg.observations;
        let scan = obs_k
            .height_scan
            .enabled
            .then(|| HeightScan::new(&terrain, &obs_k.height_scan, &d));
        let points = obs_k.height_scan.num_points();
        let frame = obs_width(obs_k.preset, nj) + points;
        let num_obs = frame * obs_k.history_length.max(1);
        let critic_frame = if obs_k.preset.is_masq() {
            GLOBAL_OBS
        } else {
            frame
        };
        let gaits = cfg.gait.curriculum.len();
        let command_curriculum = if cfg.command_curriculum.enabled {
            let c = cfg.command_curriculum.build()?;
            let w = c.weights_tensor(&d);
            Some((c, w))
        } else {
            None
        };
        let bins = command_curriculum
            .as_ref()
            .map_or(1, |(c, _)| c.bins[0] * c.bins[1]);
        let gait_curriculum = cfg
            .gait
            .enabled
            .then(|| {
                GaitCurriculum::new(cfg.gait.curriculum.clone(), cfg.gait.curriculum_threshold)
            })
            .transpose()?;
        let num_feet = m.feet().count();
        let zeros2 = |w: usize| Tensor::<2>::zeros([n, w], &d);
        let mut env = Self {
            num_envs: n,
            num_obs,
            num_critic_obs: critic_frame
                + if obs_k.privileged {
                    crate::gpu::layout::env_param::COUNT as usize
                } else {
                    0
                },
            num_actions: nj,
            commands: Commands::sample(&cfg.commands, n, &d),
            episode_steps: Tensor::<1, Int>::zeros([n], &d),
            rewards,
            dt: cfg.policy_dt(),
            base_height: robot.defaults.stand.base_height,
            origins: match &levels {
                Some(l) => l.origins(),
                None => Tensor::<2>::from_data(TensorData::new(origins, [n, 3]), &d),
            },
            levels,
            stand: row(robot.standing_joint_angles(), &d),
            soft_limits: limits,
            noise: row(noise_scales(&cfg.observations, nj), &d),
            scan,
            history: None,
            actions: zeros2(nj),
            prev_actions: zeros2(nj),
            gait: cfg.gait.enabled.then(|| GaitState::new(&cfg.gait, n, &d)),
            gait_curriculum,
            held_gait: None,
            reference: None,
            command_curriculum,
            joint_offset: cfg.randomization.sample_joint_offsets(n, nj, &d),
            delayed: (0..cfg.control.action_delay_steps)
                .map(|_| zeros2(nj))
                .collect(),
            last_joint_vel: zeros2(nj),
            feet_air_time: zeros2(num_feet),
            stride_time: zeros2(num_feet),
            last_contacts: zeros2(num_feet),
            episode_return: Tensor::zeros([n], &d),
            episode_terms: (0..k).map(|_| Tensor::zeros([n], &d)).collect(),
            log: LogSums::zeros(k, gaits, bins, &d),
            step_count: 0,
            push_every: cfg.randomization.push_every(cfg.policy_dt()),
            foot_z_cols: sphere_cols(ContactKind::Foot, &[2]),
            foot_cols: sphere_cols(ContactKind::Foot, &[0, 1, 2]),
            base_cols: sphere_cols(ContactKind::Base, &[0, 1, 2]),
            knee_cols: sphere_cols(ContactKind::Knee, &[0, 1, 2]),
            cfg: cfg.clone(),
            sim,
            device: d,
        };
        let all = Tensor::<1, Bool>::full([n], true, &env.device);
        env.reset_envs(all.clone());
        if cfg.observations.history_length > 1 {
            let (frame, _) = env.frame_observations();
            env.record(frame, all);
        }
        Ok(env)
    }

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

    /// Joint targets `[N, nj]` for actions `[N, nj]`: the reference (the
    /// standing pose without one) plus `action_scale · a`, in the encoders'
    /// frame, so the true target is off by the calibration offset.
    fn targets(&self, actions: Tensor<2>) -> Tensor<2> {
        let base = self.reference.clone().unwrap_or_else(|| self.stand.clone());
        actions.mul_scalar(self.cfg.control.action_scale) + base - self.joint_offset.clone()
    }

    /// Make the actions residuals on `reference` `[N, nj]` (joint targets,
    /// rad): from the next step on, the targets are `reference +
    /// action_scale · a` (Wang et al.'s residual action space over a
    /// reference trajectory that another component supplies each step).
    pub fn set_reference(&mut self, reference: Tensor<2>) -> Result<(), String> {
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
        self.sim.step(self.targets(applied));
        self.step_count += 1;
        self.episode_steps = self.episode_steps.clone().add_scalar(1);
        let rand = &self.cfg.randomization;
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
        self.commands = self
            .commands
            .clone()
            .tick(r, self.dt, &self.device)
            .apply_heading(r, view.yaw());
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
    fn gait_inputs(&self, view: &StateView) -> Option<GaitInputs> {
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
    fn episode_time(&self) -> Tensor<1> {
        self.episode_steps.clone().float().mul_scalar(self.dt)
    }

    /// legged_gym's foot bookkeeping: a foot is in contact with more than
    /// 1 N upwards, filtered with the previous step; returns the air time
    /// before this step, the touch-down mask and the time since each foot's
    /// previous touch-down, all `[N, feet]`, and advances both clocks.
    fn update_feet(&mut self, forces: &Tensor<2>) -> (Tensor<2>, Tensor<2>, Tensor<2>) {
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

    /// Add the envs ending now to the running episode sums.
    fn log_episodes(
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
            let n = self.num_envs;
            let slots = l.gait_counts.dims()[0];
            let ids = Tensor::<1, Int>::arange(0..slots as i64, &self.device)
                .float()
                .reshape([1, slots]);
            let onehot = g.slot.clone().reshape([n, 1]).equal(ids).float() * d.reshape([n, 1]);
            let add = |t: Tensor<2>| t.sum_dim(0).reshape([slots]);
            l.gait_scores = l.gait_scores.clone() + add(onehot.clone() * score.reshape([n, 1]));
            l.gait_counts = l.gait_counts.clone() + add(onehot);
        }
    }

    /// Per joint-grid bin of the command curriculum, the episodes ending
    /// now (`done` `[N]`, lengths `secs`) whose two tracking scores reached
    /// γ, `[bins]`.
    fn command_successes(&self, done: &Tensor<1>, secs: &Tensor<1>) -> Option<Tensor<1>> {
        let (c, _) = self.command_curriculum.as_ref()?;
        let lin = self.term_score(RewardTerm::TrackingLinVel, secs)?;
        let ang = self.term_score(RewardTerm::TrackingAngVel, secs)?;
        let ok = lin.greater_equal_elem(c.threshold).float()
            * ang.greater_equal_elem(c.threshold).float()
            * done.clone();
        let n = self.num_envs;
        let bins = c.bins[0] * c.bins[1];
        let k = c.joint_bin(
            self.commands.lin_vel_x.clone(),
            self.commands.ang_vel_yaw.clone(),
        );
        let ids = Tensor::<1, Int>::arange(0..bins as i64, &self.device)
            .float()
            .reshape([1, bins]);
        let onehot = k.reshape([n, 1]).equal(ids).float() * ok.reshape([n, 1]);
        Some(onehot.sum_dim(0).reshape([bins]))
    }

    /// Each episode's mean `term` as a fraction of its maximum, `[N]` (the
    /// curricula's scores), from the episodes' lengths `secs` `[N]`; `None`
    /// without that term.
    fn term_score(&self, term: RewardTerm, secs: &Tensor<1>) -> Option<Tensor<1>> {
        let i = self.rewards.terms.iter().position(|(t, _)| *t == term)?;
        let scale = self.rewards.terms[i].1 / self.dt;
        Some(self.episode_terms[i].clone() / secs.clone().mul_scalar(scale))
    }

    /// Keep every env on gait `gait` from the next reset on (`play
    /// --gait`); an error when the config's curriculum does not have it.
    pub fn hold_gait(&mut self, gait: super::Gait) -> Result<(), String> {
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
    fn reset_envs(&mut self, mask: Tensor<1, Bool>) {
        let n = self.num_envs;
        let state = self.cfg.init.sample(
            &self.sim.layout,
            self.origins.clone(),
            self.base_height,
            self.stand.clone(),
        );
        let params = self.cfg.randomization.sample_env_params(n, &self.device);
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
        self.episode_return = self.episode_return.clone().mask_fill(mask.clone(), 0.0);
        for t in &mut self.episode_terms {
            *t = t.clone().mask_fill(mask.clone(), 0.0);
        }
    }

    /// `(obs, critic_obs)` of the current state: with a history, the
    /// recorded frames (the newest is this state's) and the critic's
    /// observation of this state.
    pub fn observations(&self) -> (Tensor<2>, Tensor<2>) {
        let (frame, critic) = self.frame_observations();
        match &self.history {
            Some(h) => (h.clone(), critic),
            None => (frame, critic),
        }
    }

    /// Append the policy `frame` `[N, k]` to the history and return the
    /// policy observation; envs in `fresh` (`[N]`) start theirs over, every
    /// slot holding the frame. Without a history, the frame itself.
    fn record(&mut self, frame: Tensor<2>, fresh: Tensor<1, Bool>) -> Tensor<2> {
        let h = self.cfg.observations.history_length;
        if h <= 1 {
            return frame;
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
        next
    }

    /// This state's policy frame (noisy) and critic observation.
    fn frame_observations(&self) -> (Tensor<2>, Tensor<2>) {
        let mut view = StateView::new(&self.sim.tensors.state, &self.sim.layout);
        if self.cfg.randomization.joint_offset != [0.0, 0.0] {
            view.joint_pos = view.joint_pos + self.joint_offset.clone();
        }
        let k = &self.cfg.observations;
        let (mut clean, global) = match (k.preset, self.masq_inputs(&view)) {
            (ObsPreset::Masq, Some(i)) => (masq_agent_obs(&i), Some(masq_global_obs(&i))),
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
            clean.clone() + u * self.noise.clone()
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

    /// Every tensor of the env's evolving state (physics, commands, delayed
    /// actions, observation history, episode buffers) as `[N, k]` tensors, for checkpoints; [`Self::restore`]
    /// puts them back. The episode log is not included: take it first.
    pub fn snapshot(&self) -> Vec<Tensor<2>> {
        let n = self.num_envs;
        let col = |t: &Tensor<1>| t.clone().reshape([n, 1]);
        let c = &self.commands;
        let t = &self.sim.tensors;
        let mut v = vec![
            t.state.clone().transpose(),
            t.env_params.clone().transpose(),
            t.out.clone().transpose(),
            col(&c.lin_vel_x),
            col(&c.lin_vel_y),
            col(&c.ang_vel_yaw),
            col(&c.heading),
            col(&c.time_left),
            col(&self.episode_steps.clone().float()),
            self.actions.clone(),
            self.last_joint_vel.clone(),
            self.feet_air_time.clone(),
            self.last_contacts.clone(),
            col(&self.episode_return),
            Tensor::<2>::full([n, 1], self.step_count as f32, &self.device),
            self.joint_offset.clone(),
            self.stride_time.clone(),
            self.prev_actions.clone(),
        ];
        v.extend(self.delayed.iter().cloned());
        v.extend(self.history.iter().cloned());
        if let Some(l) = &self.levels {
            v.push(col(&l.levels.clone().float()));
            v.push(self.origins.clone());
        }
        if let (Some(g), Some(c)) = (&self.gait, &self.gait_curriculum) {
            v.push(col(&g.slot));
            v.push(col(&g.frequency));
            v.push(Tensor::<2>::full(
                [n, 1],
                c.available().len() as f32,
                &self.device,
            ));
        }
        if let Some((_, w)) = &self.command_curriculum {
            v.push(w.clone().unsqueeze());
        }
        v.extend(self.episode_terms.iter().map(col));
        v
    }

    /// Restore a [`Self::snapshot`] of an env with the same config.
    pub fn restore(&mut self, mut v: Vec<Tensor<2>>) -> Result<(), String> {
        let want: Vec<[usize; 2]> = self.snapshot().iter().map(|t| t.dims()).collect();
        let got: Vec<[usize; 2]> = v.iter().map(|t| t.dims()).collect();
        if want != got {
            return Err(format!(
                "env snapshot has shapes {got:?}, this env needs {want:?}"
            ));
        }
        let col = |t: Tensor<2>| t.reshape([self.num_envs]);
        let mut rest = v.split_off(18);
        let mut terms = rest.split_off(self.delayed.len());
        self.delayed = rest.into();
        if self.history.is_some() {
            let tail = terms.split_off(1);
            self.history = terms.pop();
            terms = tail;
        }
        if let Some(l) = &mut self.levels {
            let tail = terms.split_off(2);
            let [levels, origins]: [Tensor<2>; 2] = terms.try_into().expect("length checked");
            l.levels = levels.reshape([self.num_envs]).int();
            self.origins = origins;
            terms = tail;
        }
        if let (Some(g), Some(c)) = (&mut self.gait, &mut self.gait_curriculum) {
            let tail = terms.split_off(3);
            let [slot, freq, unlocked]: [Tensor<2>; 3] = terms.try_into().expect("length checked");
            g.restore(col(slot), col(freq));
            c.set_unlocked(first_value(unlocked)? as usize)?;
            terms = tail;
        }
        if let Some((c, w)) = &mut self.command_curriculum {
            let tail = terms.split_off(1);
            let weights = terms.pop().expect("length checked");
            c.weights = weights
                .clone()
                .into_data()
                .convert::<f32>()
                .try_to_vec::<f32>()
                .map_err(|e| format!("{e:?}"))?;
            *w = weights.reshape([c.weights.len()]);
            terms = tail;
        }
        let mut it = v.into_iter();
        let mut next = || it.next().expect("length checked");
        self.sim.tensors.state = next().transpose();
        self.sim.tensors.env_params = next().transpose();
        self.sim.tensors.out = next().transpose();
        self.commands.lin_vel_x = col(next());
        self.commands.lin_vel_y = col(next());
        self.commands.ang_vel_yaw = col(next());
        self.commands.heading = col(next());
        self.commands.time_left = col(next());
        self.episode_steps = col(next()).int();
        self.actions = next();
        self.last_joint_vel = next();
        self.feet_air_time = next();
        self.last_contacts = next();
        self.episode_return = col(next());
        self.step_count = first_value(next())? as u64;
        self.joint_offset = next();
        self.stride_time = next();
        self.prev_actions = next();
        self.episode_terms = terms.into_iter().map(col).collect();
        Ok(())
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
            command_area: None,
        };
        let (sums, rest) = v[6 + k..].split_at(slots);
        let (counts, successes) = rest.split_at(slots);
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
            log.gait_scores = order
                .iter()
                .zip(means)
                .map(|(g, m)| (format!("{g:?}").to_lowercase(), m))
                .collect();
        }
        log
    }
}
