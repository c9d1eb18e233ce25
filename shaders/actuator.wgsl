// Joint PD with effort limits, motor strength and the DC-motor torque-speed
// limit; mirrors src/physics/actuator.rs. Fills tau and implicit (dt * damping).

#include "aba.wgsl"

fn actuator_torques(env: u32, strength: f32, dt: f32) {
    let motor = params[P_MOTOR_KIND];
    let sat = params[P_MOTOR_SAT];
    let vlim = params[P_MOTOR_VLIM];
    let n = u32(params[P_NUM_ENVS]);
    for (var j = 0u; j < NJ; j++) {
        let b = j + 1u;
        let kp = bf(b, B_KP);
        let kd = bf(b, B_KD);
        let e = bf(b, B_EFFORT);
        let damping = bf(b, B_DAMPING);
        let qd = s_qd[j];
        let goal = targets[j * n + env];
        let raw = strength * (kp * (goal - s_q[j]) - kd * qd);
        var lo = -e;
        var hi = e;
        if (motor > 0.5) {
            hi = min(max(sat * (1.0 - qd / vlim), 0.0), e);
            lo = min(max(sat * (-1.0 - qd / vlim), -e), 0.0);
        }
        var clipped = raw;
        if (raw == raw) { clipped = min(max(raw, lo), hi); }
        let saturated = clipped != raw;
        w_tau[j] = clipped - damping * qd;
        var imp = damping;
        if (!saturated) { imp += strength * kd; }
        w_implicit[j] = dt * imp;
    }
}
