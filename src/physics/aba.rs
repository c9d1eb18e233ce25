//! Articulated-body algorithm (Featherstone 2008, §7.3 and §9.3): forward
//! dynamics of a floating-base tree in O(n), and the impulse response that
//! reuses its factorisation (ch. 7, inverse operational-space inertia).
//!
//! Gravity enters as a fictitious acceleration of the base: the passes solve
//! for `a' = a − a_g` with no gravity forces, then add `a_g` back to the base.

use std::ops::Range;

use glam::{Vec3, Vec3A};

use super::kinematics::{joint_motion, Kinematics};
use super::robot_state::RobotState;
use crate::model::RobotModel;
use crate::spatial::{ArticulatedInertia, Cholesky6, Force, Matrix3, Motion, Real, Vector3};

/// The scalar of vector type `V`.
type S<V> = <V as Vector3>::Scalar;

/// Workspace and results of one ABA call, for one env (`V = Vec3A`) or one
/// env per lane ([`Vec3x8`]). After [`aba`], the articulated inertias and
/// projections stay valid for [`AbaWorkspace::impulse_responses`] until the
/// next call.
#[derive(Clone, Debug, Default)]
pub struct AbaWorkspace<V: Vector3 = Vec3A> {
    /// Spatial inertia of each body (body frame) that ABA simulates with:
    /// the model's, unless the caller writes per-env values (mass scale,
    /// payload) here. `[num_bodies]`.
    pub body_inertia: Vec<ArticulatedInertia<V>>,
    /// Placements and velocities of the state ABA was called on.
    pub kin: Kinematics<V>,
    /// Velocity-product acceleration `c_i = v_i ×ₘ s_i q̇_i`, `[num_bodies]`.
    bias_acc: Vec<Motion<V>>,
    /// Articulated inertias, body coordinates, `[num_bodies]`.
    inertia: Vec<ArticulatedInertia<V>>,
    /// Articulated bias forces, `[num_bodies]`.
    bias_force: Vec<Force<V>>,
    /// `U_i = I^A_i s_i`, `[num_bodies]` (entry 0 unused).
    u_col: Vec<Force<V>>,
    /// `1 / D_i`, `D_i = s_iᵀ U_i + armature + extra`, `[num_bodies]`.
    d_inv: Vec<S<V>>,
    /// `u_i = τ_i − s_iᵀ p^A_i`, `[num_bodies]`.
    u_scalar: Vec<S<V>>,
    /// Factor of the base's articulated inertia.
    base_chol: Cholesky6<S<V>>,
    /// Scratch for impulse responses, up to 3 at once, `[num_bodies]`.
    resp_force: Vec<[Force<V>; 3]>,
    /// Joint impulse on each body's joint (entry 0 unused), `[num_bodies]`.
    resp_tau: Vec<[S<V>; 3]>,
    /// Bodies on the impulses' paths to the root, leaves first.
    path: Vec<usize>,
    /// Whether each body is on `path` (all false between calls), `[num_bodies]`.
    on_path: Vec<bool>,
    /// `u_i` of each response, `[num_bodies]`.
    u_resp: Vec<[S<V>; 3]>,
    /// Body velocity changes of the last impulse responses (up to 3), body
    /// coordinates, `[num_bodies]`.
    pub resp_vel: Vec<[Motion<V>; 3]>,
    /// Base spatial acceleration in base coordinates (output).
    pub base_acc: Motion<V>,
    /// Joint accelerations `[num_joints]` (output).
    pub qdd: Vec<S<V>>,
}

impl<V: Vector3> AbaWorkspace<V> {
    /// Workspace sized for `model`.
    pub fn new(model: &RobotModel) -> Self {
        let n = model.num_bodies();
        let zero = S::<V>::splat(0.0);
        Self {
            body_inertia: model
                .bodies
                .iter()
                .map(|b| ArticulatedInertia::splat(&b.spatial_inertia))
                .collect(),
            kin: Kinematics::new(model),
            bias_acc: vec![Motion::zero(); n],
            inertia: vec![ArticulatedInertia::zero(); n],
            bias_force: vec![Force::zero(); n],
            u_col: vec![Force::zero(); n],
            d_inv: vec![zero; n],
            u_scalar: vec![zero; n],
            base_chol: Cholesky6::default(),
            resp_force: vec![[Force::zero(); 3]; n],
            resp_tau: vec![[zero; 3]; n],
            path: Vec::with_capacity(n),
            on_path: vec![false; n],
            u_resp: vec![[zero; 3]; n],
            resp_vel: vec![[Motion::zero(); 3]; n],
            base_acc: Motion::zero(),
            qdd: vec![zero; model.num_joints()],
        }
    }
}

impl<V: Vector3> AbaWorkspace<V> {
    /// Generalized velocity changes `M⁻¹ Jᵀ f` of `K ≤ 3` impulse sets at
    /// once (e.g. the three directions of one contact) on the state of the
    /// last [`aba`] call: spatial impulses `impulses` (body index, impulse
    /// `k` in body coordinates) and joint-space impulses `joint_impulses`
    /// (joint index, N·m·s per set); repeated bodies or joints add up.
    /// Writes the base changes into `dv_base`, and for the bodies in
    /// `forward` (a range of body indices ≥ 1 whose parents are the base or
    /// in the range; `1..num_bodies` for all) their twist changes into
    /// [`Self::resp_vel`]`[i][k]` and their joints' rate changes into `dqd`
    /// (`[num_joints]` of `K`); other entries keep old values.
    /// [`Self::base_bias`] then holds the impulses' bias at the base.
    /// Each set gets exactly the operations of a single response; the sets
    /// share the passes over the tree. Returns false if the last ABA
    /// factorisation failed.
    pub fn impulse_responses<const K: usize>(
        &mut self,
        model: &RobotModel,
        impulses: &[(usize, [Force<V>; K])],
        joint_impulses: &[(usize, [S<V>; K])],
        forward: Range<usize>,
        dv_base: &mut [Motion<V>; K],
        dqd: &mut [[S<V>; K]],
    ) -> <S<V> as Real>::Mask {
        let base = BaseInForward::Moves;
        self.responses(model, impulses, joint_impulses, forward, base, dv_base, dqd)
    }

    /// As [`Self::impulse_responses`], but the forward pass holds the base
    /// still: `resp_vel` and `dqd` are the branch's own part of the
    /// response, the velocity change it would have on a welded base.
    /// `dv_base` and [`Self::base_bias`] are those of the full response.
    /// The full response of a body on the path adds the base coupling:
    /// along a unit impulse `g` of bias `q_g`, `−q_g · dv_base`
    /// (the forward pass is linear in the base change; see
    /// [`Self::base_bias`]). The contact solve's leg blocks.
    pub fn impulse_responses_base_held<const K: usize>(
        &mut self,
        model: &RobotModel,
        impulses: &[(usize, [Force<V>; K])],
        joint_impulses: &[(usize, [S<V>; K])],
        forward: Range<usize>,
        dv_base: &mut [Motion<V>; K],
        dqd: &mut [[S<V>; K]],
    ) -> <S<V> as Real>::Mask {
        let base = BaseInForward::Held;
        self.responses(model, impulses, joint_impulses, forward, base, dv_base, dqd)
    }

    #[allow(clippy::too_many_arguments)]
    fn responses<const K: usize>(
        &mut self,
        model: &RobotModel,
        impulses: &[(usize, [Force<V>; K])],
        joint_impulses: &[(usize, [S<V>; K])],
        forward: Range<usize>,
        base: BaseInForward,
        dv_base: &mut [Motion<V>; K],
        dqd: &mut [[S<V>; K]],
    ) -> <S<V> as Real>::Mask {
        const { assert!(K <= 3) };
        // Only the bodies on the impulses' paths to the root take part in
        // the backward pass; leaves first (descending index).
        let mut path = std::mem::take(&mut self.path);
        path.clear();
        let starts = impulses.iter().map(|(b, _)| *b);
        for mut i in starts.chain(joint_impulses.iter().map(|(j, _)| j + 1)) {
            while i != 0 && !self.on_path[i] {
                self.on_path[i] = true;
                path.push(i);
                i = model.bodies[i].parent;
            }
        }
        if impulses.len() + joint_impulses.len() > 1 {
            path.sort_unstable_by(|a, b| b.cmp(a));
        }
        let zero = S::<V>::splat(0.0);
        for &i in path.iter().chain(&[0]) {
            self.resp_force[i][..K].fill(Force::zero());
            self.resp_tau[i][..K].fill(zero);
        }
        for (b, f) in impulses {
            for k in 0..K {
                self.resp_force[*b][k] -= f[k];
            }
        }
        for (j, t) in joint_impulses {
            for k in 0..K {
                self.resp_tau[j + 1][k] = self.resp_tau[j + 1][k] + t[k];
            }
        }
        // Backward: p_i ← −f_i; u_i = τ_i − sᵀp_i; p_λ += X (p_i + U_i u_i / D_i).
        for &i in &path {
            let s = V::splat(model.joints[i - 1].axis);
            let parent = model.bodies[i].parent;
            for k in 0..K {
                let p = self.resp_force[i][k];
                let u = self.resp_tau[i][k] - s.dot(p.ang);
                self.u_resp[i][k] = u;
                let pa = p + self.u_col[i].scale(u * self.d_inv[i]);
                let up = self.kin.pose_up[i].force_to_parent(&pa);
                self.resp_force[parent][k] += up;
            }
        }
        for k in 0..K {
            dv_base[k] = if model.fixed_base {
                Motion::zero()
            } else {
                let minus = self.resp_force[0][k].scale(S::<V>::splat(-1.0));
                self.base_chol.solve_force(&minus)
            };
            self.resp_vel[0][k] = match base {
                BaseInForward::Moves => dv_base[k],
                BaseInForward::Held => Motion::zero(),
            };
        }
        for i in forward {
            let parent = model.bodies[i].parent;
            let on_path = self.on_path[i];
            for k in 0..K {
                let a = self.kin.pose_up[i].motion_from_parent(&self.resp_vel[parent][k]);
                // Off the path no impulse passed: u_i = 0.
                let u = if on_path { self.u_resp[i][k] } else { zero };
                let qdd = (u - a.dot(&self.u_col[i])) * self.d_inv[i];
                dqd[i - 1][k] = qdd;
                self.resp_vel[i][k] = a + joint_motion(model, i - 1, qdd);
            }
        }
        for &i in &path {
            self.on_path[i] = false;
        }
        self.path = path;
        let finite = S::<V>::splat(1.0).gt(zero);
        dv_base.iter().fold(finite, |ok, a| ok & a.finite())
    }

    /// Bias `q_k` at the base of impulse set `k` of the last
    /// [`Self::impulse_responses`] (base coordinates): `dv_base = −M_A⁻¹ q`
    /// with `M_A` the base's articulated inertia. A body whose path to the
    /// root leaves the base by another child sees that base change alone, so
    /// the velocity it gains along its own unit impulse `g` (whose bias is
    /// `q_g`) is `−q_g · dv_base`: the Delassus entries between two
    /// branches of the tree.
    pub fn base_bias(&self, k: usize) -> Force<V> {
        self.resp_force[0][k]
    }
}

/// What the forward pass of an impulse response starts from.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum BaseInForward {
    /// The base's velocity change: the full response.
    Moves,
    /// No base change: each branch's own part.
    Held,
}

/// Forward dynamics: base acceleration and `q̈` for joint torques `tau`
/// (`[num_joints]`), external forces `f_ext` on bodies (body coordinates,
/// `[num_bodies]` or empty) and gravity `gravity_world` (m/s²).
///
/// `extra_diag` (`[num_joints]` or empty) is added to each joint's
/// articulated-inertia diagonal, next to the armature: the stepper passes
/// `dt · damping` there to make joint damping implicit.
///
/// Body inertias come from [`AbaWorkspace::body_inertia`].
///
/// Results: [`AbaWorkspace::base_acc`] (spatial acceleration in base
/// coordinates; zero for a fixed base) and [`AbaWorkspace::qdd`]. Returns
/// false when the base's articulated inertia is not positive definite (a
/// corrupt state); outputs are then not finite.
pub fn aba(
    model: &RobotModel,
    state: &RobotState,
    tau: &[f32],
    f_ext: &[Force],
    extra_diag: &[f32],
    gravity_world: Vec3,
    ws: &mut AbaWorkspace,
) -> bool {
    ws.kin.update(model, state);
    let g = Vec3A::from(gravity_world);
    aba_passes(model, &state.qd, tau, f_ext, extra_diag, g, ws)
}

/// [`aba`]'s passes on the placements and velocities already in
/// [`AbaWorkspace::kin`] (of the state with joint rates `qd`), for one env
/// or for one env per lane: returns where (per lane) the base's
/// articulated inertia is positive definite.
pub fn aba_passes<V: Vector3>(
    model: &RobotModel,
    qd: &[S<V>],
    tau: &[S<V>],
    f_ext: &[Force<V>],
    extra_diag: &[S<V>],
    gravity_world: V,
    ws: &mut AbaWorkspace<V>,
) -> <S<V> as Real>::Mask {
    let nb = model.num_bodies();
    let zero = S::<V>::splat(0.0);
    // Pass 1: velocities (done by kinematics), bias accelerations and forces.
    for i in 0..nb {
        let v = ws.kin.vel[i];
        let ri = &ws.body_inertia[i];
        ws.inertia[i] = *ri;
        let mut p = v.cross_force(&ri.mul_motion(&v));
        if let Some(f) = f_ext.get(i) {
            p -= *f;
        }
        ws.bias_force[i] = p;
        ws.bias_acc[i] = if i == 0 {
            Motion::zero()
        } else {
            v.cross_motion(&joint_motion(model, i - 1, qd[i - 1]))
        };
    }
    // Pass 2: articulated inertias, leaves to root.
    for i in (1..nb).rev() {
        let j = &model.joints[i - 1];
        let s = V::splat(j.axis);
        let ia = ws.inertia[i];
        let u_col = Force {
            ang: ia.ang * s,
            lin: ia.cross.transpose() * s,
        };
        let extra = extra_diag.get(i - 1).copied().unwrap_or(zero);
        let d = s.dot(u_col.ang) + S::<V>::splat(j.armature) + extra;
        let d_inv = S::<V>::splat(1.0) / d;
        let u = tau[i - 1] - s.dot(ws.bias_force[i].ang);
        ws.u_col[i] = u_col;
        ws.d_inv[i] = d_inv;
        ws.u_scalar[i] = u;
        let ia_a = ia.sub_outer(&u_col, d);
        let pa = ws.bias_force[i] + ia_a.mul_motion(&ws.bias_acc[i]) + u_col.scale(u * d_inv);
        let parent = model.bodies[i].parent;
        let up = ws.kin.pose_up[i];
        ws.inertia[parent] += up.inertia_to_parent(&ia_a);
        ws.bias_force[parent] += up.force_to_parent(&pa);
    }
    // Pass 3: accelerations, root to leaves.
    let rot_t = ws.kin.pose_world[0].rot.transpose();
    let g_base = Motion {
        ang: V::ZERO,
        lin: rot_t * gravity_world,
    };
    let mut ok = S::<V>::splat(1.0).gt(zero);
    let a0 = if model.fixed_base {
        g_base.scale(S::<V>::splat(-1.0))
    } else {
        let (ch, pd) = Cholesky6::factor_where(&ws.inertia[0].to_mat6());
        ok = pd;
        ws.base_chol = ch;
        let a0 = ch.solve_force(&ws.bias_force[0].scale(S::<V>::splat(-1.0)));
        let nan = V::splat(Vec3A::NAN);
        Motion {
            ang: V::select(ok, a0.ang, nan),
            lin: V::select(ok, a0.lin, nan),
        }
    };
    // Reuse bias_acc as the (relative) body accelerations a'.
    ws.bias_acc[0] = a0;
    for i in 1..nb {
        let parent = model.bodies[i].parent;
        let a = ws.kin.pose_up[i].motion_from_parent(&ws.bias_acc[parent]) + ws.bias_acc[i];
        let qdd = (ws.u_scalar[i] - a.dot(&ws.u_col[i])) * ws.d_inv[i];
        ws.qdd[i - 1] = qdd;
        ws.bias_acc[i] = a + joint_motion(model, i - 1, qdd);
    }
    ws.base_acc = if model.fixed_base {
        Motion::zero()
    } else {
        a0 + g_base
    };
    ok
}

#[cfg(test)]
#[path = "aba_tests.rs"]
mod tests;
