//! Building a [`VecEnv`] from a run config: the simulator, the commands,
//! curricula and randomisation, and every per-env tensor the step
//! pipeline ([`super::pipeline`]) reads.

use burn::tensor::{Bool, Device, Int, Tensor, TensorData};

use super::log_sums::LogSums;
use super::pipeline::VecEnv;
use crate::gpu::{GpuLayout, Selected};
use crate::host_memory::{available_bytes, check_fits};
use crate::model::{ContactKind, Robot};
use crate::task::action_space::ActionSpace;
use crate::task::gait_curriculum::GaitCurriculum;
use crate::task::masq_observations::GLOBAL_OBS;
use crate::task::robot_overrides::{apply_control, apply_init};
use crate::task::simulator::Simulator;
use crate::task::terrain_levels::TerrainLevels;
use crate::task::EnvConfig;
use crate::task::ObsPreset;
use crate::task::ReferenceGait;
use crate::task::{
    observations::{obs_width, preset_noise},
    Commands, GaitState, HeightScan, PolicyLayout, RewardSet, RewardTerm,
};
use crate::terrain::TerrainCurriculum;

fn cols(idx: &[usize], d: &Device) -> Tensor<1, Int> {
    let v: Vec<i64> = idx.iter().map(|i| *i as i64).collect();
    Tensor::<1, Int>::from_data(TensorData::new(v, [idx.len()]), d)
}

fn row(v: Vec<f32>, d: &Device) -> Tensor<2> {
    let n = v.len();
    Tensor::<2>::from_data(TensorData::new(v, [1, n]), d)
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
fn noise_scales(k: &crate::task::ObsConfig, nj: usize) -> Vec<f32> {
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
    pub fn new(cfg: &EnvConfig, device: &Selected) -> Result<Self, String> {
        cfg.validate()?;
        let mut robot = Robot::load(&cfg.robot).map_err(|e| e.to_string())?;
        apply_init(&cfg.init, &mut robot)?;
        let n = cfg.num_envs;
        if matches!(device, Selected::Cpu) {
            let per_env = GpuLayout::new(&robot.model).cpu_bytes_per_env();
            check_fits("num_envs", n, per_env, available_bytes())?;
        }
        let (terrain, spawn) = cfg.terrain.build(cfg.seed);
        let mut acts = robot.actuators();
        apply_control(&cfg.control, &robot, &mut acts)?;
        let cartesian = cfg.control.action_space == ActionSpace::Cartesian;
        if cartesian {
            acts.cartesian = Some(cfg.control.cartesian.pd(&robot.model)?);
        }
        let sim = Simulator::new(&robot, acts, &terrain, &cfg.sim, n, device)?;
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
        let ground = scan
            .clone()
            .unwrap_or_else(|| HeightScan::new(&terrain, &obs_k.height_scan, &d));
        let points = obs_k.height_scan.num_points();
        let frame = obs_width(obs_k.preset, nj) + points;
        let privileged_policy = obs_k.privileged_policy.then(|| {
            let f = cfg.randomization.privileged_policy_fields();
            let idx: Vec<usize> = f.iter().map(|x| x.0).collect();
            let centre = row(f.iter().map(|x| x.1).collect(), &d);
            (
                cols(&idx, &d),
                centre,
                row(f.iter().map(|x| x.2).collect(), &d),
            )
        });
        let layout = PolicyLayout {
            history: frame * (obs_k.history_length.max(1) - 1),
            frame,
            privileged: privileged_policy.as_ref().map_or(0, |p| p.0.dims()[0]),
        };
        let num_obs = layout.width();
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
                let g = &cfg.gait;
                GaitCurriculum::new(
                    g.curriculum.clone(),
                    g.curriculum_mode,
                    g.curriculum_threshold,
                    g.curriculum_scales,
                    g.curriculum_step,
                )
            })
            .transpose()?;
        let num_feet = m.feet().count();
        let zeros2 = |w: usize| Tensor::<2>::zeros([n, w], &d);
        let mut env = Self {
            num_envs: n,
            num_obs,
            num_critic_obs: critic_frame
                + if obs_k.privileged {
                    sim.layout.env_param_rows() as usize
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
            ground,
            history: None,
            privileged_policy,
            layout,
            actions: zeros2(nj),
            prev_actions: zeros2(nj),
            gait: cfg.gait.enabled.then(|| GaitState::new(&cfg.gait, n, &d)),
            gait_curriculum,
            held_gait: None,
            reference: None,
            reference_gait: cfg
                .reference
                .enabled
                .then(|| {
                    ReferenceGait::new(&cfg.reference, m, &robot.standing_joint_angles(), n, &d)
                })
                .transpose()?,
            cartesian_map: cartesian
                .then(|| cfg.control.cartesian.action_map(m))
                .transpose()?
                .map(|(centre, half)| [row(centre, &d), row(half, &d)]),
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
}
