//! Forward kinematics: body placements and velocities from the generalized
//! coordinates.

use glam::{Vec3, Vec3A};

use super::robot_state::RobotState;
use crate::model::{Leg, RobotModel};
use crate::spatial::{Matrix3, Motion, Pose, Vector3};

/// The scalar of vector type `V`.
type S<V> = <V as Vector3>::Scalar;

/// Pose of body `i` in its parent for joint angle `q`: the joint placement
/// followed by a rotation `q` about the joint axis.
#[inline]
pub fn joint_pose<V: Vector3>(model: &RobotModel, joint: usize, q: S<V>) -> Pose<V> {
    let j = &model.joints[joint];
    Pose {
        rot: V::Mat::splat(j.placement.rot) * V::Mat::from_axis_angle(j.axis.into(), q),
        trans: V::splat(j.placement.trans),
    }
}

/// Per-body placements and velocities for one state (`V = Vec3A`) or for
/// one state per lane ([`crate::spatial::Vec3x8`]).
#[derive(Clone, Debug, Default)]
pub struct Kinematics<V: Vector3 = Vec3A> {
    /// Body `i` in its parent, `[num_bodies]` (entry 0: the base in the world).
    pub pose_up: Vec<Pose<V>>,
    /// Body `i` in the world, `[num_bodies]`.
    pub pose_world: Vec<Pose<V>>,
    /// Body twist in body coordinates, `[num_bodies]`.
    pub vel: Vec<Motion<V>>,
}

impl<V: Vector3> Kinematics<V> {
    /// Workspace sized for `model`.
    pub fn new(model: &RobotModel) -> Self {
        let n = model.num_bodies();
        Self {
            pose_up: vec![Pose::default(); n],
            pose_world: vec![Pose::default(); n],
            vel: vec![Motion::zero(); n],
        }
    }

    /// Compute placements and velocities of every body from the base's
    /// pose in the world and twist (base coordinates), joint angles `q`
    /// and rates `qd` (`[num_joints]`).
    pub fn update_coords(
        &mut self,
        model: &RobotModel,
        base: Pose<V>,
        base_vel: Motion<V>,
        q: &[S<V>],
        qd: &[S<V>],
    ) {
        self.pose_up[0] = base;
        self.pose_world[0] = base;
        self.vel[0] = if model.fixed_base {
            Motion::zero()
        } else {
            base_vel
        };
        for i in 1..model.num_bodies() {
            let p = model.bodies[i].parent;
            let up = joint_pose(model, i - 1, q[i - 1]);
            self.pose_up[i] = up;
            self.pose_world[i] = self.pose_world[p].then(&up);
            self.vel[i] =
                up.motion_from_parent(&self.vel[p]) + joint_motion(model, i - 1, qd[i - 1]);
        }
    }

    /// Body twists for another generalized velocity on the same placements
    /// ([`Self::pose_up`] from the last update), into `out`
    /// (`[num_bodies]`).
    pub fn velocities_for(
        &self,
        model: &RobotModel,
        base_vel: &Motion<V>,
        qd: &[S<V>],
        out: &mut [Motion<V>],
    ) {
        out[0] = if model.fixed_base {
            Motion::zero()
        } else {
            *base_vel
        };
        for i in 1..model.num_bodies() {
            let p = model.bodies[i].parent;
            out[i] =
                self.pose_up[i].motion_from_parent(&out[p]) + joint_motion(model, i - 1, qd[i - 1]);
        }
    }
}

impl Kinematics {
    /// Compute placements and velocities of every body.
    pub fn update(&mut self, model: &RobotModel, state: &RobotState) {
        let (q, qd) = (&state.q, &state.qd);
        self.update_coords(model, state.base_pose(), state.base_vel, q, qd);
    }

    /// World position of a point given in body coordinates.
    pub fn point_world(&self, body: usize, p_body: Vec3) -> Vec3 {
        self.pose_world[body].point(p_body)
    }

    /// World velocity of a point fixed to `body`, given in body coordinates.
    pub fn point_velocity_world(&self, body: usize, p_body: Vec3) -> Vec3 {
        let v = &self.vel[body];
        (self.pose_world[body].rot * (v.lin + v.ang.cross(p_body.into()))).into()
    }
}

/// Where `leg`'s foot is relative to its hip, and how it moves with the
/// leg's joints: `(p, [∂p/∂q_0, ∂p/∂q_1, ∂p/∂q_2])`, base-frame axes (m,
/// m/rad), for joint angles `q` (`[num_joints]`). The hip is the origin of
/// the first joint; the columns are the foot Jacobian `J(q)`, so the foot
/// moves relative to the base at `J q̇_leg`.
pub fn leg_foot(model: &RobotModel, leg: &Leg, q: &[f32]) -> (Vec3, [Vec3; 3]) {
    let mut pose = Pose::IDENTITY;
    let mut axes = [Vec3::ZERO; 3];
    let mut origins = [Vec3::ZERO; 3];
    for (k, &j) in leg.joints.iter().enumerate() {
        pose = pose.then(&joint_pose(model, j, q[j]));
        axes[k] = (pose.rot * model.joints[j].axis).into();
        origins[k] = pose.trans.into();
    }
    let foot = pose.point(leg.foot);
    let hip: Vec3 = model.joints[leg.joints[0]].placement.trans.into();
    (
        foot - hip,
        std::array::from_fn(|k| axes[k].cross(foot - origins[k])),
    )
}

/// Joint motion `s · q̇` of joint `j` in its child body's coordinates.
#[inline]
pub fn joint_motion<V: Vector3>(model: &RobotModel, j: usize, qd: S<V>) -> Motion<V> {
    Motion {
        ang: V::splat(model.joints[j].axis) * qd,
        lin: V::ZERO,
    }
}

/// The joint angles of `leg` that put its foot at `target` (m, relative to
/// the hip, base axes, as [`leg_foot`]), by damped least squares
/// (Levenberg–Marquardt, λ = 1e-3 m) from `q` (`[num_joints]`, only the
/// leg's three entries are read); returns the three angles and the distance
/// left to the target (m), 0 to rounding where the target is reachable and
/// the closest point the iteration found where it is not.
pub fn leg_inverse_kinematics(
    model: &RobotModel,
    leg: &Leg,
    target: Vec3,
    q: &[f32],
) -> ([f32; 3], f32) {
    const DAMPING2: f32 = 1e-6;
    let mut qv = q.to_vec();
    for _ in 0..100 {
        let (foot, cols) = leg_foot(model, leg, &qv);
        let e = target - foot;
        if e.length() < 1e-6 {
            break;
        }
        let j = glam::Mat3::from_cols(cols[0], cols[1], cols[2]);
        let jjt = j * j.transpose() + glam::Mat3::from_diagonal(Vec3::splat(DAMPING2));
        let dq = j.transpose() * (jjt.inverse() * e);
        for (k, &i) in leg.joints.iter().enumerate() {
            qv[i] += dq[k].clamp(-0.5, 0.5);
        }
    }
    let residual = (target - leg_foot(model, leg, &qv).0).length();
    (std::array::from_fn(|k| qv[leg.joints[k]]), residual)
}
