//! The contact solve of up to [`LANES`] envs at once, one env per lane:
//! [`ContactSolver`]'s detection, leg blocks, base coupling, projected
//! Gauss–Seidel and applying response with every row's arithmetic done for
//! all lanes side by side, so that the solve of one env is no longer a
//! chain of dependent scalar operations.
//!
//! The lanes' contacts and limits ([`sphere_contact`], [`limit_row`], the
//! scalar solve's detection over lanes) are laid over one union of rows
//! (the joint limits active in any lane in joint order, then the contacts
//! active in any lane in sphere order, three rows each: the order of the
//! scalar sweep), grouped by leg as in the scalar solve. A lane without a
//! row carries a zero Jacobian there, so its response, leg-block entries
//! and `W_rr` are zero; a row with `W_rr ≤ 0` is masked in that lane, so
//! its impulse stays 0 and nothing it touches changes. The responses are
//! the lanes' ABA's ([`AbaWorkspace`] over [`Vec3x8`]), the row math
//! [`SoftStep`] and [`friction_cone`] per lane, and every sum is taken in
//! the scalar solve's order: each lane's impulses equal those of its own
//! scalar solve bit for bit.

use std::mem::take;
use std::ops::Range;

use wide::f32x8;

use glam::Vec3;

#[cfg(doc)]
use super::ContactSolver;
use super::{friction_cone, limit_row, sphere_contact, ContactParams, Real, SoftStep};
use crate::model::RobotModel;
use crate::physics::aba::AbaWorkspace;
use crate::physics::kinematics::Kinematics;
use crate::spatial::{Force, Motion, Vec3x8, Vector3};
use crate::terrain::Heightfield;

pub use crate::spatial::LANES;

/// One `f32` per lane.
type Lanes = f32x8;

/// What a row of the union is.
#[derive(Clone, Copy, Debug)]
enum UnionRow {
    /// The limit row of joint `j`.
    Limit(usize),
    /// A row of sphere `s`: its three rows are consecutive, the normal
    /// first, then the two tangents.
    Contact(usize),
}

/// The contact solve of up to [`LANES`] envs side by side: per substep
/// [`Self::detect`], [`Self::prepare`], [`Self::gauss_seidel`], then
/// [`Self::apply_impulses`] and each lane's [`Self::write_forces`].
#[derive(Clone, Debug)]
pub struct ContactLanes {
    /// Each body's branch, `[num_bodies]` ([`RobotModel::branches`]).
    branches: Vec<Range<usize>>,
    /// The union's rows.
    rows: Vec<UnionRow>,
    /// Each union row's leg group (index into `groups`), `[rows]`.
    group_of: Vec<usize>,
    /// Each union row's position in its group, `[rows]`.
    pos: Vec<usize>,
    /// Union rows of each group, in row order (groups past the live ones
    /// are empty).
    groups: Vec<Vec<usize>>,
    /// First body of each live group's branch.
    group_branch: Vec<usize>,
    /// Offset of each union row's column in `w`, `[rows]`.
    col: Vec<usize>,
    /// Leg-block columns: entry `m` of row `u`'s column is the gain of
    /// member `m` of `u`'s group from a unit impulse on `u`, base held.
    w: Vec<Lanes>,
    /// Where a lane sweeps the row, as 1 or 0, `[rows]`.
    on: Vec<Lanes>,
    /// `W_rr` of each row, `[rows]`.
    diag: Vec<Lanes>,
    inv_w: Vec<Lanes>,
    lambda: Vec<Lanes>,
    v_leg: Vec<Lanes>,
    /// A limit's or contact's gap, `[rows]`.
    gap: Vec<Lanes>,
    /// A contact's normal velocity before the step, `[rows]`.
    vn_before: Vec<Lanes>,
    /// Base velocity change and base bias of each row's unit impulse.
    dv: Vec<Motion<Vec3x8>>,
    bias: Vec<Force<Vec3x8>>,
    base_dv: Motion<Vec3x8>,
    /// Each sphere's unit impulses (normal, tangent, tangent) per lane,
    /// body coordinates, and world directions, zero where the lane lacks
    /// the contact; its gap and pre-step normal velocity, `[num_contacts]`.
    jac: Vec<[Force<Vec3x8>; 3]>,
    dirs: Vec<[Vec3x8; 3]>,
    /// Where each lane has each sphere's contact, `[num_contacts]`.
    sphere_mask: Vec<Lanes>,
    sphere_gap: Vec<Lanes>,
    sphere_vn: Vec<Lanes>,
    /// Each joint's limit gap per lane, `[num_joints]`.
    joint_gap: Vec<Lanes>,
    /// Each union joint's limit sign per lane (+1 lower, −1 upper, 0 where
    /// the lane lacks the limit), `[num_joints]`.
    sign: Vec<Lanes>,
    /// Body twists of the free-motion velocity, `[num_bodies]`.
    vel: Vec<Motion<Vec3x8>>,
    /// Joint-rate changes of a contact's three responses and of a limit's
    /// one, `[num_joints]`.
    dqd3: Vec<[Lanes; 3]>,
    dqd1: Vec<[Lanes; 1]>,
    /// Which joints and spheres are in the union.
    joint_on: Vec<bool>,
    sphere_on: Vec<bool>,
    /// The union's joints and spheres, in order.
    joints: Vec<usize>,
    spheres: Vec<usize>,
    /// Union row of each joint's limit and each sphere's normal (where on).
    joint_row: Vec<usize>,
    sphere_row: Vec<usize>,
    /// The solved impulses as inputs of the lanes' ABA response: per
    /// sphere of the union, per joint of the union.
    impulses: Vec<(usize, [Force<Vec3x8>; 1])>,
    joint_impulses: Vec<(usize, [Lanes; 1])>,
    /// Joint-rate changes of the applied impulses, `[num_joints]` (one
    /// response).
    pub dqd: Vec<[Lanes; 1]>,
}

impl ContactLanes {
    /// The workspace for `model`.
    pub fn new(model: &RobotModel) -> Self {
        let (nj, nc) = (model.num_joints(), model.contacts.len());
        let zero = f32x8::ZERO;
        Self {
            branches: model.branches(),
            rows: Vec::new(),
            group_of: Vec::new(),
            pos: Vec::new(),
            groups: Vec::new(),
            group_branch: Vec::new(),
            col: Vec::new(),
            w: Vec::new(),
            on: Vec::new(),
            diag: Vec::new(),
            inv_w: Vec::new(),
            lambda: Vec::new(),
            v_leg: Vec::new(),
            gap: Vec::new(),
            vn_before: Vec::new(),
            dv: Vec::new(),
            bias: Vec::new(),
            base_dv: Motion::zero(),
            jac: vec![[Force::zero(); 3]; nc],
            dirs: vec![[Vec3x8::ZERO; 3]; nc],
            sphere_mask: vec![zero; nc],
            sphere_gap: vec![zero; nc],
            sphere_vn: vec![zero; nc],
            joint_gap: vec![zero; nj],
            sign: vec![zero; nj],
            vel: vec![Motion::zero(); model.num_bodies()],
            dqd3: vec![[zero; 3]; nj],
            dqd1: vec![[zero]; nj],
            joint_on: vec![false; nj],
            sphere_on: vec![false; nc],
            joints: Vec::with_capacity(nj),
            spheres: Vec::with_capacity(nc),
            joint_row: vec![0; nj],
            sphere_row: vec![0; nc],
            impulses: Vec::new(),
            joint_impulses: Vec::new(),
            dqd: vec![[zero]; nj],
        }
    }

    /// The contacts and limits of the first `k ≤ LANES` lanes, at the
    /// placements and twists `kin` and joint angles `q` (`[num_joints]`)
    /// of the substep: each sphere's contact frame and each joint's limit
    /// row per lane, zero where a lane has none, and the union of rows
    /// laid out.
    pub fn detect(
        &mut self,
        k: usize,
        model: &RobotModel,
        kin: &Kinematics<Vec3x8>,
        terrain: &Heightfield,
        params: &ContactParams,
        q: &[Lanes],
    ) {
        assert!(k <= LANES, "at most {LANES} lanes");
        let used = f32x8::from_lanes(|l| l as f32).simd_lt(f32x8::splat(k as f32));
        let zero = f32x8::ZERO;
        for (s, sphere) in model.contacts.iter().enumerate() {
            let c = sphere_contact(sphere, kin, terrain, params.margin);
            let on = c.active & used;
            self.sphere_on[s] = on.to_bitmask() != 0;
            self.sphere_mask[s] = on;
            let off = Force::zero();
            self.jac[s] = c.jac.map(|j| Force {
                ang: Vec3x8::select(on, j.ang, off.ang),
                lin: Vec3x8::select(on, j.lin, off.lin),
            });
            self.dirs[s] = c.dirs.map(|d| Vec3x8::select(on, d, Vec3x8::ZERO));
            self.sphere_gap[s] = on.select(c.gap, zero);
            self.sphere_vn[s] = on.select(c.vn_before, zero);
        }
        for (j, jt) in model.joints.iter().enumerate() {
            let (sign, gap) = limit_row(q[j], jt.lower, jt.upper, params.joint_limit_margin);
            let sign = if params.joint_limits {
                used.select(sign, zero)
            } else {
                zero
            };
            self.joint_on[j] = sign.simd_ne(zero).to_bitmask() != 0;
            (self.sign[j], self.joint_gap[j]) = (sign, gap);
        }
        self.lay_out(model);
    }

    /// The solve up to its sweeps, after [`Self::detect`]: the rows'
    /// gaps and pre-step normal velocities, the leg blocks and base
    /// coupling from the lanes' ABA `aba` (this substep's), and the rows'
    /// free velocities at the free-motion velocity `(base_vel, qd)` (`qd`:
    /// `[num_joints]`). Returns where the responses were finite.
    pub fn prepare(
        &mut self,
        model: &RobotModel,
        aba: &mut AbaWorkspace<Vec3x8>,
        base_vel: &Motion<Vec3x8>,
        qd: &[Lanes],
    ) -> Lanes {
        let finite = f32x8::splat(1.0).simd_gt(f32x8::ZERO);
        if self.rows.is_empty() {
            return finite;
        }
        for &s in &self.spheres {
            let u = self.sphere_row[s];
            self.gap[u..u + 3].fill(self.sphere_gap[s]);
            self.vn_before[u..u + 3].fill(self.sphere_vn[s]);
        }
        for &j in &self.joints {
            self.gap[self.joint_row[j]] = self.joint_gap[j];
        }
        let finite = self.build_blocks(model, aba);
        aba.kin.velocities_for(model, base_vel, qd, &mut self.vel);
        for (u, row) in self.rows.iter().enumerate() {
            self.v_leg[u] = match *row {
                UnionRow::Limit(j) => self.sign[j] * qd[j],
                UnionRow::Contact(s) => {
                    let d = u - self.sphere_row[s];
                    self.vel[model.contacts[s].body].dot(&self.jac[s][d])
                }
            };
        }
        finite
    }

    /// The sweeps after [`Self::prepare`], with each lane's friction
    /// coefficient `mu[l]` and restitution `restitution[l]`: afterwards
    /// each lane holds the impulses its own
    /// [`ContactSolver::gauss_seidel`] would have left
    /// ([`Self::contact_impulse`], [`Self::limit_impulse`]).
    pub fn gauss_seidel(
        &mut self,
        p: &ContactParams,
        [mu, restitution]: [&[f32; LANES]; 2],
        dt: f32,
    ) {
        if self.rows.is_empty() {
            return;
        }
        self.sweeps(p, f32x8::from(*mu), f32x8::from(*restitution), dt);
    }

    /// Lane `l`'s solved impulses (N·s) along sphere `s`'s normal and
    /// tangents, `None` where the lane has no such contact.
    pub fn contact_impulse(&self, l: usize, s: usize) -> Option<[f32; 3]> {
        let u = self.sphere_row[s];
        let active = self.sphere_on[s] && self.sphere_mask[s].to_bitmask() >> l & 1 == 1;
        active.then(|| std::array::from_fn(|d| self.lambda[u + d].lane(l)))
    }

    /// Lane `l`'s solved impulse (N·m·s) of joint `j`'s limit row, `None`
    /// where the lane has no such row.
    pub fn limit_impulse(&self, l: usize, j: usize) -> Option<f32> {
        let active = self.joint_on[j] && self.sign[j].lane(l) != 0.0;
        active.then(|| self.lambda[self.joint_row[j]].lane(l))
    }

    /// Lane `l`'s world contact force (N) of every sphere over a step
    /// `dt` into `force_world` (`[num_contacts]`; zero without contact).
    pub fn write_forces(&self, l: usize, dt: f32, force_world: &mut [Vec3]) {
        force_world.fill(Vec3::ZERO);
        let dt = f32x8::splat(dt);
        for &s in &self.spheres {
            let (d, u) = (&self.dirs[s], self.sphere_row[s]);
            let lam = &self.lambda[u..u + 3];
            let f = d[0] * lam[0] + d[1] * lam[1] + d[2] * lam[2];
            force_world[s] = Vec3::new((f.x / dt).lane(l), (f.y / dt).lane(l), (f.z / dt).lane(l));
        }
    }

    /// After [`Self::gauss_seidel`]: the lanes' impulses applied side by
    /// side, `M⁻¹ Jᵀ λ` as one response of the lanes' ABA `aba` (this
    /// substep's): every sphere and joint of the union carries its lane's
    /// impulse, zero where the lane has no such row. Returns the base
    /// velocity changes and where they are finite, with the joint-rate
    /// changes in [`Self::dqd`]; `None` when no lane has a row. A lane gets
    /// the operations of [`ContactSolver::finish`]'s response, plus zero
    /// impulses that change nothing.
    pub fn apply_impulses(
        &mut self,
        model: &RobotModel,
        aba: &mut AbaWorkspace<Vec3x8>,
    ) -> Option<(Motion<Vec3x8>, Lanes)> {
        if self.rows.is_empty() {
            return None;
        }
        self.impulses.clear();
        for &s in &self.spheres {
            let (u, j) = (self.sphere_row[s], &self.jac[s]);
            let l = &self.lambda[u..u + 3];
            let f = j[0].scale(l[0]) + j[1].scale(l[1]) + j[2].scale(l[2]);
            self.impulses.push((model.contacts[s].body, [f]));
        }
        self.joint_impulses.clear();
        for &j in &self.joints {
            let t = self.sign[j] * self.lambda[self.joint_row[j]];
            self.joint_impulses.push((j, [t]));
        }
        let mut dv = [Motion::zero()];
        let all = 1..model.num_bodies();
        let (imp, joint_imp) = (&self.impulses, &self.joint_impulses);
        let finite = aba.impulse_responses(model, imp, joint_imp, all, &mut dv, &mut self.dqd);
        Some((dv[0], finite))
    }

    /// The union of the detected rows, its groups and columns, and every
    /// lane array sized and zeroed.
    fn lay_out(&mut self, model: &RobotModel) {
        self.rows.clear();
        self.joints.clear();
        self.spheres.clear();
        for j in (0..self.joint_on.len()).filter(|&j| self.joint_on[j]) {
            self.joint_row[j] = self.rows.len();
            self.rows.push(UnionRow::Limit(j));
            self.joints.push(j);
        }
        for s in (0..self.sphere_on.len()).filter(|&s| self.sphere_on[s]) {
            self.sphere_row[s] = self.rows.len();
            self.rows.extend([UnionRow::Contact(s); 3]);
            self.spheres.push(s);
        }
        // Groups keep their allocations from substep to substep: a group
        // is live while its branch is in `group_branch`.
        self.groups.iter_mut().for_each(Vec::clear);
        self.group_branch.clear();
        self.group_of.clear();
        self.pos.clear();
        for (u, row) in self.rows.iter().enumerate() {
            let branch = self.branches[row_body(model, *row)].start;
            let found = self.group_branch.iter().position(|&b| b == branch);
            let g = found.unwrap_or_else(|| {
                self.group_branch.push(branch);
                self.group_branch.len() - 1
            });
            if g == self.groups.len() {
                self.groups.push(Vec::new());
            }
            self.group_of.push(g);
            self.pos.push(self.groups[g].len());
            self.groups[g].push(u);
        }
        self.col.clear();
        let mut offset = 0;
        for &g in &self.group_of {
            self.col.push(offset);
            offset += self.groups[g].len();
        }
        let n = self.rows.len();
        let zero = f32x8::ZERO;
        reset(&mut self.w, offset, zero);
        for v in [
            &mut self.on,
            &mut self.diag,
            &mut self.inv_w,
            &mut self.lambda,
            &mut self.v_leg,
            &mut self.gap,
            &mut self.vn_before,
        ] {
            reset(v, n, zero);
        }
        reset(&mut self.dv, n, Motion::zero());
        reset(&mut self.bias, n, Force::zero());
        self.base_dv = Motion::zero();
    }

    /// Every union row's base bias and base change and its leg-block
    /// column: one base-held response per union sphere (its three
    /// directions at once) and per union limit, as the scalar solve's
    /// [`ContactSolver::build_blocks`]; then `W_rr`, `1 / W_rr` and where
    /// each lane sweeps each row. Returns where the responses were finite.
    fn build_blocks(&mut self, model: &RobotModel, aba: &mut AbaWorkspace<Vec3x8>) -> Lanes {
        let mut finite = f32x8::splat(1.0).simd_gt(f32x8::ZERO);
        let (mut dqd3, mut dqd1) = (take(&mut self.dqd3), take(&mut self.dqd1));
        for i in 0..self.spheres.len() {
            let s = self.spheres[i];
            let body = model.contacts[s].body;
            let mut dv = [Motion::zero(); 3];
            let forward = self.branches[body].clone();
            let imp = [(body, self.jac[s])];
            finite = finite
                & aba.impulse_responses_base_held(model, &imp, &[], forward, &mut dv, &mut dqd3);
            for (d, dv) in dv.into_iter().enumerate() {
                let u = self.sphere_row[s] + d;
                (self.dv[u], self.bias[u]) = (dv, aba.base_bias(d));
                self.store_column(model, aba, u, d, |j, k| dqd3[j][k]);
            }
        }
        for i in 0..self.joints.len() {
            let j = self.joints[i];
            let mut dv = [Motion::zero()];
            let forward = self.branches[j + 1].clone();
            let imp = [(j, [self.sign[j]])];
            finite = finite
                & aba.impulse_responses_base_held(model, &[], &imp, forward, &mut dv, &mut dqd1);
            let u = self.joint_row[j];
            (self.dv[u], self.bias[u]) = (dv[0], aba.base_bias(0));
            self.store_column(model, aba, u, 0, |j, _| dqd1[j][0]);
        }
        (self.dqd3, self.dqd1) = (dqd3, dqd1);
        let zero = f32x8::ZERO;
        for u in 0..self.rows.len() {
            let own = self.w[self.col[u] + self.pos[u]];
            self.diag[u] = own - self.dv[u].dot(&self.bias[u]);
            let positive = self.diag[u].simd_gt(zero);
            self.inv_w[u] = positive.select(f32x8::ONE / self.diag[u], zero);
        }
        for (u, row) in self.rows.iter().enumerate() {
            let on = match *row {
                UnionRow::Limit(_) => self.diag[u].simd_gt(zero),
                UnionRow::Contact(s) => {
                    let un = self.sphere_row[s];
                    let normal = self.diag[un].simd_gt(zero);
                    let tangents =
                        self.diag[un + 1].simd_gt(zero) & self.diag[un + 2].simd_gt(zero);
                    if u == un {
                        normal
                    } else {
                        normal & tangents
                    }
                }
            };
            self.on[u] = on.select(f32x8::ONE, zero);
        }
        finite
    }

    /// Union row `u`'s column of its leg block from response `k` of the
    /// last base-held responses of `aba` (`rate(j, k)`: joint `j`'s rate
    /// change in it): a contact member's velocity gain along its own
    /// direction, a limit member's signed rate change.
    fn store_column(
        &mut self,
        model: &RobotModel,
        aba: &AbaWorkspace<Vec3x8>,
        u: usize,
        k: usize,
        rate: impl Fn(usize, usize) -> Lanes,
    ) {
        let col = self.col[u];
        let members = &self.groups[self.group_of[u]];
        for (w, &u2) in self.w[col..col + members.len()].iter_mut().zip(members) {
            *w = match self.rows[u2] {
                UnionRow::Limit(j) => self.sign[j] * rate(j, k),
                UnionRow::Contact(s) => {
                    let d = u2 - self.sphere_row[s];
                    aba.resp_vel[model.contacts[s].body][k].dot(&self.jac[s][d])
                }
            };
        }
    }

    /// `p.iterations` sweeps over the union, as the scalar sweep orders
    /// them: limit rows, then each contact's normal and two tangents.
    fn sweeps(&mut self, p: &ContactParams, mu: Lanes, restitution: Lanes, dt: f32) {
        let step = SoftStep::new(p, dt);
        let limits = self
            .rows
            .iter()
            .take_while(|r| matches!(r, UnionRow::Limit(_)))
            .count();
        let n = self.rows.len();
        let zero = f32x8::ZERO;
        for _ in 0..p.iterations {
            for u in 0..limits {
                let v = self.row_velocity(u);
                let lambda = self.lambda[u];
                let new = step.limit(v, lambda, self.gap[u], self.inv_w[u]);
                self.set_impulse(u, Real::select(self.on[u].gt(zero), new, lambda));
            }
            for un in (limits..n).step_by(3) {
                let vn = self.row_velocity(un);
                let lambda = self.lambda[un];
                let contact = [self.gap[un], self.vn_before[un], restitution];
                let new = step.normal(vn, lambda, contact, self.inv_w[un]);
                let new = Real::select(self.on[un].gt(zero), new, lambda);
                self.set_impulse(un, new);
                let (u1, u2) = (un + 1, un + 2);
                let (lambda1, lambda2) = (self.lambda[u1], self.lambda[u2]);
                let t1 = [lambda1, self.row_velocity(u1), self.inv_w[u1]];
                let t2 = [lambda2, self.row_velocity(u2), self.inv_w[u2]];
                let (l1, l2) = friction_cone(t1, t2, mu * new);
                let on = self.on[u1].gt(zero);
                self.set_impulse(u1, Real::select(on, l1, lambda1));
                self.set_impulse(u2, Real::select(on, l2, lambda2));
            }
        }
    }

    /// Union row `u`'s velocity per lane: its leg part less the base
    /// coupling, summed as [`crate::spatial::Motion::dot`] sums.
    #[inline(always)]
    fn row_velocity(&self, u: usize) -> Lanes {
        self.v_leg[u] - self.base_dv.dot(&self.bias[u])
    }

    /// Set union row `u`'s impulses to `new`: the base change and the
    /// velocities of its group's rows follow.
    #[inline(always)]
    fn set_impulse(&mut self, u: usize, new: Lanes) {
        let delta = new - std::mem::replace(&mut self.lambda[u], new);
        self.base_dv += self.dv[u].scale(delta);
        let col = self.col[u];
        let members = &self.groups[self.group_of[u]];
        for (w, &u2) in self.w[col..col + members.len()].iter().zip(members) {
            self.v_leg[u2] += *w * delta;
        }
    }
}

/// `v` as `n` copies of `value`.
fn reset<T: Copy>(v: &mut Vec<T>, n: usize, value: T) {
    v.clear();
    v.resize(n, value);
}

/// The body a union row acts on (a contact's body, a limit joint's child).
fn row_body(model: &RobotModel, row: UnionRow) -> usize {
    match row {
        UnionRow::Limit(j) => j + 1,
        UnionRow::Contact(s) => model.contacts[s].body,
    }
}
