//! The physics alone under random PD targets: env-steps/s of the CPU or
//! WGSL stepper for one robot, env count and device (`pronk sim`, and each
//! physics row of `pronk bench`).

use std::time::Instant;

use burn::tensor::{Distribution, Tensor};

use crate::gpu::layout::KernelVariant;
use crate::gpu::stepper::{check_envs_fit, DEFAULT_WORKGROUP};
use crate::gpu::GpuLayout;
use crate::gpu::GpuStepper;
use crate::gpu::{select, DeviceArg, Selected};
use crate::host_memory::{available_bytes, check_fits};
use crate::model::Robot;
use crate::physics::{BatchState, CpuStepper, EnvParams, SimParams};
use crate::rng::Rng;
use crate::terrain::TerrainPreset;

/// Most simulated seconds per env a run may ask for (a day; a longer
/// throughput measurement tells nothing a shorter one does not).
pub const MAX_SECONDS: f32 = 86_400.0;

/// One measurement: what to simulate, where and for how long.
#[derive(Clone, Debug)]
pub struct PhysicsRun {
    /// Robot name in robots/ or a URDF path.
    pub robot: String,
    /// Parallel envs.
    pub envs: usize,
    /// Simulated seconds per env.
    pub seconds: f32,
    /// Where the physics runs.
    pub device: DeviceArg,
    /// Seed of the random targets.
    pub seed: u64,
    /// Half-width of the uniform random joint targets around the standing
    /// pose (rad).
    pub target_noise: f32,
    /// Ground under the envs.
    pub terrain: TerrainPreset,
    /// Envs per workgroup of the WGSL stepper (`None`: the default, 64).
    pub workgroup_size: Option<u32>,
    /// How the WGSL kernel reads the model (`None`: the default,
    /// specialised).
    pub kernel: Option<KernelVariant>,
    /// Projected Gauss–Seidel sweeps per substep (`None`: the default, 12;
    /// 0 measures the contact solve without its sweeps).
    pub sweeps: Option<usize>,
    /// Contacts and joint limits solved (false: the dynamics alone, the
    /// robots fall through the ground).
    pub contacts: bool,
}

/// What a `pronk sim` run measured.
#[derive(Clone, Debug, serde::Serialize)]
pub struct SimReport {
    /// Robot name.
    pub robot: String,
    /// Device that ran.
    pub device: String,
    /// Envs.
    pub envs: usize,
    /// Policy steps taken.
    pub policy_steps: usize,
    /// Physics step (s).
    pub dt: f32,
    /// Substeps per policy step.
    pub decimation: usize,
    /// CPU worker threads (0 on a wgpu device).
    pub threads: usize,
    /// Envs per workgroup of the WGSL stepper (`None` on the CPU).
    pub workgroup_size: Option<u32>,
    /// How the WGSL kernel read the model (`None` on the CPU).
    pub kernel: Option<KernelVariant>,
    /// PGS sweeps per substep.
    pub pgs_sweeps: usize,
    /// Whether contacts and joint limits were solved.
    pub contacts: bool,
    /// Wall time inside the stepper (s), the first policy step left out.
    pub step_seconds: f64,
    /// Wall time of the first policy step on a WGSL device (s): it
    /// compiles the kernel, or loads it from the driver's shader cache.
    pub first_step_seconds: Option<f64>,
    /// Env policy steps per second.
    pub env_steps_per_s: f64,
    /// Env physics steps per second (`env_steps_per_s × decimation`).
    pub physics_steps_per_s: f64,
    /// Envs that faulted.
    pub faulted: usize,
    /// Terrain.
    pub terrain: TerrainPreset,
    /// Mean base height at the end (m).
    pub mean_base_height: f32,
}

/// The physics of a run: the defaults, with its sweeps and contacts.
fn sim_params(args: &PhysicsRun) -> SimParams {
    let mut sim = SimParams::default();
    if let Some(k) = args.sweeps {
        sim.contact.iterations = k;
    }
    if !args.contacts {
        sim.contact.margin = f32::NEG_INFINITY;
        sim.contact.joint_limits = false;
    }
    sim
}

/// Simulate and measure.
pub fn measure(args: &PhysicsRun) -> Result<SimReport, String> {
    if args.envs == 0 {
        return Err("--envs must be at least 1".into());
    }
    if !(args.seconds.is_finite() && args.seconds > 0.0 && args.seconds <= MAX_SECONDS) {
        return Err(format!(
            "--seconds must be a simulated time in (0, {MAX_SECONDS}] s per env, got {}",
            args.seconds
        ));
    }
    let device = select(args.device)?;
    if args.workgroup_size.is_some() && matches!(device, Selected::Cpu) {
        return Err(
            "--workgroup-size applies to the WGSL stepper (gpu, lavapipe), not to the CPU stepper this --device chose"
                .into(),
        );
    }
    if args.kernel.is_some() && matches!(device, Selected::Cpu) {
        return Err(
            "--kernel applies to the WGSL stepper (gpu, lavapipe), not to the CPU stepper this --device chose"
                .into(),
        );
    }
    let robot = Robot::load(&args.robot).map_err(|e| e.to_string())?;
    match &device {
        Selected::Cpu => check_fits(
            "--envs",
            args.envs,
            GpuLayout::new(&robot.model).cpu_bytes_per_env(),
            available_bytes(),
        )?,
        Selected::Wgpu(dev, _) => {
            check_envs_fit(&robot.model, args.envs, dev).map_err(|e| format!("--envs: {e}"))?
        }
    }
    let sim = sim_params(args);
    let steps = ((args.seconds / (sim.dt * sim.decimation as f32)).round() as usize).max(1);
    let height = robot.defaults.stand.base_height.max(0.05);
    let (terrain, spawn) = args.terrain.build(args.seed);
    let mut state = BatchState::new(&robot.model, args.envs, &robot.standing_state(height));
    for e in 0..args.envs {
        let [x, y] = spawn[e % spawn.len()];
        let mut s = robot.standing_state(height + terrain.height_and_normal(x, y).0);
        s.base_pos.x = x;
        s.base_pos.y = y;
        state.set_env(e, &s);
    }
    let params = EnvParams::uniform(args.envs, 1.0);
    let stand = robot.standing_joint_angles();
    let acts = robot.actuators();
    let (step_seconds, kernel, first_step_seconds) = match &device {
        Selected::Cpu => {
            let stepper = CpuStepper::new(robot.model.clone(), acts, terrain, sim.clone());
            let seconds = run_cpu(&stepper, &mut state, &params, &stand, steps, args);
            (seconds, None, None)
        }
        Selected::Wgpu(dev, _) => {
            let wg = args.workgroup_size.unwrap_or(DEFAULT_WORKGROUP);
            let variant = args.kernel.unwrap_or_default();
            let stepper = GpuStepper::with_kernel(
                &robot.model,
                &acts,
                &terrain,
                &sim,
                args.envs,
                dev,
                (wg, variant),
            )?;
            let (seconds, first) = run_gpu(&stepper, &mut state, &params, &stand, steps, args)?;
            (seconds, Some((wg, variant)), Some(first))
        }
    };
    let env_steps = (steps * args.envs) as f64;
    let mean_h = (0..args.envs)
        .map(|e| state.base_pos[e * 3 + 2])
        .sum::<f32>()
        / args.envs as f32;
    Ok(SimReport {
        robot: robot.model.name.clone(),
        device: device.label(),
        envs: args.envs,
        policy_steps: steps,
        dt: sim.dt,
        decimation: sim.decimation,
        threads: if matches!(device, Selected::Cpu) {
            rayon::current_num_threads()
        } else {
            0
        },
        workgroup_size: kernel.map(|k| k.0),
        kernel: kernel.map(|k| k.1),
        pgs_sweeps: sim.contact.iterations,
        contacts: args.contacts,
        step_seconds,
        first_step_seconds,
        env_steps_per_s: env_steps / step_seconds,
        physics_steps_per_s: env_steps * sim.decimation as f64 / step_seconds,
        faulted: state.num_faulted(),
        terrain: args.terrain,
        mean_base_height: mean_h,
    })
}

/// One-paragraph text form of a report.
pub fn report_text(r: &SimReport) -> String {
    format!(
        "{} × {} envs, {} policy steps ({} substeps of {} ms), device {}{}{}{}{}\n\
         env-steps/s {:.0}   physics-steps/s {:.0}   stepper time {:.3} s   faulted {}   mean base height {:.3} m\n",
        r.robot,
        r.envs,
        r.policy_steps,
        r.decimation,
        r.dt * 1000.0,
        r.device,
        if r.threads > 0 { format!(" ({} threads)", r.threads) } else { String::new() },
        r.workgroup_size.map_or(String::new(), |w| format!(", workgroup size {w}")),
        r.kernel.map_or(String::new(), |k| format!(", {} kernel", k.name())),
        r.first_step_seconds.map_or(String::new(), |t| format!(", first step (kernel compile or cache) {t:.1} s")),
        r.env_steps_per_s,
        r.physics_steps_per_s,
        r.step_seconds,
        r.faulted,
        r.mean_base_height
    )
}

/// CPU stepper loop; returns the seconds spent stepping.
fn run_cpu(
    stepper: &CpuStepper,
    state: &mut BatchState,
    params: &EnvParams,
    stand: &[f32],
    steps: usize,
    args: &PhysicsRun,
) -> f64 {
    let mut rng = Rng::new(args.seed);
    let nj = stand.len();
    let mut targets = vec![0.0; args.envs * nj];
    let mut seconds = 0.0;
    for _ in 0..steps {
        for (i, t) in targets.iter_mut().enumerate() {
            *t = stand[i % nj] + rng.range(-args.target_noise, args.target_noise);
        }
        let t0 = Instant::now();
        stepper.step(state, params, &targets);
        seconds += t0.elapsed().as_secs_f64();
    }
    seconds
}

/// WGSL stepper loop: targets are drawn on the device, nothing leaves it
/// until the end. One warm-up step (shader compilation) is not timed.
fn run_gpu(
    stepper: &GpuStepper,
    state: &mut BatchState,
    params: &EnvParams,
    stand: &[f32],
    steps: usize,
    args: &PhysicsRun,
) -> Result<(f64, f64), String> {
    let dev = &stepper.device;
    dev.seed(args.seed);
    let n = args.envs;
    let nj = stand.len();
    let stand_col: Vec<f32> = stand
        .iter()
        .flat_map(|a| std::iter::repeat_n(*a, n))
        .collect();
    let stand_t = Tensor::<2>::from_data(burn::tensor::TensorData::new(stand_col, [nj, n]), dev);
    let noise = Distribution::Uniform(-args.target_noise as f64, args.target_noise as f64);
    let mut gs = stepper.upload(state, params);
    let draw = || stand_t.clone() + Tensor::<2>::random([nj, n], noise, dev);
    let first = Instant::now();
    stepper.step(&mut gs, &draw());
    dev.sync().map_err(|e| format!("{e:?}"))?;
    let first_step = first.elapsed().as_secs_f64();
    let t0 = Instant::now();
    for _ in 1..steps {
        stepper.step(&mut gs, &draw());
    }
    dev.sync().map_err(|e| format!("{e:?}"))?;
    let seconds = t0.elapsed().as_secs_f64();
    stepper.download(&gs, state)?;
    Ok((
        seconds * steps as f64 / (steps - 1).max(1) as f64,
        first_step,
    ))
}
