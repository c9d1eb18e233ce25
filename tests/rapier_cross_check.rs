//! Cross-check against an independent engine: the same robot as a rapier3d
//! reduced-coordinate multibody, same initial state (random base twist and
//! joint rates), same constant joint torques, gravity, no contact. Base
//! position, orientation and joint angles agree after 0.2 s.
//!
//! Both integrate with a 1 ms step; rapier treats Coriolis and gyroscopic
//! terms linearly-implicitly where pronk is explicit, so the engines differ
//! by O(dt): tolerances are 2 mm on the base, 5 mrad on orientation and
//! 1 % of the joint motion (plus 5 mrad) on joint angles.

mod common;

use common::*;
use glam::{Mat3, Quat, Vec3};
use pronk::model::RobotModel;
use pronk::physics::integrate::{integrate_position, integrate_velocity};
use pronk::physics::{aba, AbaWorkspace, RobotState};
use pronk::rng::Rng;
use rapier3d::prelude::*;

const DT: f32 = 0.001;
const STEPS: usize = 200;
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
            .additional_mass_properties(MassProperties::with_inertia_matrix(rv(com), b.mass, rm(b.inertia_com)))
            .can_sleep(false);
        if i == 0 {
            rb = rb.pose(Pose::from_parts(rv(s.base_pos + s.base_quat * com0), rq(s.base_quat)));
        }
        handles.push(bodies.insert(rb));
    }
    for i in 1..model.num_bodies() {
        let j = &model.joints[i - 1];
        let p = model.bodies[i].parent;
        let a = Rotation::from_rotation_arc(Vector::X, rv(j.axis));
        let shift = if p == 0 { -com0 } else { Vec3::ZERO };
        let placement = Pose::from_parts(rv(j.placement.trans + shift), rq(Quat::from_mat3(&j.placement.rot)));
        let joint = GenericJointBuilder::new(JointAxesMask::LOCKED_REVOLUTE_AXES)
            .local_frame1(placement * Pose::from_rotation(a))
            .local_frame2(Pose::from_rotation(a))
            .build();
        multibodies.insert(handles[p], handles[i], joint, true).expect("tree joint");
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
    RapierRobot { bodies, multibodies, handles }
}

/// Base pose and joint angles after rapier's steps.
fn run_rapier(model: &RobotModel, s: &RobotState, tau: &[f32]) -> (Vec3, Quat, Vec<f32>) {
    let mut r = build(model, s);
    let params = IntegrationParameters { dt: DT, num_solver_iterations: 1, ..Default::default() };
    let mut pipeline = PhysicsPipeline::new();
    let mut islands = IslandManager::new();
    let mut broad = DefaultBroadPhase::new();
    let mut narrow = NarrowPhase::new();
    let mut colliders = ColliderSet::new();
    let mut impulse = ImpulseJointSet::new();
    let mut soft = SoftBodySet::new();
    let mut ccd = CCDSolver::new();
    let gravity = Vector::from_array(G);
    for _ in 0..STEPS {
        for h in &r.handles {
            r.bodies[*h].reset_torques(false);
        }
        for i in 1..model.num_bodies() {
            let axis_world = gq(r.bodies[r.handles[i]].position().rotation) * model.joints[i - 1].axis;
            let t = rv(axis_world * tau[i - 1]);
            r.bodies[r.handles[i]].add_torque(t, true);
            let p = model.bodies[i].parent;
            r.bodies[r.handles[p]].add_torque(-t, true);
        }
        pipeline.step(
            gravity, &params, &mut islands, &mut broad, &mut narrow, &mut r.bodies, &mut colliders, &mut impulse,
            &mut r.multibodies, &mut soft, &mut ccd, &(), &(),
        );
    }
    let root = r.bodies[r.handles[0]].position();
    let quat = gq(root.rotation);
    let base_pos = gv(root.translation) - quat * model.bodies[0].com;
    let q = (1..model.num_bodies())
        .map(|i| {
            let l = *r.multibodies.rigid_body_link(r.handles[i]).unwrap();
            r.multibodies[l.multibody].link(l.id).unwrap().joint().coords()[3]
        })
        .collect();
    (base_pos, quat, q)
}

fn run_pronk(model: &RobotModel, s: &RobotState, tau: &[f32]) -> RobotState {
    let mut st = s.clone();
    let mut ws = AbaWorkspace::new(model);
    for _ in 0..STEPS {
        assert!(aba(model, &st, tau, &[], &[], Vec3::from_array(G), &mut ws));
        integrate_velocity(&mut st, &ws.base_acc.clone(), &ws.qdd.clone(), DT);
        integrate_position(&mut st, DT);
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
            Vec3::new(rng.range(-1.0, 1.0), rng.range(-1.0, 1.0), rng.range(-1.0, 1.0)),
            Vec3::new(rng.range(-1.0, 1.0), rng.range(-1.0, 1.0), rng.range(0.0, 2.0)),
        );
        for v in s.qd.iter_mut() {
            *v = rng.range(-2.0, 2.0);
        }
        let tau: Vec<f32> = (0..model.num_joints()).map(|_| rng.range(-1.0, 1.0)).collect();
        let ours = run_pronk(model, &s, &tau);
        let (pos, quat, q) = run_rapier(model, &s, &tau);
        let dpos = (ours.base_pos - pos).length();
        let dang = ours.base_quat.angle_between(quat);
        let mut worst_q = 0.0f32;
        for j in 0..q.len() {
            let travel = (ours.q[j] - s.q[j]).abs();
            let err = (ours.q[j] - q[j]).abs();
            worst_q = worst_q.max(err);
            assert!(err < 0.01 * travel + 5e-3, "{name}: joint {} pronk {} rapier {}", model.joints[j].name, ours.q[j], q[j]);
        }
        println!("{name}: base Δ {:.2} mm, orientation Δ {:.2} mrad, worst joint Δ {:.2} mrad after 0.2 s", dpos * 1e3, dang * 1e3, worst_q * 1e3);
        assert!(dpos < 2e-3, "{name}: base position differs by {dpos} m");
        assert!(dang < 5e-3, "{name}: orientation differs by {dang} rad");
    }
}
