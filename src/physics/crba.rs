//! Composite-rigid-body algorithm (Featherstone 2008, §6.2): the joint-space
//! inertia matrix `M(q)` of a floating-base tree.

use super::kinematics::Kinematics;
use super::robot_state::RobotState;
use crate::model::RobotModel;
use crate::spatial::{ArticulatedInertia, Force};

/// `M(q)` as a dense row-major `[num_dofs × num_dofs]` matrix, generalized
/// velocities ordered `[ω_body, v_body, q̇]` (base rows absent for a fixed
/// base). Armature is on the joint diagonal.
pub fn crba(model: &RobotModel, state: &RobotState) -> Vec<f32> {
    let nb = model.num_bodies();
    let nbase = model.base_dofs();
    let n = model.num_dofs();
    let mut kin = Kinematics::new(model);
    kin.update(model, state);
    let mut comp: Vec<ArticulatedInertia> =
        model.bodies.iter().map(|b| b.spatial_inertia).collect();
    for i in (1..nb).rev() {
        let p = model.bodies[i].parent;
        let c = kin.pose_up[i].inertia_to_parent(&comp[i]);
        comp[p] += c;
    }
    let mut m = vec![0.0f32; n * n];
    for i in 1..nb {
        let ji = nbase + i - 1;
        let s = model.joints[i - 1].axis;
        let mut f = Force::new(comp[i].ang * s, comp[i].cross.transpose() * s);
        m[ji * n + ji] = s.dot(f.ang) + model.joints[i - 1].armature;
        let mut j = i;
        while j != 0 {
            f = kin.pose_up[j].force_to_parent(&f);
            j = model.bodies[j].parent;
            if j != 0 {
                let jj = nbase + j - 1;
                let val = model.joints[j - 1].axis.dot(f.ang);
                m[ji * n + jj] = val;
                m[jj * n + ji] = val;
            }
        }
        if nbase == 6 {
            for (r, val) in f.to_array().into_iter().enumerate() {
                m[r * n + ji] = val;
                m[ji * n + r] = val;
            }
        }
    }
    if nbase == 6 {
        let base = comp[0].to_mat6();
        for r in 0..6 {
            for c in 0..6 {
                m[r * n + c] = base[r][c];
            }
        }
    }
    m
}
