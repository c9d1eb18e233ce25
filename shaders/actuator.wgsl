// Joint PD, or the Cartesian foot PD tau = J^T (Kp (p* - p) - Kd v) - k q'
// per leg, with effort limits, motor strength and the DC-motor torque-speed
// limit; mirrors src/physics/actuator.rs. Fills tau and implicit (dt * the
// unsaturated velocity gains' diagonal, plus damping).

#include "aba.wgsl"

// Unclipped Cartesian torques of leg l into w_tau, velocity-gain diagonal
// into w_implicit.
fn cartesian_leg(l: u32, env: u32, n: u32) {
    let p = leg_foot(l);
    let a = leg_joint(l, 0u);
    let b = leg_joint(l, 1u);
    let c = leg_joint(l, 2u);
    let v = w_leg_jac[0] * s_qd[a] + w_leg_jac[1] * s_qd[b] + w_leg_jac[2] * s_qd[c];
    let goal = vec3<f32>(targets[a * n + env], targets[b * n + env], targets[c * n + env]);
    let kp = pv3(P_CART_KP);
    let kd = pv3(P_CART_KD);
    let jkd = params[P_CART_JOINT_KD];
    let f = kp * (goal - p) - kd * v;
    #unroll k in 0..3
        let j = leg_joint(l, $k);
        let col = w_leg_jac[$k];
        w_tau[j] = dot(col, f) - jkd * s_qd[j];
        w_implicit[j] = dot(kd * col, col) + jkd;
    #end
}

fn actuator_torques(env: u32, strength: f32, dt: f32) {
    let motor = params[P_MOTOR_KIND];
    let sat = params[P_MOTOR_SAT];
    let vlim = params[P_MOTOR_VLIM];
    let n = u32(params[P_NUM_ENVS]);
    // NL (the composed shader's Cartesian legs) is P_CART_LEGS.
    if (NL > 0u) {
        #unroll l in 0..NL
            cartesian_leg($l, env, n);
        #end
    } else {
        #unroll j in 0..NJ
            let b = $j + 1u;
            let kd = bf(b, B_KD);
            w_tau[$j] = bf(b, B_KP) * (targets[$j * n + env] - s_q[$j]) - kd * s_qd[$j];
            w_implicit[$j] = kd;
        #end
    }
    #unroll j in 0..NJ
        let j = $j;
        let b = j + 1u;
        let e = bf(b, B_EFFORT);
        let damping = bf(b, B_DAMPING);
        let qd = s_qd[j];
        let raw = strength * w_tau[j];
        var lo = -e;
        var hi = e;
        if (motor > 0.5) {
            hi = min(max(sat * (1.0 - qd / vlim), 0.0), e);
            lo = min(max(sat * (-1.0 - qd / vlim), -e), 0.0);
        }
        // A NaN torque stays NaN (the step's check flags the env); by its
        // bits, since a driver may fold `raw == raw` to true.
        let nan = is_nan(raw);
        var clipped = raw;
        if (!nan) { clipped = min(max(raw, lo), hi); }
        let saturated = nan || clipped != raw;
        w_tau[j] = clipped - damping * qd;
        var imp = damping;
        if (!saturated) { imp += strength * w_implicit[j]; }
        w_implicit[j] = dt * imp;
    #end
}
