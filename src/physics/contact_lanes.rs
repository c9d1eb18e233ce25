//! Projected Gauss–Seidel of up to [`LANES`] envs at once, one env per
//! lane: the sweeps of [`ContactSolver::gauss_seidel`] with every row's
//! arithmetic done for all lanes side by side, so that the solve of one
//! env is no longer a chain of dependent scalar operations.
//!
//! Each lane's solver is prepared as usual ([`ContactSolver::prepare`]);
//! the lanes' active rows are then laid over one union of rows (the joint
//! limits active in any lane in joint order, then the contacts active in
//! any lane in sphere order, three rows each: the order of the scalar
//! sweep), grouped by leg as in the scalar solve. A row a lane does not
//! have, or skips (`W_rr ≤ 0`), is masked in that lane and carries zeros,
//! so its impulse stays 0 and nothing it touches changes. The row math is
//! [`SoftStep`] and [`friction_cone`] per lane, and every sum is taken in
//! the scalar solve's order: each lane's impulses equal those of its own
//! scalar solve bit for bit.

use wide::f32x8;

use super::{friction_cone, ContactParams, ContactSolver, Real, SoftStep};
use crate::model::RobotModel;
use crate::physics::aba::AbaWorkspace;
use crate::spatial::{lanes_of, Force, Motion, Vec3x8};

pub use crate::spatial::LANES;

/// One `f32` per lane.
type Lanes = f32x8;

/// A spatial vector per lane, `[ang x, y, z, lin x, y, z]`.
type Lanes6 = [Lanes; 6];

/// What a row of the union is.
#[derive(Clone, Copy, Debug)]
enum UnionRow {
    /// The limit row of joint `j`.
    Limit(usize),
    /// A row of sphere `s`: its three rows are consecutive, the normal
    /// first, then the two tangents.
    Contact(usize),
}

/// The contact solvers of up to [`LANES`] envs and their joint sweeps.
#[derive(Clone, Debug)]
pub struct ContactLanes {
    /// One solver per lane: prepare each, then [`Self::gauss_seidel`],
    /// then finish each.
    pub solvers: Vec<ContactSolver>,
    /// First body of the branch of each body, `[num_bodies]`.
    branch_of: Vec<usize>,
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
    /// 1 where a lane sweeps the row, 0 where not, `[rows]`.
    on: Vec<Lanes>,
    inv_w: Vec<Lanes>,
    lambda: Vec<Lanes>,
    v_leg: Vec<Lanes>,
    /// A limit's or contact's gap, `[rows]`.
    gap: Vec<Lanes>,
    /// A contact's normal velocity before the step, `[rows]`.
    vn_before: Vec<Lanes>,
    dv: Vec<Lanes6>,
    bias: Vec<Lanes6>,
    base_dv: Lanes6,
    /// Union row of each of a lane's rows, per lane.
    lane_rows: Vec<Vec<usize>>,
    /// Which joints and spheres are in the union.
    joint_on: Vec<bool>,
    sphere_on: Vec<bool>,
    /// Union row of each joint's limit and each sphere's normal (where on).
    joint_row: Vec<usize>,
    sphere_row: Vec<usize>,
    /// The solved impulses as inputs of the lanes' ABA response: per
    /// sphere of the union, per joint of the union.
    impulses: Vec<(usize, [Force<Vec3x8>; 1])>,
    joint_impulses: Vec<(usize, [f32x8; 1])>,
    /// Joint-rate changes of the applied impulses, `[num_joints]` (one
    /// response).
    pub dqd: Vec<[f32x8; 1]>,
}

impl ContactLanes {
    /// [`LANES`] solvers sized for `model`.
    pub fn new(model: &RobotModel) -> Self {
        let solver = ContactSolver::new(model);
        let branch_of = solver.branches.iter().map(|b| b.start).collect();
        Self {
            solvers: vec![solver; LANES],
            branch_of,
            rows: Vec::new(),
            group_of: Vec::new(),
            pos: Vec::new(),
            groups: Vec::new(),
            group_branch: Vec::new(),
            col: Vec::new(),
            w: Vec::new(),
            on: Vec::new(),
            inv_w: Vec::new(),
            lambda: Vec::new(),
            v_leg: Vec::new(),
            gap: Vec::new(),
            vn_before: Vec::new(),
            dv: Vec::new(),
            bias: Vec::new(),
            base_dv: [f32x8::ZERO; 6],
            lane_rows: vec![Vec::new(); LANES],
            joint_on: vec![false; model.num_joints()],
            sphere_on: vec![false; model.contacts.len()],
            joint_row: vec![0; model.num_joints()],
            sphere_row: vec![0; model.contacts.len()],
            impulses: Vec::new(),
            joint_impulses: Vec::new(),
            dqd: vec![[f32x8::ZERO]; model.num_joints()],
        }
    }

    /// After [`Self::gauss_seidel`]: the first `k` lanes' impulses applied
    /// side by side, `M⁻¹ Jᵀ λ` as one response of the lanes' ABA `aba`
    /// (this substep's): every sphere and joint of the union carries its
    /// lane's impulse, zero where the lane has no such row. Returns the
    /// base velocity changes and where they are finite, with the joint-rate
    /// changes in [`Self::dqd`]; `None` when no lane has a row. A lane gets
    /// the operations of [`ContactSolver::finish`]'s response, plus zero
    /// impulses that change nothing.
    pub fn apply_impulses(
        &mut self,
        k: usize,
        model: &RobotModel,
        aba: &mut AbaWorkspace<Vec3x8>,
    ) -> Option<(Motion<Vec3x8>, f32x8)> {
        if self.rows.is_empty() {
            return None;
        }
        self.impulses.clear();
        for s in (0..self.sphere_on.len()).filter(|&s| self.sphere_on[s]) {
            let mut f = [Force::ZERO; LANES];
            for (f, solver) in f.iter_mut().zip(&self.solvers[..k]) {
                if let Some(i) = solver.active.iter().position(|c| c.sphere == s) {
                    *f = solver.contact_impulse(i);
                }
            }
            self.impulses
                .push((model.contacts[s].body, [Force::from_lanes(&f)]));
        }
        self.joint_impulses.clear();
        for j in (0..self.joint_on.len()).filter(|&j| self.joint_on[j]) {
            let mut t = [0.0; LANES];
            for (t, solver) in t.iter_mut().zip(&self.solvers[..k]) {
                let nc = 3 * solver.active.len();
                if let Some(i) = solver.limits.iter().position(|l| l.joint == j) {
                    *t = solver.limits[i].sign * solver.lambda[nc + i];
                }
            }
            self.joint_impulses.push((j, [lanes_of(&t)]));
        }
        let mut dv = [Motion::zero()];
        let all = 1..model.num_bodies();
        let (imp, joint_imp) = (&self.impulses, &self.joint_impulses);
        let finite = aba.impulse_responses(model, imp, joint_imp, all, &mut dv, &mut self.dqd);
        Some((dv[0], finite))
    }

    /// The sweeps of the first `k ≤ LANES` solvers, each prepared, with
    /// each lane's friction coefficient `mu[l]` and restitution
    /// `restitution[l]`: afterwards each solver holds its impulses, as
    /// its own [`ContactSolver::gauss_seidel`] would have left them.
    pub fn gauss_seidel(
        &mut self,
        k: usize,
        model: &RobotModel,
        p: &ContactParams,
        [mu, restitution]: [&[f32; LANES]; 2],
        dt: f32,
    ) {
        assert!(k <= LANES, "at most {LANES} lanes");
        self.lay_out(k, model);
        if self.rows.is_empty() {
            return;
        }
        for l in 0..k {
            self.load(l);
        }
        self.sweeps(p, f32x8::from(*mu), f32x8::from(*restitution), dt);
        for l in 0..k {
            let solver = &mut self.solvers[l];
            for (r, &u) in self.lane_rows[l].iter().enumerate() {
                solver.lambda[r] = self.lambda[u].as_array()[l];
            }
        }
    }

    /// The union of the first `k` lanes' rows, its groups and columns, and
    /// every lane array sized and zeroed.
    fn lay_out(&mut self, k: usize, model: &RobotModel) {
        self.joint_on.fill(false);
        self.sphere_on.fill(false);
        for s in &self.solvers[..k] {
            s.limits.iter().for_each(|l| self.joint_on[l.joint] = true);
            s.active
                .iter()
                .for_each(|c| self.sphere_on[c.sphere] = true);
        }
        self.rows.clear();
        for j in (0..self.joint_on.len()).filter(|&j| self.joint_on[j]) {
            self.joint_row[j] = self.rows.len();
            self.rows.push(UnionRow::Limit(j));
        }
        for s in (0..self.sphere_on.len()).filter(|&s| self.sphere_on[s]) {
            self.sphere_row[s] = self.rows.len();
            self.rows.extend([UnionRow::Contact(s); 3]);
        }
        // Groups keep their allocations from substep to substep: a group
        // is live while its branch is in `group_branch`.
        self.groups.iter_mut().for_each(Vec::clear);
        self.group_branch.clear();
        self.group_of.clear();
        self.pos.clear();
        for (u, row) in self.rows.iter().enumerate() {
            let body = match *row {
                UnionRow::Limit(j) => j + 1,
                UnionRow::Contact(s) => model.contacts[s].body,
            };
            let branch = self.branch_of[body];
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
            &mut self.inv_w,
            &mut self.lambda,
            &mut self.v_leg,
            &mut self.gap,
            &mut self.vn_before,
        ] {
            reset(v, n, zero);
        }
        reset(&mut self.dv, n, [zero; 6]);
        reset(&mut self.bias, n, [zero; 6]);
        self.base_dv = [zero; 6];
        for l in 0..k {
            self.map_lane(l);
        }
    }

    /// Union row of each of lane `l`'s rows (contacts, then limits).
    fn map_lane(&mut self, l: usize) {
        let s = &self.solvers[l];
        let rows = &mut self.lane_rows[l];
        rows.clear();
        for c in &s.active {
            let u = self.sphere_row[c.sphere];
            rows.extend([u, u + 1, u + 2]);
        }
        rows.extend(s.limits.iter().map(|lim| self.joint_row[lim.joint]));
    }

    /// Lane `l`'s rows into the union: values of the rows it sweeps, its
    /// leg blocks' entries between them.
    fn load(&mut self, l: usize) {
        let s = &self.solvers[l];
        let nc = 3 * s.active.len();
        let rows = &self.lane_rows[l];
        for (r, &u) in rows.iter().enumerate() {
            let (on, gap, vn_before) = if r < nc {
                let c = &s.active[r / 3];
                let rn = r - r % 3;
                let normal = s.diag[rn] > 0.0;
                let tangents = s.diag[rn + 1] > 0.0 && s.diag[rn + 2] > 0.0;
                (normal && (r % 3 == 0 || tangents), c.gap, c.vn_before)
            } else {
                (s.diag[r] > 0.0, s.limits[r - nc].gap, 0.0)
            };
            if !on {
                continue;
            }
            self.on[u].as_mut_array()[l] = 1.0;
            self.inv_w[u].as_mut_array()[l] = s.inv_w[r];
            self.v_leg[u].as_mut_array()[l] = s.v_leg[r];
            self.gap[u].as_mut_array()[l] = gap;
            self.vn_before[u].as_mut_array()[l] = vn_before;
            let (dv, bias) = (&s.row_dv[r], &s.row_bias[r]);
            for i in 0..3 {
                self.dv[u][i].as_mut_array()[l] = dv.ang[i];
                self.dv[u][3 + i].as_mut_array()[l] = dv.lin[i];
                self.bias[u][i].as_mut_array()[l] = bias.ang[i];
                self.bias[u][3 + i].as_mut_array()[l] = bias.lin[i];
            }
        }
        // Columns: a masked row's delta is 0, so its column may stay zero;
        // a masked member's velocity is never read.
        for (r, &u) in rows.iter().enumerate() {
            if self.on[u].as_array()[l] == 0.0 {
                continue;
            }
            let g = s.groups[s.row_group[r]];
            let col = g.offset + s.row_slot[r] * g.len;
            let members = &s.group_rows[g.start..g.start + g.len];
            for (&w, &r2) in s.w_leg[col..col + g.len].iter().zip(members) {
                let u2 = rows[r2];
                self.w[self.col[u] + self.pos[u2]].as_mut_array()[l] = w;
            }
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
        let (d, b) = (&self.base_dv, &self.bias[u]);
        let ang = d[0] * b[0] + d[1] * b[1] + d[2] * b[2];
        let lin = d[3] * b[3] + d[4] * b[4] + d[5] * b[5];
        self.v_leg[u] - (ang + lin)
    }

    /// Set union row `u`'s impulses to `new`: the base change and the
    /// velocities of its group's rows follow.
    #[inline(always)]
    fn set_impulse(&mut self, u: usize, new: Lanes) {
        let delta = new - std::mem::replace(&mut self.lambda[u], new);
        for (base, dv) in self.base_dv.iter_mut().zip(&self.dv[u]) {
            *base += *dv * delta;
        }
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
