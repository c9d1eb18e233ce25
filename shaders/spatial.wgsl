// Spatial algebra (Featherstone convention), mirrors src/physics/spatial.rs.
// Motion/force = (angular, linear); Pose = frame B in frame A: p_A = rot p_B + trans.

struct Motion { ang: vec3<f32>, lin: vec3<f32> }
struct Force { ang: vec3<f32>, lin: vec3<f32> }
struct Pose { rot: mat3x3<f32>, trans: vec3<f32> }
// Symmetric 6x6 inertia [[ang, cross], [cross^T, lin]].
struct Inertia6 { ang: mat3x3<f32>, cross: mat3x3<f32>, lin: mat3x3<f32> }

// NaN by its bits: a driver may fold `x == x` or `x != x`.
fn is_nan(x: f32) -> bool { return (bitcast<u32>(x) & 0x7fffffffu) > 0x7f800000u; }

fn motion_zero() -> Motion { return Motion(vec3<f32>(0.0), vec3<f32>(0.0)); }
fn force_zero() -> Force { return Force(vec3<f32>(0.0), vec3<f32>(0.0)); }
fn madd(a: Motion, b: Motion) -> Motion { return Motion(a.ang + b.ang, a.lin + b.lin); }
fn mscale(a: Motion, s: f32) -> Motion { return Motion(a.ang * s, a.lin * s); }
fn fadd(a: Force, b: Force) -> Force { return Force(a.ang + b.ang, a.lin + b.lin); }
fn fscale(a: Force, s: f32) -> Force { return Force(a.ang * s, a.lin * s); }
fn mdot(m: Motion, f: Force) -> f32 { return dot(m.ang, f.ang) + dot(m.lin, f.lin); }

fn skew(v: vec3<f32>) -> mat3x3<f32> {
    return mat3x3<f32>(vec3<f32>(0.0, v.z, -v.y), vec3<f32>(-v.z, 0.0, v.x), vec3<f32>(v.y, -v.x, 0.0));
}

fn outer(a: vec3<f32>, b: vec3<f32>) -> mat3x3<f32> {
    return mat3x3<f32>(a * b.x, a * b.y, a * b.z);
}

fn cross_motion(v: Motion, m: Motion) -> Motion {
    return Motion(cross(v.ang, m.ang), cross(v.ang, m.lin) + cross(v.lin, m.ang));
}

fn cross_force(v: Motion, f: Force) -> Force {
    return Force(cross(v.ang, f.ang) + cross(v.lin, f.lin), cross(v.ang, f.lin));
}

fn pose_then(a: Pose, b: Pose) -> Pose { return Pose(a.rot * b.rot, a.rot * b.trans + a.trans); }
fn pose_point(p: Pose, x: vec3<f32>) -> vec3<f32> { return p.rot * x + p.trans; }

fn motion_to_parent(p: Pose, m: Motion) -> Motion {
    let ang = p.rot * m.ang;
    return Motion(ang, p.rot * m.lin + cross(p.trans, ang));
}

fn motion_from_parent(p: Pose, m: Motion) -> Motion {
    let rt = transpose(p.rot);
    return Motion(rt * m.ang, rt * (m.lin - cross(p.trans, m.ang)));
}

fn force_to_parent(p: Pose, f: Force) -> Force {
    let lin = p.rot * f.lin;
    return Force(p.rot * f.ang + cross(p.trans, lin), lin);
}

fn inertia_to_parent(p: Pose, i: Inertia6) -> Inertia6 {
    let r = p.rot;
    let rt = transpose(r);
    let a = r * i.ang * rt;
    let b = r * i.cross * rt;
    let c = r * i.lin * rt;
    // Two products with [t]x instead of five (spatial.rs has the algebra).
    let e = skew_mul(p.trans, c);
    let f = mul_skew(b + e * 0.5, p.trans);
    return Inertia6(a - f - transpose(f), b + e, c);
}

// [v]x m, column by column.
fn skew_mul(v: vec3<f32>, m: mat3x3<f32>) -> mat3x3<f32> {
    return mat3x3<f32>(cross(v, m[0]), cross(v, m[1]), cross(v, m[2]));
}

// m [v]x.
fn mul_skew(m: mat3x3<f32>, v: vec3<f32>) -> mat3x3<f32> {
    return mat3x3<f32>(m[1] * v.z - m[2] * v.y, m[2] * v.x - m[0] * v.z, m[0] * v.y - m[1] * v.x);
}

fn inertia_add(a: Inertia6, b: Inertia6) -> Inertia6 {
    return Inertia6(a.ang + b.ang, a.cross + b.cross, a.lin + b.lin);
}

fn rigid_inertia(mass: f32, com: vec3<f32>, icom: mat3x3<f32>) -> Inertia6 {
    let cx = skew(com);
    return Inertia6(icom - mass * cx * cx, mass * cx, mat3x3<f32>(vec3<f32>(mass, 0.0, 0.0), vec3<f32>(0.0, mass, 0.0), vec3<f32>(0.0, 0.0, mass)));
}

fn inertia_mul(i: Inertia6, m: Motion) -> Force {
    return Force(i.ang * m.ang + i.cross * m.lin, transpose(i.cross) * m.ang + i.lin * m.lin);
}

fn inertia_sub_outer(i: Inertia6, u: Force, d: f32) -> Inertia6 {
    let inv = 1.0 / d;
    return Inertia6(i.ang - outer(u.ang, u.ang * inv), i.cross - outer(u.ang, u.lin * inv), i.lin - outer(u.lin, u.lin * inv));
}

// Quaternions as vec4 (x, y, z, w).
fn quat_to_mat(q: vec4<f32>) -> mat3x3<f32> {
    let x2 = q.x + q.x; let y2 = q.y + q.y; let z2 = q.z + q.z;
    let xx = q.x * x2; let xy = q.x * y2; let xz = q.x * z2;
    let yy = q.y * y2; let yz = q.y * z2; let zz = q.z * z2;
    let wx = q.w * x2; let wy = q.w * y2; let wz = q.w * z2;
    return mat3x3<f32>(
        vec3<f32>(1.0 - (yy + zz), xy + wz, xz - wy),
        vec3<f32>(xy - wz, 1.0 - (xx + zz), yz + wx),
        vec3<f32>(xz + wy, yz - wx, 1.0 - (xx + yy)));
}

fn quat_mul(a: vec4<f32>, b: vec4<f32>) -> vec4<f32> {
    return vec4<f32>(
        a.w * b.x + a.x * b.w + a.y * b.z - a.z * b.y,
        a.w * b.y - a.x * b.z + a.y * b.w + a.z * b.x,
        a.w * b.z + a.x * b.y - a.y * b.x + a.z * b.w,
        a.w * b.w - a.x * b.x - a.y * b.y - a.z * b.z);
}

fn quat_rotate(q: vec4<f32>, v: vec3<f32>) -> vec3<f32> { return quat_to_mat(q) * v; }

// Rotation by the vector v (axis * angle). Below 1e-2 rad (a base turning
// at 2 rad/s over 5 ms) sin(angle/2)/angle and cos(angle/2) by their series
// (dropped terms below 1e-11 relative): GPU sin/cos are accurate to an
// absolute, not relative, error, which at such angles is a large share of
// the rotation.
fn quat_from_scaled_axis(v: vec3<f32>) -> vec4<f32> {
    let a2 = dot(v, v);
    if (a2 < 1e-4) { return vec4<f32>(v * (0.5 - a2 / 48.0), 1.0 - a2 / 8.0 + a2 * a2 / 384.0); }
    let angle = sqrt(a2);
    let half = 0.5 * angle;
    return vec4<f32>(v * (sin(half) / angle), cos(half));
}

fn axis_angle_mat(axis: vec3<f32>, angle: f32) -> mat3x3<f32> {
    let s = sin(angle);
    let c = cos(angle);
    let t = 1.0 - c;
    let a = axis;
    return mat3x3<f32>(
        vec3<f32>(t * a.x * a.x + c, t * a.x * a.y + s * a.z, t * a.x * a.z - s * a.y),
        vec3<f32>(t * a.x * a.y - s * a.z, t * a.y * a.y + c, t * a.y * a.z + s * a.x),
        vec3<f32>(t * a.x * a.z + s * a.y, t * a.y * a.z - s * a.x, t * a.z * a.z + c));
}
