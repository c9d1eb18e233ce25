// Forward kinematics, mirrors src/physics/kinematics.rs. Per-invocation
// state and workspace live in private arrays.

#include "model_access.wgsl"

var<private> s_pos: vec3<f32>;
var<private> s_quat: vec4<f32>;
var<private> s_vel: Motion;
var<private> s_q: array<f32, NJA>;
var<private> s_qd: array<f32, NJA>;

var<private> w_pose_up: array<Pose, NB>;
var<private> w_pose_world: array<Pose, NB>;
var<private> w_vel: array<Motion, NB>;

fn joint_pose(b: u32, q: f32) -> Pose {
    let o = b * B_STRIDE;
    return Pose(mm3(o + B_ROT) * axis_angle_mat(joint_axis(b), q), mv3(o + B_TRANS));
}

fn joint_motion(b: u32, qd: f32) -> Motion { return Motion(joint_axis(b) * qd, vec3<f32>(0.0)); }

fn fixed_base() -> bool { return params[P_FIXED_BASE] > 0.5; }

fn update_kinematics() {
    let base = Pose(quat_to_mat(s_quat), s_pos);
    w_pose_up[0] = base;
    w_pose_world[0] = base;
    w_vel[0] = s_vel;
    if (fixed_base()) { w_vel[0] = motion_zero(); }
    #unroll i in 1..NB
        let p = body_parent($i);
        let up = joint_pose($i, s_q[$i - 1u]);
        w_pose_up[$i] = up;
        w_pose_world[$i] = pose_then(w_pose_world[p], up);
        w_vel[$i] = madd(motion_from_parent(up, w_vel[p]), joint_motion($i, s_qd[$i - 1u]));
    #end
}

// Foot of leg l relative to its hip (the first joint's origin), base-frame
// axes; fills w_leg_jac with the foot Jacobian's columns dp/dq_k.
var<private> w_leg_jac: array<vec3<f32>, 3>;

fn leg_foot(l: u32) -> vec3<f32> {
    var pose = Pose(mat3x3<f32>(vec3<f32>(1.0, 0.0, 0.0), vec3<f32>(0.0, 1.0, 0.0), vec3<f32>(0.0, 0.0, 1.0)), vec3<f32>(0.0));
    var axes: array<vec3<f32>, 3>;
    var origins: array<vec3<f32>, 3>;
    #unroll k in 0..3
        let j = leg_joint(l, $k);
        pose = pose_then(pose, joint_pose(j + 1u, s_q[j]));
        axes[$k] = pose.rot * joint_axis(j + 1u);
        origins[$k] = pose.trans;
    #end
    let foot = pose_point(pose, mv3(leg_record(l) + L_FOOT));
    #unroll k in 0..3
        w_leg_jac[$k] = cross(axes[$k], foot - origins[$k]);
    #end
    return foot - mv3((leg_joint(l, 0u) + 1u) * B_STRIDE + B_TRANS);
}
