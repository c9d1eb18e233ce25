//! `pronk soak`: fault containment under load. Many envs run under random
//! PD targets on rough terrain, with pushes, randomised dynamics and
//! random resets, while faults are injected into single envs (NaN targets,
//! absurd targets, poisoned env parameters). A twin batch takes the same
//! inputs without the faults; every `check_every` policy steps each env of
//! the faulted batch is compared with its twin, bit for bit. A fault is
//! contained when its env is flagged (or stays finite) and no other env
//! differs from its twin; an env that went non-finite unflagged, a flagged
//! env whose held state is not finite, or a changed neighbour is an
//! uncontained fault.

use std::time::Instant;

use crate::gpu::stepper::check_envs_fit;
use crate::gpu::{select, DeviceArg, GpuLayout, GpuStepper, Selected};
use crate::host_memory::{available_bytes, check_fits};
use crate::model::Robot;
use crate::physics::{BatchState, CpuStepper, EnvParams, RobotState, SimParams};
use crate::rng::Rng;
use crate::terrain::{Heightfield, TerrainPreset};

/// Half-width of the random joint targets around the standing pose (rad).
const TARGET_NOISE: f32 = 0.5;
/// Seconds between pushes of an env on average (legged_gym's
/// `push_interval_s`), and the largest push (its `max_push_vel_xy`, m/s).
const PUSH_INTERVAL_S: f32 = 15.0;
const PUSH_VEL: f32 = 1.0;
/// Episode length range (s): an env is reset at a random moment in it, so
/// resets happen throughout the run, not in lockstep.
const EPISODE_S: (f32, f32) = (5.0, 20.0);
/// A target far beyond any joint range (rad).
const ABSURD_TARGET: f32 = 1.0e6;
/// Largest speed or distance a sane state has (the steppers' own bound).
const SANE: f32 = 1.0e4;

/// What to soak.
#[derive(Clone, Debug)]
pub struct SoakRun {
    /// Robot name in robots/ or a URDF path.
    pub robot: String,
    /// Parallel envs.
    pub envs: usize,
    /// Env steps to run (rounded up to whole checks).
    pub env_steps: u64,
    /// Where the physics runs.
    pub device: DeviceArg,
    /// Seed of targets, terrain, dynamics, pushes and faults.
    pub seed: u64,
    /// Ground under the envs.
    pub terrain: TerrainPreset,
    /// Policy steps between checks against the twin batch.
    pub check_every: usize,
    /// Faults injected per check interval, into distinct random envs (at
    /// most one per env).
    pub faults_per_check: usize,
}

/// The kinds of injected fault.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Fault {
    /// One joint target NaN for one policy step.
    NanTarget,
    /// One joint target ±1e6 rad for one policy step.
    AbsurdTarget,
    /// One env parameter made non-finite or absurd until the env's reset.
    PoisonedParam,
}

/// Injected faults by kind.
#[derive(Clone, Debug, Default, serde::Serialize)]
pub struct FaultCounts {
    /// NaN joint targets.
    pub nan_target: u64,
    /// Joint targets of ±1e6 rad.
    pub absurd_target: u64,
    /// Env parameters set to NaN, ±inf or 1e30 (friction, motor strength,
    /// mass scale, payload, centre-of-mass offset, gravity offset).
    pub poisoned_param: u64,
}

/// An env the stepper flagged with no fault injected: a physics failure
/// under legitimate inputs (its twin failed the same way).
#[derive(Clone, Debug, serde::Serialize)]
pub struct Unprovoked {
    /// Env steps of the faulted batch when the check found it.
    pub env_steps: u64,
    /// The env.
    pub env: usize,
    /// Its held (last good) base position, world (m).
    pub base_pos: [f32; 3],
    /// Terrain height under it (m).
    pub terrain_height: f32,
    /// Its friction, restitution, motor strength, mass scale and payload (kg).
    pub params: [f32; 5],
}

/// What a soak saw.
#[derive(Clone, Debug, serde::Serialize)]
pub struct SoakReport {
    /// Robot name.
    pub robot: String,
    /// Device that ran.
    pub device: String,
    /// Envs (the twin batch runs as many again).
    pub envs: usize,
    /// Terrain.
    pub terrain: TerrainPreset,
    /// Seed.
    pub seed: u64,
    /// Env steps of the faulted batch.
    pub env_steps: u64,
    /// Env resets (episode ends, and every env a fault touched).
    pub resets: u64,
    /// Pushes.
    pub pushes: u64,
    /// Faults injected.
    pub faults_injected: u64,
    /// The same, by kind.
    pub faults_by_kind: FaultCounts,
    /// Envs a fault touched that the stepper flagged and held.
    pub flagged: u64,
    /// Envs a fault touched that stayed finite and sane, unflagged (an
    /// absurd target saturates the actuators; some poisons are harmless).
    pub absorbed: u64,
    /// Envs flagged with no fault injected (the same in the twin batch).
    pub flagged_without_fault: u64,
    /// The first ten of those, to reproduce them.
    pub unprovoked: Vec<Unprovoked>,
    /// Envs not touched by a fault that differed from their twin.
    pub neighbours_changed: u64,
    /// Envs non-finite or absurd without the flag.
    pub unflagged_non_finite: u64,
    /// Flagged envs whose held state is not finite.
    pub bad_holds: u64,
    /// `neighbours_changed + unflagged_non_finite + bad_holds`.
    pub uncontained: u64,
    /// Wall time (s), both batches.
    pub seconds: f64,
}

/// One batch on either stepper: the host copy is current at every check.
struct Side {
    host: BatchState,
    params: EnvParams,
    gpu: Option<crate::gpu::GpuState>,
}

enum Engine {
    Cpu(CpuStepper),
    Gpu(GpuStepper),
}

impl Engine {
    fn step(&self, side: &mut Side, targets: &[f32]) {
        match self {
            Engine::Cpu(s) => {
                s.step(&mut side.host, &side.params, targets);
            }
            Engine::Gpu(s) => {
                let t = s.targets(targets);
                s.step(side.gpu.as_mut().expect("uploaded"), &t);
            }
        }
    }

    /// Bring the host copy up to date (a GPU download).
    fn to_host(&self, side: &mut Side) -> Result<(), String> {
        match self {
            Engine::Cpu(_) => Ok(()),
            Engine::Gpu(s) => s.download(side.gpu.as_ref().expect("uploaded"), &mut side.host),
        }
    }

    /// Send the host copy and parameters to the stepper (a GPU upload).
    fn to_device(&self, side: &mut Side) {
        if let Engine::Gpu(s) = self {
            side.gpu = Some(s.upload(&side.host, &side.params));
        }
    }
}

/// The world the envs reset into.
struct World {
    robot: Robot,
    terrain: Heightfield,
    spawn: Vec<[f32; 2]>,
    stand: Vec<f32>,
    policy_dt: f32,
}

impl World {
    /// A standing start at a random spawn point, on the ground under it,
    /// with a random yaw.
    fn start(&self, rng: &mut Rng) -> RobotState {
        let [x, y] = self.spawn[(rng.next_u64() % self.spawn.len() as u64) as usize];
        let (x, y) = (x + rng.range(-1.0, 1.0), y + rng.range(-1.0, 1.0));
        let h = self.robot.defaults.stand.base_height.max(0.05);
        let mut s = self
            .robot
            .standing_state(h + self.terrain.height_and_normal(x, y).0);
        s.base_pos.x = x;
        s.base_pos.y = y;
        s.base_quat =
            glam::Quat::from_rotation_z(rng.range(-std::f32::consts::PI, std::f32::consts::PI));
        s
    }
}

/// Draw env `e`'s dynamics: legged_gym's friction (0.5–1.25) and added
/// base mass (±1 kg), walk-these-ways' gravity offset (±1 m/s²), motor
/// strength and link masses ±10 %, restitution 0–0.5, centre of mass ±5 cm.
fn draw_params(p: &mut EnvParams, e: usize, rng: &mut Rng) {
    p.friction[e] = rng.range(0.5, 1.25);
    p.restitution[e] = rng.range(0.0, 0.5);
    p.motor_strength[e] = rng.range(0.9, 1.1);
    p.mass_scale[e] = rng.range(0.9, 1.1);
    p.payload[e * 4] = rng.range(-1.0, 1.0);
    p.payload[e * 4 + 1..e * 4 + 4].fill(0.0);
    for k in 0..3 {
        p.gravity_offset[e * 3 + k] = rng.range(-1.0, 1.0);
        p.com_offset[e * 3 + k] = rng.range(-0.05, 0.05);
    }
}

/// Make one of env `e`'s parameters non-finite or absurd.
fn poison(p: &mut EnvParams, e: usize, rng: &mut Rng) {
    let bad = [f32::NAN, f32::INFINITY, f32::NEG_INFINITY, 1.0e30, -1.0e30][pick(rng, 5)];
    match pick(rng, 6) {
        0 => p.friction[e] = bad,
        1 => p.motor_strength[e] = bad,
        2 => p.mass_scale[e] = bad,
        3 => p.payload[e * 4] = bad,
        4 => p.com_offset[e * 3 + pick(rng, 3)] = bad,
        _ => p.gravity_offset[e * 3 + pick(rng, 3)] = bad,
    }
}

fn pick(rng: &mut Rng, n: usize) -> usize {
    (rng.next_u64() % n as u64) as usize
}

/// The words of env `e`'s state, as bits (NaNs compare by pattern).
fn env_bits(s: &BatchState, e: usize) -> Vec<u32> {
    let (nj, nc) = (s.num_joints, s.num_contacts);
    let mut v = Vec::new();
    let mut take =
        |a: &[f32], w: usize| v.extend(a[e * w..(e + 1) * w].iter().map(|x| x.to_bits()));
    take(&s.base_pos, 3);
    take(&s.base_quat, 4);
    take(&s.base_ang_vel, 3);
    take(&s.base_lin_vel, 3);
    take(&s.joint_pos, nj);
    take(&s.joint_vel, nj);
    take(&s.joint_torque, nj);
    take(&s.contact_force, nc * 3);
    v.push(s.faulted[e] as u32);
    v
}

/// Whether env `e`'s pose and velocities are finite and within [`SANE`].
fn sane(s: &BatchState, e: usize) -> bool {
    let nj = s.num_joints;
    let ok = |a: &[f32]| a.iter().all(|x| x.is_finite() && x.abs() < SANE);
    ok(&s.base_pos[e * 3..e * 3 + 3])
        && ok(&s.base_quat[e * 4..e * 4 + 4])
        && ok(&s.base_ang_vel[e * 3..e * 3 + 3])
        && ok(&s.base_lin_vel[e * 3..e * 3 + 3])
        && ok(&s.joint_pos[e * nj..(e + 1) * nj])
        && ok(&s.joint_vel[e * nj..(e + 1) * nj])
}

/// The running soak: both batches, the schedule and the counts.
struct Soak {
    engine: Engine,
    world: World,
    live: Side,
    twin: Side,
    rng: Rng,
    /// Envs a fault touched since the last check.
    touched: Vec<bool>,
    /// Policy steps left before each env's episode ends.
    episode_left: Vec<u32>,
    /// Target faults of the coming interval: `(step, env, joint, value)`.
    target_faults: Vec<(usize, usize, usize, f32)>,
    check_every: usize,
    faults_per_check: usize,
    report: SoakReport,
}

impl Soak {
    /// Reset env `e` in both batches to one fresh start and fresh dynamics.
    fn reset(&mut self, e: usize) {
        let s = self.world.start(&mut self.rng);
        self.live.host.set_env(e, &s);
        self.twin.host.set_env(e, &s);
        draw_params(&mut self.live.params, e, &mut self.rng);
        copy_env_params(&self.live.params, &mut self.twin.params, e);
        let (lo, hi) = EPISODE_S;
        self.episode_left[e] = (self.rng.range(lo, hi) / self.world.policy_dt) as u32;
        self.report.resets += 1;
    }

    /// Compare, count, reset what must be reset, push, and schedule the next
    /// interval's faults.
    fn check(&mut self) {
        let n = self.live.host.num_envs;
        for e in 0..n {
            let (live, twin) = (&self.live.host, &self.twin.host);
            let flagged = live.faulted[e] != 0;
            let finite = sane(live, e);
            let r = &mut self.report;
            if flagged && !finite {
                r.bad_holds += 1;
            } else if !flagged && !finite {
                r.unflagged_non_finite += 1;
            }
            let mut reset = self.episode_left[e] == 0;
            if self.touched[e] {
                if flagged {
                    r.flagged += 1;
                } else if finite {
                    r.absorbed += 1;
                }
                reset = true;
            } else if env_bits(live, e) != env_bits(twin, e) {
                r.neighbours_changed += 1;
                reset = true;
            } else if flagged {
                r.flagged_without_fault += 1;
                if r.unprovoked.len() < 10 {
                    let b = [
                        live.base_pos[e * 3],
                        live.base_pos[e * 3 + 1],
                        live.base_pos[e * 3 + 2],
                    ];
                    let p = &self.live.params;
                    r.unprovoked.push(Unprovoked {
                        env_steps: r.env_steps,
                        env: e,
                        base_pos: b,
                        terrain_height: self.world.terrain.height_and_normal(b[0], b[1]).0,
                        params: [
                            p.friction[e],
                            p.restitution[e],
                            p.motor_strength[e],
                            p.mass_scale[e],
                            p.payload[e * 4],
                        ],
                    });
                }
                reset = true;
            }
            if reset {
                self.reset(e);
            }
            self.touched[e] = false;
        }
        self.push();
    }

    /// Kick random envs (both batches alike): each with the probability of
    /// a push in one check interval.
    fn push(&mut self) {
        let n = self.live.host.num_envs;
        let interval_s = self.world.policy_dt * self.check_every as f32;
        let p = interval_s / PUSH_INTERVAL_S;
        for e in 0..n {
            if self.rng.uniform() >= p {
                continue;
            }
            let v = [
                self.rng.range(-PUSH_VEL, PUSH_VEL),
                self.rng.range(-PUSH_VEL, PUSH_VEL),
            ];
            for side in [&mut self.live, &mut self.twin] {
                side.host.base_lin_vel[e * 3] += v[0];
                side.host.base_lin_vel[e * 3 + 1] += v[1];
            }
            self.report.pushes += 1;
        }
    }

    /// Choose the next interval's faults: target faults by step, poisoned
    /// parameters now (the faulted batch only).
    fn schedule_faults(&mut self) {
        self.target_faults.clear();
        let n = self.live.host.num_envs;
        let nj = self.live.host.num_joints;
        // Distinct envs, so each fault is judged on its own.
        for _ in 0..self.faults_per_check.min(n) {
            let mut e = pick(&mut self.rng, n);
            while self.touched[e] {
                e = (e + 1) % n;
            }
            self.touched[e] = true;
            self.report.faults_injected += 1;
            let kind = [Fault::NanTarget, Fault::AbsurdTarget, Fault::PoisonedParam]
                [pick(&mut self.rng, 3)];
            let step = pick(&mut self.rng, self.check_every);
            let joint = pick(&mut self.rng, nj);
            let c = &mut self.report.faults_by_kind;
            match kind {
                Fault::NanTarget => {
                    c.nan_target += 1;
                    self.target_faults.push((step, e, joint, f32::NAN));
                }
                Fault::AbsurdTarget => {
                    c.absurd_target += 1;
                    let sign = if self.rng.uniform() < 0.5 { -1.0 } else { 1.0 };
                    self.target_faults
                        .push((step, e, joint, sign * ABSURD_TARGET));
                }
                Fault::PoisonedParam => {
                    c.poisoned_param += 1;
                    poison(&mut self.live.params, e, &mut self.rng);
                }
            }
        }
    }
}

/// Copy env `e`'s parameters from `from` into `to`.
fn copy_env_params(from: &EnvParams, to: &mut EnvParams, e: usize) {
    to.friction[e] = from.friction[e];
    to.restitution[e] = from.restitution[e];
    to.motor_strength[e] = from.motor_strength[e];
    to.mass_scale[e] = from.mass_scale[e];
    to.payload[e * 4..e * 4 + 4].copy_from_slice(&from.payload[e * 4..e * 4 + 4]);
    to.gravity_offset[e * 3..e * 3 + 3].copy_from_slice(&from.gravity_offset[e * 3..e * 3 + 3]);
    to.com_offset[e * 3..e * 3 + 3].copy_from_slice(&from.com_offset[e * 3..e * 3 + 3]);
}

/// Check the arguments and the memory both batches need.
fn check_args(args: &SoakRun, robot: &Robot, device: &Selected) -> Result<(), String> {
    if args.envs == 0 {
        return Err("--envs must be at least 1".into());
    }
    if args.env_steps == 0 {
        return Err("--steps must be at least 1".into());
    }
    if args.check_every == 0 {
        return Err("--check-every must be at least 1 policy step".into());
    }
    match device {
        Selected::Cpu => check_fits(
            "--envs",
            2 * args.envs,
            GpuLayout::new(&robot.model).cpu_bytes_per_env(),
            available_bytes(),
        ),
        Selected::Wgpu(dev, _) => {
            check_envs_fit(&robot.model, args.envs, dev).map_err(|e| format!("--envs: {e}"))
        }
    }
}

impl Soak {
    /// Both batches at fresh starts with fresh dynamics, the first
    /// interval's faults scheduled.
    fn new(args: &SoakRun) -> Result<Self, String> {
        let device = select(args.device)?;
        let robot = Robot::load(&args.robot).map_err(|e| e.to_string())?;
        check_args(args, &robot, &device)?;
        let sim = SimParams::default();
        let (terrain, spawn) = args.terrain.build(args.seed);
        let n = args.envs;
        let world = World {
            stand: robot.standing_joint_angles(),
            policy_dt: sim.dt * sim.decimation as f32,
            robot,
            terrain,
            spawn,
        };
        let engine = match &device {
            Selected::Cpu => Engine::Cpu(CpuStepper::new(
                world.robot.model.clone(),
                world.robot.actuators(),
                world.terrain.clone(),
                sim.clone(),
            )),
            Selected::Wgpu(dev, _) => Engine::Gpu(GpuStepper::new(
                &world.robot.model,
                &world.robot.actuators(),
                &world.terrain,
                &sim,
                n,
                dev,
            )?),
        };
        let blank = || Side {
            host: BatchState::new(&world.robot.model, n, &world.robot.standing_state(0.3)),
            params: EnvParams::uniform(n, 1.0),
            gpu: None,
        };
        let mut soak = Soak {
            live: blank(),
            twin: blank(),
            engine,
            rng: Rng::new(args.seed),
            touched: vec![false; n],
            episode_left: vec![0; n],
            target_faults: Vec::new(),
            check_every: args.check_every,
            faults_per_check: args.faults_per_check,
            report: SoakReport {
                robot: world.robot.model.name.clone(),
                device: device.label(),
                envs: n,
                terrain: args.terrain,
                seed: args.seed,
                env_steps: 0,
                resets: 0,
                pushes: 0,
                faults_injected: 0,
                faults_by_kind: FaultCounts::default(),
                flagged: 0,
                absorbed: 0,
                flagged_without_fault: 0,
                unprovoked: Vec::new(),
                neighbours_changed: 0,
                unflagged_non_finite: 0,
                bad_holds: 0,
                uncontained: 0,
                seconds: 0.0,
            },
            world,
        };
        for e in 0..n {
            soak.reset(e);
        }
        soak.report.resets = 0;
        Ok(soak)
    }

    /// Schedule this interval's faults and step both batches through it
    /// (random targets, the target faults in the faulted batch only), then
    /// bring them to the host.
    fn interval(&mut self) -> Result<(), String> {
        self.schedule_faults();
        let n = self.live.host.num_envs;
        let nj = self.world.stand.len();
        self.engine.to_device(&mut self.live);
        self.engine.to_device(&mut self.twin);
        let mut targets = vec![0.0f32; n * nj];
        let mut faulty = targets.clone();
        for k in 0..self.check_every {
            for (i, t) in targets.iter_mut().enumerate() {
                *t = self.world.stand[i % nj] + self.rng.range(-TARGET_NOISE, TARGET_NOISE);
            }
            faulty.copy_from_slice(&targets);
            for &(step, e, j, v) in &self.target_faults {
                if step == k {
                    faulty[e * nj + j] = v;
                }
            }
            self.engine.step(&mut self.live, &faulty);
            self.engine.step(&mut self.twin, &targets);
            for left in self.episode_left.iter_mut() {
                *left = left.saturating_sub(1);
            }
            self.report.env_steps += n as u64;
        }
        self.engine.to_host(&mut self.live)?;
        self.engine.to_host(&mut self.twin)
    }
}

/// Run the soak. Its report counts what was contained and what was not;
/// the caller decides what an uncontained fault means (`pronk soak` exits 1).
pub fn run(args: &SoakRun) -> Result<SoakReport, String> {
    let mut soak = Soak::new(args)?;
    let t0 = Instant::now();
    while soak.report.env_steps < args.env_steps {
        soak.interval()?;
        soak.check();
    }
    let r = &mut soak.report;
    r.seconds = t0.elapsed().as_secs_f64();
    r.uncontained = r.neighbours_changed + r.unflagged_non_finite + r.bad_holds;
    Ok(soak.report)
}

/// The report as text; its last line reads `uncontained faults: N`.
pub fn report_text(r: &SoakReport) -> String {
    let k = &r.faults_by_kind;
    format!(
        "{} × {} envs (and a twin batch) on {}, terrain {}, seed {}: {} env steps in {:.1} s \
         ({:.0} env-steps/s per batch), {} resets, {} pushes\n\
         faults injected {} (NaN target {}, absurd target {}, poisoned parameter {})\n\
         contained: flagged and held {}, absorbed (finite, unflagged) {}; \
         flagged without an injected fault {}{}\n\
         neighbours changed {}, non-finite unflagged {}, bad holds {}\n\
         uncontained faults: {}\n",
        r.robot,
        r.envs,
        r.device,
        format!("{:?}", r.terrain).to_lowercase(),
        r.seed,
        r.env_steps,
        r.seconds,
        r.env_steps as f64 / r.seconds.max(1e-9),
        r.resets,
        r.pushes,
        r.faults_injected,
        k.nan_target,
        k.absurd_target,
        k.poisoned_param,
        r.flagged,
        r.absorbed,
        r.flagged_without_fault,
        r.unprovoked.first().map_or(String::new(), |u| format!(
            " (the first found at {} env steps: env {}, base at ({:.2}, {:.2}, {:.3}) m over ground at {:.3} m)",
            u.env_steps, u.env, u.base_pos[0], u.base_pos[1], u.base_pos[2], u.terrain_height
        )),
        r.neighbours_changed,
        r.unflagged_non_finite,
        r.bad_holds,
        r.uncontained
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    fn small() -> SoakRun {
        SoakRun {
            robot: "a1".into(),
            envs: 4,
            env_steps: 40,
            device: DeviceArg::Cpu,
            seed: 1,
            terrain: TerrainPreset::Flat,
            check_every: 5,
            faults_per_check: 0,
        }
    }

    /// The checker sees what it is there to see: a neighbour that differs
    /// from its twin by one bit, an env non-finite without its flag, a
    /// flagged env holding a non-finite state.
    #[test]
    fn check_counts_changed_neighbours_and_unflagged_non_finite_envs() {
        let mut soak = Soak::new(&small()).unwrap();
        soak.interval().unwrap();
        soak.check();
        assert_eq!(soak.report.neighbours_changed, 0);
        soak.interval().unwrap();
        let h = &mut soak.live.host;
        h.joint_vel[h.num_joints] = f32::from_bits(h.joint_vel[h.num_joints].to_bits() ^ 1);
        h.base_pos[2 * 3] = f32::NAN;
        h.base_lin_vel[3 * 3] = f32::INFINITY;
        h.faulted[3] = 1;
        soak.check();
        let r = &soak.report;
        assert_eq!(
            r.neighbours_changed, 3,
            "envs 1, 2 and 3 differ from their twins"
        );
        assert_eq!(r.unflagged_non_finite, 1, "env 2");
        assert_eq!(r.bad_holds, 1, "env 3");
        // The changed envs were reset in both batches: in step again.
        soak.interval().unwrap();
        soak.check();
        assert_eq!(soak.report.neighbours_changed, 3);
    }
}
