//! Sphere–heightfield contacts and joint position limits, solved together as
//! velocity-level soft unilateral constraints.
//!
//! Per substep: find spheres within `margin` of the terrain and joints within
//! `joint_limit_margin` of a limit; build the Delassus matrix
//! `W = J M⁻¹ Jᵀ` (rows in contact frames: normal, two tangents) in its
//! base-coupled form `W = −Qᵀ DV + blockdiag(W_leg)`: every row `r` keeps the
//! bias `q_r` its unit impulse leaves at the base and the base velocity
//! change `dv_r = −S⁻¹ q_r` it causes (`S` the base's articulated inertia,
//! see [`AbaWorkspace::base_bias`]), and each leg (a branch of the tree) a
//! small dense block of its own rows' responses with the base held — all
//! from unit-impulse responses that reuse the substep's ABA factorisation
//! and walk only their own leg. The impulses are solved by projected
//! Gauss–Seidel against the leg blocks and one 6-vector, the base velocity
//! change so far — normal rows softened as a spring–damper of natural
//! frequency `stiffness_hz` and damping ratio `damping_ratio` (the "soft
//! step" of Box2D v3), friction projected onto the Coulomb cone, limit rows
//! softened like normal rows — and `M⁻¹ Jᵀ λ` is applied as a velocity
//! change (one more response, of all impulses).
//!
//! [`ContactSolver`] solves one env; [`ContactLanes`] solves 8 side by side
//! (the CPU stepper's), from the same detection ([`sphere_contact`],
//! [`limit_row`]), responses and row math, and is tested against it bit
//! for bit.

use std::ops::Range;

use glam::{Vec3, Vec3A};

use super::aba::AbaWorkspace;
use super::contact_params::ContactParams;
use super::kinematics::Kinematics;
use crate::model::{ContactSphere, RobotModel};
use crate::spatial::{Force, Matrix3, Motion, Real, Vector3};
use crate::terrain::Heightfield;

/// One active contact row triple (normal, tangent 1, tangent 2).
#[derive(Clone, Copy, Debug, Default)]
struct ActiveContact {
    sphere: usize,
    body: usize,
    /// Gap along the normal (m), negative when penetrating.
    gap: f32,
    /// World directions: normal, tangent, tangent.
    dirs: [Vec3; 3],
    /// Unit impulse along each direction as a body-coordinate spatial force.
    jac: [Force; 3],
    /// Normal velocity before the step (m/s), for restitution.
    vn_before: f32,
}

/// One active joint-limit row.
#[derive(Clone, Copy, Debug, Default)]
struct ActiveLimit {
    joint: usize,
    /// +1 at the lower limit (`q̇ ≥ …`), −1 at the upper limit.
    sign: f32,
    /// Distance to the limit (rad), negative when past it.
    gap: f32,
}

/// The rows of one leg (one branch of the tree; the base's own rows form a
/// group too, whose block is zero) and where its block lies.
#[derive(Clone, Copy, Debug, Default)]
struct RowGroup {
    /// First body of the branch (0 for the base).
    branch: usize,
    /// First entry of this group in [`ContactSolver::group_rows`].
    start: usize,
    /// Rows in the group.
    len: usize,
    /// Offset of its `[len × len]` column-major block in
    /// [`ContactSolver::w_leg`].
    offset: usize,
}

/// Reusable contact workspace for one env at a time.
#[derive(Clone, Debug, Default)]
pub struct ContactSolver {
    active: Vec<ActiveContact>,
    limits: Vec<ActiveLimit>,
    /// Each body's branch, `[num_bodies]` ([`RobotModel::branches`]).
    branches: Vec<Range<usize>>,
    /// The row groups, one per leg with active rows.
    groups: Vec<RowGroup>,
    /// Rows ordered by group, `[rows]`.
    group_rows: Vec<usize>,
    /// Group of each row, `[rows]`.
    row_group: Vec<usize>,
    /// Position of each row in its group, `[rows]`.
    row_slot: Vec<usize>,
    /// The leg blocks: entry `(r2, r)` of a group's block is row `r2`'s
    /// velocity gain from a unit impulse on row `r` with the base held.
    w_leg: Vec<f32>,
    /// Base velocity change of each row's unit impulse, `[rows]`.
    row_dv: Vec<Motion>,
    /// Bias at the base of each row's unit impulse, `[rows]`.
    row_bias: Vec<Force>,
    /// `W_rr` of each row, `[rows]`.
    diag: Vec<f32>,
    /// `1 / W_rr` of each row, `[rows]`.
    inv_w: Vec<f32>,
    lambda: Vec<f32>,
    /// Each row's velocity without the base coupling: the free velocity
    /// plus its leg block's share of the impulses so far, `[rows]`.
    v_leg: Vec<f32>,
    /// Base velocity change of the impulses so far (base coordinates).
    base_dv: Motion,
    vel: Vec<Motion>,
    /// Joint-rate changes of a contact's three responses, `[num_joints]`.
    dqd3: Vec<[f32; 3]>,
    /// Joint-rate changes of a limit row's or of the final response,
    /// `[num_joints]`.
    dqd1: Vec<[f32; 1]>,
    /// The solved impulses as ABA inputs: per contact, per limit.
    impulses: Vec<(usize, [Force; 1])>,
    joint_impulses: Vec<(usize, [f32; 1])>,
}

impl ContactSolver {
    /// Workspace sized for `model`.
    pub fn new(model: &RobotModel) -> Self {
        Self {
            vel: vec![Motion::ZERO; model.num_bodies()],
            dqd3: vec![[0.0; 3]; model.num_joints()],
            dqd1: vec![[0.0]; model.num_joints()],
            branches: model.branches(),
            ..Default::default()
        }
    }

    /// Resolve contacts and joint limits on the free-motion velocity
    /// `(base_vel, qd)` in place, at joint angles `q`. `ws` holds the ABA of
    /// this substep (placements, pre-step velocities and factorisation).
    /// Writes the world contact force (N) of every sphere into `force_world`
    /// (`[num_contacts]`). Returns false if a response was not finite.
    /// The same as [`Self::prepare`], [`Self::gauss_seidel`] and
    /// [`Self::finish`] in turn.
    #[allow(clippy::too_many_arguments)]
    pub fn solve(
        &mut self,
        model: &RobotModel,
        ws: &mut AbaWorkspace,
        terrain: &Heightfield,
        params: &ContactParams,
        friction: f32,
        restitution: f32,
        dt: f32,
        q: &[f32],
        base_vel: &mut Motion,
        qd: &mut [f32],
        force_world: &mut [Vec3],
    ) -> bool {
        let mut ok = self.prepare(model, ws, terrain, params, q, base_vel, qd, force_world);
        self.gauss_seidel(params, friction, restitution, dt);
        ok &= self.finish(model, ws, dt, base_vel, qd, force_world);
        ok
    }

    /// The solve up to its sweeps: zero `force_world`, detect the active
    /// contacts and limits, build the base-coupled Delassus factors and the
    /// rows' free velocities, impulses zero. Returns false if a response
    /// was not finite.
    #[allow(clippy::too_many_arguments)]
    pub fn prepare(
        &mut self,
        model: &RobotModel,
        ws: &mut AbaWorkspace,
        terrain: &Heightfield,
        params: &ContactParams,
        q: &[f32],
        base_vel: &Motion,
        qd: &[f32],
        force_world: &mut [Vec3],
    ) -> bool {
        self.detect_rows(model, ws, terrain, params, q, force_world);
        let rows = self.rows();
        if rows == 0 {
            return true;
        }
        self.group_rows();
        let ok = self.build_blocks(model, ws);
        ws.kin.velocities_for(model, base_vel, qd, &mut self.vel);
        self.v_leg.clear();
        for c in &self.active {
            for d in 0..3 {
                self.v_leg.push(self.vel[c.body].dot(&c.jac[d]));
            }
        }
        for l in &self.limits {
            self.v_leg.push(l.sign * qd[l.joint]);
        }
        self.base_dv = Motion::ZERO;
        ok
    }

    /// The first part of [`Self::prepare`]: zero `force_world`, detect the
    /// active contacts (on the placements and velocities of `ws.kin`) and
    /// limits (at joint angles `q`), impulses zero.
    fn detect_rows(
        &mut self,
        model: &RobotModel,
        ws: &AbaWorkspace,
        terrain: &Heightfield,
        params: &ContactParams,
        q: &[f32],
        force_world: &mut [Vec3],
    ) {
        force_world.iter_mut().for_each(|f| *f = Vec3::ZERO);
        self.detect(model, ws, terrain, params);
        self.detect_limits(model, params, q);
        self.lambda.clear();
        self.lambda.resize(self.rows(), 0.0);
    }

    /// The solve after its sweeps: apply the impulses to `(base_vel, qd)`
    /// and write each sphere's world force (N) into `force_world`. Returns
    /// false if the response was not finite.
    pub fn finish(
        &mut self,
        model: &RobotModel,
        ws: &mut AbaWorkspace,
        dt: f32,
        base_vel: &mut Motion,
        qd: &mut [f32],
        force_world: &mut [Vec3],
    ) -> bool {
        if self.rows() == 0 {
            return true;
        }
        let ok = self.apply_impulses(model, ws, base_vel, qd);
        self.write_forces(dt, force_world);
        ok
    }

    /// Each active sphere's world contact force (N) of the solved impulses
    /// over a step `dt` into `force_world` (`[num_contacts]`; the others
    /// keep the zero [`Self::prepare`] wrote).
    pub fn write_forces(&self, dt: f32, force_world: &mut [Vec3]) {
        for (i, c) in self.active.iter().enumerate() {
            let l = &self.lambda[3 * i..3 * i + 3];
            force_world[c.sphere] = (c.dirs[0] * l[0] + c.dirs[1] * l[1] + c.dirs[2] * l[2]) / dt;
        }
    }

    /// The solved impulse of active contact `i` as a spatial force on its
    /// body (body coordinates).
    #[inline]
    fn contact_impulse(&self, i: usize) -> Force {
        let (c, l) = (&self.active[i], &self.lambda[3 * i..3 * i + 3]);
        c.jac[0].scale(l[0]) + c.jac[1].scale(l[1]) + c.jac[2].scale(l[2])
    }

    /// Active rows: three per active contact, one per active limit.
    pub fn rows(&self) -> usize {
        3 * self.active.len() + self.limits.len()
    }

    /// Spheres within `margin` of the terrain, with their contact frames.
    fn detect(
        &mut self,
        model: &RobotModel,
        ws: &AbaWorkspace,
        terrain: &Heightfield,
        params: &ContactParams,
    ) {
        self.active.clear();
        for (si, s) in model.contacts.iter().enumerate() {
            let c = sphere_contact(s, &ws.kin, terrain, params.margin);
            if !c.active {
                continue;
            }
            self.active.push(ActiveContact {
                sphere: si,
                body: s.body,
                gap: c.gap,
                dirs: c.dirs.map(Vec3::from),
                jac: c.jac,
                vn_before: c.vn_before,
            });
        }
    }

    /// Joints within `joint_limit_margin` of a finite limit.
    fn detect_limits(&mut self, model: &RobotModel, params: &ContactParams, q: &[f32]) {
        self.limits.clear();
        if !params.joint_limits {
            return;
        }
        for (j, jt) in model.joints.iter().enumerate() {
            let (sign, gap) = limit_row(q[j], jt.lower, jt.upper, params.joint_limit_margin);
            if sign != 0.0 {
                self.limits.push(ActiveLimit {
                    joint: j,
                    sign,
                    gap,
                });
            }
        }
    }

    /// The body a row acts on (a contact's body, a limit joint's child).
    fn row_body(&self, r: usize) -> usize {
        let nc = 3 * self.active.len();
        if r < nc {
            self.active[r / 3].body
        } else {
            self.limits[r - nc].joint + 1
        }
    }

    /// Group the rows by leg (groups in order of first row, rows in row
    /// order within a group) and lay out the zeroed leg blocks.
    fn group_rows(&mut self) {
        let rows = 3 * self.active.len() + self.limits.len();
        self.groups.clear();
        self.row_group.clear();
        for r in 0..rows {
            let branch = self.branches[self.row_body(r)].start;
            let g = match self.groups.iter().position(|g| g.branch == branch) {
                Some(g) => g,
                None => {
                    self.groups.push(RowGroup {
                        branch,
                        ..Default::default()
                    });
                    self.groups.len() - 1
                }
            };
            self.groups[g].len += 1;
            self.row_group.push(g);
        }
        let (mut start, mut offset) = (0, 0);
        for g in &mut self.groups {
            (g.start, g.offset) = (start, offset);
            start += g.len;
            offset += g.len * g.len;
            g.len = 0;
        }
        self.group_rows.resize(rows, 0);
        self.row_slot.resize(rows, 0);
        for r in 0..rows {
            let g = &mut self.groups[self.row_group[r]];
            self.row_slot[r] = g.len;
            self.group_rows[g.start + g.len] = r;
            g.len += 1;
        }
        self.w_leg.clear();
        self.w_leg.resize(offset, 0.0);
    }

    /// Every row's base bias and base change, and the leg blocks: one
    /// response per contact (its three directions at once) and per limit,
    /// each through its own leg with the base held. `W_rr` follows as the
    /// block's diagonal entry plus the base coupling `−q_r · dv_r`.
    fn build_blocks(&mut self, model: &RobotModel, ws: &mut AbaWorkspace) -> bool {
        let nc = 3 * self.active.len();
        let rows = nc + self.limits.len();
        self.row_dv.resize(rows, Motion::ZERO);
        self.row_bias.resize(rows, Force::ZERO);
        let mut ok = true;
        for i in 0..self.active.len() {
            let c = self.active[i];
            let mut dv = [Motion::ZERO; 3];
            let forward = self.branches[c.body].clone();
            let imp = [(c.body, c.jac)];
            ok &=
                ws.impulse_responses_base_held(model, &imp, &[], forward, &mut dv, &mut self.dqd3);
            let dqd = std::mem::take(&mut self.dqd3);
            for (k, dv) in dv.iter().enumerate() {
                self.store_row(ws, 3 * i + k, *dv, ws.base_bias(k), k, |j| dqd[j][k]);
            }
            self.dqd3 = dqd;
        }
        for i in 0..self.limits.len() {
            let l = self.limits[i];
            let mut dv = [Motion::ZERO];
            let forward = self.branches[l.joint + 1].clone();
            let imp = [(l.joint, [l.sign])];
            ok &=
                ws.impulse_responses_base_held(model, &[], &imp, forward, &mut dv, &mut self.dqd1);
            let dqd = std::mem::take(&mut self.dqd1);
            self.store_row(ws, nc + i, dv[0], ws.base_bias(0), 0, |j| dqd[j][0]);
            self.dqd1 = dqd;
        }
        self.diag.clear();
        self.inv_w.clear();
        for r in 0..rows {
            let g = &self.groups[self.row_group[r]];
            let own = self.w_leg[g.offset + (g.len + 1) * self.row_slot[r]];
            let w = own - self.row_dv[r].dot(&self.row_bias[r]);
            self.diag.push(w);
            self.inv_w.push(1.0 / w);
        }
        ok
    }

    /// Row `r`'s base change `dv` and bias `bias`, and its column of the leg
    /// block from response `k` of the last base-held impulse responses
    /// (`rate(j)`: joint `j`'s rate change in that response).
    fn store_row(
        &mut self,
        ws: &AbaWorkspace,
        r: usize,
        dv: Motion,
        bias: Force,
        k: usize,
        rate: impl Fn(usize) -> f32,
    ) {
        let nc = 3 * self.active.len();
        self.row_dv[r] = dv;
        self.row_bias[r] = bias;
        let g = self.groups[self.row_group[r]];
        let col = g.offset + self.row_slot[r] * g.len;
        let members = &self.group_rows[g.start..g.start + g.len];
        for (w, &r2) in self.w_leg[col..col + g.len].iter_mut().zip(members) {
            *w = if r2 < nc {
                let c2 = &self.active[r2 / 3];
                ws.resp_vel[c2.body][k].dot(&c2.jac[r2 % 3])
            } else {
                let l2 = &self.limits[r2 - nc];
                l2.sign * rate(l2.joint)
            };
        }
    }

    /// Row `r`'s velocity under the impulses so far: its leg's part and the
    /// base coupling.
    #[inline]
    fn row_velocity(&self, r: usize) -> f32 {
        self.v_leg[r] - self.base_dv.dot(&self.row_bias[r])
    }

    /// Set row `r`'s impulse to `new`: the base change and the velocities
    /// of the rows of its leg follow (`W` times the change, factored).
    #[inline]
    fn set_impulse(&mut self, r: usize, new: f32) {
        let delta = new - self.lambda[r];
        self.lambda[r] = new;
        if delta == 0.0 {
            return;
        }
        self.base_dv += self.row_dv[r].scale(delta);
        let g = self.groups[self.row_group[r]];
        let col = g.offset + self.row_slot[r] * g.len;
        let members = &self.group_rows[g.start..g.start + g.len];
        for (w, &r2) in self.w_leg[col..col + g.len].iter().zip(members) {
            self.v_leg[r2] += w * delta;
        }
    }

    /// Apply the solved impulses: `(base_vel, qd) += M⁻¹ Jᵀ λ`, one
    /// response of all of them at once.
    fn apply_impulses(
        &mut self,
        model: &RobotModel,
        ws: &mut AbaWorkspace,
        base_vel: &mut Motion,
        qd: &mut [f32],
    ) -> bool {
        self.impulses.clear();
        for i in 0..self.active.len() {
            self.impulses
                .push((self.active[i].body, [self.contact_impulse(i)]));
        }
        let nc = 3 * self.active.len();
        self.joint_impulses.clear();
        for (l, lambda) in self.limits.iter().zip(&self.lambda[nc..]) {
            self.joint_impulses.push((l.joint, [l.sign * lambda]));
        }
        let mut dv = [Motion::ZERO];
        let all = 1..model.num_bodies();
        let ok = ws.impulse_responses(
            model,
            &self.impulses,
            &self.joint_impulses,
            all,
            &mut dv,
            &mut self.dqd1,
        );
        *base_vel += dv[0];
        qd.iter_mut().zip(&self.dqd1).for_each(|(q, d)| *q += d[0]);
        ok
    }

    /// Projected Gauss–Seidel on `v + W λ` with soft normal rows and the
    /// friction cone `|λ_t| ≤ μ λ_n`: limit rows, then each contact's
    /// normal and its two tangents at once. Runs on the state
    /// [`Self::prepare`] left.
    pub fn gauss_seidel(&mut self, p: &ContactParams, mu: f32, restitution: f32, dt: f32) {
        let nc = 3 * self.active.len();
        let step = SoftStep::new(p, dt);
        for _ in 0..p.iterations {
            for i in 0..self.limits.len() {
                let r = nc + i;
                if !(self.diag[r] > 0.0) {
                    continue;
                }
                let (v, lambda) = (self.row_velocity(r), self.lambda[r]);
                let new = step.limit(v, lambda, self.limits[i].gap, self.inv_w[r]);
                self.set_impulse(r, new);
            }
            for i in 0..self.active.len() {
                let c = self.active[i];
                let rn = 3 * i;
                if !(self.diag[rn] > 0.0) {
                    continue;
                }
                let (vn, lambda) = (self.row_velocity(rn), self.lambda[rn]);
                let contact = [c.gap, c.vn_before, restitution];
                let new = step.normal(vn, lambda, contact, self.inv_w[rn]);
                self.set_impulse(rn, new);
                let (r1, r2) = (rn + 1, rn + 2);
                if !(self.diag[r1] > 0.0 && self.diag[r2] > 0.0) {
                    continue;
                }
                let t1 = [self.lambda[r1], self.row_velocity(r1), self.inv_w[r1]];
                let t2 = [self.lambda[r2], self.row_velocity(r2), self.inv_w[r2]];
                let (l1, l2) = friction_cone(t1, t2, mu * new);
                self.set_impulse(r1, l1);
                self.set_impulse(r2, l2);
            }
        }
    }
}

/// A contact sphere against the terrain, for one env or one env per lane.
#[derive(Clone, Copy, Debug)]
pub struct SphereContact<V: Vector3> {
    /// Where the sphere is within the contact margin of the terrain.
    pub active: <V::Scalar as Real>::Mask,
    /// Gap along the normal (m), negative when penetrating.
    pub gap: V::Scalar,
    /// World directions: the terrain normal, tangent, tangent.
    pub dirs: [V; 3],
    /// Unit impulse along each direction as a body-coordinate spatial force.
    pub jac: [Force<V>; 3],
    /// Normal velocity before the step (m/s), for restitution.
    pub vn_before: V::Scalar,
}

/// Sphere `s` against `terrain` at the placements and twists `kin`, with
/// contact margin `margin` (m): its gap, contact frame (the normal, and a
/// tangent from the world x axis, or y where the normal is within
/// `acos 0.9` of x) and Jacobian. Branch-free, glam's operations in
/// glam's order, so a lane gets one env's bits.
pub fn sphere_contact<V: Vector3>(
    s: &ContactSphere,
    kin: &Kinematics<V>,
    terrain: &Heightfield,
    margin: f32,
) -> SphereContact<V> {
    let r = |x: f32| V::Scalar::splat(x);
    let pose = &kin.pose_world[s.body];
    let center = pose.rot * V::splat(s.center.into()) + pose.trans;
    let [cx, cy, cz] = center.xyz();
    let (h, [nx, ny, nz]) = terrain.height_and_normal_of(cx, cy);
    let gap = nz * (cz - h) - r(s.radius);
    let n = V::new(nx, ny, nz);
    let rot_t = pose.rot.transpose();
    let p_body = V::splat(s.center.into()) - (rot_t * n) * r(s.radius);
    let tangent = |axis: Vec3A, along| normalize(V::splat(axis) - n * along);
    let t1 = V::select(
        nx.abs().lt(r(0.9)),
        tangent(Vec3A::X, nx),
        tangent(Vec3A::Y, ny),
    );
    let dirs = [n, t1, n.cross(t1)];
    let jac = dirs.map(|d| {
        let f = rot_t * d;
        Force {
            ang: p_body.cross(f),
            lin: f,
        }
    });
    SphereContact {
        active: !gap.ge(r(margin)),
        gap,
        dirs,
        jac,
        vn_before: kin.vel[s.body].dot(&jac[0]),
    }
}

/// `v / |v|` as glam's `normalize` (times the reciprocal of the length).
#[inline(always)]
fn normalize<V: Vector3>(v: V) -> V {
    v * (V::Scalar::splat(1.0) / v.dot(v).sqrt())
}

/// A joint's limit row at angle `q` with limits `[lower, upper]` (rad)
/// and margin `margin`: `(sign, gap)`, sign +1 within the margin of the
/// lower limit, −1 of the upper, 0 (no row) elsewhere; the gap to that
/// limit (rad).
#[inline]
pub fn limit_row<R: Real>(q: R, lower: f32, upper: f32, margin: f32) -> (R, R) {
    let (lo, hi) = (q - R::splat(lower), R::splat(upper) - q);
    let margin = R::splat(margin);
    let at_lower = lo.lt(margin);
    let at_upper = !at_lower & hi.lt(margin);
    let sign = R::select(at_upper, R::splat(-1.0), R::splat(0.0));
    (
        R::select(at_lower, R::splat(1.0), sign),
        R::select(at_lower, lo, hi),
    )
}

/// The soft step's constants for one physics step: a unilateral row of
/// gap `g` and velocity `v` is pushed towards `v = −g / dt` when open, and
/// as a spring–damper of natural frequency `stiffness_hz` and damping ratio
/// `damping_ratio` when penetrating (Box2D v3's soft step). The row math of
/// every Gauss–Seidel sweep, scalar and over env lanes
/// ([`ContactLanes`]), is these functions.
#[derive(Clone, Copy, Debug)]
pub struct SoftStep {
    dt: f32,
    bias_rate: f32,
    mass_scale: f32,
    impulse_scale: f32,
    max_push_velocity: f32,
    restitution_threshold: f32,
}

impl SoftStep {
    /// The constants of `p` at step `dt` (s).
    pub fn new(p: &ContactParams, dt: f32) -> Self {
        let omega = 2.0 * std::f32::consts::PI * p.stiffness_hz;
        let zeta = p.damping_ratio;
        let hw = dt * omega;
        let denom = 1.0 + hw * (2.0 * zeta + hw);
        Self {
            dt,
            bias_rate: omega / (2.0 * zeta + hw),
            mass_scale: hw * (2.0 * zeta + hw) / denom,
            impulse_scale: 1.0 / denom,
            max_push_velocity: p.max_push_velocity,
            restitution_threshold: p.restitution_threshold,
        }
    }

    /// Impulse change of a soft row at velocity `v`, gap `gap` (m or rad),
    /// impulse so far `lambda`, `inv_w = 1 / W_rr`.
    #[inline(always)]
    fn soft<R: Real>(&self, v: R, gap: R, lambda: R, inv_w: R) -> R {
        let open = -(v + gap / R::splat(self.dt)) * inv_w;
        let bias = (R::splat(self.bias_rate) * gap).max(R::splat(-self.max_push_velocity));
        let closed =
            R::splat(-self.mass_scale) * (v + bias) * inv_w - R::splat(self.impulse_scale) * lambda;
        R::select(gap.gt(R::splat(0.0)), open, closed)
    }

    /// A joint-limit row's new impulse (N·m·s, ≥ 0).
    #[inline(always)]
    pub fn limit<R: Real>(&self, v: R, lambda: R, gap: R, inv_w: R) -> R {
        (lambda + self.soft(v, gap, lambda, inv_w)).max(R::splat(0.0))
    }

    /// A contact normal's new impulse (N·s, ≥ 0) at normal velocity `vn`
    /// for `[gap, vn_before, restitution]` (m, m/s, 1): a penetrating
    /// contact that approached faster than the restitution threshold
    /// bounces, any other is soft.
    #[inline(always)]
    pub fn normal<R: Real>(&self, vn: R, lambda: R, [gap, vn_before, e]: [R; 3], inv_w: R) -> R {
        let zero = R::splat(0.0);
        let fast = vn_before.lt(R::splat(-self.restitution_threshold));
        let bounce = e.gt(zero) & fast & gap.le(zero);
        let bounced = -(vn + e * vn_before) * inv_w;
        let soft = self.soft(vn, gap, lambda, inv_w);
        (lambda + R::select(bounce, bounced, soft)).max(zero)
    }
}

/// Both tangents of a contact at once, each `[impulse so far, velocity,
/// 1 / W_rr]`, clamped to the Coulomb cone of radius `limit = μ λ_n`
/// (`|l| > μλ_n` compared squared, μλ_n ≥ 0).
#[inline(always)]
pub fn friction_cone<R: Real>(t1: [R; 3], t2: [R; 3], limit: R) -> (R, R) {
    let l1 = t1[0] - t1[1] * t1[2];
    let l2 = t2[0] - t2[1] * t2[2];
    let norm2 = l1 * l1 + l2 * l2;
    let norm = norm2.sqrt();
    let zero = R::splat(0.0);
    let s = R::select(norm.gt(zero), limit / norm, zero);
    let outside = norm2.gt(limit * limit);
    (
        R::select(outside, l1 * s, l1),
        R::select(outside, l2 * s, l2),
    )
}

#[path = "contact_lanes.rs"]
mod lanes;
pub use lanes::{ContactLanes, LANES};

#[cfg(test)]
#[path = "contact_tests.rs"]
mod tests;
