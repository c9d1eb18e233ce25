//! Forward and inverse dynamics are inverses: for random states of every
//! robot, `aba(q, v, M(q)·a + h(q, v)) = a`, RNEA of ABA's acceleration
//! reproduces the torques with zero base wrench, and CRBA's `M(q)` is
//! symmetric positive definite and equals RNEA's columns `M e_i = rnea(e_i) − h`.
//!
//! Tolerance: 2e-3 relative to `1 + |x|` — f32 round-off through 13 bodies
//! and mass ratios of ~100 (trunk vs foot) in the worst-conditioned states.

mod common;

use common::*;
use glam::Vec3;
use pronk::model::Robot;
use pronk::physics::{aba, crba, rnea, AbaWorkspace};
use pronk::rng::Rng;
use pronk::spatial::{Force, Motion};

const G: Vec3 = Vec3::new(0.0, 0.0, -9.81);
const TOL: f32 = 2e-3;

fn robots() -> Vec<Robot> {
    let mut v: Vec<Robot> = SHIPPED.iter().map(|n| shipped(n)).collect();
    v.extend(shared_robot("legged_gym_a1/a1.urdf"));
    v.extend(shared_robot("legged_gym_anymal_c/anymal_c.urdf"));
    v
}

#[test]
fn aba_of_rnea_torque_returns_the_acceleration() {
    let mut rng = Rng::new(7);
    for robot in robots() {
        let m = &robot.model;
        let mut ws = AbaWorkspace::new(m);
        for _ in 0..20 {
            let s = random_state(m, &mut rng);
            let acc: Vec<f32> = (0..m.num_dofs()).map(|_| rng.range(-3.0, 3.0)).collect();
            let tau_full = rnea(m, &s, &acc, G);
            // The base is unactuated: supply RNEA's base wrench as an external force.
            let w = &tau_full[0..6];
            let mut f_ext = vec![Force::ZERO; m.num_bodies()];
            f_ext[0] = Force::new(Vec3::new(w[0], w[1], w[2]), Vec3::new(w[3], w[4], w[5]));
            assert!(aba(m, &s, &tau_full[6..], &f_ext, &[], G, &mut ws));
            let mut got = ws.base_acc.ang.to_array().to_vec();
            got.extend(ws.base_acc.lin.to_array());
            got.extend(&ws.qdd);
            let err = max_rel_err(&got, &acc);
            assert!(
                err < TOL,
                "{}: aba(rnea(a)) differs from a by {err}",
                m.name
            );
        }
    }
}

#[test]
fn rnea_of_aba_acceleration_gives_torques_and_zero_base_wrench() {
    let mut rng = Rng::new(11);
    for robot in robots() {
        let m = &robot.model;
        let mut ws = AbaWorkspace::new(m);
        for _ in 0..20 {
            let s = random_state(m, &mut rng);
            let tau: Vec<f32> = (0..m.num_joints())
                .map(|_| rng.range(-20.0, 20.0))
                .collect();
            assert!(aba(m, &s, &tau, &[], &[], G, &mut ws));
            let mut acc = ws.base_acc.ang.to_array().to_vec();
            acc.extend(ws.base_acc.lin.to_array());
            acc.extend(&ws.qdd);
            let back = rnea(m, &s, &acc, G);
            let mut expect = vec![0.0; 6];
            expect.extend(&tau);
            // Scale by the torque magnitude so the check is relative.
            let err = back
                .iter()
                .zip(&expect)
                .map(|(a, b)| (a - b).abs())
                .fold(0.0, f32::max)
                / 20.0;
            assert!(
                err < TOL,
                "{}: rnea(aba(tau)) differs from (0, tau) by {err}",
                m.name
            );
        }
    }
}

#[test]
fn crba_is_symmetric_positive_definite_and_matches_rnea_columns() {
    let mut rng = Rng::new(3);
    for robot in robots() {
        let m = &robot.model;
        let n = m.num_dofs();
        for _ in 0..5 {
            let s = random_state(m, &mut rng);
            let mm = crba(m, &s);
            for i in 0..n {
                for j in 0..n {
                    let (a, b) = (mm[i * n + j], mm[j * n + i]);
                    assert!(
                        (a - b).abs() <= 1e-5 * (1.0 + a.abs()),
                        "{}: M not symmetric at {i},{j}",
                        m.name
                    );
                }
            }
            assert!(cholesky_ok(&mm, n), "{}: M not positive definite", m.name);
            // M e_i = rnea(q, v, e_i) − rnea(q, v, 0), with gravity off.
            let h = rnea(m, &s, &vec![0.0; n], Vec3::ZERO);
            let scale = mm.iter().fold(0.0f32, |a, b| a.max(b.abs()));
            for i in 0..n {
                let mut e = vec![0.0; n];
                e[i] = 1.0;
                let col = rnea(m, &s, &e, Vec3::ZERO);
                for r in 0..n {
                    let d = (col[r] - h[r] - mm[r * n + i]).abs();
                    assert!(
                        d < 1e-4 * scale,
                        "{}: M[{r},{i}] = {} but rnea gives {}",
                        m.name,
                        mm[r * n + i],
                        col[r] - h[r]
                    );
                }
            }
        }
    }
}

#[test]
fn impulse_response_equals_inverse_mass_matrix() {
    let mut rng = Rng::new(5);
    let robot = shipped("a1");
    let m = &robot.model;
    let n = m.num_dofs();
    let mut ws = AbaWorkspace::new(m);
    let s = random_state(m, &mut rng);
    assert!(aba(m, &s, &vec![0.0; m.num_joints()], &[], &[], G, &mut ws));
    let mm = crba(m, &s);
    // A unit force at the foot body; M · Δv must equal Jᵀ f (the generalized force).
    let body = m.contacts[0].body;
    let f = Force::new(Vec3::new(0.01, -0.02, 0.03), Vec3::new(0.0, 0.0, 1.0));
    let mut dv = [Motion::ZERO];
    let mut rates = vec![[0.0]; m.num_joints()];
    assert!(ws.impulse_responses(
        m,
        &[(body, [f])],
        &[],
        1..m.num_bodies(),
        &mut dv,
        &mut rates
    ));
    let (dv, dqd): (Motion, Vec<f32>) = (dv[0], rates.iter().map(|r| r[0]).collect());
    let mut x = dv.ang.to_array().to_vec();
    x.extend(dv.lin.to_array());
    x.extend(&dqd);
    let mx: Vec<f32> = (0..n)
        .map(|r| (0..n).map(|c| mm[r * n + c] * x[c]).sum())
        .collect();
    // Generalized force of f: the RNEA of a zero-velocity, zero-gravity system
    // with f as external force equals −Jᵀf; compare through ABA instead:
    let mut f_ext = vec![Force::ZERO; m.num_bodies()];
    f_ext[body] = f;
    let zero = pronk::physics::RobotState {
        base_vel: Motion::ZERO,
        qd: vec![0.0; m.num_joints()],
        ..s.clone()
    };
    let mut ws2 = AbaWorkspace::new(m);
    assert!(aba(
        m,
        &zero,
        &vec![0.0; m.num_joints()],
        &f_ext,
        &[],
        Vec3::ZERO,
        &mut ws2
    ));
    let mut a = ws2.base_acc.ang.to_array().to_vec();
    a.extend(ws2.base_acc.lin.to_array());
    a.extend(&ws2.qdd);
    assert!(
        max_rel_err(&x, &a) < TOL,
        "impulse response differs from ABA with the same force"
    );
    let ma: Vec<f32> = (0..n)
        .map(|r| (0..n).map(|c| mm[r * n + c] * a[c]).sum())
        .collect();
    assert!(max_rel_err(&mx, &ma) < TOL);
}

fn cholesky_ok(m: &[f32], n: usize) -> bool {
    let mut l = vec![0.0f64; n * n];
    for j in 0..n {
        let mut d = m[j * n + j] as f64;
        for k in 0..j {
            d -= l[j * n + k] * l[j * n + k];
        }
        if d <= 0.0 {
            return false;
        }
        let d = d.sqrt();
        l[j * n + j] = d;
        for i in j + 1..n {
            let mut s = m[i * n + j] as f64;
            for k in 0..j {
                s -= l[i * n + k] * l[j * n + k];
            }
            l[i * n + j] = s / d;
        }
    }
    true
}

/// Three impulse responses at once (a contact's normal and tangents) are
/// bit-for-bit the three single responses.
#[test]
fn batched_impulse_responses_equal_single_ones() {
    let mut rng = Rng::new(8);
    let robot = shipped("a1");
    let m = &robot.model;
    let mut ws = AbaWorkspace::new(m);
    let s = random_state(m, &mut rng);
    assert!(aba(m, &s, &vec![0.0; m.num_joints()], &[], &[], G, &mut ws));
    let body = m.contacts[1].body;
    let forces: [Force; 3] = std::array::from_fn(|k| {
        let d = Vec3::AXES[k];
        Force::new(Vec3::new(0.02, -0.01, 0.05).cross(d), d)
    });
    let mut dv3 = [Motion::ZERO; 3];
    let mut dqd3 = vec![[0.0; 3]; m.num_joints()];
    assert!(ws.impulse_responses(
        m,
        &[(body, forces)],
        &[],
        1..m.num_bodies(),
        &mut dv3,
        &mut dqd3
    ));
    for (k, f) in forces.iter().enumerate() {
        let mut dv = [Motion::ZERO];
        let mut dqd = vec![[0.0]; m.num_joints()];
        assert!(ws.impulse_responses(
            m,
            &[(body, [*f])],
            &[],
            1..m.num_bodies(),
            &mut dv,
            &mut dqd
        ));
        assert_eq!(dv[0], dv3[k], "direction {k}: base");
        let single: Vec<f32> = dqd.iter().map(|r| r[0]).collect();
        let batched: Vec<f32> = dqd3.iter().map(|r| r[k]).collect();
        assert_eq!(single, batched, "direction {k}: joints");
    }
}

/// A response that runs forward through its own branch only gives the full
/// pass's values there; between branches the velocity a body gains along its
/// own unit impulse `g` is `−q_g · dv_base`, `q_g` being `g`'s bias at the
/// base. Checked for every shipped robot, between feet of different legs
/// and between a foot and a joint impulse on another leg. Tolerance 1e-4 of
/// the entry's scale: the coupled value sums the same terms in another order
/// (f32).
#[test]
fn branch_responses_and_base_coupling_match_the_full_response() {
    let mut rng = Rng::new(9);
    for robot in robots() {
        let m = &robot.model;
        let (nb, nj) = (m.num_bodies(), m.num_joints());
        let branches = m.branches();
        assert_eq!(branches[0], 0..0, "{}: the base has no branch", m.name);
        let mut ws = AbaWorkspace::new(m);
        let s = random_state(m, &mut rng);
        assert!(aba(m, &s, &vec![0.0; nj], &[], &[], G, &mut ws));
        let feet: Vec<usize> = m.feet().map(|(_, c)| c.body).collect();
        let (a, b) = (feet[0], feet[feet.len() - 1]);
        assert_ne!(branches[a].start, branches[b].start, "{}", m.name);
        let force = |rng: &mut Rng| {
            Force::new(
                Vec3::new(rng.range(-0.05, 0.05), rng.range(-0.05, 0.05), 0.0),
                Vec3::new(rng.range(-1.0, 1.0), rng.range(-1.0, 1.0), 1.0),
            )
        };
        let (f, g) = (force(&mut rng), force(&mut rng));
        let (mut dv, mut dqd) = ([Motion::ZERO], vec![[0.0]; nj]);
        assert!(ws.impulse_responses(m, &[(a, [f])], &[], 1..nb, &mut dv, &mut dqd));
        let full_at_a = ws.resp_vel[a][0];
        let full_at_b = ws.resp_vel[b][0].dot(&g);
        let full_rates = dqd.clone();
        let (mut dv2, mut dqd2) = ([Motion::ZERO], vec![[f32::NAN]; nj]);
        let branch = branches[a].clone();
        assert!(ws.impulse_responses(m, &[(a, [f])], &[], branch.clone(), &mut dv2, &mut dqd2));
        assert_eq!(dv2, dv, "{}: base change", m.name);
        assert_eq!(ws.resp_vel[a][0], full_at_a, "{}: own body", m.name);
        for i in branch {
            assert_eq!(
                dqd2[i - 1],
                full_rates[i - 1],
                "{}: joint {}",
                m.name,
                i - 1
            );
        }
        // Foot b's bias, and the coupled entry.
        let mut dv_b = [Motion::ZERO];
        assert!(ws.impulse_responses(
            m,
            &[(b, [g])],
            &[],
            branches[b].clone(),
            &mut dv_b,
            &mut dqd2
        ));
        let coupled = -dv[0].dot(&ws.base_bias(0));
        let scale = full_at_b.abs().max(1e-2);
        assert!(
            (coupled - full_at_b).abs() < 1e-4 * scale,
            "{}: foot to foot {coupled} vs {full_at_b}",
            m.name
        );
        // A unit joint impulse on b's first joint, against foot a.
        let j = branches[b].start - 1;
        assert!(ws.impulse_responses(
            m,
            &[],
            &[(j, [1.0])],
            branches[b].clone(),
            &mut dv_b,
            &mut dqd2
        ));
        let coupled = -dv[0].dot(&ws.base_bias(0));
        let full = full_rates[j][0];
        assert!(
            (coupled - full).abs() < 1e-4 * full.abs().max(1e-2),
            "{}: foot to joint {coupled} vs {full}",
            m.name
        );
    }
}
