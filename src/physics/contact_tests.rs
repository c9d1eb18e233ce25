//! Tests of the contact solve's base-coupled Delassus factors
//! ([`super`]), with access to its private state.

use wide::f32x8;

use super::*;
use crate::physics::aba::{aba, aba_passes};
use crate::physics::test_robots::{random_state, robots};
use crate::physics::RobotState;
use crate::rng::Rng;
use crate::spatial::{lanes_of, Pose, Vec3x8, Vector3};

/// The base-coupled Delassus matrix (leg blocks with the base held plus
/// `−q_r2 · dv_r` between every pair of rows) equals the one read off
/// full responses (every body's twist change for every row), with every
/// sphere and every joint limit active, on random states of every
/// shipped robot and ANYmal C. Tolerance 1e-5 of the largest entry: the
/// two sum the same terms in another order, in f32.
#[test]
fn base_coupled_delassus_equals_full_responses() {
    let mut rng = Rng::new(3);
    let g = Vec3::new(0.0, 0.0, -9.81);
    let params = ContactParams {
        margin: 10.0,
        joint_limit_margin: 10.0,
        ..ContactParams::default()
    };
    let robots = robots();
    assert!(robots.len() >= 4);
    for robot in &robots {
        let m = &robot.model;
        let mut ws = AbaWorkspace::new(m);
        let mut solver = ContactSolver::new(m);
        for _ in 0..5 {
            let state = random_state(robot, &mut rng);
            let tau = vec![0.0; m.num_joints()];
            assert!(aba(m, &state, &tau, &[], &[], g, &mut ws));
            solver.detect(m, &ws, &Heightfield::flat(), &params);
            solver.detect_limits(m, &params, &state.q);
            assert_eq!(solver.active.len(), m.contacts.len());
            let finite = m.joints.iter().filter(|j| j.lower.is_finite()).count();
            assert_eq!(solver.limits.len(), finite, "{}", m.name);
            solver.group_rows();
            assert!(solver.build_blocks(m, &mut ws));
            let full = full_delassus(&solver, m, &mut ws);
            let rows = solver.row_group.len();
            let largest = full.iter().fold(0.0f32, |a, w| a.max(w.abs()));
            let mut worst = 0.0f32;
            for r in 0..rows {
                for r2 in 0..rows {
                    let coupled = factored_entry(&solver, r2, r);
                    worst = worst.max((coupled - full[r * rows + r2]).abs());
                }
                let diag = full[r * rows + r];
                assert!(
                    (solver.diag[r] - diag).abs() <= 1e-5 * largest,
                    "{}",
                    m.name
                );
            }
            assert!(
                worst <= 1e-5 * largest,
                "{}: largest difference {worst}, largest entry {largest}",
                m.name
            );
        }
    }
}

/// Entry `(r2, r)` of `W` from the factored form.
fn factored_entry(s: &ContactSolver, r2: usize, r: usize) -> f32 {
    let coupling = -s.row_dv[r].dot(&s.row_bias[r2]);
    let g = &s.groups[s.row_group[r]];
    let own = if s.row_group[r2] == s.row_group[r] {
        s.w_leg[g.offset + s.row_slot[r] * g.len + s.row_slot[r2]]
    } else {
        0.0
    };
    coupling + own
}

/// The oracle: `W` column-major from one full response per row.
fn full_delassus(s: &ContactSolver, m: &RobotModel, ws: &mut AbaWorkspace) -> Vec<f32> {
    let nc = 3 * s.active.len();
    let rows = nc + s.limits.len();
    let mut w = vec![0.0; rows * rows];
    for r in 0..rows {
        let (mut dv, mut dqd) = ([Motion::ZERO], vec![[0.0]; m.num_joints()]);
        let all = 1..m.num_bodies();
        if r < nc {
            let c = s.active[r / 3];
            let imp = [(c.body, [c.jac[r % 3]])];
            assert!(ws.impulse_responses(m, &imp, &[], all, &mut dv, &mut dqd));
        } else {
            let l = s.limits[r - nc];
            let imp = [(l.joint, [l.sign])];
            assert!(ws.impulse_responses(m, &[], &imp, all, &mut dv, &mut dqd));
        }
        for r2 in 0..rows {
            w[r * rows + r2] = if r2 < nc {
                let c2 = &s.active[r2 / 3];
                ws.resp_vel[c2.body][0].dot(&c2.jac[r2 % 3])
            } else {
                let l2 = &s.limits[r2 - nc];
                l2.sign * dqd[l2.joint][0]
            };
        }
    }
    w
}

/// The solve over env lanes (detection, leg blocks, base coupling and
/// sweeps) leaves every lane the contacts, limits and impulses of its own
/// scalar solve, bit for bit, and the lanes' response to them gives every
/// lane its own scalar response's velocities and contact forces (IEEE
/// `==`: a lane's zero impulses may turn a `-0` into `+0`): random states of every shipped
/// robot and ANYmal C at random heights (so the lanes' active contacts and
/// limits differ), random friction and restitution, all [`LANES`] lanes
/// and fewer. Exact: each lane does the scalar solve's operations in its
/// order.
#[test]
fn lane_solve_equals_each_lanes_scalar_solve() {
    let mut rng = Rng::new(11);
    let g = Vec3::new(0.0, 0.0, -9.81);
    let params = ContactParams {
        joint_limit_margin: 0.3,
        ..ContactParams::default()
    };
    let dt = 0.005;
    let flat = Heightfield::flat();
    let (mut differing, mut limited) = (0, 0);
    for robot in &robots() {
        let m = &robot.model;
        let mut lanes = ContactLanes::new(m);
        let mut aba_ws: Vec<AbaWorkspace> = (0..LANES).map(|_| AbaWorkspace::new(m)).collect();
        for k in [LANES, 3] {
            let mut mu = [0.0; LANES];
            let mut restitution = [0.0; LANES];
            let mut scalar = Vec::new();
            let mut states = Vec::new();
            for l in 0..k {
                let mut state = random_state(robot, &mut rng);
                state.base_pos.z = rng.range(0.0, 0.4);
                states.push(state.clone());
                let tau = vec![0.0; m.num_joints()];
                let ws = &mut aba_ws[l];
                assert!(aba(m, &state, &tau, &[], &[], g, ws));
                let mut forces = vec![Vec3::ZERO; m.contacts.len()];
                let mut alone = ContactSolver::new(m);
                let (q, v, qd) = (&state.q, &state.base_vel, &state.qd);
                assert!(alone.prepare(m, ws, &flat, &params, q, v, qd, &mut forces));
                mu[l] = rng.range(0.2, 1.2);
                restitution[l] = if l % 2 == 0 { rng.range(0.0, 0.8) } else { 0.0 };
                alone.gauss_seidel(&params, mu[l], restitution[l], dt);
                scalar.push(alone);
            }
            let sizes: Vec<usize> = scalar.iter().map(|s| s.rows()).collect();
            differing += usize::from(sizes.iter().any(|&n| n != sizes[0]));
            limited += scalar.iter().filter(|s| !s.limits.is_empty()).count();
            let mut aba8 = lane_aba(m, &states, g);
            let lanes_of_joint = |f: fn(&RobotState) -> &[f32]| -> Vec<f32x8> {
                (0..m.num_joints())
                    .map(|j| lanes_of(&states.iter().map(|s| f(s)[j]).collect::<Vec<_>>()))
                    .collect()
            };
            let (q8, qd8) = (lanes_of_joint(|s| &s.q), lanes_of_joint(|s| &s.qd));
            let vels: Vec<Motion> = states.iter().map(|s| s.base_vel).collect();
            lanes.detect(k, m, &aba8.kin, &flat, &params, &q8);
            let finite = lanes.prepare(m, &mut aba8, &Motion::from_lanes(&vels), &qd8);
            assert_eq!(f32x8::mask_bits(finite) & ((1 << k) - 1), (1 << k) - 1);
            lanes.gauss_seidel(&params, [&mu, &restitution], dt);
            for (l, alone) in scalar.iter().enumerate() {
                let nc = 3 * alone.active.len();
                for s in 0..m.contacts.len() {
                    let i = alone.active.iter().position(|c| c.sphere == s);
                    let want = i.map(|i| [0, 1, 2].map(|d| alone.lambda[3 * i + d]));
                    assert_eq!(lanes.contact_impulse(l, s), want, "{} lane {l}", m.name);
                }
                for j in 0..m.num_joints() {
                    let i = alone.limits.iter().position(|lim| lim.joint == j);
                    let want = i.map(|i| alone.lambda[nc + i]);
                    assert_eq!(lanes.limit_impulse(l, j), want, "{} lane {l}", m.name);
                }
            }
            // The impulses applied side by side: each lane's velocity
            // change and forces are its own scalar response's.
            let (dv, finite) = lanes.apply_impulses(m, &mut aba8).unwrap();
            assert_eq!(f32x8::mask_bits(finite) & ((1 << k) - 1), (1 << k) - 1);
            for (l, alone) in scalar.iter_mut().enumerate() {
                let (mut v, mut qd) = (states[l].base_vel, states[l].qd.clone());
                let mut forces = vec![Vec3::ZERO; m.contacts.len()];
                assert!(alone.finish(m, &mut aba_ws[l], dt, &mut v, &mut qd, &mut forces));
                let mut v8 = states[l].base_vel;
                v8 += dv.lane(l);
                assert_eq!(v, v8, "{} lane {l}", m.name);
                for (j, q) in qd.iter().enumerate() {
                    let q8 = states[l].qd[j] + lanes.dqd[j][0].as_array()[l];
                    assert_eq!(*q, q8, "{}", m.name);
                }
                let mut forces8 = vec![Vec3::ONE; m.contacts.len()];
                lanes.write_forces(l, dt, &mut forces8);
                assert_eq!(forces, forces8, "{} lane {l}", m.name);
            }
            let pushed = scalar.iter().flat_map(|s| &s.lambda).any(|&x| x > 0.0);
            assert!(pushed, "{}: no impulse at all", m.name);
        }
    }
    assert!(differing > 0 && limited > 0, "{differing} {limited}");
}

/// The lanes' ABA of `states` (at most [`LANES`]) under gravity `g`, no
/// torques.
fn lane_aba(m: &RobotModel, states: &[RobotState], g: Vec3) -> AbaWorkspace<Vec3x8> {
    let mut ws = AbaWorkspace::<Vec3x8>::new(m);
    let joint = |j: usize, f: fn(&RobotState) -> &[f32]| {
        lanes_of(&states.iter().map(|s| f(s)[j]).collect::<Vec<_>>())
    };
    let q: Vec<f32x8> = (0..m.num_joints()).map(|j| joint(j, |s| &s.q)).collect();
    let qd: Vec<f32x8> = (0..m.num_joints()).map(|j| joint(j, |s| &s.qd)).collect();
    let poses: Vec<Pose> = states.iter().map(|s| s.base_pose()).collect();
    let vels: Vec<Motion> = states.iter().map(|s| s.base_vel).collect();
    let base = (Pose::from_lanes(&poses), Motion::from_lanes(&vels));
    ws.kin.update_coords(m, base.0, base.1, &q, &qd);
    let tau = vec![f32x8::ZERO; m.num_joints()];
    let g = Vec3x8::splat(g.into());
    aba_passes(m, &qd, &tau, &[], &[], g, &mut ws);
    ws
}
