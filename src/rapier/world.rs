//! The same robots as rapier3d reduced-coordinate multibodies, for the
//! cross-check test, `pronk bench --vs rapier` and the sim-to-sim engine
//! (cargo feature `rapier`).
//!
//! Each body becomes a rapier rigid body with the model's exact mass
//! properties (scaled per body and with a payload as an env's draw asks,
//! [`RobotParams`]), each revolute joint a multibody joint with the URDF
//! placement (rapier hinges about the frame's local x, so the frames are
//! rotated onto the axis). The root's rapier frame sits at the base's centre
//! of mass, payload included (rapier integrates a free root about its own
//! origin). Joint torques are applied as equal and opposite world torques on
//! child and parent, which is exactly a generalized force on that joint.
//! The ground is a box (flat terrain) or rapier's heightfield of the same
//! samples over a box at the lowest height (rapier triangulates each cell
//! where pronk interpolates bilinearly); friction and restitution are the
//! robot's, multiplied by the ground's 1.

use glam::{Mat3, Quat, Vec3, Vec3A};
use rapier3d::parry::utils::Array2;
use rapier3d::prelude::*;

use crate::model::RobotModel;
use crate::physics::{Actuators, RobotState};
use crate::spatial::Motion;
use crate::terrain::Heightfield;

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

/// One robot's physical parameters: an env's draw of pronk's `EnvParams`.
#[derive(Clone, Debug, PartialEq)]
pub struct RobotParams {
    /// Coulomb friction of its contact spheres on the ground.
    pub friction: f32,
    /// Restitution of its contact spheres on the ground.
    pub restitution: f32,
    /// Scale on each body's mass and inertia, `[num_bodies]`.
    pub mass_scale: Vec<f32>,
    /// Shift of the base's centre of mass, base frame (m).
    pub com_offset: Vec3,
    /// Point payload on the base: mass (kg), then its position in the base
    /// frame (m).
    pub payload: [f32; 4],
}

impl RobotParams {
    /// The model as written: friction 1, no restitution, no scales, no
    /// payload.
    pub fn nominal(model: &RobotModel) -> Self {
        Self {
            friction: 1.0,
            restitution: 0.0,
            mass_scale: vec![1.0; model.num_bodies()],
            com_offset: Vec3::ZERO,
            payload: [0.0; 4],
        }
    }
}

/// One robot inside a rapier world.
pub struct RapierRobot {
    /// Rigid body of each model body.
    pub handles: Vec<RigidBodyHandle>,
    /// Collider of each contact sphere (empty without contacts).
    spheres: Vec<ColliderHandle>,
    /// Offset of each joint in the multibody's generalized coordinates.
    assembly: Vec<usize>,
    /// Where the root's rapier frame sits in the base frame: the base's
    /// centre of mass with its payload (m).
    root: Vec3,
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
    /// Whether robots added from now on get the URDF's joint limits (as
    /// pronk's steppers enforce them; off for the free-flight cross-check).
    pub joint_limits: bool,
}

const ROBOT_GROUP: Group = Group::GROUP_1;
const GROUND_GROUP: Group = Group::GROUP_2;

impl RapierWorld {
    /// An empty world with step `dt` (one solver substep per step), on
    /// flat ground at height 0 when `ground` is set.
    pub fn new(dt: f32, gravity: Vec3, ground: bool) -> Self {
        let mut w = Self::empty(dt, gravity);
        if ground {
            w.colliders.insert(ground_box(0.0));
        }
        w
    }

    /// An empty world with step `dt` on `terrain`: a box where it is flat,
    /// else its heightfield over a box at its lowest height. Robots get the
    /// URDF's joint limits.
    pub fn on_terrain(dt: f32, gravity: Vec3, terrain: &Heightfield) -> Self {
        let mut w = Self::empty(dt, gravity);
        w.joint_limits = true;
        let low = terrain
            .heights
            .iter()
            .copied()
            .fold(f32::INFINITY, f32::min);
        let high = terrain
            .heights
            .iter()
            .copied()
            .fold(f32::NEG_INFINITY, f32::max);
        w.colliders.insert(ground_box(low));
        if high > low {
            w.colliders.insert(heightfield(terrain));
        }
        w
    }

    fn empty(dt: f32, gravity: Vec3) -> Self {
        let colliders = ColliderSet::new();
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
            joint_limits: false,
        }
    }

    /// Add a robot in state `s` with the model's own masses; with
    /// `contacts`, its contact spheres become massless ball colliders.
    pub fn add(&mut self, model: &RobotModel, s: &RobotState, contacts: bool) -> usize {
        self.add_with(model, s, contacts, &RobotParams::nominal(model))
    }

    /// Add a robot in state `s` with parameters `p`.
    pub fn add_with(
        &mut self,
        model: &RobotModel,
        s: &RobotState,
        contacts: bool,
        p: &RobotParams,
    ) -> usize {
        let robot = self.build(model, s, contacts, p);
        self.robots.push(robot);
        self.robots.len() - 1
    }

    /// Replace robot `r` by a robot in state `s` with parameters `p` (an
    /// env's reset).
    pub fn replace(&mut self, r: usize, model: &RobotModel, s: &RobotState, p: &RobotParams) {
        let contacts = !self.robots[r].spheres.is_empty();
        for h in self.robots[r].handles.clone() {
            self.bodies.remove(
                h,
                &mut self.islands,
                &mut self.colliders,
                &mut self.impulse,
                &mut self.multibodies,
                &mut self.soft,
                true,
            );
        }
        self.robots[r] = self.build(model, s, contacts, p);
    }

    fn build(
        &mut self,
        model: &RobotModel,
        s: &RobotState,
        contacts: bool,
        p: &RobotParams,
    ) -> RapierRobot {
        let base = &model.bodies[0];
        let base_mass = base.mass * p.mass_scale[0];
        let base_com = base.com + p.com_offset;
        let pay = Vec3::new(p.payload[1], p.payload[2], p.payload[3]);
        let com0 = (base_mass * base_com + p.payload[0] * pay) / (base_mass + p.payload[0]);
        let mut handles = Vec::new();
        for (i, b) in model.bodies.iter().enumerate() {
            let k = p.mass_scale[i];
            let com = if i == 0 { base_com - com0 } else { b.com };
            let mut mp =
                MassProperties::with_inertia_matrix(rv(com), b.mass * k, rm(b.inertia_com * k));
            if i == 0 && p.payload[0] > 0.0 {
                mp +=
                    MassProperties::with_inertia_matrix(rv(pay - com0), p.payload[0], Matrix::ZERO);
            }
            let mut rb = RigidBodyBuilder::dynamic()
                .additional_mass_properties(mp)
                .can_sleep(false);
            if i == 0 {
                rb = rb.pose(Pose::from_parts(
                    rv(s.base_pos + s.base_quat * com0),
                    rq(s.base_quat),
                ));
            }
            handles.push(self.bodies.insert(rb));
        }
        let mut spheres = Vec::new();
        if contacts {
            for c in &model.contacts {
                let center = if c.body == 0 {
                    c.center - com0
                } else {
                    c.center
                };
                spheres.push(
                    self.colliders.insert_with_parent(
                        ColliderBuilder::ball(c.radius)
                            .density(0.0)
                            .friction(p.friction)
                            .friction_combine_rule(CoefficientCombineRule::Multiply)
                            .restitution(p.restitution)
                            .restitution_combine_rule(CoefficientCombineRule::Multiply)
                            .translation(rv(center))
                            .collision_groups(InteractionGroups::new(
                                ROBOT_GROUP,
                                GROUND_GROUP,
                                InteractionTestMode::And,
                            )),
                        handles[c.body],
                        &mut self.bodies,
                    ),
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
            let mut joint = GenericJointBuilder::new(JointAxesMask::LOCKED_REVOLUTE_AXES)
                .local_frame1(placement * Pose::from_rotation(a))
                .local_frame2(Pose::from_rotation(a))
                .contacts_enabled(false);
            if self.joint_limits && j.lower.is_finite() && j.upper.is_finite() && j.lower < j.upper
            {
                joint = joint.limits(JointAxis::AngX, [j.lower, j.upper]);
            }
            let joint = joint.build();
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
        RapierRobot {
            handles,
            spheres,
            assembly,
            root: com0,
        }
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
    pub fn base(&self, r: usize) -> (Vec3, Quat) {
        let root = self.bodies[self.robots[r].handles[0]].position();
        let quat = gq(root.rotation);
        (
            Vec3::from_array(root.translation.to_array()) - quat * self.robots[r].root,
            quat,
        )
    }

    /// Robot `r`'s state in pronk's coordinates: base origin pose, the base
    /// origin's velocity and the angular velocity in the base frame, joint
    /// angles and rates.
    pub fn state(&self, r: usize) -> RobotState {
        let rob = &self.robots[r];
        let (base_pos, base_quat) = self.base(r);
        let (q, qd) = self.joints(r);
        let l = *self
            .multibodies
            .rigid_body_link(rob.handles[0])
            .expect("root link");
        let v = self.multibodies[l.multibody].generalized_velocity();
        let v_root = Vec3::new(v[0], v[1], v[2]);
        let w = Vec3::new(v[3], v[4], v[5]);
        let v_origin = v_root - w.cross(base_quat * rob.root);
        RobotState {
            base_pos,
            base_quat,
            base_vel: Motion {
                ang: Vec3A::from(base_quat.inverse() * w),
                lin: Vec3A::from(base_quat.inverse() * v_origin),
            },
            q,
            qd,
        }
    }

    /// World force on each of robot `r`'s contact spheres in the last step
    /// (N), `[num_contacts · 3]` (the normal and friction impulses of its
    /// contacts with the ground over the step).
    pub fn contact_forces(&self, r: usize) -> Vec<f32> {
        let mut out = Vec::with_capacity(self.robots[r].spheres.len() * 3);
        for &h in &self.robots[r].spheres {
            let mut f = Vector::ZERO;
            for pair in self.narrow.contact_pairs_with(h) {
                let sign = if pair.collider2 == h { 1.0 } else { -1.0 };
                f += sign * pair.total_impulse();
            }
            out.extend_from_slice(&(f / self.params.dt).to_array());
        }
        out
    }

    /// Height of the highest ground surface at `(x, y)` (m; a ray cast
    /// down from 100 m), or `None` off every ground collider.
    pub fn ground_height(&self, x: f32, y: f32) -> Option<f32> {
        let ray = Ray::new(Vector::new(x, y, 100.0), Vector::new(0.0, 0.0, -1.0));
        self.colliders
            .iter()
            .filter(|(_, c)| c.parent().is_none())
            .filter_map(|(_, c)| c.shape().cast_ray(c.position(), &ray, 1000.0, true))
            .map(|t| 100.0 - t)
            .reduce(f32::max)
    }

    /// Add force `f` (world, N) at the centre of mass of each of robot
    /// `r`'s bodies, scaled by the body's mass (`f` per kg: a gravity
    /// offset), for the next step.
    pub fn set_gravity_offset(&mut self, r: usize, per_kg: Vec3) {
        for h in self.robots[r].handles.clone() {
            let b = &mut self.bodies[h];
            b.reset_forces(false);
            let m = b.mass();
            b.add_force(rv(per_kg * m), true);
        }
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

/// The ground under a heightfield: a 1 km box whose top is at `top` (m).
fn ground_box(top: f32) -> Collider {
    ground(ColliderBuilder::cuboid(500.0, 500.0, 0.5).translation(Vector::new(0.0, 0.0, top - 0.5)))
}

/// A ground collider: friction and restitution 1 (the robot's own
/// coefficients multiply them), colliding with robots only.
fn ground(c: ColliderBuilder) -> Collider {
    c.friction(1.0)
        .restitution(1.0)
        .collision_groups(InteractionGroups::new(
            GROUND_GROUP,
            ROBOT_GROUP,
            InteractionTestMode::And,
        ))
        .build()
}

/// pronk's heightfield as rapier's: parry's is y-up over its local x–z
/// plane centred at the origin, so it is turned +90° about x (local y →
/// world z, local z → world −y) and its rows run from the terrain's last
/// y-sample to its first.
fn heightfield(t: &Heightfield) -> Collider {
    let (nx, ny) = (t.nx, t.ny);
    let mut data = vec![0.0; nx * ny];
    for ix in 0..nx {
        for i in 0..ny {
            data[i + ix * ny] = t.heights[(ny - 1 - i) * nx + ix];
        }
    }
    let size = Vec3::new(
        (nx - 1) as f32 * t.spacing,
        1.0,
        (ny - 1) as f32 * t.spacing,
    );
    let centre = Vector::new(t.origin[0] + 0.5 * size.x, t.origin[1] + 0.5 * size.z, 0.0);
    ground(
        ColliderBuilder::heightfield(Array2::new(ny, nx, data), rv(size)).position(
            Pose::from_parts(
                centre,
                Rotation::from_axis_angle(Vector::X, std::f32::consts::FRAC_PI_2),
            ),
        ),
    )
}
