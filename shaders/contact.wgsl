// Sphere-heightfield contacts and joint limits as soft unilateral
// constraints, mirrors src/physics/contact.rs: Delassus matrix from impulse
// responses, projected Gauss-Seidel, soft normal rows, Coulomb cone.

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
var<private> k_cols: array<f32, MAXR * NDOF>;
var<private> k_lambda: array<f32, MAXR>;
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

fn base_dofs() -> u32 { if (fixed_base()) { return 0u; } return 6u; }

fn build_delassus(rows: u32) {
    let nc = 3u * c_count;
    let nbase = base_dofs();
    let ndof = nbase + NJ;
    for (var r = 0u; r < rows; r++) {
        var dv: Motion;
        if (r < nc) {
            dv = impulse_response(c_body[r / 3u], c_jac[r / 3u][r % 3u], NJ, 0.0);
        } else {
            let l = r - nc;
            dv = impulse_response(0u, force_zero(), l_joint[l], l_sign[l]);
        }
        if (nbase == 6u) {
            k_cols[r * ndof + 0u] = dv.ang.x; k_cols[r * ndof + 1u] = dv.ang.y; k_cols[r * ndof + 2u] = dv.ang.z;
            k_cols[r * ndof + 3u] = dv.lin.x; k_cols[r * ndof + 4u] = dv.lin.y; k_cols[r * ndof + 5u] = dv.lin.z;
        }
        for (var j = 0u; j < NJ; j++) { k_cols[r * ndof + nbase + j] = w_dqd[j]; }
        for (var r2 = 0u; r2 < nc; r2++) {
            k_w[r2 * rows + r] = mdot(w_resp_vel[c_body[r2 / 3u]], c_jac[r2 / 3u][r2 % 3u]);
        }
        for (var i = 0u; i < l_count; i++) {
            k_w[(nc + i) * rows + r] = l_sign[i] * w_dqd[l_joint[i]];
        }
    }
}

fn apply_column(rows: u32, col: u32, delta: f32) {
    if (delta == 0.0) { return; }
    for (var r = 0u; r < rows; r++) { k_vc[r] += k_w[r * rows + col] * delta; }
}

fn soft_delta(v: f32, gap: f32, lambda: f32, w: f32, dt: f32) -> f32 {
    if (gap > 0.0) { return -(v + gap / dt) / w; }
    let omega = 6.283185307179586 * params[P_STIFFNESS_HZ];
    let zeta = params[P_DAMPING_RATIO];
    let hw = dt * omega;
    let denom = 1.0 + hw * (2.0 * zeta + hw);
    let bias_rate = omega / (2.0 * zeta + hw);
    let mass_scale = hw * (2.0 * zeta + hw) / denom;
    let impulse_scale = 1.0 / denom;
    let bias = max(bias_rate * gap, -params[P_MAX_PUSH]);
    return -mass_scale * (v + bias) / w - impulse_scale * lambda;
}

fn gauss_seidel(rows: u32, mu: f32, restitution: f32, dt: f32) {
    let nc = 3u * c_count;
    let iters = u32(params[P_ITERATIONS]);
    let thresh = params[P_RESTITUTION_THRESHOLD];
    for (var it = 0u; it < iters; it++) {
        for (var i = 0u; i < l_count; i++) {
            let r = nc + i;
            let w = k_w[r * rows + r];
            if (!(w > 0.0)) { continue; }
            let nl = max(k_lambda[r] + soft_delta(k_vc[r], l_gap[i], k_lambda[r], w, dt), 0.0);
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
                delta = -(vn + restitution * c_vn_before[i]) / wnn;
            } else {
                delta = soft_delta(vn, c_gap[i], k_lambda[rn], wnn, dt);
            }
            let nl = max(k_lambda[rn] + delta, 0.0);
            apply_column(rows, rn, nl - k_lambda[rn]);
            k_lambda[rn] = nl;
            let r1 = rn + 1u;
            let r2 = rn + 2u;
            let w1 = k_w[r1 * rows + r1];
            let w2 = k_w[r2 * rows + r2];
            if (!(w1 > 0.0 && w2 > 0.0)) { continue; }
            var l1 = k_lambda[r1] - k_vc[r1] / w1;
            var l2 = k_lambda[r2] - k_vc[r2] / w2;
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
    let nbase = base_dofs();
    let ndof = nbase + NJ;
    var dang = vec3<f32>(0.0);
    var dlin = vec3<f32>(0.0);
    for (var r = 0u; r < rows; r++) {
        let l = k_lambda[r];
        if (l == 0.0) { continue; }
        if (nbase == 6u) {
            dang += l * vec3<f32>(k_cols[r * ndof], k_cols[r * ndof + 1u], k_cols[r * ndof + 2u]);
            dlin += l * vec3<f32>(k_cols[r * ndof + 3u], k_cols[r * ndof + 4u], k_cols[r * ndof + 5u]);
        }
        for (var j = 0u; j < NJ; j++) { s_qd[j] += l * k_cols[r * ndof + nbase + j]; }
    }
    s_vel = Motion(s_vel.ang + dang, s_vel.lin + dlin);
    for (var i = 0u; i < c_count; i++) {
        let d = c_dirs[i];
        k_forces[c_sphere[i]] = (d[0] * k_lambda[3u * i] + d[1] * k_lambda[3u * i + 1u] + d[2] * k_lambda[3u * i + 2u]) / dt;
    }
}
