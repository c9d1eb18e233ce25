//! Tests of the contact solve's base-coupled Delassus factors
//! ([`super`]), with access to its private state.

use super::*;
use crate::model::{shipped_robots, Robot};
use crate::physics::aba::aba;
use crate::physics::RobotState;
use crate::rng::Rng;
use glam::Quat;

/// Every shipped robot, and ANYmal C where `../shared/robots` exists.
fn robots() -> Vec<Robot> {
    let mut v: Vec<Robot> = shipped_robots()
        .iter()
        .map(|n| Robot::load(n).unwrap())
        .collect();
    let anymal = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../shared/robots/legged_gym_anymal_c/anymal_c.urdf"
    );
    if std::path::Path::new(anymal).exists() {
        v.push(Robot::load(anymal).unwrap());
    }
    v
}

/// A random state: any orientation, joints within ±1 rad, rates ±2.
fn random_state(robot: &Robot, rng: &mut Rng) -> RobotState {
    let mut state = robot.standing_state(0.1);
    let axis = Vec3::new(
        rng.range(-1.0, 1.0),
        rng.range(-1.0, 1.0),
        rng.range(-1.0, 1.0),
    );
    state.base_quat = Quat::from_axis_angle(axis.normalize_or(Vec3::Z), rng.range(-3.0, 3.0));
    state.base_vel = Motion::new(
        Vec3::new(
            rng.range(-2.0, 2.0),
            rng.range(-2.0, 2.0),
            rng.range(-2.0, 2.0),
        ),
        Vec3::new(
            rng.range(-2.0, 2.0),
            rng.range(-2.0, 2.0),
            rng.range(-2.0, 2.0),
        ),
    );
    state.q.iter_mut().for_each(|q| *q = rng.range(-1.0, 1.0));
    state.qd.iter_mut().for_each(|q| *q = rng.range(-2.0, 2.0));
    state
}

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

/// The sweeps over env lanes leave every lane the impulses of its own
/// scalar sweep, bit for bit: random states of every shipped robot and
/// ANYmal C at random heights (so the lanes' active contacts and limits
/// differ), random friction and restitution, all [`LANES`] lanes and
/// fewer. Exact: each lane does the scalar sweep's operations in its order.
#[test]
fn lane_sweeps_equal_each_lanes_scalar_sweeps() {
    let mut rng = Rng::new(11);
    let g = Vec3::new(0.0, 0.0, -9.81);
    let params = ContactParams {
        joint_limit_margin: 0.3,
        ..ContactParams::default()
    };
    let dt = 0.005;
    let (mut differing, mut limited) = (0, 0);
    for robot in &robots() {
        let m = &robot.model;
        let mut lanes = ContactLanes::new(m);
        let mut aba_ws: Vec<AbaWorkspace> = (0..LANES).map(|_| AbaWorkspace::new(m)).collect();
        for k in [LANES, 3] {
            let mut mu = [0.0; LANES];
            let mut restitution = [0.0; LANES];
            let mut scalar = Vec::new();
            for l in 0..k {
                let mut state = random_state(robot, &mut rng);
                state.base_pos.z = rng.range(0.0, 0.4);
                let tau = vec![0.0; m.num_joints()];
                let ws = &mut aba_ws[l];
                assert!(aba(m, &state, &tau, &[], &[], g, ws));
                let mut forces = vec![Vec3::ZERO; m.contacts.len()];
                let s = &mut lanes.solvers[l];
                let flat = Heightfield::flat();
                let (q, v, qd) = (&state.q, &state.base_vel, &state.qd);
                assert!(s.prepare(m, ws, &flat, &params, q, v, qd, &mut forces));
                mu[l] = rng.range(0.2, 1.2);
                restitution[l] = if l % 2 == 0 { rng.range(0.0, 0.8) } else { 0.0 };
                let mut alone = s.clone();
                alone.gauss_seidel(&params, mu[l], restitution[l], dt);
                scalar.push(alone);
            }
            let sizes: Vec<usize> = lanes.solvers[..k].iter().map(|s| s.rows()).collect();
            differing += usize::from(sizes.iter().any(|&n| n != sizes[0]));
            limited += lanes.solvers[..k]
                .iter()
                .filter(|s| !s.limits.is_empty())
                .count();
            lanes.gauss_seidel(k, m, &params, [&mu, &restitution], dt);
            for (l, alone) in scalar.iter().enumerate() {
                assert_eq!(lanes.solvers[l].lambda, alone.lambda, "{} lane {l}", m.name);
            }
            let pushed = scalar.iter().flat_map(|s| &s.lambda).any(|&x| x > 0.0);
            assert!(pushed, "{}: no impulse at all", m.name);
        }
    }
    assert!(differing > 0 && limited > 0, "{differing} {limited}");
}
