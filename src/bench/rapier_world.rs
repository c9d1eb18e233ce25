//! The same robots as rapier3d reduced-coordinate multibodies, for the
//! cross-check test and `pronk bench --vs rapier` (cargo feature `rapier`).
//!
//! Each body becomes a rapier rigid body with the model's exact mass
//! properties, each revolute joint a multibody joint with the URDF placement
//! (rapier hinges about the frame's local x, so the frames are rotated onto
//! the axis). The root's rapier frame sits at the base centre of mass (rapier
//! integrates a free root about its own origin). Joint torques are applied as
//! equal and opposite world torques on child and parent, which is exactly a
//! generalized force on that joint.

use glam::{Mat3, Quat, Vec3};
use rapier3d::prelude::*;

use crate::model::RobotModel;
use crate::physics::{Actuators, RobotState};

fn rv(v: Vec3) -> Vector {
    Vector::from_array(v.to_array())
}

fn rq(q: Quat) -> Rotation {
    Rotation::from_array(q.to_array())
}

fn gq(q: Rotation) -> Quat {
    Quat::from_array(q.to_array())
}

fn rm(m: Mat3) -> Matrix {
    Matrix::from_cols_array(&m.to_cols_array())
}

/// One robot inside a rapier world.
pub struct RapierRobot {
    /// Rigid body of each model body.
    pub handles: Vec<RigidBodyHandle>,
    /// Offset of each joint in the multibody's generalized coordinates.
    assembly: Vec<usize>,
}

/// A rapier world holding any number of robots (they do not collide with
/// each other), on flat ground when `ground` is set.
pub struct RapierWorld {
    /// Rigid bodies.
    pub bodies: RigidBodySet,
    /// Multibody joints.
    pub multibodies: MultibodyJointSet,
    colliders: ColliderSet,
    pipeline: PhysicsPipeline,
    islands: IslandManager,
    broad: DefaultBroadPhase,
    narrow: NarrowPhase,
    impulse: ImpulseJointSet,
    soft: SoftBodySet,
    ccd: CCDSolver,
    params: IntegrationParameters,
    gravity: Vector,
    /// The robots.
    pub robots: Vec<RapierRobot>,
}

const ROBOT_GROUP: Group = Group::GROUP_1;
const GROUND_GROUP: Group = Group::GROUP_2;

impl RapierWorld {
    /// An empty world with step `dt` (one solver substep per step).
    pub fn new(dt: f32, gravity: Vec3, ground: bool) -> Self {
        let mut colliders = ColliderSet::new();
        if ground {
            colliders.insert(
                ColliderBuilder::cuboid(500.0, 500.0, 0.5)
                    .translation(Vector::new(0.0, 0.0, -0.5))
                    .friction(1.0)
                    .collision_groups(InteractionGroups::new(
                        GROUND_GROUP,
                        ROBOT_GROUP,
                        InteractionTestMode::And,
                    )),
            );
        }
        Self {
            bodies: RigidBodySet::new(),
            multibodies: MultibodyJointSet::new(),
            colliders,
            pipeline: PhysicsPipeline::new(),
            islands: IslandManager::new(),
            broad: DefaultBroadPhase::new(),
            narrow: NarrowPhase::new(),
            impulse: ImpulseJointSet::new(),
            soft: SoftBodySet::new(),
            ccd: CCDSolver::new(),
            params: IntegrationParameters {
                dt,
                num_solver_iterations: 1,
                ..Default::default()
            },
            gravity: rv(gravity),
            robots: Vec::new(),
        }
    }

    /// Add a robot in state `s`; with `contacts`, its contact spheres become
    /// massless ball colliders.
    pub fn add(&mut self, model: &RobotModel, s: &RobotState, contacts: bool) -> usize {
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
            handles.push(self.bodies.insert(rb));
        }
        if contacts {
            for c in &model.contacts {
                let center = if c.body == 0 {
                    c.center - com0
                } else {
                    c.center
                };
                self.colliders.insert_with_parent(
                    ColliderBuilder::ball(c.radius)
                        .density(0.0)
                        .friction(1.0)
                        .translation(rv(center))
                        .collision_groups(InteractionGroups::new(
                            ROBOT_GROUP,
                            GROUND_GROUP,
                            InteractionTestMode::And,
                        )),
                    handles[c.body],
                    &mut self.bodies,
                );
            }
        }
        for i in 1..model.num_bodies() {
            let j = &model.joints[i - 1];
            let p = model.bodies[i].parent;
            let a = Rotation::from_rotation_arc(Vector::X, rv(j.axis.into()));
            let shift = if p == 0 { -com0 } else { Vec3::ZERO };
            let placement = Pose::from_parts(
                rv(Vec3::from(j.placement.trans) + shift),
                rq(Quat::from_mat3a(&j.placement.rot)),
            );
            let joint = GenericJointBuilder::new(JointAxesMask::LOCKED_REVOLUTE_AXES)
                .local_frame1(placement * Pose::from_rotation(a))
                .local_frame2(Pose::from_rotation(a))
                .contacts_enabled(false)
                .build();
            self.multibodies
                .insert(handles[p], handles[i], joint, true)
                .expect("tree joint");
        }
        let link = |w: &Self, h: RigidBodyHandle| {
            *w.multibodies.rigid_body_link(h).expect("multibody link")
        };
        let assembly: Vec<usize> = (1..model.num_bodies())
            .map(|i| {
                let l = link(self, handles[i]);
                self.multibodies[l.multibody]
                    .link(l.id)
                    .expect("link")
                    .assembly_id()
            })
            .collect();
        let id = link(self, handles[1]);
        let mb = self
            .multibodies
            .get_multibody_mut(id.multibody)
            .expect("multibody");
        mb.damping_mut().fill(0.0);
        let mut disp = vec![0.0; mb.ndofs()];
        for (k, &a) in assembly.iter().enumerate() {
            disp[a] = s.q[k];
        }
        mb.apply_displacements(&disp);
        let mut v = mb.generalized_velocity_mut();
        let w = s.base_ang_vel_world();
        let v_com = s.base_quat * Vec3::from(s.base_vel.lin + s.base_vel.ang.cross(com0.into()));
        for k in 0..3 {
            v[k] = v_com[k];
            v[3 + k] = w[k];
        }
        for (k, &a) in assembly.iter().enumerate() {
            v[a] = s.qd[k];
        }
        self.robots.push(RapierRobot { handles, assembly });
        self.robots.len() - 1
    }

    /// Joint angles and rates of robot `r`.
    pub fn joints(&self, r: usize) -> (Vec<f32>, Vec<f32>) {
        let rob = &self.robots[r];
        let l = *self
            .multibodies
            .rigid_body_link(rob.handles[0])
            .expect("root link");
        let mb = &self.multibodies[l.multibody];
        let gv = mb.generalized_velocity();
        let q = rob.handles[1..]
            .iter()
            .map(|h| {
                let l = *self.multibodies.rigid_body_link(*h).expect("link");
                mb.link(l.id).expect("link").joint().coords()[3]
            })
            .collect();
        let qd = rob.assembly.iter().map(|&a| gv[a]).collect();
        (q, qd)
    }

    /// Base origin position and orientation of robot `r`.
    pub fn base(&self, r: usize, model: &RobotModel) -> (Vec3, Quat) {
        let root = self.bodies[self.robots[r].handles[0]].position();
        let quat = gq(root.rotation);
        (
            Vec3::from_array(root.translation.to_array()) - quat * model.bodies[0].com,
            quat,
        )
    }

    /// Apply joint torques `tau` of robot `r` for the next step.
    pub fn set_torques(&mut self, r: usize, model: &RobotModel, tau: &[f32]) {
        let handles = self.robots[r].handles.clone();
        for h in &handles {
            self.bodies[*h].reset_torques(false);
        }
        for i in 1..model.num_bodies() {
            let axis_world = gq(self.bodies[handles[i]].position().rotation)
                * Vec3::from(model.joints[i - 1].axis);
            let t = rv(axis_world * tau[i - 1]);
            self.bodies[handles[i]].add_torque(t, true);
            self.bodies[handles[model.bodies[i].parent]].add_torque(-t, true);
        }
    }

    /// PD torques towards `targets` (`[num_robots, num_joints]`) for every robot.
    pub fn set_pd_torques(
        &mut self,
        model: &RobotModel,
        acts: &Actuators,
        targets: &[f32],
        dt: f32,
    ) {
        let nj = model.num_joints();
        let (mut tau, mut implicit) = (vec![0.0; nj], vec![0.0; nj]);
        for r in 0..self.robots.len() {
            let (q, qd) = self.joints(r);
            acts.torques(
                model,
                &q,
                &qd,
                &targets[r * nj..(r + 1) * nj],
                1.0,
                dt,
                &mut tau,
                &mut implicit,
            );
            self.set_torques(r, model, &tau);
        }
    }

    /// Advance the world by one step.
    pub fn step(&mut self) {
        self.pipeline.step(
            self.gravity,
            &self.params,
            &mut self.islands,
            &mut self.broad,
            &mut self.narrow,
            &mut self.bodies,
            &mut self.colliders,
            &mut self.impulse,
            &mut self.multibodies,
            &mut self.soft,
            &mut self.ccd,
            &(),
            &(),
        );
    }
}
