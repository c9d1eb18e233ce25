//! Recursive Newton–Euler inverse dynamics (Featherstone 2008, §5.3), with a
//! floating base: the generalized force that produces a given acceleration.

use glam::Vec3;

use super::kinematics::{joint_motion, Kinematics};
use super::robot_state::RobotState;
use crate::model::RobotModel;
use crate::spatial::{Force, Motion};

/// Generalized force `M(q) a + h(q, v)` for generalized acceleration
/// `acc = [base spatial acceleration in base coordinates (6), q̈ (n)]`
/// (`[n]` only for a fixed base), under gravity `gravity_world`.
///
/// Returns `[base wrench in base coordinates (moment, force), τ (n)]`
/// (`[n]` for a fixed base): the base wrench is what an actuator on the
/// base would have to supply; zero for a free-floating motion.
pub fn rnea(model: &RobotModel, state: &RobotState, acc: &[f32], gravity_world: Vec3) -> Vec<f32> {
    let nb = model.num_bodies();
    let nbase = model.base_dofs();
    let mut kin = Kinematics::new(model);
    kin.update(model, state);
    let g_base = Motion::new(
        Vec3::ZERO,
        kin.pose_world[0].rot.transpose() * gravity_world,
    );
    let mut a = vec![Motion::ZERO; nb];
    let mut f = vec![Force::ZERO; nb];
    a[0] = if model.fixed_base {
        g_base.scale(-1.0)
    } else {
        Motion::new(Vec3::from_slice(&acc[0..3]), Vec3::from_slice(&acc[3..6])) - g_base
    };
    for i in 0..nb {
        if i > 0 {
            let p = model.bodies[i].parent;
            let v = kin.vel[i];
            a[i] = kin.pose_up[i].motion_from_parent(&a[p])
                + joint_motion(model, i - 1, acc[nbase + i - 1])
                + v.cross_motion(&joint_motion(model, i - 1, state.qd[i - 1]));
        }
        let inertia = &model.bodies[i].spatial_inertia;
        let v = kin.vel[i];
        f[i] = inertia.mul_motion(&a[i]) + v.cross_force(&inertia.mul_motion(&v));
    }
    let mut out = vec![0.0; model.num_dofs()];
    for i in (1..nb).rev() {
        let j = &model.joints[i - 1];
        out[nbase + i - 1] = j.axis.dot(f[i].ang) + j.armature * acc[nbase + i - 1];
        let p = model.bodies[i].parent;
        let fp = kin.pose_up[i].force_to_parent(&f[i]);
        f[p] += fp;
    }
    if !model.fixed_base {
        out[0..6].copy_from_slice(&f[0].to_array());
    }
    out
}
