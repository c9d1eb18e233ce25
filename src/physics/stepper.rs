//! The batched CPU reference stepper: one call advances every env by one
//! policy step of `decimation` substeps, multi-threaded over envs.
//!
//! Each substep is the pipeline actuator → kinematics + ABA → integrate
//! velocity → contacts → integrate position. A thread advances its envs
//! [`LANES`] at a time in lockstep, substep by substep, so that the
//! kinematics and ABA of those envs ([`aba_passes`] over [`Vec3x8`]) and
//! the contact solve's Gauss–Seidel sweeps ([`ContactLanes`]) run side by
//! side, one env per SIMD lane; the other stages run env by env. A lane
//! does the operations of one env alone, so an env's results do not depend
//! on which envs share its lanes.

use glam::{Vec3, Vec3A};
use rayon::prelude::*;
use wide::f32x8;

use super::aba::{aba_passes, AbaWorkspace};
use super::actuator::Actuators;
use super::batch_state::BatchState;
use super::contact::{ContactLanes, LANES};
use super::contact_params::ContactParams;
use super::integrate::{integrate_position, integrate_velocity_coords};
use super::kinematics::Kinematics;
use super::robot_state::RobotState;
use crate::model::RobotModel;
use crate::spatial::{lanes_of, ArticulatedInertia, Motion, Pose, Real, Vec3x8};
use crate::terrain::Heightfield;

/// Simulation constants shared by all envs.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct SimParams {
    /// Physics step (s).
    pub dt: f32,
    /// Physics steps per policy step.
    pub decimation: usize,
    /// Gravity, world frame (m/s²).
    pub gravity: [f32; 3],
    /// Contact model.
    pub contact: ContactParams,
    /// Which engine steps the physics (see [`PhysicsEngine`]).
    pub engine: PhysicsEngine,
}

/// The engine behind the task layer's simulator.
#[derive(
    Clone,
    Copy,
    Debug,
    Default,
    PartialEq,
    Eq,
    serde::Serialize,
    serde::Deserialize,
    clap::ValueEnum,
)]
#[serde(rename_all = "snake_case")]
pub enum PhysicsEngine {
    /// pronk's own steppers (the CPU reference or the WGSL kernel).
    #[default]
    Pronk,
    /// rapier3d multibodies on the CPU, with pronk's actuators (feature
    /// `rapier`): the second engine of sim-to-sim evaluation.
    Rapier,
}

impl Default for SimParams {
    /// legged_gym's defaults: 5 ms physics step, 4 substeps (a 50 Hz policy).
    fn default() -> Self {
        Self {
            dt: 0.005,
            decimation: 4,
            gravity: [0.0, 0.0, -9.81],
            contact: ContactParams::default(),
            engine: PhysicsEngine::Pronk,
        }
    }
}

impl SimParams {
    /// Largest physics step accepted (s): legged_gym and Isaac Lab step at
    /// 5 ms, the soft contact step is tested there; 20 ms is already coarse.
    pub const MAX_DT: f32 = 0.02;
    /// Largest gravity magnitude accepted (m/s², about 10 g).
    pub const MAX_GRAVITY: f32 = 100.0;

    /// Reject values the physics cannot mean, naming the key (`sim.…`).
    pub fn validate(&self) -> Result<(), String> {
        let dt = self.dt;
        if !(dt.is_finite() && dt > 0.0 && dt <= Self::MAX_DT) {
            return Err(format!(
                "key `sim.dt` must be a step in (0, {}] s, got {dt}",
                Self::MAX_DT
            ));
        }
        if !(1..=100).contains(&self.decimation) {
            return Err(format!(
                "key `sim.decimation` must be 1 to 100 physics steps per policy step, got {}",
                self.decimation
            ));
        }
        let g = self.gravity;
        let norm = g.iter().map(|x| x * x).sum::<f32>().sqrt();
        if !(g.iter().all(|x| x.is_finite()) && norm <= Self::MAX_GRAVITY) {
            return Err(format!(
                "key `sim.gravity` must be finite with a magnitude of at most {} m/s², got {g:?}",
                Self::MAX_GRAVITY
            ));
        }
        if self.engine == PhysicsEngine::Rapier && !cfg!(feature = "rapier") {
            return Err(
                "key `sim.engine = \"rapier\"` needs pronk built with the `rapier` feature".into(),
            );
        }
        self.contact.validate()
    }
}

/// Per-env physical parameters (domain randomisation), `[num_envs]` each.
#[derive(Clone, Debug, PartialEq)]
pub struct EnvParams {
    /// Coulomb friction coefficient of the feet/terrain pair.
    pub friction: Vec<f32>,
    /// Restitution coefficient in `[0, 1]`.
    pub restitution: Vec<f32>,
    /// Scale on the PD torque (1 = nominal motor).
    pub motor_strength: Vec<f32>,
    /// Scale on every link's mass and inertia (1 = nominal).
    pub mass_scale: Vec<f32>,
    /// A further scale per body, `[num_envs, num_bodies]` (base first), or
    /// empty for all 1 (Bellegarda's per-link mass randomisation).
    pub link_mass_scale: Vec<f32>,
    /// Payload on the base, `[num_envs, 4]`: mass (kg) and its position in
    /// the base frame (m).
    pub payload: Vec<f32>,
    /// Added to the gravity vector, world frame (m/s²), `[num_envs, 3]`.
    pub gravity_offset: Vec<f32>,
    /// Shift of the base's centre of mass, base frame (m), `[num_envs, 3]`.
    pub com_offset: Vec<f32>,
}

impl EnvParams {
    /// `num_envs` envs with the same friction, no restitution, full
    /// strength, nominal masses and no payload.
    pub fn uniform(num_envs: usize, friction: f32) -> Self {
        Self {
            friction: vec![friction; num_envs],
            restitution: vec![0.0; num_envs],
            motor_strength: vec![1.0; num_envs],
            mass_scale: vec![1.0; num_envs],
            link_mass_scale: Vec::new(),
            payload: vec![0.0; num_envs * 4],
            gravity_offset: vec![0.0; num_envs * 3],
            com_offset: vec![0.0; num_envs * 3],
        }
    }
}

/// What one policy step did.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct StepReport {
    /// Envs that faulted during this step (state held at the last good one).
    pub newly_faulted: usize,
}

/// The multi-threaded CPU stepper for one robot model and terrain.
#[derive(Clone, Debug)]
pub struct CpuStepper {
    /// The robot.
    pub model: RobotModel,
    /// PD gains and limits.
    pub actuators: Actuators,
    /// The ground.
    pub terrain: Heightfield,
    /// Step, substeps, gravity, contact model.
    pub sim: SimParams,
    /// Envs per parallel work item.
    pub block: usize,
}

/// Per-thread scratch: one env's workspace per lane, the lanes' ABA and
/// their contact solvers.
struct Workspace {
    lanes: Vec<LaneWorkspace>,
    aba: AbaWorkspace<Vec3x8>,
    /// The lanes' joint angles, rates, torques and implicit damping
    /// (`dt · damping`), `[num_joints]` each; after the free motion `qd`
    /// and `base_vel` hold its velocity.
    base_vel: Motion<Vec3x8>,
    q: Vec<f32x8>,
    qd: Vec<f32x8>,
    tau: Vec<f32x8>,
    implicit: Vec<f32x8>,
    contacts: ContactLanes,
}

impl Workspace {
    fn new(model: &RobotModel) -> Self {
        let nj = vec![f32x8::ZERO; model.num_joints()];
        Self {
            lanes: (0..LANES).map(|_| LaneWorkspace::new(model)).collect(),
            aba: AbaWorkspace::new(model),
            base_vel: Motion::zero(),
            q: nj.clone(),
            qd: nj.clone(),
            tau: nj.clone(),
            implicit: nj,
            contacts: ContactLanes::new(model),
        }
    }

    /// `f` of each of the first `k` lanes' workspaces, side by side.
    fn gather(&self, k: usize, f: impl Fn(&LaneWorkspace) -> f32) -> f32x8 {
        let mut x = [0.0; LANES];
        for (x, w) in x.iter_mut().zip(&self.lanes[..k]) {
            *x = f(w);
        }
        lanes_of(&x[..k])
    }
}

/// The scratch of the env in one lane.
struct LaneWorkspace {
    /// The env's body inertias, `[num_bodies]`.
    inertia: Vec<ArticulatedInertia>,
    /// Its placements and twists after the step, for the outputs.
    kin: Kinematics,
    state: RobotState,
    tau: Vec<f32>,
    implicit: Vec<f32>,
    forces: Vec<Vec3>,
}

impl LaneWorkspace {
    fn new(model: &RobotModel) -> Self {
        let nj = model.num_joints();
        Self {
            inertia: model.bodies.iter().map(|b| b.spatial_inertia).collect(),
            kin: Kinematics::new(model),
            state: RobotState::zeros(model),
            tau: vec![0.0; nj],
            implicit: vec![0.0; nj],
            forces: vec![Vec3::ZERO; model.contacts.len()],
        }
    }
}

/// Mutable views of one block of envs.
struct Block<'a> {
    base_pos: &'a mut [f32],
    base_quat: &'a mut [f32],
    base_ang_vel: &'a mut [f32],
    base_lin_vel: &'a mut [f32],
    joint_pos: &'a mut [f32],
    joint_vel: &'a mut [f32],
    joint_torque: &'a mut [f32],
    contact_force: &'a mut [f32],
    sphere_pos: &'a mut [f32],
    sphere_vel: &'a mut [f32],
    faulted: &'a mut [u8],
    targets: &'a [f32],
    friction: &'a [f32],
    restitution: &'a [f32],
    strength: &'a [f32],
    mass_scale: &'a [f32],
    link_scale: &'a [f32],
    payload: &'a [f32],
    gravity: &'a [f32],
    com: &'a [f32],
}

impl<'a> Block<'a> {
    /// Split the first `k` envs off into their own block.
    fn split_off_front(&mut self, k: usize, nj: usize, nc: usize, nb: usize) -> Block<'a> {
        fn front<'b, T>(s: &mut &'b mut [T], n: usize) -> &'b mut [T] {
            let (a, b) = std::mem::take(s).split_at_mut(n);
            *s = b;
            a
        }
        fn front_ref<'b, T>(s: &mut &'b [T], n: usize) -> &'b [T] {
            let (a, b) = s.split_at(n);
            *s = b;
            a
        }
        Block {
            base_pos: front(&mut self.base_pos, k * 3),
            base_quat: front(&mut self.base_quat, k * 4),
            base_ang_vel: front(&mut self.base_ang_vel, k * 3),
            base_lin_vel: front(&mut self.base_lin_vel, k * 3),
            joint_pos: front(&mut self.joint_pos, k * nj),
            joint_vel: front(&mut self.joint_vel, k * nj),
            joint_torque: front(&mut self.joint_torque, k * nj),
            contact_force: front(&mut self.contact_force, k * nc * 3),
            sphere_pos: front(&mut self.sphere_pos, k * nc * 3),
            sphere_vel: front(&mut self.sphere_vel, k * nc * 3),
            faulted: front(&mut self.faulted, k),
            targets: front_ref(&mut self.targets, k * nj),
            friction: front_ref(&mut self.friction, k),
            restitution: front_ref(&mut self.restitution, k),
            strength: front_ref(&mut self.strength, k),
            mass_scale: front_ref(&mut self.mass_scale, k),
            link_scale: front_ref(&mut self.link_scale, k * nb),
            payload: front_ref(&mut self.payload, k * 4),
            gravity: front_ref(&mut self.gravity, k * 3),
            com: front_ref(&mut self.com, k * 3),
        }
    }
}

/// Largest speed (m/s or rad/s) or distance from the origin (m) a sane state has.
const ABSURD: f32 = 1.0e4;

impl CpuStepper {
    /// A stepper with rayon blocks of 16 envs.
    pub fn new(
        model: RobotModel,
        actuators: Actuators,
        terrain: Heightfield,
        sim: SimParams,
    ) -> Self {
        Self {
            model,
            actuators,
            terrain,
            sim,
            block: 16,
        }
    }

    /// Advance every env by one policy step towards joint targets `targets`
    /// (rad, `[num_envs, num_joints]`). Envs already faulted are held.
    pub fn step(&self, state: &mut BatchState, params: &EnvParams, targets: &[f32]) -> StepReport {
        self.run(state, params, targets, self.sim.decimation as usize)
    }

    /// Recompute the outputs that follow from the state alone (contact
    /// sphere positions and velocities) without stepping; torques and
    /// contact forces read zero until the next step (e.g. after a reset).
    pub fn kinematics(&self, state: &mut BatchState, params: &EnvParams) {
        let targets = vec![0.0; state.num_envs * state.num_joints];
        self.run(state, params, &targets, 0);
    }

    /// `substeps` physics steps of every env, then the outputs.
    fn run(
        &self,
        state: &mut BatchState,
        params: &EnvParams,
        targets: &[f32],
        substeps: usize,
    ) -> StepReport {
        let n = state.num_envs;
        let nj = state.num_joints;
        let nc = state.num_contacts;
        assert_eq!(
            targets.len(),
            n * nj,
            "targets must be [num_envs, num_joints]"
        );
        assert_eq!(
            params.friction.len(),
            n,
            "env params must have num_envs entries"
        );
        let nb = self.model.num_bodies();
        let links = params.link_mass_scale.len();
        assert_eq!(
            params.com_offset.len(),
            n * 3,
            "com offsets must be [num_envs, 3]"
        );
        assert!(
            links == 0 || links == n * nb,
            "link mass scales must be empty or [num_envs, num_bodies]"
        );
        // Empty link scales: zero-width blocks.
        let nb_links = if links == 0 { 0 } else { nb };
        let b = self.block.max(1);
        let mut rest = Block {
            base_pos: &mut state.base_pos,
            base_quat: &mut state.base_quat,
            base_ang_vel: &mut state.base_ang_vel,
            base_lin_vel: &mut state.base_lin_vel,
            joint_pos: &mut state.joint_pos,
            joint_vel: &mut state.joint_vel,
            joint_torque: &mut state.joint_torque,
            contact_force: &mut state.contact_force,
            sphere_pos: &mut state.sphere_pos,
            sphere_vel: &mut state.sphere_vel,
            faulted: &mut state.faulted,
            targets,
            friction: &params.friction,
            restitution: &params.restitution,
            strength: &params.motor_strength,
            mass_scale: &params.mass_scale,
            link_scale: &params.link_mass_scale,
            payload: &params.payload,
            gravity: &params.gravity_offset,
            com: &params.com_offset,
        };
        let mut blocks = Vec::with_capacity(n.div_ceil(b));
        let mut left = n;
        while left > 0 {
            let k = b.min(left);
            blocks.push(rest.split_off_front(k, nj, nc, nb_links));
            left -= k;
        }
        let newly = blocks
            .into_par_iter()
            .map_init(
                || Workspace::new(&self.model),
                |ws, blk| self.step_block(ws, blk, substeps),
            )
            .sum();
        StepReport {
            newly_faulted: newly,
        }
    }

    /// The block's envs that have not faulted, up to [`LANES`] at a time
    /// side by side. Returns how many faulted in this step.
    fn step_block(&self, ws: &mut Workspace, mut blk: Block, substeps: usize) -> usize {
        let mut newly = 0;
        let mut next = 0;
        loop {
            let mut envs = [0; LANES];
            let mut k = 0;
            while next < blk.faulted.len() && k < LANES {
                if blk.faulted[next] == 0 {
                    envs[k] = next;
                    k += 1;
                }
                next += 1;
            }
            if k == 0 {
                return newly;
            }
            newly += self.step_lanes(ws, &mut blk, &envs[..k], substeps);
        }
    }

    /// `substeps` physics steps of envs `envs` of the block (one per lane),
    /// then their outputs. Returns how many faulted.
    fn step_lanes(
        &self,
        ws: &mut Workspace,
        blk: &mut Block,
        envs: &[usize],
        substeps: usize,
    ) -> usize {
        let nj = self.model.num_joints();
        let nb = self.model.num_bodies();
        let mut gravity = [Vec3A::ZERO; LANES];
        let mut ok = [true; LANES];
        let (mut mu, mut restitution) = ([0.0; LANES], [0.0; LANES]);
        for (l, &e) in envs.iter().enumerate() {
            let w = &mut ws.lanes[l];
            load(&mut w.state, blk, e, nj);
            env_inertias(
                &self.model,
                blk.mass_scale[e],
                blk.link_scale.get(e * nb..(e + 1) * nb),
                Vec3::from_slice(&blk.com[e * 3..e * 3 + 3]),
                &blk.payload[e * 4..e * 4 + 4],
                &mut w.inertia,
            );
            gravity[l] = Vec3A::from_array(self.sim.gravity)
                + Vec3A::from_slice(&blk.gravity[e * 3..e * 3 + 3]);
            (mu[l], restitution[l]) = (blk.friction[e], blk.restitution[e]);
            w.tau.fill(0.0);
            w.forces.fill(Vec3::ZERO);
        }
        let k = envs.len();
        let gravity = Vec3x8::from_lanes(&gravity[..k]);
        for i in 0..nb {
            let body: [ArticulatedInertia; LANES] = std::array::from_fn(|l| ws.lanes[l].inertia[i]);
            ws.aba.body_inertia[i] = ArticulatedInertia::from_lanes(&body[..k]);
        }
        for _ in 0..substeps {
            self.free_motion(ws, blk, envs, gravity, &mut ok);
            self.contacts(ws, k, [&mu, &restitution], &mut ok);
        }
        let mut newly = 0;
        for (l, &e) in envs.iter().enumerate() {
            if ok[l] && sane(&ws.lanes[l].state) {
                self.write_outputs(&mut ws.lanes[l], blk, e);
            } else {
                // Keep the last good state (already in the buffers) and flag.
                blk.faulted[e] = 1;
                newly += 1;
            }
        }
        newly
    }

    /// Env `e`'s state, torques and contact forces into the block, and
    /// where its spheres are after the step and how fast they move.
    fn write_outputs(&self, w: &mut LaneWorkspace, blk: &mut Block, e: usize) {
        let nj = self.model.num_joints();
        let nc = self.model.contacts.len();
        store(&w.state, blk, e, nj);
        blk.joint_torque[e * nj..(e + 1) * nj].copy_from_slice(&w.tau);
        for (c, f) in w.forces.iter().enumerate() {
            blk.contact_force[(e * nc + c) * 3..(e * nc + c) * 3 + 3]
                .copy_from_slice(&f.to_array());
        }
        let kin = &mut w.kin;
        kin.update(&self.model, &w.state);
        for (c, s) in self.model.contacts.iter().enumerate() {
            let at = (e * nc + c) * 3..(e * nc + c) * 3 + 3;
            blk.sphere_pos[at.clone()]
                .copy_from_slice(&kin.point_world(s.body, s.center).to_array());
            blk.sphere_vel[at]
                .copy_from_slice(&kin.point_velocity_world(s.body, s.center).to_array());
        }
    }

    /// The contacts and limits of one physics step of the first `k` lanes
    /// after their free motion, each lane's friction and restitution in
    /// `[mu, restitution]`: detection, leg blocks, sweeps and the impulses'
    /// response side by side ([`ContactLanes`]), then each lane's forces
    /// and position integration. Clears `ok[l]` where a response was not
    /// finite.
    fn contacts(
        &self,
        ws: &mut Workspace,
        k: usize,
        [mu, restitution]: [&[f32; LANES]; 2],
        ok: &mut [bool; LANES],
    ) {
        let (model, dt) = (&self.model, self.sim.dt);
        let (terrain, params) = (&self.terrain, &self.sim.contact);
        (ws.contacts).detect(k, model, &ws.aba.kin, terrain, params, &ws.q);
        let finite = (ws.contacts).prepare(model, &mut ws.aba, &ws.base_vel, &ws.qd);
        let finite = f32x8::mask_bits(finite);
        (0..k).for_each(|l| ok[l] &= finite >> l & 1 == 1);
        (ws.contacts).gauss_seidel(params, [mu, restitution], dt);
        let applied = ws.contacts.apply_impulses(model, &mut ws.aba);
        for (l, w) in ws.lanes[..k].iter_mut().enumerate() {
            let st = &mut w.state;
            if let Some((dv, finite)) = applied {
                st.base_vel += dv.lane(l);
                for (qd, dqd) in st.qd.iter_mut().zip(&ws.contacts.dqd) {
                    *qd += dqd[0].as_array()[l];
                }
                ok[l] &= f32x8::mask_bits(finite) >> l & 1 == 1;
            }
            ws.contacts.write_forces(l, dt, &mut w.forces);
            if model.fixed_base {
                st.base_vel = Motion::ZERO;
            }
            integrate_position(st, dt);
        }
    }

    /// The free motion of one physics step of envs `envs` of the block in
    /// their lanes' states: PD torques towards the targets at each env's
    /// motor strength (env by env), kinematics, ABA under each lane's
    /// `gravity` (world, m/s²) and the velocity update side by side (into
    /// `ws.base_vel`, `ws.qd` and each lane's state). Clears `ok[l]` where
    /// ABA failed.
    fn free_motion(
        &self,
        ws: &mut Workspace,
        blk: &Block,
        envs: &[usize],
        gravity: Vec3x8,
        ok: &mut [bool; LANES],
    ) {
        let (dt, nj, k) = (self.sim.dt, self.model.num_joints(), envs.len());
        for (w, &e) in ws.lanes.iter_mut().zip(envs) {
            let st = &w.state;
            let target = &blk.targets[e * nj..(e + 1) * nj];
            let (tau, implicit) = (&mut w.tau, &mut w.implicit);
            let strength = blk.strength[e];
            (self.actuators).torques(
                &self.model,
                &st.q,
                &st.qd,
                target,
                strength,
                dt,
                tau,
                implicit,
            );
        }
        for j in 0..nj {
            ws.q[j] = ws.gather(k, |w| w.state.q[j]);
            ws.qd[j] = ws.gather(k, |w| w.state.qd[j]);
            ws.tau[j] = ws.gather(k, |w| w.tau[j]);
            ws.implicit[j] = ws.gather(k, |w| w.implicit[j]);
        }
        let poses: [Pose; LANES] = std::array::from_fn(|l| ws.lanes[l].state.base_pose());
        let vels: [Motion; LANES] = std::array::from_fn(|l| ws.lanes[l].state.base_vel);
        let (base, base_vel) = (
            Pose::from_lanes(&poses[..k]),
            Motion::from_lanes(&vels[..k]),
        );
        let model = &self.model;
        ws.aba
            .kin
            .update_coords(model, base, base_vel, &ws.q, &ws.qd);
        let (tau, implicit) = (&ws.tau, &ws.implicit);
        let good = aba_passes(model, &ws.qd, tau, &[], implicit, gravity, &mut ws.aba);
        let good = f32x8::mask_bits(good);
        ws.base_vel = base_vel;
        let (acc, qdd) = (&ws.aba.base_acc, &ws.aba.qdd);
        integrate_velocity_coords(&mut ws.base_vel, &mut ws.qd, acc, qdd, f32x8::splat(dt));
        for (l, w) in ws.lanes[..k].iter_mut().enumerate() {
            ok[l] &= good >> l & 1 == 1;
            w.state.base_vel = ws.base_vel.lane(l);
            for (v, v8) in w.state.qd.iter_mut().zip(&ws.qd) {
                *v = v8.as_array()[l];
            }
        }
    }
}

/// Body inertias of one env: every link scaled by `scale` and by its own
/// `links[i]` (`[num_bodies]`, all 1 when `None`), the base's centre of
/// mass shifted by `com` (base frame), plus a point payload `[mass, x, y,
/// z]` on the base.
pub fn env_inertias(
    model: &RobotModel,
    scale: f32,
    links: Option<&[f32]>,
    com: Vec3,
    payload: &[f32],
    out: &mut [ArticulatedInertia],
) {
    for (i, (o, b)) in out.iter_mut().zip(&model.bodies).enumerate() {
        let s = scale * links.map_or(1.0, |l| l[i]);
        let c = if i == 0 { b.com + com } else { b.com };
        *o = ArticulatedInertia::rigid(b.mass * s, c, b.inertia_com * s);
    }
    if payload[0] != 0.0 {
        out[0] += ArticulatedInertia::rigid(
            payload[0],
            Vec3::new(payload[1], payload[2], payload[3]),
            glam::Mat3::ZERO,
        );
    }
}

fn sane(s: &RobotState) -> bool {
    s.is_finite()
        && s.base_pos.abs().max_element() < ABSURD
        && s.base_vel.ang.abs().max_element() < ABSURD
        && s.base_vel.lin.abs().max_element() < ABSURD
        && s.qd.iter().all(|v| v.abs() < ABSURD)
}

fn load(s: &mut RobotState, b: &Block, e: usize, nj: usize) {
    s.base_pos = Vec3::from_slice(&b.base_pos[e * 3..]);
    s.base_quat = glam::Quat::from_slice(&b.base_quat[e * 4..]);
    s.base_vel.ang = Vec3A::from_slice(&b.base_ang_vel[e * 3..]);
    s.base_vel.lin = Vec3A::from_slice(&b.base_lin_vel[e * 3..]);
    s.q.copy_from_slice(&b.joint_pos[e * nj..(e + 1) * nj]);
    s.qd.copy_from_slice(&b.joint_vel[e * nj..(e + 1) * nj]);
}

fn store(s: &RobotState, b: &mut Block, e: usize, nj: usize) {
    b.base_pos[e * 3..e * 3 + 3].copy_from_slice(&s.base_pos.to_array());
    b.base_quat[e * 4..e * 4 + 4].copy_from_slice(&s.base_quat.to_array());
    b.base_ang_vel[e * 3..e * 3 + 3].copy_from_slice(&s.base_vel.ang.to_array());
    b.base_lin_vel[e * 3..e * 3 + 3].copy_from_slice(&s.base_vel.lin.to_array());
    b.joint_pos[e * nj..(e + 1) * nj].copy_from_slice(&s.q);
    b.joint_vel[e * nj..(e + 1) * nj].copy_from_slice(&s.qd);
}
