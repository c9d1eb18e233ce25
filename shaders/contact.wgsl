// Sphere-heightfield contacts and joint limits as soft unilateral
// constraints, mirrors src/physics/contact.rs: Delassus matrix from impulse
// responses (each through its own branch, entries between branches from the
// base coupling), projected Gauss-Seidel, soft normal rows, Coulomb cone.

#include "aba.wgsl"
#include "heightfield.wgsl"

var<private> c_sphere: array<u32, NC>;
var<private> c_body: array<u32, NC>;
var<private> c_gap: array<f32, NC>;
var<private> c_dirs: array<array<vec3<f32>, 3>, NC>;
var<private> c_jac: array<array<Force, 3>, NC>;
var<private> c_vn_before: array<f32, NC>;
var<private> c_count: u32;
var<private> l_joint: array<u32, NJA>;
var<private> l_sign: array<f32, NJA>;
var<private> l_gap: array<f32, NJA>;
var<private> l_count: u32;
var<private> k_w: array<f32, MAXR * MAXR>;
var<private> k_row_branch: array<u32, MAXR>;
var<private> k_row_dv: array<Motion, MAXR>;
var<private> k_row_bias: array<Force, MAXR>;
var<private> k_lambda: array<f32, MAXR>;
var<private> k_inv_w: array<f32, MAXR>;
var<private> k_vc: array<f32, MAXR>;
var<private> k_vel: array<Motion, NB>;
var<private> k_forces: array<vec3<f32>, NC>;

fn detect_contacts() {
    c_count = 0u;
    for (var si = 0u; si < NC; si++) {
        let body = u32(cf(si, C_BODY));
        let center = contact_center(si);
        let radius = cf(si, C_RADIUS);
        let cw = pose_point(w_pose_world[body], center);
        let hn = height_and_normal(cw.x, cw.y);
        let n = hn.yzw;
        let gap = n.z * (cw.z - hn.x) - radius;
        if (!(gap < params[P_MARGIN])) { continue; }
        let rot_t = transpose(w_pose_world[body].rot);
        let p_body = center - radius * (rot_t * n);
        var t1: vec3<f32>;
        if (abs(n.x) < 0.9) { t1 = normalize(vec3<f32>(1.0, 0.0, 0.0) - n.x * n); } else { t1 = normalize(vec3<f32>(0.0, 1.0, 0.0) - n.y * n); }
        let dirs = array<vec3<f32>, 3>(n, t1, cross(n, t1));
        var jac: array<Force, 3>;
        for (var d = 0u; d < 3u; d++) {
            let f = rot_t * dirs[d];
            jac[d] = Force(cross(p_body, f), f);
        }
        let k = c_count;
        c_sphere[k] = si;
        c_body[k] = body;
        c_gap[k] = gap;
        c_dirs[k] = dirs;
        c_jac[k] = jac;
        c_vn_before[k] = mdot(w_vel[body], jac[0]);
        c_count = k + 1u;
    }
}

fn detect_limits() {
    l_count = 0u;
    if (params[P_LIMITS_ON] < 0.5) { return; }
    let margin = params[P_LIMIT_MARGIN];
    for (var j = 0u; j < NJ; j++) {
        let lo = s_q[j] - bf(j + 1u, B_LOWER);
        let hi = bf(j + 1u, B_UPPER) - s_q[j];
        if (lo < margin) {
            l_joint[l_count] = j; l_sign[l_count] = 1.0; l_gap[l_count] = lo; l_count += 1u;
        } else if (hi < margin) {
            l_joint[l_count] = j; l_sign[l_count] = -1.0; l_gap[l_count] = hi; l_count += 1u;
        }
    }
}


// The body whose joint or sphere row r acts on.
fn row_body(r: u32, nc: u32) -> u32 {
    if (r < nc) { return c_body[r / 3u]; }
    return l_joint[r - nc] + 1u;
}

// Row r's unit impulse in w_resp_force / w_resp_tau; returns its body.
fn set_row_impulse(r: u32, nc: u32) -> u32 {
    let body = row_body(r, nc);
    if (r < nc) {
        w_resp_force[body] = fscale(c_jac[r / 3u][r % 3u], -1.0);
    } else {
        w_resp_tau[body] = l_sign[r - nc];
    }
    return body;
}

// k_w[r2 * rows + r] = J_r2 M^-1 J_r^T: rows of column r's branch from its
// response, the others (r < r2, both entries of the symmetric pair) as
// -q_r2 . dv_r.
fn build_delassus(rows: u32) {
    let nc = 3u * c_count;
    for (var r = 0u; r < rows; r++) { k_row_branch[r] = branch_start(row_body(r, nc)); }
    for (var r = 0u; r < rows; r++) {
        clear_impulses();
        let body = set_row_impulse(r, nc);
        let branch = k_row_branch[r];
        k_row_dv[r] = impulse_response(branch, branch_end(body));
        k_row_bias[r] = w_resp_force[0];
        for (var r2 = 0u; r2 < nc; r2++) {
            if (k_row_branch[r2] == branch) {
                k_w[r2 * rows + r] = mdot(w_resp_vel[c_body[r2 / 3u]], c_jac[r2 / 3u][r2 % 3u]);
            }
        }
        for (var i = 0u; i < l_count; i++) {
            if (k_row_branch[nc + i] == branch) {
                k_w[(nc + i) * rows + r] = l_sign[i] * w_dqd[l_joint[i]];
            }
        }
    }
    for (var r = 0u; r < rows; r++) {
        for (var r2 = r + 1u; r2 < rows; r2++) {
            if (k_row_branch[r2] != k_row_branch[r]) {
                let w = -mdot(k_row_dv[r], k_row_bias[r2]);
                k_w[r2 * rows + r] = w;
                k_w[r * rows + r2] = w;
            }
        }
    }
}

// (s_vel, s_qd) += M^-1 J^T lambda: one response of all solved impulses.
fn apply_impulses(nc: u32) {
    clear_impulses();
    for (var i = 0u; i < c_count; i++) {
        let j = c_jac[i];
        let f = fadd(fadd(fscale(j[0], k_lambda[3u * i]), fscale(j[1], k_lambda[3u * i + 1u])), fscale(j[2], k_lambda[3u * i + 2u]));
        w_resp_force[c_body[i]] = fadd(w_resp_force[c_body[i]], fscale(f, -1.0));
    }
    for (var i = 0u; i < l_count; i++) { w_resp_tau[l_joint[i] + 1u] += l_sign[i] * k_lambda[nc + i]; }
    s_vel = madd(s_vel, impulse_response(1u, NB));
    for (var j = 0u; j < NJ; j++) { s_qd[j] += w_dqd[j]; }
}

fn apply_column(rows: u32, col: u32, delta: f32) {
    if (delta == 0.0) { return; }
    for (var r = 0u; r < rows; r++) { k_vc[r] += k_w[r * rows + col] * delta; }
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

fn gauss_seidel(rows: u32, mu: f32, restitution: f32, dt: f32) {
    let nc = 3u * c_count;
    let iters = u32(params[P_ITERATIONS]);
    let thresh = params[P_RESTITUTION_THRESHOLD];
    for (var r = 0u; r < rows; r++) { k_inv_w[r] = 1.0 / k_w[r * rows + r]; }
    for (var it = 0u; it < iters; it++) {
        for (var i = 0u; i < l_count; i++) {
            let r = nc + i;
            let w = k_w[r * rows + r];
            if (!(w > 0.0)) { continue; }
            let nl = max(k_lambda[r] + soft_delta(k_vc[r], l_gap[i], k_lambda[r], k_inv_w[r], dt), 0.0);
            apply_column(rows, r, nl - k_lambda[r]);
            k_lambda[r] = nl;
        }
        for (var i = 0u; i < c_count; i++) {
            let rn = 3u * i;
            let wnn = k_w[rn * rows + rn];
            if (!(wnn > 0.0)) { continue; }
            let vn = k_vc[rn];
            let bounce = restitution > 0.0 && c_vn_before[i] < -thresh;
            var delta: f32;
            if (bounce && c_gap[i] <= 0.0) {
                delta = -(vn + restitution * c_vn_before[i]) * k_inv_w[rn];
            } else {
                delta = soft_delta(vn, c_gap[i], k_lambda[rn], k_inv_w[rn], dt);
            }
            let nl = max(k_lambda[rn] + delta, 0.0);
            apply_column(rows, rn, nl - k_lambda[rn]);
            k_lambda[rn] = nl;
            let r1 = rn + 1u;
            let r2 = rn + 2u;
            let w1 = k_w[r1 * rows + r1];
            let w2 = k_w[r2 * rows + r2];
            if (!(w1 > 0.0 && w2 > 0.0)) { continue; }
            var l1 = k_lambda[r1] - k_vc[r1] * k_inv_w[r1];
            var l2 = k_lambda[r2] - k_vc[r2] * k_inv_w[r2];
            let limit = mu * nl;
            let norm = sqrt(l1 * l1 + l2 * l2);
            if (norm > limit) {
                var s = 0.0;
                if (norm > 0.0) { s = limit / norm; }
                l1 *= s;
                l2 *= s;
            }
            apply_column(rows, r1, l1 - k_lambda[r1]);
            apply_column(rows, r2, l2 - k_lambda[r2]);
            k_lambda[r1] = l1;
            k_lambda[r2] = l2;
        }
    }
}

// Resolve contacts and limits on the free velocity in s_vel / s_qd.
fn solve_contacts(mu: f32, restitution: f32, dt: f32) {
    for (var c = 0u; c < NC; c++) { k_forces[c] = vec3<f32>(0.0); }
    detect_contacts();
    detect_limits();
    let nc = 3u * c_count;
    let rows = nc + l_count;
    if (rows == 0u) { return; }
    build_delassus(rows);
    // Body twists of the free velocity on this substep's placements.
    k_vel[0] = s_vel;
    if (fixed_base()) { k_vel[0] = motion_zero(); }
    for (var i = 1u; i < NB; i++) {
        k_vel[i] = madd(motion_from_parent(w_pose_up[i], k_vel[body_parent(i)]), joint_motion(i, s_qd[i - 1u]));
    }
    for (var r = 0u; r < nc; r++) { k_vc[r] = mdot(k_vel[c_body[r / 3u]], c_jac[r / 3u][r % 3u]); }
    for (var i = 0u; i < l_count; i++) { k_vc[nc + i] = l_sign[i] * s_qd[l_joint[i]]; }
    for (var r = 0u; r < rows; r++) { k_lambda[r] = 0.0; }
    gauss_seidel(rows, mu, restitution, dt);
    apply_impulses(nc);
    for (var i = 0u; i < c_count; i++) {
        let d = c_dirs[i];
        k_forces[c_sphere[i]] = (d[0] * k_lambda[3u * i] + d[1] * k_lambda[3u * i + 1u] + d[2] * k_lambda[3u * i + 2u]) / dt;
    }
}
