// Articulated-body algorithm with a floating base and its impulse response,
// mirrors src/physics/aba.rs (same passes, same gravity trick).

#include "kinematics.wgsl"

// This env's mass scale per body, shift of the base's centre of mass, and
// payload (mass, then position in the base frame): body_inertia(i) builds
// a body's inertia from them and the model where ABA needs it, instead of
// keeping NB inertias (27 words each) per invocation.
var<private> w_link_scale: array<f32, NB>;
var<private> w_com: vec3<f32>;
var<private> w_payload: vec4<f32>;
var<private> w_bias_acc: array<Motion, NB>;
// The backward pass's sums of the children's articulated inertias and
// bias forces, each body's (with its own first) in slot ACC_SLOT[i] from
// its first child's turn to its own (GpuLayout::wgsl_tables): NACC slots,
// not one per body.
var<private> w_acc_ia: array<Inertia6, NACC>;
var<private> w_acc_p: array<Force, NACC>;
var<private> w_u_col: array<Force, NB>;
var<private> w_d_inv: array<f32, NB>;
var<private> w_u: array<f32, NB>;
var<private> w_chol: array<f32, 36>;
var<private> w_resp_force: array<Force, NB>;
var<private> w_resp_vel: array<Motion, NB>;
var<private> w_base_acc: Motion;
var<private> w_qdd: array<f32, NJA>;
var<private> w_tau: array<f32, NJA>;
var<private> w_implicit: array<f32, NJA>;

// Factor the base articulated inertia into w_chol (lower, row-major, with
// 1 / L_jj on the diagonal so solves multiply).
fn cholesky6(i: Inertia6) -> bool {
    var m: array<f32, 36>;
    #unroll r in 0..3
    #unroll c in 0..3
        m[$r * 6u + $c] = i.ang[$c][$r];
        m[$r * 6u + $c + 3u] = i.cross[$c][$r];
        m[($r + 3u) * 6u + $c] = i.cross[$r][$c];
        m[($r + 3u) * 6u + $c + 3u] = i.lin[$c][$r];
    #end
    #end
    var ok = true;
    #unroll j in 0..6
        var d = m[$j * 6u + $j];
        #unroll k in 0..$j
            d -= w_chol[$j * 6u + $k] * w_chol[$j * 6u + $k];
        #end
        ok = ok && d > 0.0;
        let inv = 1.0 / sqrt(d);
        w_chol[$j * 6u + $j] = inv;
        #unroll r in $j + 1..6
            var s = m[$r * 6u + $j];
            #unroll k in 0..$j
                s -= w_chol[$r * 6u + $k] * w_chol[$j * 6u + $k];
            #end
            w_chol[$r * 6u + $j] = s * inv;
        #end
    #end
    return ok;
}

// y = L^-1 f for the factor I = L L^T in w_chol (the forward half of a
// solve).
fn chol_forward(f: Force) -> array<f32, 6> {
    let b = array<f32, 6>(f.ang.x, f.ang.y, f.ang.z, f.lin.x, f.lin.y, f.lin.z);
    var y: array<f32, 6>;
    #unroll i in 0..6
        var s = b[$i];
        #unroll k in 0..$i
            s -= w_chol[$i * 6u + $k] * y[$k];
        #end
        y[$i] = s * w_chol[$i * 6u + $i];
    #end
    return y;
}

// Solve I a = f with the factor in w_chol.
fn chol_solve(f: Force) -> Motion {
    let y = chol_forward(f);
    var x: array<f32, 6>;
    // Rows 5 down to 0: row 5 - ii.
    #unroll ii in 0..6
        var s = y[5u - $ii];
        #unroll k in 6 - $ii..6
            s -= w_chol[$k * 6u + 5u - $ii] * x[$k];
        #end
        x[5u - $ii] = s * w_chol[(5u - $ii) * 6u + 5u - $ii];
    #end
    return Motion(vec3<f32>(x[0], x[1], x[2]), vec3<f32>(x[3], x[4], x[5]));
}

// The inertias of one env (mirrors stepper.rs env_inertias): every body
// scaled by `scale` and by its own per-body scale (env parameter rows
// E_LINK_SCALE + i), the base's centre of mass shifted by `com`, plus a
// point payload (mass, position) on the base.
fn env_inertias(env: u32, n: u32, scale: f32, com: vec3<f32>, payload_mass: f32, payload_pos: vec3<f32>) {
    #unroll i in 0..NB
        w_link_scale[$i] = scale * env_params[(E_LINK_SCALE + $i) * n + env];
    #end
    w_com = com;
    w_payload = vec4<f32>(payload_mass, payload_pos);
}

// Body i's spatial inertia in its own frame for this env.
fn body_inertia(i: u32) -> Inertia6 {
    let o = i * B_STRIDE;
    let s = w_link_scale[i];
    var c = mv3(o + B_COM);
    if (i == 0u) { c += w_com; }
    let ri = rigid_inertia(model_at(o + B_MASS) * s, c, mm3(o + B_ICOM) * s);
    if (i == 0u && w_payload.x != 0.0) {
        return inertia_add(ri, rigid_inertia(w_payload.x, w_payload.yzw, mat3x3<f32>()));
    }
    return ri;
}

// Body i as a rigid body: its inertia and its bias force v x* I v.
struct Articulated { ia: Inertia6, p: Force }

fn rigid_articulated(i: u32) -> Articulated {
    let ri = body_inertia(i);
    let v = w_vel[i];
    return Articulated(ri, cross_force(v, inertia_mul(ri, v)));
}

// Body i's articulated inertia and bias force once its children are
// summed (in its slot; a leaf's are its own).
fn articulated(i: u32) -> Articulated {
    if (ACC_SLOT[i] < 0) { return rigid_articulated(i); }
    let k = u32(ACC_SLOT[i]);
    return Articulated(w_acc_ia[k], w_acc_p[k]);
}

// Add body i's contribution (articulated inertia ia_a and bias force pa
// in its parent's frame) into its parent's slot, which the first child
// starts from the parent's own.
fn add_to_parent(i: u32, ia: Inertia6, p: Force) {
    let k = u32(ACC_SLOT[body_parent(i)]);
    if (ACC_OPEN[i] != 0u) {
        let own = rigid_articulated(body_parent(i));
        w_acc_ia[k] = own.ia;
        w_acc_p[k] = own.p;
    }
    w_acc_ia[k] = inertia_add(w_acc_ia[k], ia);
    w_acc_p[k] = fadd(w_acc_p[k], p);
}

// Forward dynamics for w_tau, w_implicit; writes w_base_acc and w_qdd.
fn aba(gravity: vec3<f32>) -> bool {
    update_kinematics();
    w_bias_acc[0] = motion_zero();
    #unroll i in 1..NB
        w_bias_acc[$i] = cross_motion(w_vel[$i], joint_motion($i, s_qd[$i - 1u]));
    #end
    // Bodies NB - 1 down to 1: body NB - ii.
    #unroll ii in 1..NB
        let i = NB - $ii;
        let s = joint_axis(i);
        let a = articulated(i);
        let ia = a.ia;
        let u_col = Force(ia.ang * s, transpose(ia.cross) * s);
        let d = dot(s, u_col.ang) + bf(i, B_ARMATURE) + w_implicit[i - 1u];
        let d_inv = 1.0 / d;
        let u = w_tau[i - 1u] - dot(s, a.p.ang);
        w_u_col[i] = u_col;
        w_d_inv[i] = d_inv;
        w_u[i] = u;
        let ia_a = inertia_sub_outer(ia, u_col, d);
        let pa = fadd(fadd(a.p, inertia_mul(ia_a, w_bias_acc[i])), fscale(u_col, u * d_inv));
        let up = w_pose_up[i];
        add_to_parent(i, inertia_to_parent(up, ia_a), force_to_parent(up, pa));
    #end
    let base = articulated(0u);
    let g_base = Motion(vec3<f32>(0.0), transpose(w_pose_world[0].rot) * gravity);
    var ok = true;
    var a0 = mscale(g_base, -1.0);
    if (!fixed_base()) {
        ok = cholesky6(base.ia);
        a0 = chol_solve(fscale(base.p, -1.0));
    }
    w_bias_acc[0] = a0;
    #unroll i in 1..NB
        let p = body_parent($i);
        let a = madd(motion_from_parent(w_pose_up[$i], w_bias_acc[p]), w_bias_acc[$i]);
        let qdd = (w_u[$i] - mdot(a, w_u_col[$i])) * w_d_inv[$i];
        w_qdd[$i - 1u] = qdd;
        w_bias_acc[$i] = madd(a, joint_motion($i, qdd));
    #end
    w_base_acc = madd(a0, g_base);
    if (fixed_base()) { w_base_acc = motion_zero(); }
    return ok;
}

// Velocity change M^-1 J^T f of the impulses in w_resp_force (spatial,
// body coordinates, negated as ABA biases: w_resp_force[i] = -f_i) and
// w_resp_tau (joint impulses on each body's joint); the backward pass sums
// into w_resp_force, so clear_impulses() both before the next response.
// The impulses act on `body` and its ancestors only (NB: on any body), so
// the backward pass walks that path alone (elsewhere the bias is zero).
// Returns the base change; writes the twist changes of bodies `first` until
// `end` (a range whose bodies' parents are the base or in the range) into
// w_resp_vel and their joint-rate changes into w_dqd, with the base moving
// or, when `hold_base`, held still (each branch's own part, see
// AbaWorkspace::impulse_responses_base_held; the base change is then not
// solved for, and reads zero). w_resp_force[0] is then the impulses' bias
// at the base (see AbaWorkspace::base_bias).
var<private> w_dqd: array<f32, NJA>;
var<private> w_resp_tau: array<f32, NB>;

fn impulse_response(body: u32, first: u32, end: u32, hold_base: bool) -> Motion {
    #unroll ii in 1..NB
        let i = NB - $ii;
        if (body == NB || on_path(body, i)) {
            let s = joint_axis(i);
            let p = w_resp_force[i];
            let u = w_resp_tau[i] - dot(s, p.ang);
            w_u[i] = u;
            let pa = fadd(p, fscale(w_u_col[i], u * w_d_inv[i]));
            let par = body_parent(i);
            w_resp_force[par] = fadd(w_resp_force[par], force_to_parent(w_pose_up[i], pa));
        } else {
            w_u[i] = 0.0;
        }
    #end
    var a0 = motion_zero();
    if (!fixed_base() && !hold_base) { a0 = chol_solve(fscale(w_resp_force[0], -1.0)); }
    w_resp_vel[0] = a0;
    #unroll i in 1..NB
        if ($i >= first && $i < end) {
            let par = body_parent($i);
            let a = motion_from_parent(w_pose_up[$i], w_resp_vel[par]);
            let qdd = (w_u[$i] - mdot(a, w_u_col[$i])) * w_d_inv[$i];
            w_dqd[$i - 1u] = qdd;
            w_resp_vel[$i] = madd(a, joint_motion($i, qdd));
        }
    #end
    return a0;
}

// Clear the impulse inputs of impulse_response.
fn clear_impulses() {
    #unroll i in 0..NB
        w_resp_force[$i] = force_zero();
        w_resp_tau[$i] = 0.0;
    #end
}
