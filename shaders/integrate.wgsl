// Semi-implicit Euler, mirrors src/physics/integrate.rs.

#include "aba.wgsl"

fn integrate_velocity(dt: f32) {
    s_vel = madd(s_vel, mscale(w_base_acc, dt));
    #unroll j in 0..NJ
        s_qd[$j] += w_qdd[$j] * dt;
    #end
}

fn integrate_position(dt: f32) {
    s_pos += quat_rotate(s_quat, s_vel.lin * dt);
    s_quat = normalize(quat_mul(s_quat, quat_from_scaled_axis(s_vel.ang * dt)));
    #unroll j in 0..NJ
        s_q[$j] += s_qd[$j] * dt;
    #end
}
