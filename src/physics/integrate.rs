//! Semi-implicit (symplectic) Euler: velocities first, then positions with
//! the new velocities; the base rotation by the exponential map, renormalised.

use glam::{Quat, Vec3};

use super::robot_state::RobotState;
use crate::spatial::Motion;

/// Advance velocities by `dt` with accelerations (base spatial acceleration in
/// base coordinates and `q̈`).
pub fn integrate_velocity(state: &mut RobotState, base_acc: &Motion, qdd: &[f32], dt: f32) {
    state.base_vel += base_acc.scale(dt);
    for (v, a) in state.qd.iter_mut().zip(qdd) {
        *v += a * dt;
    }
}

/// Advance positions by `dt` with the current velocities.
pub fn integrate_position(state: &mut RobotState, dt: f32) {
    let v = state.base_vel;
    state.base_pos += state.base_quat * Vec3::from(v.lin * dt);
    state.base_quat = (state.base_quat * Quat::from_scaled_axis((v.ang * dt).into())).normalize();
    for (q, v) in state.q.iter_mut().zip(&state.qd) {
        *q += v * dt;
    }
}
