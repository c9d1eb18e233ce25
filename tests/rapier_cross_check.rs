//! Cross-check against an independent engine: the same robot as a rapier3d
//! reduced-coordinate multibody, same initial state (random base twist and
//! joint rates), same constant joint torques, gravity, no contact. Base
//! position, orientation and joint angles agree after 0.2 s.
//!
//! Rapier treats Coriolis and gyroscopic terms linearly-implicitly where
//! pronk is explicit, so the engines differ by O(dt). We run both at 0.5 ms
//! and 0.25 ms: the differences must shrink with the step (both converge to
//! one trajectory) and, at 0.25 ms, be under 0.5 mm on the base, 2 mrad on
//! its orientation and, on every joint, 1 % of the largest joint travel
//! (plus 2 mrad). Measured on
//! the A1 at 0.25 ms: 0.15 mm, 1.0 mrad, 6.5 mrad on a joint that moved 1.4 rad.

mod common;

use common::*;
use glam::{Mat3, Quat, Vec3};
use pronk::model::RobotModel;
use pronk::physics::integrate::{integrate_position, integrate_velocity};
use pronk::physics::{aba, AbaWorkspace, RobotState};
use pronk::rng::Rng;
use rapier3d::prelude::*;

const DURATION: f32 = 0.2;
const G: [f32; 3] = [0.0, 0.0, -9.81];

fn rv(v: Vec3) -> Vector {
    Vector::from_array(v.to_array())
}

fn rq(q: Quat) -> Rotation {
    Rotation::from_array(q.to_array())
}

fn rm(m: Mat3) -> Matrix {
    Matrix::from_cols_array(&m.to_cols_array())
}

fn gv(v: Vector) -> Vec3 {
    Vec3::from_array(v.to_array())
}

fn gq(q: Rotation) -> Quat {
    Quat::from_array(q.to_array())
}

struct RapierRobot {
    bodies: RigidBodySet,
    multibodies: MultibodyJointSet,
    handles: Vec<RigidBodyHandle>,
}

/// The model as a rapier multibody; the root's rapier frame sits at the base
/// centre of mass (rapier integrates a free root about its origin).
fn build(model: &RobotModel, s: &RobotState) -> RapierRobot {
    let mut bodies = RigidBodySet::new();
    let mut multibodies = MultibodyJointSet::new();
    let com0 = model.bodies[0].com;
    let mut handles = Vec::new();
    for (i, b) in model.bodies.iter().enumerate() {
        let com = if i == 0 { Vec3::ZERO } else { b.com };
        let mut rb = RigidBodyBuilder::dynamic()
            .additional_mass_properties(MassProperties::with_inertia_matrix(
                rv(com),
                b.mass,
                rm(b.inertia_com),
            ))
            .can_sleep(false);
        if i == 0 {
            rb = rb.pose(Pose::from_parts(
                rv(s.base_pos + s.base_quat * com0),
                rq(s.base_quat),
            ));
        }
        handles.push(bodies.insert(rb));
    }
    for i in 1..model.num_bodies() {
        let j = &model.joints[i - 1];
        let p = model.bodies[i].parent;
        let a = Rotation::from_rotation_arc(Vector::X, rv(j.axis));
        let shift = if p == 0 { -com0 } else { Vec3::ZERO };
        let placement = Pose::from_parts(
            rv(j.placement.trans + shift),
            rq(Quat::from_mat3(&j.placement.rot)),
        );
        let joint = GenericJointBuilder::new(JointAxesMask::LOCKED_REVOLUTE_AXES)
            .local_frame1(placement * Pose::from_rotation(a))
            .local_frame2(Pose::from_rotation(a))
            .build();
        multibodies
            .insert(handles[p], handles[i], joint, true)
            .expect("tree joint");
    }
    let id = *multibodies.rigid_body_link(handles[1]).unwrap();
    let mb = multibodies.get_multibody_mut(id.multibody).unwrap();
    mb.damping_mut().fill(0.0);
    let mut disp = vec![0.0; mb.ndofs()];
    let assembly: Vec<usize> = (1..model.num_bodies())
        .map(|i| {
            let l = *multibodies.rigid_body_link(handles[i]).unwrap();
            multibodies[l.multibody].link(l.id).unwrap().assembly_id()
        })
        .collect();
    let mb = multibodies.get_multibody_mut(id.multibody).unwrap();
    for (k, &a) in assembly.iter().enumerate() {
        disp[a] = s.q[k];
    }
    mb.apply_displacements(&disp);
    let mut v = mb.generalized_velocity_mut();
    let w = s.base_quat * s.base_vel.ang;
    let v_com = s.base_quat * (s.base_vel.lin + s.base_vel.ang.cross(com0));
    for k in 0..3 {
        v[k] = v_com[k];
        v[3 + k] = w[k];
    }
    for (k, &a) in assembly.iter().enumerate() {
        v[a] = s.qd[k];
    }
    RapierRobot {
        bodies,
        multibodies,
        handles,
    }
}

/// Base pose and joint angles after rapier's steps.
fn run_rapier(model: &RobotModel, s: &RobotState, tau: &[f32], dt: f32) -> (Vec3, Quat, Vec<f32>) {
    let mut r = build(model, s);
    let params = IntegrationParameters {
        dt,
        num_solver_iterations: 1,
        ..Default::default()
    };
    let mut pipeline = PhysicsPipeline::new();
    let mut islands = IslandManager::new();
    let mut broad = DefaultBroadPhase::new();
    let mut narrow = NarrowPhase::new();
    let mut colliders = ColliderSet::new();
    let mut impulse = ImpulseJointSet::new();
    let mut soft = SoftBodySet::new();
    let mut ccd = CCDSolver::new();
    let gravity = Vector::from_array(G);
    for _ in 0..(DURATION / dt).round() as usize {
        for h in &r.handles {
            r.bodies[*h].reset_torques(false);
        }
        for i in 1..model.num_bodies() {
            let axis_world =
                gq(r.bodies[r.handles[i]].position().rotation) * model.joints[i - 1].axis;
            let t = rv(axis_world * tau[i - 1]);
            r.bodies[r.handles[i]].add_torque(t, true);
            let p = model.bodies[i].parent;
            r.bodies[r.handles[p]].add_torque(-t, true);
        }
        pipeline.step(
            gravity,
            &params,
            &mut islands,
            &mut broad,
            &mut narrow,
            &mut r.bodies,
            &mut colliders,
            &mut impulse,
            &mut r.multibodies,
            &mut soft,
            &mut ccd,
            &(),
            &(),
        );
    }
    let root = r.bodies[r.handles[0]].position();
    let quat = gq(root.rotation);
    let base_pos = gv(root.translation) - quat * model.bodies[0].com;
    let q = (1..model.num_bodies())
        .map(|i| {
            let l = *r.multibodies.rigid_body_link(r.handles[i]).unwrap();
            r.multibodies[l.multibody]
                .link(l.id)
                .unwrap()
                .joint()
                .coords()[3]
        })
        .collect();
    (base_pos, quat, q)
}

fn run_pronk(model: &RobotModel, s: &RobotState, tau: &[f32], dt: f32) -> RobotState {
    let mut st = s.clone();
    let mut ws = AbaWorkspace::new(model);
    for _ in 0..(DURATION / dt).round() as usize {
        assert!(aba(model, &st, tau, &[], &[], Vec3::from_array(G), &mut ws));
        integrate_velocity(&mut st, &ws.base_acc.clone(), &ws.qdd.clone(), dt);
        integrate_position(&mut st, dt);
    }
    st
}

#[test]
fn free_flight_matches_rapier_multibody() {
    let mut rng = Rng::new(99);
    for name in ["a1", "go2"] {
        let robot = shipped(name);
        let model = &robot.model;
        let mut s = robot.standing_state(1.0);
        s.base_vel = pronk::physics::Motion::new(
            Vec3::new(
                rng.range(-1.0, 1.0),
                rng.range(-1.0, 1.0),
                rng.range(-1.0, 1.0),
            ),
            Vec3::new(
                rng.range(-1.0, 1.0),
                rng.range(-1.0, 1.0),
                rng.range(0.0, 2.0),
            ),
        );
        for v in s.qd.iter_mut() {
            *v = rng.range(-2.0, 2.0);
        }
        let tau: Vec<f32> = (0..model.num_joints())
            .map(|_| rng.range(-1.0, 1.0))
            .collect();
        // Errors at a step and at half that step: both engines must converge
        // to the same trajectory (first order), and be close at the finer one.
        let errors = |dt: f32| {
            let ours = run_pronk(model, &s, &tau, dt);
            let (pos, quat, q) = run_rapier(model, &s, &tau, dt);
            let dq = ours.base_quat.inverse() * quat;
            let joint: Vec<f32> = (0..q.len()).map(|j| (ours.q[j] - q[j]).abs()).collect();
            let travel: Vec<f32> = (0..q.len()).map(|j| (ours.q[j] - s.q[j]).abs()).collect();
            (
                (ours.base_pos - pos).length(),
                2.0 * dq.xyz().length().min(1.0).asin(),
                joint,
                travel,
            )
        };
        let (p1, o1, j1, _) = errors(0.0005);
        let (p2, o2, j2, travel) = errors(0.00025);
        let worst = |v: &[f32]| v.iter().cloned().fold(0.0f32, f32::max);
        println!(
            "{name}: after 0.2 s, dt 0.5 ms → 0.25 ms: base Δ {:.3} → {:.3} mm, orientation Δ {:.2} → {:.2} mrad, worst joint Δ {:.2} → {:.2} mrad",
            p1 * 1e3, p2 * 1e3, o1 * 1e3, o2 * 1e3, worst(&j1) * 1e3, worst(&j2) * 1e3
        );
        assert!(p2 < 5e-4, "{name}: base position differs by {p2} m");
        assert!(o2 < 2e-3, "{name}: orientation differs by {o2} rad");
        let max_travel = worst(&travel);
        assert!(
            worst(&j2) < 0.01 * max_travel + 2e-3,
            "{name}: joints differ by up to {} rad",
            worst(&j2)
        );
        assert!(
            p2 < 0.6 * p1 && o2 < 0.6 * o1 && worst(&j2) < 0.6 * worst(&j1),
            "{name}: the engines do not converge together"
        );
    }
}
