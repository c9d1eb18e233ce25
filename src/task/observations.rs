//! Observation presets over the [`StateView`]: legged_gym's 48-dim
//! proprioception (base linear velocity × 2, angular velocity × 0.25,
//! projected gravity, commands (vx, vy × 2, ωz × 0.25), joint angles minus
//! the standing pose, joint rates × 0.05, last actions; clipped to ±100)
//! and Margolis et al.'s 42 dims (no base velocities: joint angles, joint
//! rates, projected gravity, last actions, commands; the paper gives no
//! scales, so legged_gym's are used).

use burn::tensor::Tensor;

use super::masq_observations::{agent_obs_width, masq_noise, GLOBAL_OBS};
use super::state_view::{cross, quat_rotate_inverse};
use super::{Commands, StateView};
use super::{ObsNoise, ObsPreset};

/// legged_gym's observation scales.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ObsScales {
    /// Base linear velocity.
    pub lin_vel: f32,
    /// Base angular velocity.
    pub ang_vel: f32,
    /// Joint angles (after subtracting the standing pose).
    pub dof_pos: f32,
    /// Joint rates.
    pub dof_vel: f32,
    /// Foot contact forces (N), in Wang's observation.
    pub contact_force: f32,
    /// Clip of every entry.
    pub clip: f32,
}

impl Default for ObsScales {
    fn default() -> Self {
        Self {
            lin_vel: 2.0,
            ang_vel: 0.25,
            dof_pos: 1.0,
            dof_vel: 0.05,
            contact_force: 0.01,
            clip: 100.0,
        }
    }
}

/// The scaled command `[vx, vy, ωz]`, `[N, 3]`.
pub fn scaled_command(c: &Commands, k: &ObsScales) -> Tensor<2> {
    Tensor::stack::<2>(
        vec![
            c.lin_vel_x.clone().mul_scalar(k.lin_vel),
            c.lin_vel_y.clone().mul_scalar(k.lin_vel),
            c.ang_vel_yaw.clone().mul_scalar(k.ang_vel),
        ],
        1,
    )
}

/// Width of a preset's observation for `nj` joints.
pub fn obs_width(preset: ObsPreset, nj: usize) -> usize {
    match preset {
        ObsPreset::LeggedGym => 12 + 3 * nj,
        ObsPreset::Margolis => 6 + 3 * nj,
        ObsPreset::Masq | ObsPreset::MasqOneHot => {
            4 * agent_obs_width(preset.agent_id().expect("a per-agent preset"))
        }
        ObsPreset::MasqGlobal => GLOBAL_OBS,
        ObsPreset::Bellegarda => 12 + 2 * nj + 6 * (nj / 3),
        ObsPreset::Wang => 9 + nj + 7 * (nj / 3),
        ObsPreset::WangPartial => 9 + nj + 4 * (nj / 3),
    }
}

/// A preset's slots in order, `(name, width)`, for `nj` joints (three per
/// foot); their widths sum to [`obs_width`]. Velocities and joint terms are
/// scaled by `observations.scales` as the builders below do.
pub fn obs_slots(preset: ObsPreset, nj: usize) -> Vec<(String, usize)> {
    let feet = nj / 3;
    let named = |v: &[(&str, usize)]| v.iter().map(|(n, w)| (n.to_string(), *w)).collect();
    match preset {
        ObsPreset::LeggedGym => named(&[
            ("base_lin_vel", 3),
            ("base_ang_vel", 3),
            ("projected_gravity", 3),
            ("command_vx_vy_wz", 3),
            ("joint_pos_minus_default", nj),
            ("joint_vel", nj),
            ("last_actions", nj),
        ]),
        ObsPreset::Margolis => named(&[
            ("joint_pos_minus_default", nj),
            ("joint_vel", nj),
            ("projected_gravity", 3),
            ("last_actions", nj),
            ("command_vx_vy_wz", 3),
        ]),
        ObsPreset::Bellegarda => named(&[
            ("command_vx", 1),
            ("base_height", 1),
            ("base_quat_xyzw", 4),
            ("base_lin_vel", 3),
            ("base_ang_vel", 3),
            ("joint_pos_minus_default", nj),
            ("joint_vel", nj),
            ("feet_pos_base_frame", 3 * feet),
            ("feet_vel_base_frame", 3 * feet),
        ]),
        ObsPreset::Wang | ObsPreset::WangPartial => {
            let mut v = named(&[
                ("base_lin_vel", 3),
                ("joint_vel", nj),
                ("euler_rpy", 3),
                ("euler_rates", 3),
                ("foot_contacts", feet),
                ("foot_forces", 3 * feet),
            ]);
            if preset == ObsPreset::Wang {
                v.push(("feet_pos_base_frame".into(), 3 * feet));
            }
            v
        }
        ObsPreset::MasqGlobal => named(&[
            ("joint_pos", 12),
            ("joint_vel", 12),
            ("prev_actions", 12),
            ("actions", 12),
            ("gait_directors", 4),
            ("projected_gravity", 3),
            ("command", 15),
            ("base_lin_vel", 3),
        ]),
        ObsPreset::Masq | ObsPreset::MasqOneHot => {
            let id = agent_obs_width(preset.agent_id().expect("a per-agent preset")) - 34;
            (0..4)
                .flat_map(|l| {
                    [
                        ("joint_pos", 3),
                        ("joint_vel", 3),
                        ("prev_actions", 3),
                        ("actions", 3),
                        ("gait_director", 1),
                        ("projected_gravity", 3),
                        ("command", 15),
                        ("base_lin_vel", 3),
                        ("agent_id", id),
                    ]
                    .map(|(n, w)| (format!("agent{l}_{n}"), w))
                })
                .collect()
        }
    }
}

/// A preset's observation (see [`legged_gym_obs`], [`margolis_obs`]); the
/// MASQ presets need more inputs and are built from
/// [`super::masq_observations::MasqInputs`] instead.
pub fn preset_obs(
    preset: ObsPreset,
    s: &StateView,
    c: &Commands,
    default_pos: Tensor<2>,
    last_actions: Tensor<2>,
    k: &ObsScales,
) -> Tensor<2> {
    match preset {
        ObsPreset::LeggedGym => legged_gym_obs(s, c, default_pos, last_actions, k),
        ObsPreset::Margolis => margolis_obs(s, c, default_pos, last_actions, k),
        ObsPreset::Masq
        | ObsPreset::MasqOneHot
        | ObsPreset::MasqGlobal
        | ObsPreset::Bellegarda
        | ObsPreset::Wang
        | ObsPreset::WangPartial => {
            unreachable!("VecEnv builds the MASQ and Bellegarda observations from more inputs")
        }
    }
}

/// A preset's noise half-widths (see [`legged_gym_noise`], [`margolis_noise`]).
pub fn preset_noise(preset: ObsPreset, nj: usize, noise: &ObsNoise, k: &ObsScales) -> Vec<f32> {
    match preset {
        ObsPreset::LeggedGym => legged_gym_noise(nj, noise, k),
        ObsPreset::Margolis => margolis_noise(nj, noise, k),
        ObsPreset::Masq | ObsPreset::MasqOneHot => masq_noise(preset.agent_id(), noise, k),
        ObsPreset::MasqGlobal => masq_noise(None, noise, k),
        ObsPreset::Bellegarda => bellegarda_noise(nj, noise, k),
        ObsPreset::Wang => wang_noise(nj, true, noise, k),
        ObsPreset::WangPartial => wang_noise(nj, false, noise, k),
    }
}

/// Margolis et al.'s `x_t = [q − q₀, q̇, g, a_{t−1}, v_cmd]`, `[N, 6 + 3 nj]`
/// (42 for 12 joints), scaled and clipped as [`legged_gym_obs`].
pub fn margolis_obs(
    s: &StateView,
    c: &Commands,
    default_pos: Tensor<2>,
    last_actions: Tensor<2>,
    k: &ObsScales,
) -> Tensor<2> {
    Tensor::cat(
        vec![
            (s.joint_pos.clone() - default_pos).mul_scalar(k.dof_pos),
            s.joint_vel.clone().mul_scalar(k.dof_vel),
            s.projected_gravity(),
            last_actions,
            scaled_command(c, k),
        ],
        1,
    )
    .clamp(-k.clip, k.clip)
}

/// Half-width of the uniform noise on each slot of [`margolis_obs`]; zero
/// on the last actions and the commands.
pub fn margolis_noise(nj: usize, noise: &ObsNoise, k: &ObsScales) -> Vec<f32> {
    let l = if noise.enabled { noise.level } else { 0.0 };
    let mut v = Vec::with_capacity(6 + 3 * nj);
    v.extend(std::iter::repeat_n(noise.dof_pos * l * k.dof_pos, nj));
    v.extend(std::iter::repeat_n(noise.dof_vel * l * k.dof_vel, nj));
    v.extend([noise.gravity * l; 3]);
    v.extend(std::iter::repeat_n(0.0, nj + 3));
    v
}

/// legged_gym's proprioceptive observation, `[N, 12 + 3 nj]` (48 for 12
/// joints): `default_pos` is the standing pose `[N, nj]` (or `[1, nj]`,
/// broadcast), `last_actions` `[N, nj]`.
pub fn legged_gym_obs(
    s: &StateView,
    c: &Commands,
    default_pos: Tensor<2>,
    last_actions: Tensor<2>,
    k: &ObsScales,
) -> Tensor<2> {
    let cmd = scaled_command(c, k);
    Tensor::cat(
        vec![
            s.base_lin_vel.clone().mul_scalar(k.lin_vel),
            s.base_ang_vel.clone().mul_scalar(k.ang_vel),
            s.projected_gravity(),
            cmd,
            (s.joint_pos.clone() - default_pos).mul_scalar(k.dof_pos),
            s.joint_vel.clone().mul_scalar(k.dof_vel),
            last_actions,
        ],
        1,
    )
    .clamp(-k.clip, k.clip)
}

/// Half-width of the uniform noise on each slot of [`legged_gym_obs`],
/// `[12 + 3 nj]`: the noise scales times the observation scales; zero on
/// the commands and the last actions (legged_gym's `noise_scale_vec`).
pub fn legged_gym_noise(nj: usize, noise: &ObsNoise, k: &ObsScales) -> Vec<f32> {
    let l = if noise.enabled { noise.level } else { 0.0 };
    let mut v = Vec::with_capacity(12 + 3 * nj);
    v.extend([noise.lin_vel * l * k.lin_vel; 3]);
    v.extend([noise.ang_vel * l * k.ang_vel; 3]);
    v.extend([noise.gravity * l; 3]);
    v.extend([0.0; 3]);
    v.extend(std::iter::repeat_n(noise.dof_pos * l * k.dof_pos, nj));
    v.extend(std::iter::repeat_n(noise.dof_vel * l * k.dof_vel, nj));
    v.extend(std::iter::repeat_n(0.0, nj));
    v
}

/// The feet relative to the base, in the base frame: positions
/// `R^T (p_f − p_b)` and velocities `R^T v_f − v_b − ω × r`, each
/// `[N, 3 · feet]`, from the foot spheres' world positions and velocities
/// `[N, 3 · feet]`.
pub fn feet_in_base_frame(
    s: &StateView,
    feet_pos: Tensor<2>,
    feet_vel: Tensor<2>,
) -> (Tensor<2>, Tensor<2>) {
    let feet = feet_pos.dims()[1] / 3;
    let (mut pos, mut vel) = (Vec::new(), Vec::new());
    for f in 0..feet {
        let p = feet_pos.clone().narrow(1, 3 * f, 3) - s.base_pos.clone();
        let r = quat_rotate_inverse(s.base_quat.clone(), p);
        let v = quat_rotate_inverse(s.base_quat.clone(), feet_vel.clone().narrow(1, 3 * f, 3));
        vel.push(v - s.base_lin_vel.clone() - cross(s.base_ang_vel.clone(), r.clone()));
        pos.push(r);
    }
    (Tensor::cat(pos, 1), Tensor::cat(vel, 1))
}

/// Bellegarda et al.'s observation (Section III-B: the velocity command,
/// body state, joint state and foot state), `[N, 12 + 2 nj + 6 feet]`: the
/// commanded `v_x` (× lin_vel scale), base height, base quaternion
/// `(x, y, z, w)`, base linear and angular velocity (base frame, scaled),
/// joint angles minus the pose and joint rates (scaled), and each foot's
/// position and velocity relative to the base in its frame (unscaled).
/// The paper does not say which position; pronk gives the height, the
/// one that does not grow without bound.
pub fn bellegarda_obs(
    s: &StateView,
    c: &Commands,
    default_pos: Tensor<2>,
    feet: (Tensor<2>, Tensor<2>),
    k: &ObsScales,
) -> Tensor<2> {
    let n = s.base_pos.dims()[0];
    Tensor::cat(
        vec![
            c.lin_vel_x.clone().reshape([n, 1]).mul_scalar(k.lin_vel),
            s.base_pos.clone().narrow(1, 2, 1),
            s.base_quat.clone(),
            s.base_lin_vel.clone().mul_scalar(k.lin_vel),
            s.base_ang_vel.clone().mul_scalar(k.ang_vel),
            (s.joint_pos.clone() - default_pos).mul_scalar(k.dof_pos),
            s.joint_vel.clone().mul_scalar(k.dof_vel),
            feet.0,
            feet.1,
        ],
        1,
    )
    .clamp(-k.clip, k.clip)
}

/// Half-width of the uniform noise on each slot of [`bellegarda_obs`]:
/// legged_gym's on the base velocities and the joints, none on the
/// command, height, orientation and feet.
pub fn bellegarda_noise(nj: usize, noise: &ObsNoise, k: &ObsScales) -> Vec<f32> {
    let l = if noise.enabled { noise.level } else { 0.0 };
    let mut v = vec![0.0; 6];
    v.extend([noise.lin_vel * l * k.lin_vel; 3]);
    v.extend([noise.ang_vel * l * k.ang_vel; 3]);
    v.extend(std::iter::repeat_n(noise.dof_pos * l * k.dof_pos, nj));
    v.extend(std::iter::repeat_n(noise.dof_vel * l * k.dof_vel, nj));
    v.extend(std::iter::repeat_n(0.0, 6 * (nj / 3)));
    v
}

/// Wang et al.'s observation (Section 3, 49 or 37 dims): base velocity
/// (base frame, scaled), joint rates (scaled), roll-pitch-yaw and their
/// rates, each foot's contact state (0/1) and contact force (world frame,
/// × `contact_force`), and with `feet_pos` (`[N, 3 · feet]`, base frame)
/// the feet's positions relative to the body (the full observation).
pub fn wang_obs(
    s: &StateView,
    contacts: Tensor<2>,
    forces: Tensor<2>,
    feet_pos: Option<Tensor<2>>,
    k: &ObsScales,
) -> Tensor<2> {
    let mut parts = vec![
        s.base_lin_vel.clone().mul_scalar(k.lin_vel),
        s.joint_vel.clone().mul_scalar(k.dof_vel),
        s.euler(),
        s.euler_rates(),
        contacts,
        forces.mul_scalar(k.contact_force),
    ];
    parts.extend(feet_pos);
    Tensor::cat(parts, 1).clamp(-k.clip, k.clip)
}

/// Half-width of the uniform noise on each slot of [`wang_obs`]: legged_gym's
/// on the base velocity, joint rates (and the gravity level on the angles,
/// the angular one on their rates); none on contacts, forces and feet.
pub fn wang_noise(nj: usize, full: bool, noise: &ObsNoise, k: &ObsScales) -> Vec<f32> {
    let l = if noise.enabled { noise.level } else { 0.0 };
    let feet = nj / 3;
    let mut v = vec![noise.lin_vel * l * k.lin_vel; 3];
    v.extend(std::iter::repeat_n(noise.dof_vel * l * k.dof_vel, nj));
    v.extend([noise.gravity * l; 3]);
    v.extend([noise.ang_vel * l; 3]);
    v.extend(std::iter::repeat_n(0.0, feet * if full { 7 } else { 4 }));
    v
}
