//! Joint actuators: PD position control with effort limits, a per-env motor
//! strength, and an optional DC-motor torque–speed limit.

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
}

impl Actuators {
    /// Joint torques for position targets, and the implicit damping terms.
    ///
    /// `τ = clip(strength · (kp (q* − q) − kd q̇)) − damping · q̇`. Where the PD
    /// torque is not saturated its velocity term is treated implicitly:
    /// `implicit[j] = dt · (strength · kd + damping)` goes on the ABA
    /// diagonal, so `−kd q̇` acts on the end-of-step velocity (stable for any
    /// `kd` at the 5 ms step). All slices are `[num_joints]`.
    #[allow(clippy::too_many_arguments)]
    pub fn torques(
        &self,
        q: &[f32],
        qd: &[f32],
        target: &[f32],
        strength: f32,
        dt: f32,
        tau: &mut [f32],
        implicit: &mut [f32],
    ) {
        for j in 0..q.len() {
            let raw = strength * (self.kp[j] * (target[j] - q[j]) - self.kd[j] * qd[j]);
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
                        strength * self.kd[j]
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

#[cfg(test)]
mod tests {
    use super::*;

    fn acts(motor: MotorModel) -> Actuators {
        Actuators {
            kp: vec![20.0],
            kd: vec![0.5],
            effort_limit: vec![10.0],
            damping: vec![0.0],
            motor,
        }
    }

    #[test]
    fn pd_clips_to_effort_and_scales_with_strength() {
        let a = acts(MotorModel::Ideal);
        let (mut t, mut imp) = ([0.0], [0.0]);
        a.torques(&[0.0], &[0.0], &[0.2], 1.0, 0.005, &mut t, &mut imp);
        assert!((t[0] - 4.0).abs() < 1e-6 && (imp[0] - 0.0025).abs() < 1e-7);
        a.torques(&[0.0], &[0.0], &[0.2], 0.5, 0.005, &mut t, &mut imp);
        assert!((t[0] - 2.0).abs() < 1e-6);
        a.torques(&[0.0], &[0.0], &[2.0], 1.0, 0.005, &mut t, &mut imp);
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
        a.torques(&[0.0], &[10.0], &[10.0], 1.0, 0.005, &mut t, &mut imp);
        assert!((t[0] - 6.0).abs() < 1e-5, "{}", t[0]);
    }
}
