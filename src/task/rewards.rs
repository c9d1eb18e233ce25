//! Reward terms as an enum, each a small function over `[N]` tensors, and a
//! weighted sum with per-term values for episode logging (legged_gym's
//! `_reward_*` functions, without dispatch by string). Terms with a zero
//! scale are dropped when the set is built, so they cost nothing.
//!
//! legged_gym multiplies every scale by the policy step `dt`; so does
//! [`RewardSet::new`].

use burn::tensor::{Tensor, TensorData};

use super::{Commands, StateView};

/// One reward term.
#[derive(
    Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash, serde::Serialize, serde::Deserialize,
)]
#[serde(rename_all = "snake_case")]
pub enum RewardTerm {
    /// `exp(−|v*_xy − v_xy|² / σ)`, base frame.
    TrackingLinVel,
    /// `exp(−(ω*_z − ω_z)² / σ)`.
    TrackingAngVel,
    /// `v_z²`.
    LinVelZ,
    /// `ω_x² + ω_y²`.
    AngVelXy,
    /// `g_x² + g_y²` of the projected gravity (non-flat base).
    Orientation,
    /// `(z − z*)²` of the base height.
    BaseHeight,
    /// `Σ τ²`.
    Torques,
    /// `Σ q̇²`.
    DofVel,
    /// `Σ (a_t − a_{t−1})²`.
    ActionRate,
    /// Number of collision spheres (knees, base) pressing with more than 0.1 N.
    Collision,
    /// `Σ ((q̇_t − q̇_{t−1}) / dt)²`.
    DofAcc,
    /// `Σ_feet (t_air − 0.5) · first_contact`, when the planar command is
    /// faster than 0.1 m/s (legged_gym's reward for long steps).
    FeetAirTime,
    /// `Σ` how far each joint is outside its soft limits (rad).
    DofPosLimits,
    /// 1 on an episode's last step when it ended by termination (not time-out).
    Termination,
    /// `1 − terminated`: 1 on every step an env lives through (Isaac Lab's
    /// `is_alive`, Gym's healthy reward). Bellegarda's configs use it to
    /// keep a standing robot's step reward above a fall's (see
    /// configs/a1_bellegarda.toml).
    Alive,
    /// `Σ_feet contact · |v_xy|²` of the foot sphere centres (world frame):
    /// feet sliding on the ground (MASQ's and walk-these-ways' feet slip).
    FeetSlip,
    /// `Σ |τ · q̇|` (W): mechanical power, so its dt-scaled episode sum is
    /// the energy spent (Bellegarda's energy penalty, counting regenerated
    /// power as spent too).
    Energy,
    /// `1 − |v*_x − v_x|`, base frame (Bellegarda's velocity reward).
    ForwardVelocity,
    /// `‖q − (0, 0, 0, 1)‖` of the base quaternion `(x, y, z, w)`
    /// (Bellegarda's orientation penalty).
    QuatDeviation,
    /// `|y − y₀|`: sideways distance from the env's origin, world frame
    /// (Bellegarda's lateral drift penalty).
    LateralDrift,
    /// `|z − z*|` of the base height (Bellegarda's height penalty; z* is
    /// `base_height_target`).
    BaseHeightAbs,
    /// `Σ_feet (t_k − t_{k−1} − 0.5) · touch-down`: on each touch-down, the
    /// time since that foot's previous one minus 0.5 s (Bellegarda's feet
    /// swing reward; the first touch-down counts from the episode start).
    FeetSwing,
    /// `Σ (a_t − 2 a_{t−1} + a_{t−2})²` (MASQ's action smoothness 2; its
    /// smoothness 1 is `action_rate`).
    #[serde(rename = "action_smoothness_2")]
    ActionSmoothness2,
    /// `Σ_feet |p*_xy − p_xy|²` in the base's yaw frame: each foot against
    /// the Raibert-heuristic foothold `p*` = nominal stance (`gait.stance_*`)
    /// + `(|1 − 2φ| − ½) · v* · ½/k` (v* the commanded `v_x`, and
    /// `ω*_z · length/2` sideways, mirrored for the rear legs), with `φ`
    /// the foot's gait phase and `k` the gait frequency (MASQ's Raibert
    /// heuristic, as in walk-these-ways). Needs `[gait]`.
    RaibertHeuristic,
    /// `−mean_feet c_d (1 − exp(−|v_f|² / σ_gv))`: stance feet (desired
    /// contact `c_d`) should not move (MASQ's tracking contacts shaped
    /// velocity; its Table I writes a sum without the sign, walk-these-ways,
    /// whose term and scale it takes, the mean over the feet and the minus
    /// sign). Needs `[gait]`.
    TrackingContactsShapedVel,
    /// `min(v*_x, v_x)` (Wang et al.'s R_v).
    WangVelocity,
    /// `c_k Σ_j |τ_j q̇_j|`, with Wang's curriculum factor
    /// `c_k = 1 − tanh(4.5 min(v_x − v*_x, 0)²)` (their R_e with a
    /// negative scale; the policy step is the Δt). The absolute value is
    /// their Eq. (12)'s power: braking costs energy too.
    WangEnergy,
    /// `c_k (1 − tanh(4 |ω_xy|²))` (c_b = 4): Wang's R_b with a positive
    /// scale, largest for a level, steady base. The printed
    /// `c_k (tanh(c_b |ω_xy|²) − 1)` is the negative of this term and,
    /// with a positive weight, would reward rotation; their text calls R_b
    /// with R_v the largest share of the reward after convergence, which
    /// this (positive, per step alive) reading gives.
    WangBaseMotion,
    /// `2.5 Σ_contact |v_f|` (c_f = 2.5): the speed of the feet on the
    /// ground, Wang's R_f as its text describes it (the printed formula
    /// repeats R_v's `min(V_d, V_c)`), a penalty with a negative scale.
    WangFootVelocity,
    /// `max(C_t − C_d, 0)`: feet on the ground beyond those the gait wants
    /// (C_d the number of feet whose desired contact state is over ½);
    /// Wang's R_c with a negative scale. Needs `[gait]`.
    WangTouchdown,
}

impl RewardTerm {
    /// Config and log name (`tracking_lin_vel`, …).
    pub fn name(self) -> &'static str {
        match self {
            RewardTerm::TrackingLinVel => "tracking_lin_vel",
            RewardTerm::TrackingAngVel => "tracking_ang_vel",
            RewardTerm::LinVelZ => "lin_vel_z",
            RewardTerm::AngVelXy => "ang_vel_xy",
            RewardTerm::Orientation => "orientation",
            RewardTerm::BaseHeight => "base_height",
            RewardTerm::Torques => "torques",
            RewardTerm::DofVel => "dof_vel",
            RewardTerm::ActionRate => "action_rate",
            RewardTerm::Collision => "collision",
            RewardTerm::DofAcc => "dof_acc",
            RewardTerm::FeetAirTime => "feet_air_time",
            RewardTerm::DofPosLimits => "dof_pos_limits",
            RewardTerm::Termination => "termination",
            RewardTerm::Alive => "alive",
            RewardTerm::FeetSlip => "feet_slip",
            RewardTerm::Energy => "energy",
            RewardTerm::ForwardVelocity => "forward_velocity",
            RewardTerm::QuatDeviation => "quat_deviation",
            RewardTerm::LateralDrift => "lateral_drift",
            RewardTerm::BaseHeightAbs => "base_height_abs",
            RewardTerm::FeetSwing => "feet_swing",
            RewardTerm::ActionSmoothness2 => "action_smoothness_2",
            RewardTerm::RaibertHeuristic => "raibert_heuristic",
            RewardTerm::TrackingContactsShapedVel => "tracking_contacts_shaped_vel",
            RewardTerm::WangVelocity => "wang_velocity",
            RewardTerm::WangEnergy => "wang_energy",
            RewardTerm::WangBaseMotion => "wang_base_motion",
            RewardTerm::WangFootVelocity => "wang_foot_velocity",
            RewardTerm::WangTouchdown => "wang_touchdown",
        }
    }
}

/// What the terms read, all `[N, k]` (or `[N]`) on one device.
pub struct RewardInputs<'a> {
    /// Physics state.
    pub state: &'a StateView,
    /// Commands.
    pub commands: &'a Commands,
    /// Applied joint torques, `[N, nj]`.
    pub torques: Tensor<2>,
    /// Actions this step and the last, `[N, nj]`.
    pub actions: Tensor<2>,
    /// Actions of the previous step, `[N, nj]`.
    pub last_actions: Tensor<2>,
    /// Contact forces of the collision spheres (knees, base), `[N, 3 · k]`.
    pub collision_forces: Tensor<2>,
    /// Tracking width σ (legged_gym: 0.25).
    pub tracking_sigma: f32,
    /// Target base height above the terrain (m).
    pub base_height_target: f32,
    /// Base height above the terrain under it (m), `[N]`.
    pub base_height: Tensor<1>,
    /// Joint rates of the previous policy step, `[N, nj]`.
    pub last_joint_vel: Tensor<2>,
    /// Policy step (s).
    pub dt: f32,
    /// Seconds each foot was in the air before this step, `[N, feet]`.
    pub feet_air_time: Tensor<2>,
    /// 1 where a foot touched down this step, else 0, `[N, feet]`.
    pub first_contact: Tensor<2>,
    /// Seconds since each foot's previous touch-down, as of this step,
    /// `[N, feet]`.
    pub stride_time: Tensor<2>,
    /// Soft joint limits (rad), each `[1, nj]` (or `[N, nj]`).
    pub soft_limits: [Tensor<2>; 2],
    /// 1 where the episode ended by termination this step, `[N]`.
    pub terminated: Tensor<1>,
    /// World velocity of each foot sphere's centre, `[N, 3 · feet]`.
    pub foot_velocities: Tensor<2>,
    /// 1 where a foot touches the ground this step, `[N, feet]`.
    pub foot_contact: Tensor<2>,
    /// Base position minus the env's origin, world frame, `[N, 3]`.
    pub from_origin: Tensor<2>,
    /// Actions of the step before `last_actions`, `[N, nj]`.
    pub prev_actions: Tensor<2>,
    /// The gait schedule's quantities, with `[gait]` enabled.
    pub gait: Option<GaitInputs>,
}

/// What the gait terms read.
#[derive(Clone, Debug)]
pub struct GaitInputs {
    /// Gait phase of each foot, `[N, 4]` (FL, FR, RL, RR).
    pub phases: Tensor<2>,
    /// Desired contact state of each foot, `[N, 4]`.
    pub desired_contact: Tensor<2>,
    /// Gait frequency (Hz), `[N]`.
    pub frequency: Tensor<1>,
    /// Foot positions relative to the base in its yaw frame, `[N, 4, 2]`.
    pub feet_xy: Tensor<3>,
    /// Nominal stance width and length (m).
    pub stance: [f32; 2],
    /// Width σ_gv of the contact-velocity kernel (walk-these-ways: 0.5).
    pub gait_vel_sigma: f32,
}

fn col(t: &Tensor<2>, k: usize) -> Tensor<1> {
    t.clone().narrow(1, k, 1).squeeze_dim::<1>(1)
}

fn sum_sq(t: Tensor<2>) -> Tensor<1> {
    t.square().sum_dim(1).squeeze_dim::<1>(1)
}

impl RewardTerm {
    /// The unscaled term, `[N]`.
    pub fn compute(self, x: &RewardInputs) -> Tensor<1> {
        let s = x.state;
        let c = x.commands;
        match self {
            RewardTerm::TrackingLinVel => {
                let ex = c.lin_vel_x.clone() - col(&s.base_lin_vel, 0);
                let ey = c.lin_vel_y.clone() - col(&s.base_lin_vel, 1);
                (ex.square() + ey.square())
                    .div_scalar(-x.tracking_sigma)
                    .exp()
            }
            RewardTerm::TrackingAngVel => (c.ang_vel_yaw.clone() - col(&s.base_ang_vel, 2))
                .square()
                .div_scalar(-x.tracking_sigma)
                .exp(),
            RewardTerm::LinVelZ => col(&s.base_lin_vel, 2).square(),
            RewardTerm::AngVelXy => sum_sq(s.base_ang_vel.clone().narrow(1, 0, 2)),
            RewardTerm::Orientation => sum_sq(s.projected_gravity().narrow(1, 0, 2)),
            RewardTerm::BaseHeight => x
                .base_height
                .clone()
                .sub_scalar(x.base_height_target)
                .square(),
            RewardTerm::Torques => sum_sq(x.torques.clone()),
            RewardTerm::DofVel => sum_sq(s.joint_vel.clone()),
            RewardTerm::ActionRate => sum_sq(x.actions.clone() - x.last_actions.clone()),
            RewardTerm::Collision => {
                let k = x.collision_forces.dims()[1] / 3;
                let n = x.collision_forces.dims()[0];
                let f = x
                    .collision_forces
                    .clone()
                    .reshape([n, k, 3])
                    .square()
                    .sum_dim(2)
                    .sqrt()
                    .reshape([n, k]);
                f.greater_elem(0.1).float().sum_dim(1).squeeze_dim::<1>(1)
            }
            RewardTerm::DofAcc => {
                sum_sq((s.joint_vel.clone() - x.last_joint_vel.clone()).div_scalar(x.dt))
            }
            RewardTerm::FeetAirTime => {
                let moving = (c.lin_vel_x.clone().square() + c.lin_vel_y.clone().square())
                    .sqrt()
                    .greater_elem(0.1)
                    .float();
                let steps = (x.feet_air_time.clone().sub_scalar(0.5) * x.first_contact.clone())
                    .sum_dim(1)
                    .squeeze_dim::<1>(1);
                steps * moving
            }
            RewardTerm::DofPosLimits => {
                let [lower, upper] = x.soft_limits.clone();
                let below = (lower - s.joint_pos.clone()).clamp_min(0.0);
                let above = (s.joint_pos.clone() - upper).clamp_min(0.0);
                (below + above).sum_dim(1).squeeze_dim::<1>(1)
            }
            RewardTerm::Termination => x.terminated.clone(),
            RewardTerm::Alive => x.terminated.clone().neg().add_scalar(1.0),
            RewardTerm::FeetSlip => {
                let [n, w] = x.foot_velocities.dims();
                let v = x.foot_velocities.clone().reshape([n, w / 3, 3]);
                let planar = v.narrow(2, 0, 2).square().sum_dim(2).reshape([n, w / 3]);
                (planar * x.foot_contact.clone())
                    .sum_dim(1)
                    .squeeze_dim::<1>(1)
            }
            RewardTerm::Energy => (x.torques.clone() * s.joint_vel.clone())
                .abs()
                .sum_dim(1)
                .squeeze_dim::<1>(1),
            RewardTerm::ForwardVelocity => (c.lin_vel_x.clone() - col(&s.base_lin_vel, 0))
                .abs()
                .neg()
                .add_scalar(1.0),
            RewardTerm::QuatDeviation => {
                let n = s.base_quat.dims()[0];
                let id = Tensor::<2>::zeros([n, 3], &s.base_quat.device());
                let id = Tensor::cat(vec![id, Tensor::ones([n, 1], &s.base_quat.device())], 1);
                sum_sq(s.base_quat.clone() - id).sqrt()
            }
            RewardTerm::LateralDrift => col(&x.from_origin, 1).abs(),
            RewardTerm::BaseHeightAbs => {
                x.base_height.clone().sub_scalar(x.base_height_target).abs()
            }
            RewardTerm::FeetSwing => (x.stride_time.clone().sub_scalar(0.5)
                * x.first_contact.clone())
            .sum_dim(1)
            .squeeze_dim::<1>(1),
            RewardTerm::ActionSmoothness2 => sum_sq(
                x.actions.clone() - x.last_actions.clone().mul_scalar(2.0) + x.prev_actions.clone(),
            ),
            RewardTerm::RaibertHeuristic => match &x.gait {
                Some(g) => raibert_error(g, c),
                None => Tensor::zeros([c.lin_vel_x.dims()[0]], &c.lin_vel_x.device()),
            },
            RewardTerm::TrackingContactsShapedVel => match &x.gait {
                Some(g) => {
                    let [n, w] = x.foot_velocities.dims();
                    let speed2 = x
                        .foot_velocities
                        .clone()
                        .reshape([n, w / 3, 3])
                        .square()
                        .sum_dim(2)
                        .reshape([n, w / 3]);
                    let moving = speed2
                        .div_scalar(-g.gait_vel_sigma)
                        .exp()
                        .neg()
                        .add_scalar(1.0);
                    (g.desired_contact.clone() * moving)
                        .mean_dim(1)
                        .squeeze_dim::<1>(1)
                        .neg()
                }
                None => Tensor::zeros([c.lin_vel_x.dims()[0]], &c.lin_vel_x.device()),
            },
            RewardTerm::WangVelocity => c.lin_vel_x.clone().min_pair(col(&s.base_lin_vel, 0)),
            RewardTerm::WangEnergy => wang_curriculum(x) * RewardTerm::Energy.compute(x),
            RewardTerm::WangBaseMotion => {
                wang_curriculum(x)
                    * sum_sq(s.base_ang_vel.clone().narrow(1, 0, 2))
                        .mul_scalar(4.0)
                        .tanh()
                        .neg()
                        .add_scalar(1.0)
            }
            RewardTerm::WangFootVelocity => {
                let [n, w] = x.foot_velocities.dims();
                let speed = x
                    .foot_velocities
                    .clone()
                    .reshape([n, w / 3, 3])
                    .square()
                    .sum_dim(2)
                    .sqrt()
                    .reshape([n, w / 3]);
                (speed * x.foot_contact.clone())
                    .sum_dim(1)
                    .squeeze_dim::<1>(1)
                    .mul_scalar(2.5)
            }
            RewardTerm::WangTouchdown => match &x.gait {
                Some(g) => {
                    let wanted = g.desired_contact.clone().greater_elem(0.5).float();
                    (x.foot_contact.clone() - wanted)
                        .sum_dim(1)
                        .squeeze_dim::<1>(1)
                        .clamp_min(0.0)
                }
                None => Tensor::zeros([c.lin_vel_x.dims()[0]], &c.lin_vel_x.device()),
            },
        }
    }
}

/// Wang et al.'s curriculum factor `c_k = 1 − tanh(4.5 min(v_x − v*_x, 0)²)`,
/// `[N]`: small while the robot is slower than commanded.
fn wang_curriculum(x: &RewardInputs) -> Tensor<1> {
    let slow = (col(&x.state.base_lin_vel, 0) - x.commands.lin_vel_x.clone()).clamp_max(0.0);
    slow.square().mul_scalar(4.5).tanh().neg().add_scalar(1.0)
}

/// [`RewardTerm::RaibertHeuristic`]'s squared foothold error, `[N]`.
fn raibert_error(g: &GaitInputs, c: &Commands) -> Tensor<1> {
    let n = g.phases.dims()[0];
    let d = g.phases.device();
    let [w, l] = g.stance;
    let legs = |v: [f32; 4]| Tensor::<2>::from_data(TensorData::new(v.to_vec(), [1, 4]), &d);
    let swing = g
        .phases
        .clone()
        .mul_scalar(2.0)
        .neg()
        .add_scalar(1.0)
        .abs()
        .sub_scalar(0.5);
    let half_period = g.frequency.clone().recip().mul_scalar(0.5).reshape([n, 1]);
    let vx = c.lin_vel_x.clone().reshape([n, 1]);
    let vy = c.ang_vel_yaw.clone().reshape([n, 1]).mul_scalar(0.5 * l);
    let x_des =
        legs([0.5 * l, 0.5 * l, -0.5 * l, -0.5 * l]) + swing.clone() * vx * half_period.clone();
    let y_des = legs([0.5 * w, -0.5 * w, 0.5 * w, -0.5 * w])
        + swing * vy * half_period * legs([1.0, 1.0, -1.0, -1.0]);
    let x = g.feet_xy.clone().narrow(2, 0, 1).reshape([n, 4]);
    let y = g.feet_xy.clone().narrow(2, 1, 1).reshape([n, 4]);
    sum_sq(x_des - x) + sum_sq(y_des - y)
}

/// The terms with non-zero scales.
#[derive(Clone, Debug, PartialEq)]
pub struct RewardSet {
    /// (term, scale × dt), zero scales dropped.
    pub terms: Vec<(RewardTerm, f32)>,
    /// Clip the total (without the termination term) at zero, as
    /// legged_gym's `only_positive_rewards` does.
    pub only_positive: bool,
    /// With `Some(σ)`, the total (without the termination term) is
    /// `P · exp(M / σ)` instead: `P` the sum of the terms' positive parts,
    /// `M` of their negative parts (scaled values, per env; walk-these-ways'
    /// `only_positive_rewards_ji22_style`), so penalties shrink the reward
    /// without ever zeroing its signal.
    pub exp_negative_sigma: Option<f32>,
}

impl RewardSet {
    /// From (term, scale) pairs; scales are multiplied by the policy step `dt`.
    pub fn new(scales: &[(RewardTerm, f32)], dt: f32, only_positive: bool) -> Self {
        Self {
            only_positive,
            exp_negative_sigma: None,
            terms: scales
                .iter()
                .filter(|(_, s)| *s != 0.0)
                .map(|(t, s)| (*t, s * dt))
                .collect(),
        }
    }

    /// Combine positive and negative parts as `P · exp(M / σ)` (see
    /// [`Self::exp_negative_sigma`]).
    pub fn with_exp_negative(mut self, sigma: f32) -> Self {
        self.exp_negative_sigma = Some(sigma);
        self
    }

    /// With [`Self::exp_negative_sigma`], the factor `exp(M / σ)` `[N]` by
    /// which this step's penalties scaled its positive terms, from the
    /// scaled `parts` that [`Self::compute`] returned (termination aside);
    /// `None` without the combination.
    pub fn combination_factor(&self, parts: &[(RewardTerm, Tensor<1>)]) -> Option<Tensor<1>> {
        let sigma = self.exp_negative_sigma?;
        let negative = parts
            .iter()
            .filter(|(t, _)| *t != RewardTerm::Termination)
            .map(|(_, v)| v.clone().clamp_max(0.0))
            .reduce(|a, b| a + b)?;
        Some(negative.div_scalar(sigma).exp())
    }

    /// Total reward `[N]` and each term's scaled value `[N]` (for episode sums).
    pub fn compute(&self, x: &RewardInputs) -> (Tensor<1>, Vec<(RewardTerm, Tensor<1>)>) {
        let n = x.state.base_pos.dims()[0];
        let zeros = || Tensor::<1>::zeros([n], &x.state.base_pos.device());
        let (mut positive, mut negative) = (zeros(), zeros());
        let mut parts = Vec::with_capacity(self.terms.len());
        let mut termination = None;
        for (term, scale) in &self.terms {
            let v = term.compute(x).mul_scalar(*scale);
            if *term == RewardTerm::Termination {
                termination = Some(v.clone());
            } else {
                positive = positive + v.clone().clamp_min(0.0);
                negative = negative + v.clone().clamp_max(0.0);
            }
            parts.push((*term, v));
        }
        let mut total = match self.exp_negative_sigma {
            Some(sigma) => positive * negative.div_scalar(sigma).exp(),
            None => positive + negative,
        };
        if self.only_positive && self.exp_negative_sigma.is_none() {
            total = total.clamp_min(0.0);
        }
        if let Some(t) = termination {
            total = total + t;
        }
        (total, parts)
    }
}
