// One policy step of one env per invocation: decimation x (actuator ->
// kinematics + ABA -> integrate velocity -> contacts -> integrate position),
// mirrors src/physics/stepper.rs. State is field-major: field k of env e at
// state[k * num_envs + e]. Reads `state` and `out`, writes every field of
// `state_next` and `out_next`.

#include "actuator.wgsl"
#include "contact.wgsl"
#include "integrate.wgsl"

fn st(k: u32, env: u32, n: u32) -> f32 { return state[k * n + env]; }

fn load_env(env: u32, n: u32) {
    s_pos = vec3<f32>(st(S_POS, env, n), st(S_POS + 1u, env, n), st(S_POS + 2u, env, n));
    s_quat = vec4<f32>(st(S_QUAT, env, n), st(S_QUAT + 1u, env, n), st(S_QUAT + 2u, env, n), st(S_QUAT + 3u, env, n));
    s_vel = Motion(vec3<f32>(st(S_ANG, env, n), st(S_ANG + 1u, env, n), st(S_ANG + 2u, env, n)),
                   vec3<f32>(st(S_LIN, env, n), st(S_LIN + 1u, env, n), st(S_LIN + 2u, env, n)));
    #unroll j in 0..NJ
        s_q[$j] = st(S_Q + $j, env, n);
        s_qd[$j] = st(S_QD + $j, env, n);
    #end
}

fn put(k: u32, env: u32, n: u32, v: f32) { state_next[k * n + env] = v; }

fn store_env(env: u32, n: u32) {
    put(S_POS, env, n, s_pos.x); put(S_POS + 1u, env, n, s_pos.y); put(S_POS + 2u, env, n, s_pos.z);
    put(S_QUAT, env, n, s_quat.x); put(S_QUAT + 1u, env, n, s_quat.y);
    put(S_QUAT + 2u, env, n, s_quat.z); put(S_QUAT + 3u, env, n, s_quat.w);
    put(S_ANG, env, n, s_vel.ang.x); put(S_ANG + 1u, env, n, s_vel.ang.y); put(S_ANG + 2u, env, n, s_vel.ang.z);
    put(S_LIN, env, n, s_vel.lin.x); put(S_LIN + 1u, env, n, s_vel.lin.y); put(S_LIN + 2u, env, n, s_vel.lin.z);
    #unroll j in 0..NJ
        put(S_Q + $j, env, n, s_q[$j]);
        put(S_QD + $j, env, n, s_qd[$j]);
    #end
}

// A faulted env stays as it was: its state and outputs carried over.
fn carry_env(env: u32, n: u32) {
    for (var k = 0u; k < S_QD + NJ; k++) { state_next[k * n + env] = state[k * n + env]; }
    for (var k = 0u; k <= O_FAULT; k++) { out_next[k * n + env] = out[k * n + env]; }
}

// Not NaN or infinite by the exponent bits (a driver may fold `x == x` to
// true), and within ABSURD.
fn finite(x: f32) -> bool { return (bitcast<u32>(x) & 0x7f800000u) != 0x7f800000u && abs(x) < ABSURD; }

fn sane() -> bool {
    var ok = finite(s_pos.x) && finite(s_pos.y) && finite(s_pos.z);
    ok = ok && finite(s_quat.x) && finite(s_quat.y) && finite(s_quat.z) && finite(s_quat.w);
    ok = ok && finite(s_vel.ang.x) && finite(s_vel.ang.y) && finite(s_vel.ang.z);
    ok = ok && finite(s_vel.lin.x) && finite(s_vel.lin.y) && finite(s_vel.lin.z);
    #unroll j in 0..NJ
        ok = ok && finite(s_q[$j]) && finite(s_qd[$j]);
    #end
    return ok;
}

@compute @workgroup_size(WORKGROUP_SIZE)
fn main(@builtin(global_invocation_id) gid: vec3<u32>) {
    let n = u32(params[P_NUM_ENVS]);
    let env = gid.x;
    if (env >= n) { return; }
    if (out[O_FAULT * n + env] != 0.0) {
        carry_env(env, n);
        return;
    }
    let dt = params[P_DT];
    let gravity = pv3(P_GRAVITY) + vec3<f32>(env_params[E_GRAVITY * n + env], env_params[(E_GRAVITY + 1u) * n + env], env_params[(E_GRAVITY + 2u) * n + env]);
    let friction = env_params[E_FRICTION * n + env];
    let restitution = env_params[E_RESTITUTION * n + env];
    let strength = env_params[E_STRENGTH * n + env];
    load_env(env, n);
    let payload = vec3<f32>(env_params[(E_PAYLOAD + 1u) * n + env], env_params[(E_PAYLOAD + 2u) * n + env], env_params[(E_PAYLOAD + 3u) * n + env]);
    let com = vec3<f32>(env_params[E_COM * n + env], env_params[(E_COM + 1u) * n + env], env_params[(E_COM + 2u) * n + env]);
    env_inertias(env, n, env_params[E_MASS_SCALE * n + env], com, env_params[E_PAYLOAD * n + env], payload);
    var ok = true;
    let substeps = u32(params[P_DECIMATION]);
    for (var k = 0u; k < substeps; k++) {
        actuator_torques(env, strength, dt);
        ok = aba(gravity) && ok;
        integrate_velocity(dt);
        solve_contacts(friction, restitution, dt);
        if (fixed_base()) { s_vel = motion_zero(); }
        integrate_position(dt);
    }
    ok = ok && sane();
    if (!ok) {
        carry_env(env, n);
        out_next[O_FAULT * n + env] = 1.0;
        return;
    }
    store_env(env, n);
    out_next[O_FAULT * n + env] = 0.0;
    #unroll j in 0..NJ
        out_next[(O_TORQUE + $j) * n + env] = w_tau[$j];
    #end
    #unroll c in 0..NC
        out_next[(O_FORCE + 3u * $c) * n + env] = k_forces[$c].x;
        out_next[(O_FORCE + 3u * $c + 1u) * n + env] = k_forces[$c].y;
        out_next[(O_FORCE + 3u * $c + 2u) * n + env] = k_forces[$c].z;
    #end
    // Where the spheres are after the step, and how fast they move.
    update_kinematics();
    #unroll c in 0..NC
        let body = sphere_body($c);
        let center = contact_center($c);
        let p = pose_point(w_pose_world[body], center);
        let v = w_pose_world[body].rot * (w_vel[body].lin + cross(w_vel[body].ang, center));
        #unroll d in 0..3
            out_next[(O_SPHERE_POS + 3u * $c + $d) * n + env] = p[$d];
            out_next[(O_SPHERE_VEL + 3u * $c + $d) * n + env] = v[$d];
        #end
    #end
}
