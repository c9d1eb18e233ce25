//! Tests of ABA over env lanes ([`super`]), with access to its private
//! state.

use glam::{Mat3, Vec3};
use wide::f32x8;

use super::*;
use crate::physics::test_robots::{random_state, robots};
use crate::rng::Rng;
use crate::spatial::{lanes_of, Pose, Vec3x8, LANES};

/// The bits of a pose, a motion and a force, for exact comparison.
fn pose_bits(p: &Pose) -> Vec<u32> {
    let m = p.rot.to_cols_array();
    m.iter()
        .chain(&p.trans.to_array())
        .map(|x| x.to_bits())
        .collect()
}

fn six_bits(ang: Vec3A, lin: Vec3A) -> Vec<u32> {
    ang.to_array()
        .iter()
        .chain(&lin.to_array())
        .map(|x| x.to_bits())
        .collect()
}

/// Kinematics and ABA of 8 (and of 3) envs side by side give every lane
/// the bits of that env's own scalar [`aba`]: placements, twists, the
/// projections and base factor the impulse responses read, base
/// acceleration and `q̈`, for random states, torques, implicit damping,
/// body inertias and gravity per env, on every shipped robot and ANYmal C.
#[test]
fn lane_aba_equals_each_lanes_scalar_aba() {
    let mut rng = Rng::new(11);
    for robot in &robots() {
        let m = &robot.model;
        let (nj, nb) = (m.num_joints(), m.num_bodies());
        for k in [LANES, 3] {
            let mut scalar: Vec<AbaWorkspace> = (0..k).map(|_| AbaWorkspace::new(m)).collect();
            let mut lanes = AbaWorkspace::<Vec3x8>::new(m);
            let states: Vec<_> = (0..k).map(|_| random_state(robot, &mut rng)).collect();
            let mut r = |lo, hi| rng.range(lo, hi);
            let tau: Vec<Vec<f32>> = (0..k)
                .map(|_| (0..nj).map(|_| r(-20.0, 20.0)).collect())
                .collect();
            let extra: Vec<Vec<f32>> = (0..k)
                .map(|_| (0..nj).map(|_| r(0.0, 0.01)).collect())
                .collect();
            let g: Vec<Vec3> = (0..k)
                .map(|_| Vec3::new(r(-1.0, 1.0), r(-1.0, 1.0), r(-10.0, -9.0)))
                .collect();
            for (ws, _) in scalar.iter_mut().zip(0..k) {
                for (b, body) in ws.body_inertia.iter_mut().zip(&m.bodies) {
                    let s = r(0.8, 1.2);
                    *b = ArticulatedInertia::rigid(
                        body.mass * s,
                        body.com,
                        body.inertia_com * s + Mat3::IDENTITY * 1e-4,
                    );
                }
            }
            for i in 0..nb {
                let per: Vec<_> = scalar.iter().map(|w| w.body_inertia[i]).collect();
                lanes.body_inertia[i] = ArticulatedInertia::from_lanes(&per);
            }
            let joint =
                |x: &[Vec<f32>], j: usize| lanes_of(&x.iter().map(|v| v[j]).collect::<Vec<_>>());
            let q: Vec<Vec<f32>> = states.iter().map(|s| s.q.clone()).collect();
            let qd: Vec<Vec<f32>> = states.iter().map(|s| s.qd.clone()).collect();
            let (q8, qd8, tau8, extra8): (Vec<f32x8>, Vec<f32x8>, Vec<f32x8>, Vec<f32x8>) = (
                (0..nj).map(|j| joint(&q, j)).collect(),
                (0..nj).map(|j| joint(&qd, j)).collect(),
                (0..nj).map(|j| joint(&tau, j)).collect(),
                (0..nj).map(|j| joint(&extra, j)).collect(),
            );
            let poses: Vec<Pose> = states.iter().map(|s| s.base_pose()).collect();
            let vels: Vec<Motion> = states.iter().map(|s| s.base_vel).collect();
            let g8 = Vec3x8::from_lanes(&g.iter().map(|g| Vec3A::from(*g)).collect::<Vec<_>>());
            lanes.kin.update_coords(
                m,
                Pose::from_lanes(&poses),
                Motion::from_lanes(&vels),
                &q8,
                &qd8,
            );
            let good = aba_passes(m, &qd8, &tau8, &[], &extra8, g8, &mut lanes);
            assert_eq!(
                f32x8::mask_bits(good) & ((1 << k) - 1),
                (1 << k) - 1,
                "{}",
                m.name
            );
            for l in 0..k {
                let ws = &mut scalar[l];
                assert!(aba(m, &states[l], &tau[l], &[], &extra[l], g[l], ws));
                let mut copy = AbaWorkspace::new(m);
                copy.copy_lane(&lanes, l);
                for i in 0..nb {
                    let (a, b) = (&ws.kin, &copy.kin);
                    assert_eq!(
                        pose_bits(&a.pose_up[i]),
                        pose_bits(&b.pose_up[i]),
                        "{} body {i}",
                        m.name
                    );
                    assert_eq!(pose_bits(&a.pose_world[i]), pose_bits(&b.pose_world[i]));
                    assert_eq!(
                        six_bits(a.vel[i].ang, a.vel[i].lin),
                        six_bits(b.vel[i].ang, b.vel[i].lin)
                    );
                    let (u, v) = (ws.u_col[i], copy.u_col[i]);
                    assert_eq!(
                        six_bits(u.ang, u.lin),
                        six_bits(v.ang, v.lin),
                        "{} body {i}",
                        m.name
                    );
                    assert_eq!(ws.d_inv[i].to_bits(), copy.d_inv[i].to_bits());
                }
                let (a, b) = (ws.base_acc, copy.base_acc);
                assert_eq!(
                    six_bits(a.ang, a.lin),
                    six_bits(b.ang, b.lin),
                    "{} lane {l}",
                    m.name
                );
                let bits = |x: &[f32]| x.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
                assert_eq!(bits(&ws.qdd), bits(&copy.qdd), "{} lane {l}", m.name);
                let e = [1.0, -2.0, 0.5, 3.0, -1.0, 0.25];
                assert_eq!(
                    ws.base_chol.solve(e).map(f32::to_bits),
                    copy.base_chol.solve(e).map(f32::to_bits)
                );
            }
        }
    }
}

impl AbaWorkspace {
    /// Lane `l` of the ABA of a workspace of lanes: what the impulse
    /// responses and the contact solve read (placements, velocities,
    /// projections, the base's factor) and the results.
    fn copy_lane(&mut self, lanes: &AbaWorkspace<Vec3x8>, l: usize) {
        let (kin, from) = (&mut self.kin, &lanes.kin);
        for i in 0..kin.pose_up.len() {
            kin.pose_up[i] = from.pose_up[i].lane(l);
            kin.pose_world[i] = from.pose_world[i].lane(l);
            kin.vel[i] = from.vel[i].lane(l);
            self.u_col[i] = lanes.u_col[i].lane(l);
            self.d_inv[i] = lanes.d_inv[i].as_array()[l];
        }
        self.base_chol = lanes.base_chol.map(|x| x.as_array()[l]);
        self.base_acc = lanes.base_acc.lane(l);
        for (q, from) in self.qdd.iter_mut().zip(&lanes.qdd) {
            *q = from.as_array()[l];
        }
    }
}
