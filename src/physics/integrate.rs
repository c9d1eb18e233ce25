//! Semi-implicit (symplectic) Euler: velocities first, then positions with
//! the new velocities; the base rotation by the exponential map, renormalised.

use glam::{Quat, Vec3};

use super::robot_state::RobotState;
use crate::spatial::{Motion, Vector3};

/// Advance velocities by `dt` with accelerations (base spatial acceleration in
/// base coordinates and `q̈`).
pub fn integrate_velocity(state: &mut RobotState, base_acc: &Motion, qdd: &[f32], dt: f32) {
    integrate_velocity_coords(&mut state.base_vel, &mut state.qd, base_acc, qdd, dt);
}

/// [`integrate_velocity`] on the base twist and joint rates (`[num_joints]`)
/// of one env or of one env per lane.
pub fn integrate_velocity_coords<V: Vector3>(
    base_vel: &mut Motion<V>,
    qd: &mut [V::Scalar],
    base_acc: &Motion<V>,
    qdd: &[V::Scalar],
    dt: V::Scalar,
) {
    *base_vel += base_acc.scale(dt);
    for (v, a) in qd.iter_mut().zip(qdd) {
        *v = *v + *a * dt;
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
