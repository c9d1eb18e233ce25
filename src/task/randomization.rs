//! Domain randomisation (legged_gym's `domain_rand`): per-env friction,
//! restitution, motor strength, link-mass scale and a base payload at a
//! random offset, drawn at every reset; joint calibration offsets (the
//! encoders read `q + δ`); periodic pushes that set each base's
//! horizontal world velocity to a random value; and gravity offsets (MASQ,
//! as walk-these-ways: per episode, or as impulses held for a while on a
//! period).

use burn::tensor::{Bool, Device, Distribution, Tensor};
use serde::{Deserialize, Serialize};

use super::state_view::{quat_rotate, quat_rotate_inverse};
use crate::gpu::layout::env_param;
use crate::gpu::GpuLayout;

/// Uniform ranges `[low, high]`; equal ends disable a term.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Randomization {
    /// Friction coefficient (legged_gym: 0.5–1.25).
    pub friction: [f32; 2],
    /// Restitution in `[0, 1]`.
    pub restitution: [f32; 2],
    /// Scale on the PD torque.
    pub motor_strength: [f32; 2],
    /// Scale on every link's mass and inertia, one draw per env (MASQ:
    /// ±20 %).
    pub mass_scale: [f32; 2],
    /// A further scale on each body's mass and inertia, one draw per env
    /// and body (Bellegarda: each body part individually by up to 20 %).
    pub link_mass_scale: [f32; 2],
    /// Payload on the base (kg).
    pub payload_mass: [f32; 2],
    /// Half-extents of the box, base frame, where the payload sits (m).
    pub payload_offset: [f32; 3],
    /// Chance that an env carries the payload at all (Bellegarda: 0.8);
    /// otherwise its payload mass is 0.
    pub payload_probability: f32,
    /// Half-extents of the box, base frame, where the base's own centre of
    /// mass is moved (m; Isaac Lab's `randomize_rigid_body_com`).
    pub com_offset: [f32; 3],
    /// Joint calibration offset `δ` per env and joint (rad, MASQ's "joint
    /// position calibration"): the policy observes `q + δ` and its targets
    /// are reached at `q* − δ`, as on a robot whose encoders are off by `δ`.
    pub joint_offset: [f32; 2],
    /// Seconds between pushes; 0 = no pushes.
    pub push_interval_s: f32,
    /// Largest horizontal speed a push sets (m/s).
    pub push_max_vel: f32,
    /// Offset added to each axis of the gravity vector (m/s², world).
    pub gravity_offset: [f32; 2],
    /// Seconds between gravity draws, for all envs at once (MASQ: 8 s);
    /// 0 = one draw per env at each reset, held for the episode.
    pub gravity_interval_s: f32,
    /// With an interval: seconds each draw lasts before gravity is nominal
    /// again (MASQ's "gravity impulse duration", 0.99 s).
    pub gravity_duration_s: f32,
    /// Seconds between redraws of every env's dynamics parameters
    /// (friction, restitution, motor strength, masses, payload, centre of
    /// mass; gravity keeps its own schedule) in mid-episode, for all envs
    /// at once (walk-these-ways' `rand_interval_s`, MASQ IV-D's "overall
    /// randomization every 4 s"); 0 = drawn at each reset only.
    pub redraw_interval_s: f32,
}

impl Default for Randomization {
    /// legged_gym's defaults: friction 0.5–1.25, pushes of up to 1 m/s
    /// every 15 s, nothing else randomised.
    fn default() -> Self {
        Self {
            friction: [0.5, 1.25],
            restitution: [0.0, 0.0],
            motor_strength: [1.0, 1.0],
            mass_scale: [1.0, 1.0],
            link_mass_scale: [1.0, 1.0],
            payload_mass: [0.0, 0.0],
            payload_offset: [0.0; 3],
            payload_probability: 1.0,
            com_offset: [0.0; 3],
            joint_offset: [0.0, 0.0],
            push_interval_s: 15.0,
            push_max_vel: 1.0,
            gravity_offset: [0.0, 0.0],
            gravity_interval_s: 0.0,
            gravity_duration_s: 0.0,
            redraw_interval_s: 0.0,
        }
    }
}

/// Uniform `[n]` samples in `[lo, hi]` (a constant where the ends meet).
pub fn uniform([lo, hi]: [f32; 2], n: usize, device: &Device) -> Tensor<1> {
    if lo == hi {
        return Tensor::<1>::zeros([n], device).add_scalar(lo);
    }
    Tensor::<1>::random([n], Distribution::Uniform(lo as f64, hi as f64), device)
}

impl Randomization {
    /// Reject inverted or out-of-range intervals, naming the key.
    pub fn validate(&self) -> Result<(), String> {
        let ranges = [
            ("friction", self.friction, 0.0, f32::INFINITY),
            ("restitution", self.restitution, 0.0, 1.0),
            ("motor_strength", self.motor_strength, 0.0, f32::INFINITY),
            ("mass_scale", self.mass_scale, 0.01, f32::INFINITY),
            ("link_mass_scale", self.link_mass_scale, 0.01, f32::INFINITY),
            ("payload_mass", self.payload_mass, 0.0, f32::INFINITY),
            ("joint_offset", self.joint_offset, -0.5, 0.5),
            ("gravity_offset", self.gravity_offset, -9.0, 9.0),
        ];
        for (key, [lo, hi], min, max) in ranges {
            if !(lo.is_finite() && hi.is_finite() && lo <= hi && lo >= min && hi <= max) {
                return Err(format!(
                    "key `randomization.{key}` must be [low, high] with {min} <= low <= high <= {max}, got [{lo}, {hi}]"
                ));
            }
        }
        let box_ok = |b: &[f32; 3]| b.iter().all(|o| o.is_finite() && *o >= 0.0);
        let p = self.payload_probability;
        if !(0.0..=1.0).contains(&p) {
            return Err(format!(
                "key `randomization.payload_probability` must be in [0, 1], got {p}"
            ));
        }
        for (key, ok) in [
            ("payload_offset", box_ok(&self.payload_offset)),
            ("com_offset", box_ok(&self.com_offset)),
            (
                "push_interval_s",
                self.push_interval_s.is_finite() && self.push_interval_s >= 0.0,
            ),
            (
                "push_max_vel",
                self.push_max_vel.is_finite() && self.push_max_vel >= 0.0,
            ),
            (
                "gravity_interval_s",
                self.gravity_interval_s.is_finite() && self.gravity_interval_s >= 0.0,
            ),
            (
                "gravity_duration_s",
                self.gravity_duration_s.is_finite() && self.gravity_duration_s >= 0.0,
            ),
            (
                "redraw_interval_s",
                self.redraw_interval_s.is_finite() && self.redraw_interval_s >= 0.0,
            ),
        ] {
            if !ok {
                return Err(format!("key `randomization.{key}` must be finite and >= 0"));
            }
        }
        Ok(())
    }

    /// The env-parameter rows a teacher policy observes as its privileged
    /// `d_t` (Margolis et al. Section III-B: friction, restitution, motor
    /// strength, body mass as the mass scale and the payload's mass, centre
    /// of mass as the payload's position and the base's CoM shift; 11
    /// rows), each with the `(centre, 1 / half-width)` of its randomisation
    /// range, so that `(p − centre) / half-width` is in `[−1, 1]` (a range
    /// of zero width gives 0). Gravity offsets and per-link scales are not
    /// part of it.
    pub fn privileged_policy_fields(&self) -> Vec<(usize, f32, f32)> {
        let p = env_param::PAYLOAD as usize;
        let c = env_param::COM as usize;
        let sym = |h: f32| [-h, h];
        let mut fields = vec![
            (env_param::FRICTION as usize, self.friction),
            (env_param::RESTITUTION as usize, self.restitution),
            (env_param::STRENGTH as usize, self.motor_strength),
            (env_param::MASS_SCALE as usize, self.mass_scale),
            (p, self.payload_mass),
        ];
        fields.extend((0..3).map(|k| (p + 1 + k, sym(self.payload_offset[k]))));
        fields.extend((0..3).map(|k| (c + k, sym(self.com_offset[k]))));
        fields
            .into_iter()
            .map(|(row, [lo, hi])| {
                let half = 0.5 * (hi - lo);
                let inv = if half > 0.0 { 1.0 / half } else { 0.0 };
                (row, 0.5 * (lo + hi), inv)
            })
            .collect()
    }

    /// Fresh per-env parameters for a robot of `nb` bodies, field-major
    /// `[env_param::COUNT + nb, n]`.
    pub fn sample_env_params(&self, n: usize, nb: usize, device: &Device) -> Tensor<2> {
        let mut rows = vec![Tensor::<1>::zeros([n], device); env_param::COUNT as usize + nb];
        rows[env_param::FRICTION as usize] = uniform(self.friction, n, device);
        rows[env_param::RESTITUTION as usize] = uniform(self.restitution, n, device);
        rows[env_param::STRENGTH as usize] = uniform(self.motor_strength, n, device);
        rows[env_param::MASS_SCALE as usize] = uniform(self.mass_scale, n, device);
        let p = env_param::PAYLOAD as usize;
        rows[p] = uniform(self.payload_mass, n, device);
        if self.payload_probability < 1.0 {
            let carried = uniform([0.0, 1.0], n, device).lower_elem(self.payload_probability);
            rows[p] = rows[p].clone().mask_fill(carried.bool_not(), 0.0);
        }
        for k in 0..3 {
            let h = self.payload_offset[k];
            rows[p + 1 + k] = uniform([-h, h], n, device);
        }
        for k in 0..3 {
            let h = self.com_offset[k];
            rows[env_param::COM as usize + k] = uniform([-h, h], n, device);
        }
        if self.gravity_interval_s == 0.0 {
            for k in 0..3 {
                rows[env_param::GRAVITY as usize + k] = uniform(self.gravity_offset, n, device);
            }
        }
        for b in 0..nb {
            rows[env_param::LINK_SCALE as usize + b] = uniform(self.link_mass_scale, n, device);
        }
        Tensor::stack::<2>(rows, 0)
    }

    /// Gravity impulses (with `gravity_interval_s`): at policy step `step`
    /// (step `dt`, s), the env parameters `[COUNT, N]` with fresh offsets
    /// for every env when an interval starts, nominal gravity again when
    /// the duration has passed; `None` when nothing changes.
    pub fn gravity_impulse(&self, env_params: &Tensor<2>, step: u64, dt: f32) -> Option<Tensor<2>> {
        let [lo, hi] = self.gravity_offset;
        if self.gravity_interval_s <= 0.0 || lo == hi && lo == 0.0 {
            return None;
        }
        let every = ((self.gravity_interval_s / dt).round() as u64).max(1);
        let hold = (self.gravity_duration_s / dt).round() as u64;
        let n = env_params.dims()[1];
        let device = env_params.device();
        let rows = match step % every {
            0 => Tensor::stack::<2>(
                (0..3)
                    .map(|_| uniform(self.gravity_offset, n, &device))
                    .collect(),
                0,
            ),
            k if k == hold => Tensor::zeros([3, n], &device),
            _ => return None,
        };
        let g = env_param::GRAVITY as usize;
        Some(env_params.clone().slice_assign([g..g + 3, 0..n], rows))
    }

    /// Mid-episode redraws (with `redraw_interval_s`): at policy step
    /// `step` (step `dt`, s), fresh env parameters `[COUNT + nb, N]` for
    /// every env when an interval starts, with the gravity rows of
    /// `env_params` kept; `None` at other steps.
    pub fn redraw(&self, env_params: &Tensor<2>, step: u64, dt: f32) -> Option<Tensor<2>> {
        if self.redraw_interval_s <= 0.0 {
            return None;
        }
        let every = ((self.redraw_interval_s / dt).round() as u64).max(1);
        if step % every != 0 {
            return None;
        }
        let [rows, n] = env_params.dims();
        let nb = rows - env_param::COUNT as usize;
        let fresh = self.sample_env_params(n, nb, &env_params.device());
        let g = env_param::GRAVITY as usize;
        let gravity = env_params.clone().slice([g..g + 3, 0..n]);
        Some(fresh.slice_assign([g..g + 3, 0..n], gravity))
    }

    /// Fresh joint calibration offsets `[n, nj]` (no draw when the range is
    /// a point).
    pub fn sample_joint_offsets(&self, n: usize, nj: usize, device: &Device) -> Tensor<2> {
        let [lo, hi] = self.joint_offset;
        if lo == hi {
            return Tensor::<2>::zeros([n, nj], device).add_scalar(lo);
        }
        Tensor::<2>::random([n, nj], Distribution::Uniform(lo as f64, hi as f64), device)
    }

    /// Policy steps between pushes (0 = never) at policy step `dt` (s).
    pub fn push_every(&self, dt: f32) -> u64 {
        if self.push_interval_s <= 0.0 || self.push_max_vel <= 0.0 {
            return 0;
        }
        ((self.push_interval_s / dt).round() as u64).max(1)
    }

    /// Set the horizontal world velocity of the bases in `mask` (`[N]`) to
    /// uniform values in `±push_max_vel`; `state` is field-major
    /// `[state_width, N]`, whose linear velocity is in the base frame.
    pub fn push(&self, state: Tensor<2>, layout: &GpuLayout, mask: Tensor<1, Bool>) -> Tensor<2> {
        let n = state.dims()[1];
        let device = state.device();
        let quat = state.clone().narrow(0, 3, 4).transpose();
        let lin = layout.state_offsets()[3].1 as usize;
        let v_base = state.clone().narrow(0, lin, 3).transpose();
        let v_world = quat_rotate(quat.clone(), v_base);
        let m = self.push_max_vel;
        let pushed = Tensor::cat(
            vec![
                uniform([-m, m], n, &device).reshape([n, 1]),
                uniform([-m, m], n, &device).reshape([n, 1]),
                v_world.clone().narrow(1, 2, 1),
            ],
            1,
        );
        let v_world = v_world.mask_where(mask.reshape([n, 1]).expand([n, 3]), pushed);
        let v_base = quat_rotate_inverse(quat, v_world).transpose();
        state.slice_assign([lin..lin + 3, 0..n], v_base)
    }
}
