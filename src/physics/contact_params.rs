//! The contact model's parameters ([`super::contact`]): the soft normal
//! step, the contact and joint-limit margins, the Gauss–Seidel sweeps.

/// Contact model parameters (shared by all envs).
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ContactParams {
    /// Natural frequency of the soft normal constraint (Hz).
    pub stiffness_hz: f32,
    /// Damping ratio of the soft normal constraint (1 = critical).
    pub damping_ratio: f32,
    /// Largest velocity used to push a penetrating sphere out (m/s).
    pub max_push_velocity: f32,
    /// Spheres closer than this to the terrain are solved (m); positive
    /// gaps are speculative contacts that only stop approach.
    pub margin: f32,
    /// Projected Gauss–Seidel sweeps per substep.
    pub iterations: usize,
    /// Approach speed above which restitution applies (m/s).
    pub restitution_threshold: f32,
    /// Enforce the URDF joint position limits.
    pub joint_limits: bool,
    /// Joints closer than this to a limit are solved (rad).
    pub joint_limit_margin: f32,
}

impl Default for ContactParams {
    fn default() -> Self {
        Self {
            stiffness_hz: 50.0,
            damping_ratio: 5.0,
            max_push_velocity: 1.0,
            margin: 0.01,
            iterations: 12,
            restitution_threshold: 0.5,
            joint_limits: true,
            joint_limit_margin: 0.02,
        }
    }
}

impl ContactParams {
    /// Reject values the contact model cannot mean, naming the key
    /// (`sim.contact.…`).
    pub fn validate(&self) -> Result<(), String> {
        if !(self.stiffness_hz.is_finite() && self.stiffness_hz > 0.0) {
            return Err(format!(
                "key `sim.contact.stiffness_hz` must be a positive frequency, got {}",
                self.stiffness_hz
            ));
        }
        let non_negative = [
            ("damping_ratio", self.damping_ratio),
            ("max_push_velocity", self.max_push_velocity),
            ("margin", self.margin),
            ("restitution_threshold", self.restitution_threshold),
            ("joint_limit_margin", self.joint_limit_margin),
        ];
        for (k, v) in non_negative {
            if !(v.is_finite() && v >= 0.0) {
                return Err(format!(
                    "key `sim.contact.{k}` must be finite and >= 0, got {v}"
                ));
            }
        }
        if !(1..=1000).contains(&self.iterations) {
            return Err(format!(
                "key `sim.contact.iterations` must be 1 to 1000 sweeps, got {}",
                self.iterations
            ));
        }
        Ok(())
    }
}
