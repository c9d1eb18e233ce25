//! Joint actuators: PD position control with effort limits, a per-env motor
//! strength, and an optional DC-motor torque–speed limit; or Bellegarda et
//! al.'s Cartesian foot PD, `τ = Jᵀ(Kp (p* − p) − Kd v) − k_joint q̇` per leg.

use glam::Vec3;

use super::kinematics::leg_foot;
use crate::model::{Leg, Robot, RobotModel};

/// Torque–speed model of the motor.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum MotorModel {
    /// Torque limited only by the joint's effort limit.
    Ideal,
    /// DC motor: `τ ∈ [sat·(−1 − q̇/v_max), sat·(1 − q̇/v_max)]`, then the
    /// effort limit.
    DcMotor {
        /// Stall torque (N·m).
        saturation_effort: f32,
        /// No-load speed (rad/s).
        velocity_limit: f32,
    },
}

/// Cartesian PD on each foot (Bellegarda et al., eq. 1): the targets are
/// foot positions relative to each hip in base-frame axes (m); the target
/// of leg `l`'s coordinate `k` sits in the slot of joint `legs[l].joints[k]`.
#[derive(Clone, Debug, PartialEq)]
pub struct CartesianPd {
    /// The legs, each three joints ending at a foot.
    pub legs: Vec<Leg>,
    /// Position gain per axis (N/m).
    pub kp: Vec3,
    /// Velocity gain per axis (N·s/m), on the foot's velocity relative to
    /// the base.
    pub kd: Vec3,
    /// Damping gain on every leg joint (N·m·s/rad).
    pub joint_kd: f32,
}

/// Per-joint PD gains and limits.
#[derive(Clone, Debug, PartialEq)]
pub struct Actuators {
    /// Position gain per joint (N·m/rad), `[num_joints]`.
    pub kp: Vec<f32>,
    /// Velocity gain per joint (N·m·s/rad), `[num_joints]`.
    pub kd: Vec<f32>,
    /// Effort limit per joint (N·m), `[num_joints]`.
    pub effort_limit: Vec<f32>,
    /// Viscous joint damping (N·m·s/rad), `[num_joints]`, from the URDF.
    pub damping: Vec<f32>,
    /// Torque–speed model.
    pub motor: MotorModel,
    /// Cartesian foot PD in place of the joint PD (`kp`, `kd` unused).
    pub cartesian: Option<CartesianPd>,
}

impl Actuators {
    /// Joint torques for the targets, and the implicit damping terms.
    ///
    /// `τ = clip(strength · τ_pd) − damping · q̇` with `τ_pd = kp (q* − q) −
    /// kd q̇` (joint PD, targets in rad) or the Cartesian PD (targets are foot
    /// positions, see [`CartesianPd`]). Where the PD torque is not saturated
    /// the diagonal of its velocity term is treated implicitly:
    /// `implicit[j] = dt · (strength · c_j + damping)` goes on the ABA
    /// diagonal (`c_j = kd`, or `(Jᵀ Kd J)_jj + k_joint`), so the damping
    /// acts on the end-of-step velocity (stable for any gain at the physics
    /// step). All slices are `[num_joints]`.
    #[allow(clippy::too_many_arguments)]
    pub fn torques(
        &self,
        model: &RobotModel,
        q: &[f32],
        qd: &[f32],
        target: &[f32],
        strength: f32,
        dt: f32,
        tau: &mut [f32],
        implicit: &mut [f32],
    ) {
        match &self.cartesian {
            None => {
                for j in 0..q.len() {
                    tau[j] = self.kp[j] * (target[j] - q[j]) - self.kd[j] * qd[j];
                    implicit[j] = self.kd[j];
                }
            }
            Some(c) => c.torques(model, q, qd, target, tau, implicit),
        }
        for j in 0..q.len() {
            let raw = strength * tau[j];
            let (lo, hi) = self.limits(j, qd[j]);
            // NaN (a bad target or state) passes through so the stepper flags
            // the env; min/max rather than clamp, which panics on NaN bounds.
            let clipped = if raw.is_nan() {
                raw
            } else {
                raw.max(lo).min(hi)
            };
            let saturated = clipped != raw;
            tau[j] = clipped - self.damping[j] * qd[j];
            implicit[j] = dt
                * (self.damping[j]
                    + if saturated {
                        0.0
                    } else {
                        strength * implicit[j]
                    });
        }
    }

    /// Torque bounds for joint `j` at speed `qd`.
    fn limits(&self, j: usize, qd: f32) -> (f32, f32) {
        let e = self.effort_limit[j];
        match self.motor {
            MotorModel::Ideal => (-e, e),
            MotorModel::DcMotor {
                saturation_effort: s,
                velocity_limit: v,
            } => {
                let hi = (s * (1.0 - qd / v)).max(0.0).min(e);
                let lo = (s * (-1.0 - qd / v)).max(-e).min(0.0);
                (lo, hi)
            }
        }
    }
}

impl CartesianPd {
    /// Cartesian PD on every leg of `model` (see [`RobotModel::legs`]).
    pub fn new(model: &RobotModel, kp: Vec3, kd: Vec3, joint_kd: f32) -> Result<Self, String> {
        Ok(Self {
            legs: model.legs()?,
            kp,
            kd,
            joint_kd,
        })
    }

    /// Unclipped torques `Jᵀ(Kp (p* − p) − Kd J q̇) − k_joint q̇` into `tau`
    /// and their velocity gains' diagonal `(Jᵀ Kd J)_jj + k_joint` into
    /// `gain` (`[num_joints]`).
    fn torques(
        &self,
        model: &RobotModel,
        q: &[f32],
        qd: &[f32],
        target: &[f32],
        tau: &mut [f32],
        gain: &mut [f32],
    ) {
        for leg in &self.legs {
            let (p, jac) = leg_foot(model, leg, q);
            let [a, b, c] = leg.joints;
            let v = jac[0] * qd[a] + jac[1] * qd[b] + jac[2] * qd[c];
            let goal = Vec3::new(target[a], target[b], target[c]);
            let f = self.kp * (goal - p) - self.kd * v;
            for (k, &j) in leg.joints.iter().enumerate() {
                tau[j] = jac[k].dot(f) - self.joint_kd * qd[j];
                gain[j] = (self.kd * jac[k] * jac[k]).element_sum() + self.joint_kd;
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::{load_urdf_str, LoadOptions};

    /// A fixed-base one-joint arm (the joint-PD tests do not read it).
    fn arm() -> RobotModel {
        let urdf = r#"<robot name="arm">
          <link name="base"><inertial><mass value="1"/><inertia ixx="0.1" iyy="0.1" izz="0.1" ixy="0" ixz="0" iyz="0"/></inertial></link>
          <link name="foot"><inertial><mass value="1"/><inertia ixx="0.1" iyy="0.1" izz="0.1" ixy="0" ixz="0" iyz="0"/></inertial></link>
          <joint name="j" type="revolute"><parent link="base"/><child link="foot"/><axis xyz="0 1 0"/>
            <limit lower="-3" upper="3" effort="10" velocity="10"/></joint>
        </robot>"#;
        let opts = LoadOptions {
            fixed_base: true,
            ..LoadOptions::default()
        };
        load_urdf_str(urdf, std::path::Path::new("arm.urdf"), &opts).unwrap()
    }

    fn acts(motor: MotorModel) -> Actuators {
        Actuators {
            kp: vec![20.0],
            kd: vec![0.5],
            effort_limit: vec![10.0],
            damping: vec![0.0],
            motor,
            cartesian: None,
        }
    }

    #[test]
    fn pd_clips_to_effort_and_scales_with_strength() {
        let (a, m) = (acts(MotorModel::Ideal), arm());
        let (mut t, mut imp) = ([0.0], [0.0]);
        a.torques(&m, &[0.0], &[0.0], &[0.2], 1.0, 0.005, &mut t, &mut imp);
        assert!((t[0] - 4.0).abs() < 1e-6 && (imp[0] - 0.0025).abs() < 1e-7);
        a.torques(&m, &[0.0], &[0.0], &[0.2], 0.5, 0.005, &mut t, &mut imp);
        assert!((t[0] - 2.0).abs() < 1e-6);
        a.torques(&m, &[0.0], &[0.0], &[2.0], 1.0, 0.005, &mut t, &mut imp);
        assert_eq!(t[0], 10.0);
        assert_eq!(imp[0], 0.0);
    }

    #[test]
    fn dc_motor_loses_torque_with_speed() {
        let a = acts(MotorModel::DcMotor {
            saturation_effort: 12.0,
            velocity_limit: 20.0,
        });
        let (mut t, mut imp) = ([0.0], [0.0]);
        // Moving at half the no-load speed in the direction of the torque: 6 N·m.
        a.torques(
            &arm(),
            &[0.0],
            &[10.0],
            &[10.0],
            1.0,
            0.005,
            &mut t,
            &mut imp,
        );
        assert!((t[0] - 6.0).abs() < 1e-5, "{}", t[0]);
    }
}

/// The robot's actuators, here rather than in `model` so that the model
/// layer does not depend on the physics.
impl Robot {
    /// The PD actuators of the defaults, limits from the URDF.
    pub fn actuators(&self) -> Actuators {
        let n = self.model.num_joints();
        let pd = &self.defaults.pd;
        Actuators {
            kp: vec![pd.kp; n],
            kd: vec![pd.kd; n],
            effort_limit: self.model.joints.iter().map(|j| j.effort).collect(),
            damping: self.model.joints.iter().map(|j| j.damping).collect(),
            motor: match &self.defaults.motor {
                Some(m) => MotorModel::DcMotor {
                    saturation_effort: m.saturation_effort,
                    velocity_limit: m.velocity_limit,
                },
                None => MotorModel::Ideal,
            },
            cartesian: None,
        }
    }
}
