//! Sphere–heightfield contacts and joint position limits, solved together as
//! velocity-level soft unilateral constraints.
//!
//! Per substep: find spheres within `margin` of the terrain and joints within
//! `joint_limit_margin` of a limit; build the
//! Delassus matrix `W = J M⁻¹ Jᵀ` in contact frames (normal, two tangents)
//! from unit-impulse responses that reuse the substep's ABA factorisation
//! (each response walks only its own branch of the tree; entries between
//! branches come from the base coupling, see [`AbaWorkspace::base_bias`]);
//! solve the impulses with projected Gauss–Seidel — normal rows softened as a
//! spring–damper of natural frequency `stiffness_hz` and damping ratio
//! `damping_ratio` (the "soft step" of Box2D v3), friction projected onto the
//! Coulomb cone, limit rows softened like normal rows — and apply
//! `M⁻¹ Jᵀ λ` as a velocity change (one more response, of all impulses).

use std::ops::Range;

use glam::Vec3;

use super::aba::AbaWorkspace;
use crate::model::RobotModel;
use crate::spatial::{Force, Motion};
use crate::terrain::Heightfield;

/// Contact model parameters (shared by all envs).
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ContactParams {
    /// Natural frequency of the soft normal constraint (Hz).
    pub stiffness_hz: f32,
    /// Damping ratio of the soft normal constraint (1 = critical).
    pub damping_ratio: f32,
    /// Largest velocity used to push a penetrating sphere out (m/s).
    pub max_push_velocity: f32,
    /// Spheres closer than this to the terrain are solved (m); positive
    /// gaps are speculative contacts that only stop approach.
    pub margin: f32,
    /// Projected Gauss–Seidel sweeps per substep.
    pub iterations: usize,
    /// Approach speed above which restitution applies (m/s).
    pub restitution_threshold: f32,
    /// Enforce the URDF joint position limits.
    pub joint_limits: bool,
    /// Joints closer than this to a limit are solved (rad).
    pub joint_limit_margin: f32,
}

impl Default for ContactParams {
    fn default() -> Self {
        Self {
            stiffness_hz: 50.0,
            damping_ratio: 5.0,
            max_push_velocity: 1.0,
            margin: 0.01,
            iterations: 12,
            restitution_threshold: 0.5,
            joint_limits: true,
            joint_limit_margin: 0.02,
        }
    }
}

impl ContactParams {
    /// Reject values the contact model cannot mean, naming the key
    /// (`sim.contact.…`).
    pub fn validate(&self) -> Result<(), String> {
        if !(self.stiffness_hz.is_finite() && self.stiffness_hz > 0.0) {
            return Err(format!(
                "key `sim.contact.stiffness_hz` must be a positive frequency, got {}",
                self.stiffness_hz
            ));
        }
        let non_negative = [
            ("damping_ratio", self.damping_ratio),
            ("max_push_velocity", self.max_push_velocity),
            ("margin", self.margin),
            ("restitution_threshold", self.restitution_threshold),
            ("joint_limit_margin", self.joint_limit_margin),
        ];
        for (k, v) in non_negative {
            if !(v.is_finite() && v >= 0.0) {
                return Err(format!(
                    "key `sim.contact.{k}` must be finite and >= 0, got {v}"
                ));
            }
        }
        if !(1..=1000).contains(&self.iterations) {
            return Err(format!(
                "key `sim.contact.iterations` must be 1 to 1000 sweeps, got {}",
                self.iterations
            ));
        }
        Ok(())
    }
}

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

/// Reusable contact workspace for one env at a time.
#[derive(Clone, Debug, Default)]
pub struct ContactSolver {
    active: Vec<ActiveContact>,
    limits: Vec<ActiveLimit>,
    /// Delassus matrix, column-major `[3k × 3k]` (`w[c · rows + r]` is
    /// row `r`, column `c`), so a column update reads contiguous memory.
    w: Vec<f32>,
    /// Each body's branch, `[num_bodies]` ([`RobotModel::branches`]).
    branches: Vec<Range<usize>>,
    /// Branch (first body) of each row, `[3k]`.
    row_branch: Vec<usize>,
    /// Base velocity change of each row's unit impulse, `[3k]`.
    row_dv: Vec<Motion>,
    /// Bias at the base of each row's unit impulse, `[3k]`.
    row_bias: Vec<Force>,
    lambda: Vec<f32>,
    /// `1 / W_rr` of each row, `[3k]`.
    inv_w: Vec<f32>,
    /// Contact-frame velocities `[3k]`.
    vc: Vec<f32>,
    vel: Vec<Motion>,
    /// Joint-rate changes of a contact's three responses, `[num_joints]`.
    dqd3: Vec<[f32; 3]>,
    /// Joint-rate changes of a limit row's or of the final response,
    /// `[num_joints]`.
    dqd1: Vec<[f32; 1]>,
    /// One response's rate changes at the limit joints, `[limits]`.
    limit_rates: Vec<f32>,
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
        force_world.iter_mut().for_each(|f| *f = Vec3::ZERO);
        self.detect(model, ws, terrain, params);
        self.detect_limits(model, params, q);
        let rows = 3 * self.active.len() + self.limits.len();
        if rows == 0 {
            return true;
        }
        let mut ok = self.build_delassus(model, ws);
        ws.kin.velocities_for(model, base_vel, qd, &mut self.vel);
        self.vc.clear();
        for c in &self.active {
            for d in 0..3 {
                self.vc.push(self.vel[c.body].dot(&c.jac[d]));
            }
        }
        for l in &self.limits {
            self.vc.push(l.sign * qd[l.joint]);
        }
        self.lambda.clear();
        self.lambda.resize(rows, 0.0);
        self.gauss_seidel(params, friction, restitution, dt);
        ok &= self.apply_impulses(model, ws, base_vel, qd);
        for (i, c) in self.active.iter().enumerate() {
            let l = &self.lambda[3 * i..3 * i + 3];
            force_world[c.sphere] = (c.dirs[0] * l[0] + c.dirs[1] * l[1] + c.dirs[2] * l[2]) / dt;
        }
        ok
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
            let center = ws.kin.point_world(s.body, s.center);
            let (h, n) = terrain.height_and_normal(center.x, center.y);
            let gap = n.z * (center.z - h) - s.radius;
            if gap >= params.margin {
                continue;
            }
            let rot_t = ws.kin.pose_world[s.body].rot.transpose();
            let p_body = s.center - s.radius * (rot_t * n);
            let t1 = if n.x.abs() < 0.9 {
                (Vec3::X - n.x * n).normalize()
            } else {
                (Vec3::Y - n.y * n).normalize()
            };
            let dirs = [n, t1, n.cross(t1)];
            let jac = dirs.map(|d| {
                let f = rot_t * d;
                Force::new(p_body.cross(f), f)
            });
            let vn_before = ws.kin.vel[s.body].dot(&jac[0]);
            self.active.push(ActiveContact {
                sphere: si,
                body: s.body,
                gap,
                dirs,
                jac,
                vn_before,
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
            let q = q[j];
            let lo = q - jt.lower;
            let hi = jt.upper - q;
            if lo < params.joint_limit_margin {
                self.limits.push(ActiveLimit {
                    joint: j,
                    sign: 1.0,
                    gap: lo,
                });
            } else if hi < params.joint_limit_margin {
                self.limits.push(ActiveLimit {
                    joint: j,
                    sign: -1.0,
                    gap: hi,
                });
            }
        }
    }

    /// The Delassus matrix `J M⁻¹ Jᵀ`; rows are the contact triples (one
    /// three-direction impulse response each), then the limit rows. A
    /// response runs forward through its own branch only and fills the
    /// entries of rows in that branch; entries between rows `r < r2` of
    /// different branches are `−q_r2 · dv_r` (base coupling; `W` is
    /// symmetric, so both entries get that value).
    fn build_delassus(&mut self, model: &RobotModel, ws: &mut AbaWorkspace) -> bool {
        let nc = 3 * self.active.len();
        let rows = nc + self.limits.len();
        self.w.resize(rows * rows, 0.0);
        let branches = &self.branches;
        self.row_branch.clear();
        self.row_branch
            .extend(self.active.iter().flat_map(|c| [branches[c.body].start; 3]));
        self.row_branch
            .extend(self.limits.iter().map(|l| branches[l.joint + 1].start));
        self.row_dv.resize(rows, Motion::ZERO);
        self.row_bias.resize(rows, Force::ZERO);
        let mut ok = true;
        for i in 0..self.active.len() {
            let c = self.active[i];
            let mut dv = [Motion::ZERO; 3];
            let forward = self.branches[c.body].clone();
            let imp = [(c.body, c.jac)];
            ok &= ws.impulse_responses(model, &imp, &[], forward, &mut dv, &mut self.dqd3);
            for (k, dv) in dv.iter().enumerate() {
                let dqd = &self.dqd3;
                let rates = self.limits.iter().map(|l| dqd[l.joint][k]);
                self.limit_rates.clear();
                self.limit_rates.extend(rates);
                self.store_branch_column(ws, 3 * i + k, dv, ws.base_bias(k), k);
            }
        }
        for i in 0..self.limits.len() {
            let l = self.limits[i];
            let mut dv = [Motion::ZERO];
            let forward = self.branches[l.joint + 1].clone();
            let imp = [(l.joint, [l.sign])];
            ok &= ws.impulse_responses(model, &[], &imp, forward, &mut dv, &mut self.dqd1);
            let dqd = &self.dqd1;
            let rates = self.limits.iter().map(|l| dqd[l.joint][0]);
            self.limit_rates.clear();
            self.limit_rates.extend(rates);
            self.store_branch_column(ws, nc + i, &dv[0], ws.base_bias(0), 0);
        }
        // Between branches; the two entries of a pair are one value.
        for r in 0..rows {
            for r2 in r + 1..rows {
                if self.row_branch[r2] != self.row_branch[r] {
                    let w = -self.row_dv[r].dot(&self.row_bias[r2]);
                    self.w[r * rows + r2] = w;
                    self.w[r2 * rows + r] = w;
                }
            }
        }
        ok
    }

    /// Column `r` of the Delassus matrix in the rows of its own branch, from
    /// response `k` of the last impulse responses (with the rate changes of
    /// the limit joints in `self.limit_rates`), and the row's base change
    /// `dv` and bias `bias`.
    fn store_branch_column(
        &mut self,
        ws: &AbaWorkspace,
        r: usize,
        dv: &Motion,
        bias: Force,
        k: usize,
    ) {
        let nc = 3 * self.active.len();
        let rows = nc + self.limits.len();
        self.row_dv[r] = *dv;
        self.row_bias[r] = bias;
        let branch = self.row_branch[r];
        let w_col = &mut self.w[r * rows..(r + 1) * rows];
        for (r2, w) in w_col[..nc].iter_mut().enumerate() {
            let c2 = &self.active[r2 / 3];
            if self.row_branch[r2] == branch {
                *w = ws.resp_vel[c2.body][k].dot(&c2.jac[r2 % 3]);
            }
        }
        let limits = self.limits.iter().zip(&self.limit_rates);
        for (i, (w, (l2, rate))) in w_col[nc..].iter_mut().zip(limits).enumerate() {
            if self.row_branch[nc + i] == branch {
                *w = l2.sign * rate;
            }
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
        for (i, c) in self.active.iter().enumerate() {
            let l = &self.lambda[3 * i..3 * i + 3];
            let f = c.jac[0].scale(l[0]) + c.jac[1].scale(l[1]) + c.jac[2].scale(l[2]);
            self.impulses.push((c.body, [f]));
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

    /// Projected Gauss–Seidel on `vc + W λ` with soft normal rows and the
    /// friction cone `|λ_t| ≤ μ λ_n`.
    fn gauss_seidel(&mut self, p: &ContactParams, mu: f32, restitution: f32, dt: f32) {
        let nc = 3 * self.active.len();
        let rows = nc + self.limits.len();
        let omega = 2.0 * std::f32::consts::PI * p.stiffness_hz;
        let zeta = p.damping_ratio;
        let hw = dt * omega;
        let denom = 1.0 + hw * (2.0 * zeta + hw);
        let bias_rate = omega / (2.0 * zeta + hw);
        let mass_scale = hw * (2.0 * zeta + hw) / denom;
        let impulse_scale = 1.0 / denom;
        // `inv_w = 1 / W_rr`, hoisted out of the sweeps.
        let soft = |v: f32, gap: f32, lambda: f32, inv_w: f32| {
            if gap > 0.0 {
                -(v + gap / dt) * inv_w
            } else {
                let bias = (bias_rate * gap).max(-p.max_push_velocity);
                -mass_scale * (v + bias) * inv_w - impulse_scale * lambda
            }
        };
        self.inv_w.clear();
        self.inv_w
            .extend((0..rows).map(|r| 1.0 / self.w[r * rows + r]));
        for _ in 0..p.iterations {
            for (i, l) in self.limits.iter().enumerate() {
                let r = nc + i;
                let w = self.w[r * rows + r];
                if !(w > 0.0) {
                    continue;
                }
                let inv_w = self.inv_w[r];
                let new =
                    (self.lambda[r] + soft(self.vc[r], l.gap, self.lambda[r], inv_w)).max(0.0);
                apply(&self.w, rows, r, new - self.lambda[r], &mut self.vc);
                self.lambda[r] = new;
            }
            for (i, c) in self.active.iter().enumerate() {
                let rn = 3 * i;
                let wnn = self.w[rn * rows + rn];
                if !(wnn > 0.0) {
                    continue;
                }
                let vn = self.vc[rn];
                let bounce = restitution > 0.0 && c.vn_before < -p.restitution_threshold;
                let delta = if bounce && c.gap <= 0.0 {
                    -(vn + restitution * c.vn_before) * self.inv_w[rn]
                } else {
                    soft(vn, c.gap, self.lambda[rn], self.inv_w[rn])
                };
                let new = (self.lambda[rn] + delta).max(0.0);
                apply(&self.w, rows, rn, new - self.lambda[rn], &mut self.vc);
                self.lambda[rn] = new;
                // Friction: both tangents at once, clamped to the cone.
                let (r1, r2) = (rn + 1, rn + 2);
                let (w1, w2) = (self.w[r1 * rows + r1], self.w[r2 * rows + r2]);
                if !(w1 > 0.0 && w2 > 0.0) {
                    continue;
                }
                let mut l1 = self.lambda[r1] - self.vc[r1] * self.inv_w[r1];
                let mut l2 = self.lambda[r2] - self.vc[r2] * self.inv_w[r2];
                let limit = mu * new;
                let norm = (l1 * l1 + l2 * l2).sqrt();
                if norm > limit {
                    let s = if norm > 0.0 { limit / norm } else { 0.0 };
                    l1 *= s;
                    l2 *= s;
                }
                let deltas = [l1 - self.lambda[r1], l2 - self.lambda[r2]];
                apply_pair(&self.w, rows, [r1, r2], deltas, &mut self.vc);
                self.lambda[r1] = l1;
                self.lambda[r2] = l2;
            }
        }
    }
}

/// `apply` of two columns in one pass: each entry gets the first column's
/// term, then the second's, as two `apply` calls would add them.
fn apply_pair(w: &[f32], rows: usize, [c1, c2]: [usize; 2], [d1, d2]: [f32; 2], vc: &mut [f32]) {
    if d1 == 0.0 || d2 == 0.0 {
        apply(w, rows, c1, d1, vc);
        apply(w, rows, c2, d2, vc);
        return;
    }
    let (w1, w2) = (
        &w[c1 * rows..(c1 + 1) * rows],
        &w[c2 * rows..(c2 + 1) * rows],
    );
    for ((v, a), b) in vc.iter_mut().zip(w1).zip(w2) {
        *v += a * d1;
        *v += b * d2;
    }
}

/// `vc += W[:, col] · delta` (`w` column-major).
fn apply(w: &[f32], rows: usize, col: usize, delta: f32, vc: &mut [f32]) {
    if delta == 0.0 {
        return;
    }
    for (v, w) in vc.iter_mut().zip(&w[col * rows..(col + 1) * rows]) {
        *v += w * delta;
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::Robot;
    use crate::physics::aba::aba;

    /// The branch-wise Delassus matrix equals the one read off full
    /// responses (every body's twist change for every row), with every
    /// sphere and every joint limit active: foot and knee on one body, the
    /// base sphere, limit rows in each leg. Tolerance 1e-5 of the largest
    /// entry: the base-coupled entries sum the same terms in another order.
    #[test]
    fn branch_delassus_equals_full_responses() {
        let robot = Robot::load("a1").unwrap();
        let m = &robot.model;
        let mut state = robot.standing_state(0.1);
        state
            .qd
            .iter_mut()
            .enumerate()
            .for_each(|(i, q)| *q = 0.1 * i as f32);
        let mut ws = AbaWorkspace::new(m);
        let g = Vec3::new(0.0, 0.0, -9.81);
        assert!(aba(
            m,
            &state,
            &vec![0.0; m.num_joints()],
            &[],
            &[],
            g,
            &mut ws
        ));
        let params = ContactParams {
            margin: 10.0,
            joint_limit_margin: 10.0,
            ..ContactParams::default()
        };
        let mut solver = ContactSolver::new(m);
        solver.detect(m, &ws, &Heightfield::flat(), &params);
        solver.detect_limits(m, &params, &state.q);
        assert_eq!(solver.active.len(), m.contacts.len());
        assert_eq!(solver.limits.len(), m.num_joints());
        assert!(solver.build_delassus(m, &mut ws));
        let rows = 3 * solver.active.len() + solver.limits.len();
        let nc = 3 * solver.active.len();
        let largest = solver.w.iter().fold(0.0f32, |a, w| a.max(w.abs()));
        let mut worst = 0.0f32;
        for r in 0..rows {
            let (mut dv, mut dqd) = ([Motion::ZERO], vec![[0.0]; m.num_joints()]);
            let all = 1..m.num_bodies();
            if r < nc {
                let c = solver.active[r / 3];
                let imp = [(c.body, [c.jac[r % 3]])];
                assert!(ws.impulse_responses(m, &imp, &[], all, &mut dv, &mut dqd));
            } else {
                let l = solver.limits[r - nc];
                let imp = [(l.joint, [l.sign])];
                assert!(ws.impulse_responses(m, &[], &imp, all, &mut dv, &mut dqd));
            }
            for r2 in 0..rows {
                let full = if r2 < nc {
                    let c2 = &solver.active[r2 / 3];
                    ws.resp_vel[c2.body][0].dot(&c2.jac[r2 % 3])
                } else {
                    let l2 = &solver.limits[r2 - nc];
                    l2.sign * dqd[l2.joint][0]
                };
                worst = worst.max((solver.w[r * rows + r2] - full).abs());
            }
        }
        assert!(
            worst <= 1e-5 * largest,
            "largest difference {worst}, largest entry {largest}"
        );
    }
}
