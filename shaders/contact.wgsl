// Sphere-heightfield contacts and joint limits as soft unilateral
// constraints, mirrors src/physics/contact.rs: the Delassus matrix in its
// base-coupled form (per leg a block of its rows' responses with the base
// held, and per row its bias at the base), projected Gauss-Seidel against
// the leg blocks and the base's share, soft normal rows, Coulomb cone. The
// CPU keeps each row's base change and bias; here the bias whitened by the
// base's Cholesky factor stands for both (k_y), the same W to rounding,
// and a leg block keeps its lower triangle (W is symmetric). Every row
// has a fixed slot, group-major (slot g * MAXGS + k is row k of leg g; a
// sphere's three directions are consecutive), and an active flag, so
// addresses do not depend on which contacts are active.

#include "aba.wgsl"
#include "heightfield.wgsl"

var<private> c_active: array<bool, NC>;
var<private> c_gap: array<f32, NC>;
// Per sphere: the world normal (its tangents follow from it, contact_dirs),
// the contact point and the normal and tangents in the body's frame; the
// rows' Jacobians are built from these (jac).
var<private> c_normal: array<vec3<f32>, NC>;
var<private> c_point: array<vec3<f32>, NC>;
var<private> c_body_dirs: array<array<vec3<f32>, 3>, NC>;
var<private> c_vn_before: array<f32, NC>;
var<private> l_active: array<bool, NJA>;
var<private> l_sign: array<f32, NJA>;
var<private> l_gap: array<f32, NJA>;
// Leg blocks, symmetric, so each keeps its lower triangle (TRI words per
// leg): leg_entry(s, k) is the gain of slot (s / MAXGS) * MAXGS + k of the
// same leg from slot s's unit impulse with the base held, and of slot s
// from that one's. Each slot's build writes its whole row; of a pair the
// later build's value stays (the same to rounding). The other arrays are
// per slot.
const TRI: u32 = MAXGS * (MAXGS + 1u) / 2u;
var<private> k_wleg: array<f32, NG * TRI>;

fn leg_entry(s: u32, k: u32) -> u32 {
    let a = s % MAXGS;
    let i = max(a, k);
    return (s / MAXGS) * TRI + i * (i + 1u) / 2u + min(a, k);
}
// Slot s's bias at the base b_s whitened by the base's articulated
// inertia S = L L^T: y_s = L^-1 b_s, so that the base's share of W is
// W_rs = y_r . y_s (b_r^T S^-1 b_s) and one 6-vector per slot stands for
// the base change and the bias both (zero for a fixed base).
var<private> k_y: array<array<f32, 6>, NS>;
var<private> k_diag: array<f32, NS>;
var<private> k_inv_w: array<f32, NS>;
var<private> k_lambda: array<f32, NS>;
var<private> k_vleg: array<f32, NS>;
// Y = sum of y_s lambda_s over the impulses so far: the base's share of
// slot s's velocity is y_s . Y.
var<private> k_base_y: array<f32, 6>;
// Per leg, one past its last active slot: the (unrolled) walks over a
// leg's slots skip the slots from there (a leg's slots are its feet's
// first, then knees, then limits).
var<private> k_last: array<u32, NG>;
var<private> k_forces: array<vec3<f32>, NC>;

fn detect_contacts() {
    #unroll si in 0..NC
        detect_contact($si);
    #end
}

fn detect_contact(si: u32) {
    let body = sphere_body(si);
    let center = contact_center(si);
    let radius = cf(si, C_RADIUS);
    let cw = pose_point(w_pose_world[body], center);
    let hn = height_and_normal(cw.x, cw.y);
    let n = hn.yzw;
    let gap = n.z * (cw.z - hn.x) - radius;
    c_active[si] = gap < params[P_MARGIN];
    if (!c_active[si]) { return; }
    let rot_t = transpose(w_pose_world[body].rot);
    let dirs = contact_dirs(n);
    c_normal[si] = n;
    c_point[si] = center - radius * (rot_t * n);
    #unroll d in 0..3
        c_body_dirs[si][$d] = rot_t * dirs[$d];
    #end
    c_gap[si] = gap;
    c_vn_before[si] = mdot(w_vel[body], jac(si, 0u));
}

// World normal and tangents of a contact with normal n.
fn contact_dirs(n: vec3<f32>) -> array<vec3<f32>, 3> {
    var t1: vec3<f32>;
    if (abs(n.x) < 0.9) { t1 = normalize(vec3<f32>(1.0, 0.0, 0.0) - n.x * n); } else { t1 = normalize(vec3<f32>(0.0, 1.0, 0.0) - n.y * n); }
    return array<vec3<f32>, 3>(n, t1, cross(n, t1));
}

// The body-frame spatial force of sphere c's row in direction d (normal,
// tangent, tangent) at the contact point.
fn jac(c: u32, d: u32) -> Force {
    let f = c_body_dirs[c][d];
    return Force(cross(c_point[c], f), f);
}

fn detect_limits() {
    let on = params[P_LIMITS_ON] > 0.5;
    let margin = params[P_LIMIT_MARGIN];
    #unroll j in 0..NJ
        let lo = s_q[$j] - bf($j + 1u, B_LOWER);
        let hi = bf($j + 1u, B_UPPER) - s_q[$j];
        l_active[$j] = on && (lo < margin || hi < margin);
        if (lo < margin) {
            l_sign[$j] = 1.0; l_gap[$j] = lo;
        } else {
            l_sign[$j] = -1.0; l_gap[$j] = hi;
        }
    #end
}

// Row r (3c + d: sphere c, direction d; 3 NC + j: joint j's limit): the
// body it acts on, and its unit impulse put in w_resp_force / w_resp_tau.
fn row_body(r: u32) -> u32 {
    if (r < 3u * NC) { return sphere_body(r / 3u); }
    return r - 3u * NC + 1u;
}

fn set_row_impulse(r: u32) -> u32 {
    let body = row_body(r);
    if (r < 3u * NC) {
        w_resp_force[body] = fscale(jac(r / 3u, r % 3u), -1.0);
    } else {
        w_resp_tau[body] = l_sign[r - 3u * NC];
    }
    return body;
}

// Slot s's velocity gain in the last impulse response (0 if padding or
// inactive).
fn slot_gain(s: u32) -> f32 {
    let row = slot_row(s);
    if (row < 0) { return 0.0; }
    let r = u32(row);
    if (r < 3u * NC) {
        if (!c_active[r / 3u]) { return 0.0; }
        return mdot(w_resp_vel[sphere_body(r / 3u)], jac(r / 3u, r % 3u));
    }
    let j = r - 3u * NC;
    if (!l_active[j]) { return 0.0; }
    return l_sign[j] * w_dqd[j];
}

// Row r in slot s: whitened bias at the base and leg-block column, from
// one response through its own leg with the base held; then W_rr.
fn build_slot(r: u32, s: u32) {
    clear_impulses();
    let body = set_row_impulse(r);
    impulse_response(body, branch_start(body), branch_end(body), true);
    var y: array<f32, 6>;
    if (!fixed_base()) { y = chol_forward(w_resp_force[0]); }
    k_y[s] = y;
    let first = (s / MAXGS) * MAXGS;
    #unroll k in 0..MAXGS
        if ($k < k_last[s / MAXGS]) { k_wleg[leg_entry(s, $k)] = slot_gain(first + $k); }
    #end
    k_diag[s] = k_wleg[leg_entry(s, s - first)] + dot6(y, y);
    k_inv_w[s] = 1.0 / k_diag[s];
}

fn dot6(a: array<f32, 6>, b: array<f32, 6>) -> f32 {
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2] + a[3] * b[3] + a[4] * b[4] + a[5] * b[5];
}

fn build_blocks() {
    #unroll i in 0..NC
        if (c_active[$i]) {
            #unroll d in 0..3
                build_slot(3u * $i + $d, sphere_slot($i) + $d);
            #end
        }
    #end
    #unroll j in 0..NJ
        if (l_active[$j]) { build_slot(3u * NC + $j, limit_slot($j)); }
    #end
}

// (s_vel, s_qd) += M^-1 J^T lambda: one response of all solved impulses.
fn apply_impulses() {
    clear_impulses();
    #unroll i in 0..NC
        if (c_active[$i]) {
            let s = sphere_slot($i);
            let f = fadd(fadd(fscale(jac($i, 0u), k_lambda[s]), fscale(jac($i, 1u), k_lambda[s + 1u])), fscale(jac($i, 2u), k_lambda[s + 2u]));
            let body = sphere_body($i);
            w_resp_force[body] = fadd(w_resp_force[body], fscale(f, -1.0));
        }
    #end
    #unroll j in 0..NJ
        if (l_active[$j]) { w_resp_tau[$j + 1u] += l_sign[$j] * k_lambda[limit_slot($j)]; }
    #end
    s_vel = madd(s_vel, impulse_response(NB, 1u, NB, false));
    #unroll j in 0..NJ
        s_qd[$j] += w_dqd[$j];
    #end
}

// Slot s's velocity under the impulses so far.
fn row_velocity(s: u32) -> f32 {
    return k_vleg[s] + dot6(k_y[s], k_base_y);
}

// Set slot s's impulse to `value`: the base change and the velocities of the
// slots of its leg follow.
fn set_impulse(s: u32, value: f32) {
    let delta = value - k_lambda[s];
    k_lambda[s] = value;
    if (delta == 0.0) { return; }
    #unroll d in 0..6
        k_base_y[$d] += k_y[s][$d] * delta;
    #end
    let first = (s / MAXGS) * MAXGS;
    #unroll k in 0..MAXGS
        if ($k < k_last[s / MAXGS]) { k_vleg[first + $k] += k_wleg[leg_entry(s, $k)] * delta; }
    #end
}

// inv_w = 1 / W_rr (k_inv_w, hoisted out of the sweeps).
fn soft_delta(v: f32, gap: f32, lambda: f32, inv_w: f32, dt: f32) -> f32 {
    if (gap > 0.0) { return -(v + gap / dt) * inv_w; }
    let omega = 6.283185307179586 * params[P_STIFFNESS_HZ];
    let zeta = params[P_DAMPING_RATIO];
    let hw = dt * omega;
    let denom = 1.0 + hw * (2.0 * zeta + hw);
    let bias_rate = omega / (2.0 * zeta + hw);
    let mass_scale = hw * (2.0 * zeta + hw) / denom;
    let impulse_scale = 1.0 / denom;
    let bias = max(bias_rate * gap, -params[P_MAX_PUSH]);
    return -mass_scale * (v + bias) * inv_w - impulse_scale * lambda;
}

fn gauss_seidel(mu: f32, restitution: f32, dt: f32) {
    let iters = u32(params[P_ITERATIONS]);
    let thresh = params[P_RESTITUTION_THRESHOLD];
    for (var it = 0u; it < iters; it++) {
        #unroll j in 0..NJ
            limit_sweep($j, dt);
        #end
        #unroll i in 0..NC
            contact_sweep($i, mu, restitution, thresh, dt);
        #end
    }
}

// One Gauss-Seidel update of joint j's limit row.
fn limit_sweep(j: u32, dt: f32) {
    if (!l_active[j]) { return; }
    let r = limit_slot(j);
    if (!(k_diag[r] > 0.0)) { return; }
    let lambda = k_lambda[r];
    set_impulse(r, max(lambda + soft_delta(row_velocity(r), l_gap[j], lambda, k_inv_w[r], dt), 0.0));
}

// One Gauss-Seidel update of sphere i's normal row, then its tangent rows
// projected on the friction cone.
fn contact_sweep(i: u32, mu: f32, restitution: f32, thresh: f32, dt: f32) {
    if (!c_active[i]) { return; }
    let rn = sphere_slot(i);
    if (!(k_diag[rn] > 0.0)) { return; }
    let vn = row_velocity(rn);
    let lambda = k_lambda[rn];
    let bounce = restitution > 0.0 && c_vn_before[i] < -thresh;
    var delta: f32;
    if (bounce && c_gap[i] <= 0.0) {
        delta = -(vn + restitution * c_vn_before[i]) * k_inv_w[rn];
    } else {
        delta = soft_delta(vn, c_gap[i], lambda, k_inv_w[rn], dt);
    }
    let nl = max(lambda + delta, 0.0);
    set_impulse(rn, nl);
    let r1 = rn + 1u;
    let r2 = rn + 2u;
    if (!(k_diag[r1] > 0.0 && k_diag[r2] > 0.0)) { return; }
    var l1 = k_lambda[r1] - row_velocity(r1) * k_inv_w[r1];
    var l2 = k_lambda[r2] - row_velocity(r2) * k_inv_w[r2];
    // Inside the cone costs no square root.
    let limit = mu * nl;
    let norm2 = l1 * l1 + l2 * l2;
    if (norm2 > limit * limit) {
        let norm = sqrt(norm2);
        var s = 0.0;
        if (norm > 0.0) { s = limit / norm; }
        l1 *= s;
        l2 *= s;
    }
    set_impulse(r1, l1);
    set_impulse(r2, l2);
}

// Resolve contacts and limits on the free velocity in s_vel / s_qd.
fn solve_contacts(mu: f32, restitution: f32, dt: f32) {
    #unroll c in 0..NC
        k_forces[$c] = vec3<f32>(0.0);
    #end
    detect_contacts();
    detect_limits();
    var any = false;
    #unroll c in 0..NC
        any = any || c_active[$c];
    #end
    #unroll j in 0..NJ
        any = any || l_active[$j];
    #end
    if (!any) { return; }
    #unroll g in 0..NG
        k_last[$g] = 0u;
    #end
    #unroll c in 0..NC
        if (c_active[$c]) { let s = sphere_slot($c); k_last[s / MAXGS] = max(k_last[s / MAXGS], s % MAXGS + 3u); }
    #end
    #unroll j in 0..NJ
        if (l_active[$j]) { let s = limit_slot($j); k_last[s / MAXGS] = max(k_last[s / MAXGS], s % MAXGS + 1u); }
    #end
    build_blocks();
    // Body twists of the free velocity on this substep's placements, over
    // those of the substep's start (detection has read them).
    w_vel[0] = s_vel;
    if (fixed_base()) { w_vel[0] = motion_zero(); }
    #unroll i in 1..NB
        w_vel[$i] = madd(motion_from_parent(w_pose_up[$i], w_vel[body_parent($i)]), joint_motion($i, s_qd[$i - 1u]));
    #end
    #unroll s in 0..NS
        k_lambda[$s] = 0.0;
        k_vleg[$s] = 0.0;
    #end
    #unroll i in 0..NC
        if (c_active[$i]) {
            let v = w_vel[sphere_body($i)];
            #unroll d in 0..3
                k_vleg[sphere_slot($i) + $d] = mdot(v, jac($i, $d));
            #end
        }
    #end
    #unroll j in 0..NJ
        if (l_active[$j]) { k_vleg[limit_slot($j)] = l_sign[$j] * s_qd[$j]; }
    #end
    k_base_y = array<f32, 6>();
    gauss_seidel(mu, restitution, dt);
    apply_impulses();
    #unroll i in 0..NC
        if (c_active[$i]) {
            let d = contact_dirs(c_normal[$i]);
            let s = sphere_slot($i);
            k_forces[$i] = (d[0] * k_lambda[s] + d[1] * k_lambda[s + 1u] + d[2] * k_lambda[s + 2u]) / dt;
        }
    #end
}
