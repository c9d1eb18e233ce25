//! `pronk bench`: env-steps/s of the physics over a grid of env counts and
//! devices, optionally against rapier3d on the same robots, as a table and
//! as JSON, with the device memory each env needs.

use std::time::Instant;

use super::physics_rate::{measure, PhysicsRun};
use super::task_step::task_rate;
use crate::config::Config;
use crate::gpu::layout::{GpuLayout, KernelVariant};
use crate::gpu::shader_source::{compose, private_bytes};
use crate::gpu::stepper::{max_envs, DEFAULT_WORKGROUP, MAX_WORKGROUP};
use crate::gpu::DeviceArg;
use crate::model::Robot;

/// What to compare against.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum Versus {
    /// rapier3d multibodies, one world for all envs or one per env, whichever
    /// is faster (the `rapier` feature, on by default).
    Rapier,
}

/// Arguments of `pronk bench`.
#[derive(Clone, Debug, clap::Args)]
pub struct BenchArgs {
    /// Robot name in robots/ or a URDF path.
    #[arg(long, default_value = "a1")]
    pub robot: String,
    /// Env counts, comma-separated.
    #[arg(long, value_delimiter = ',', default_value = "1,64,256,1024,4096")]
    pub envs: Vec<usize>,
    /// Devices, comma-separated (auto, cpu, gpu, lavapipe).
    #[arg(long, value_delimiter = ',', value_enum, default_value = "cpu")]
    pub device: Vec<DeviceArg>,
    /// Simulated seconds per measurement.
    #[arg(long, default_value_t = 1.0)]
    pub seconds: f32,
    /// Also run this engine on the same robots and print the ratio.
    #[arg(long, value_enum)]
    pub vs: Option<Versus>,
    /// Write the results as JSON to this file (refuses to overwrite), or
    /// print them instead of the table with `-` (or `--json` alone).
    #[arg(long, num_args = 0..=1, default_missing_value = crate::json_file::STDOUT)]
    pub json: Option<std::path::PathBuf>,
    /// Measure whole task steps (physics and the task layer: commands,
    /// rewards, resets, observations) of this run config (`a1_flat` for the
    /// shipped preset) instead of the physics alone.
    #[arg(long, conflicts_with_all = ["vs", "robot"])]
    pub task: Option<String>,
    /// Override a key of the `--task` config, `key.path=value`
    /// (repeatable; as `pronk train --set`).
    #[arg(long = "set", value_name = "KEY=VALUE", requires = "task")]
    pub set: Vec<String>,
    /// Envs per workgroup of the WGSL stepper, comma-separated (each size
    /// is one measurement per WGSL device and N; default 64); the CPU
    /// rows are measured once.
    #[arg(
        long,
        value_delimiter = ',',
        conflicts_with = "task",
        value_parser = clap::value_parser!(u32).range(1..=MAX_WORKGROUP as i64)
    )]
    pub workgroup_size: Vec<u32>,
    /// How the WGSL stepper's kernel reads the robot model, comma-separated
    /// (`specialised`: the model as constants of a shader composed for the
    /// robot, the default; `generic`: from a buffer); each is one
    /// measurement per WGSL device and N.
    #[arg(long, value_delimiter = ',', value_enum, conflicts_with = "task")]
    pub kernel: Vec<KernelVariant>,
    /// Projected Gauss–Seidel sweeps per substep, comma-separated (each is
    /// one measurement per device and N; default 12, the physics default;
    /// 0 times the contact solve without its sweeps).
    #[arg(long, value_delimiter = ',', conflicts_with_all = ["task", "vs"], value_parser = clap::value_parser!(u32).range(0..=1000))]
    pub pgs_sweeps: Vec<u32>,
    /// Contacts and joint limits solved or not, comma-separated (`on`,
    /// `off`: the dynamics alone, robots falling through the ground).
    #[arg(long, value_delimiter = ',', conflicts_with_all = ["task", "vs"], value_parser = parse_on_off)]
    pub contacts: Vec<bool>,
}

fn parse_on_off(s: &str) -> Result<bool, String> {
    match s {
        "on" => Ok(true),
        "off" => Ok(false),
        _ => Err(format!("`{s}`: expected `on` or `off`")),
    }
}

/// One measured row.
#[derive(Clone, Debug, serde::Serialize)]
pub struct BenchRow {
    /// Device label (`cpu`, `lavapipe (…)`, `gpu (…)`, `rapier`).
    pub device: String,
    /// Envs.
    pub envs: usize,
    /// Env (policy) steps per second.
    pub env_steps_per_s: f64,
    /// Physics steps per second.
    pub physics_steps_per_s: f64,
    /// Envs per workgroup of the WGSL stepper (`None`: CPU, rapier, task).
    pub workgroup_size: Option<u32>,
    /// How the WGSL kernel read the model (`None`: CPU, rapier, task).
    pub kernel: Option<KernelVariant>,
    /// Wall time of the first policy step on a WGSL device (s): the kernel's
    /// compile, or its load from the driver's shader cache.
    pub first_step_seconds: Option<f64>,
    /// PGS sweeps per substep (`None`: rapier, task: their own settings).
    pub pgs_sweeps: Option<usize>,
    /// Contacts and joint limits solved.
    pub contacts: bool,
    /// pronk / rapier env-steps/s at this N (when `--vs rapier`).
    pub vs_rapier: Option<f64>,
}

/// Device memory of the WGSL stepper.
#[derive(Clone, Debug, serde::Serialize)]
pub struct MemoryReport {
    /// Bytes per env: state, outputs, env params and targets.
    pub bytes_per_env: u64,
    /// Of which the state (positions and velocities).
    pub state_bytes_per_env: u64,
    /// The kernel's private workspace per invocation (`var<private>`,
    /// WGSL layout): held only by the invocations resident at once, not
    /// per env.
    pub workspace_bytes_per_invocation: u64,
    /// Largest env count one dispatch covers (65 535 workgroups of the
    /// default size, 64).
    pub max_envs_dispatch: u64,
    /// Largest env count lavapipe's storage-binding limit allows, if present.
    pub max_envs_lavapipe: Option<u64>,
    /// Largest env count an 80 GB GPU holds by memory alone.
    pub max_envs_80gb: u64,
}

/// Memory per env for `robot`.
pub fn memory(robot: &Robot) -> Result<MemoryReport, String> {
    let l = GpuLayout::new(&robot.model);
    let words = (l.state_width() + l.out_width() + l.env_param_rows() + l.nj) as u64;
    let widest = l.state_width().max(l.out_width()) as u64 * 4;
    let packed = l.pack_model(&robot.model, &robot.actuators());
    let prelude = l.wgsl_prelude(DEFAULT_WORKGROUP, KernelVariant::default(), &packed);
    let source = compose("stepper.wgsl", &prelude)?;
    Ok(MemoryReport {
        bytes_per_env: words * 4,
        state_bytes_per_env: l.state_width() as u64 * 4,
        workspace_bytes_per_invocation: private_bytes(&source)?,
        max_envs_dispatch: max_envs(DEFAULT_WORKGROUP) as u64,
        max_envs_lavapipe: crate::gpu::probe().max_binding.1.map(|b| b / widest),
        max_envs_80gb: 80_000_000_000 / (words * 4),
    })
}

/// Run the grid; print the table; write JSON if asked.
pub fn run(args: &BenchArgs) -> Result<(Vec<BenchRow>, MemoryReport), String> {
    if let Some(p) = &args.json {
        crate::json_file::check_target(p)?;
    }
    if args.envs.is_empty() || args.envs.contains(&0) {
        return Err("--envs needs positive env counts".into());
    }
    let max = super::physics_rate::MAX_SECONDS;
    if !(args.seconds.is_finite() && args.seconds > 0.0 && args.seconds <= max) {
        return Err(format!(
            "--seconds must be a simulated time in (0, {max}] s per measurement, got {}",
            args.seconds
        ));
    }
    let wgsl = args.device.iter().any(|d| d.runs_wgsl());
    for (flag, asked) in [
        ("--workgroup-size", !args.workgroup_size.is_empty()),
        ("--kernel", !args.kernel.is_empty()),
    ] {
        if asked && !wgsl {
            return Err(format!(
                "{flag} needs a WGSL device in --device (gpu, lavapipe, or auto where a GPU exists)"
            ));
        }
    }
    let task = match &args.task {
        Some(name) => Some(
            Config::load_or_preset(std::path::Path::new(name))
                .map_err(|e| format!("--task {name}: {e}"))?
                .with_overrides(&args.set)?,
        ),
        None => None,
    };
    let robot_name = task
        .as_ref()
        .map_or(args.robot.clone(), |c| c.env.robot.clone());
    let robot = Robot::load(&robot_name).map_err(|e| e.to_string())?;
    let mut rows = Vec::new();
    let rapier: Vec<Option<(f64, &str)>> = match args.vs {
        Some(Versus::Rapier) => args
            .envs
            .iter()
            .map(|&n| rapier_rate(&robot, n, args.seconds).map(Some))
            .collect::<Result<_, _>>()?,
        None => vec![None; args.envs.len()],
    };
    for &d in &args.device {
        for (k, &n) in args.envs.iter().enumerate() {
            if let Some(cfg) = &task {
                let (device, rate) = task_rate(cfg, n, d, args.seconds)?;
                rows.push(BenchRow {
                    device,
                    envs: n,
                    env_steps_per_s: rate,
                    physics_steps_per_s: rate * cfg.env.sim.decimation as f64,
                    workgroup_size: d.runs_wgsl().then_some(DEFAULT_WORKGROUP),
                    kernel: d.runs_wgsl().then(KernelVariant::default),
                    first_step_seconds: None,
                    pgs_sweeps: None,
                    contacts: true,
                    vs_rapier: None,
                });
                continue;
            }
            for Variant {
                workgroup: wg,
                kernel,
                sweeps,
                contacts,
            } in variants(args, d)
            {
                let r = measure(&PhysicsRun {
                    robot: args.robot.clone(),
                    envs: n,
                    seconds: args.seconds,
                    device: d,
                    seed: 0,
                    target_noise: 0.25,
                    terrain: crate::terrain::TerrainPreset::Flat,
                    workgroup_size: wg,
                    kernel,
                    sweeps,
                    contacts,
                })?;
                rows.push(BenchRow {
                    device: r.device,
                    envs: n,
                    env_steps_per_s: r.env_steps_per_s,
                    physics_steps_per_s: r.physics_steps_per_s,
                    workgroup_size: r.workgroup_size,
                    kernel: r.kernel,
                    first_step_seconds: r.first_step_seconds,
                    pgs_sweeps: Some(r.pgs_sweeps),
                    contacts: r.contacts,
                    vs_rapier: rapier[k].map(|(x, _)| r.env_steps_per_s / x),
                });
            }
        }
    }
    for (k, &n) in args.envs.iter().enumerate() {
        if let Some((x, layout)) = rapier[k] {
            rows.push(BenchRow {
                device: layout.into(),
                envs: n,
                env_steps_per_s: x,
                physics_steps_per_s: x * 4.0,
                workgroup_size: None,
                kernel: None,
                first_step_seconds: None,
                pgs_sweeps: None,
                contacts: true,
                vs_rapier: Some(1.0),
            });
        }
    }
    let mem = memory(&robot)?;
    if let Some(p) = &args.json {
        let v = serde_json::json!({ "robot": robot.model.name, "task": args.task, "dt": 0.005, "decimation": 4, "rows": rows, "memory": mem });
        crate::json_file::write(p, &v)?;
    }
    Ok((rows, mem))
}

/// One measurement's settings on a device.
struct Variant {
    workgroup: Option<u32>,
    kernel: Option<KernelVariant>,
    sweeps: Option<usize>,
    contacts: bool,
}

/// The variants to measure on device `d`: each workgroup size and kernel
/// (none asked or the CPU, whose stepper has neither, or `auto` that chose
/// it: one run at the stepper's own setting) × PGS sweeps × contacts on/off.
fn variants(args: &BenchArgs, d: DeviceArg) -> Vec<Variant> {
    fn each<T: Copy>(asked: &[T], applies: bool) -> Vec<Option<T>> {
        if applies && !asked.is_empty() {
            asked.iter().map(|&x| Some(x)).collect()
        } else {
            vec![None]
        }
    }
    let wgs = each(&args.workgroup_size, d.runs_wgsl());
    let kernels = each(&args.kernel, d.runs_wgsl());
    let sweeps: Vec<Option<usize>> = each(&args.pgs_sweeps, true)
        .into_iter()
        .map(|k| k.map(|k| k as usize))
        .collect();
    let contacts = if args.contacts.is_empty() {
        vec![true]
    } else {
        args.contacts.clone()
    };
    let mut v = Vec::new();
    for &workgroup in &wgs {
        for &kernel in &kernels {
            for &sweeps in &sweeps {
                for &contacts in &contacts {
                    v.push(Variant {
                        workgroup,
                        kernel,
                        sweeps,
                        contacts,
                    });
                }
            }
        }
    }
    v
}

/// The table as text; `task` names the run config of a `--task` run.
pub fn table(rows: &[BenchRow], mem: &MemoryReport, task: Option<&str>) -> String {
    let mut s = match task {
        Some(t) => format!("whole task steps of `{t}` (physics, commands, rewards, resets, observations), random actions in [-1, 1]\n"),
        None => String::from("physics: 5 ms step, 4 substeps per policy step, random PD targets; contacts: contacts and joint limits solved\n"),
    };
    s += &format!(
        "{:<44} {:>8} {:>10} {:>12} {:>7} {:>9} {:>14} {:>16} {:>10} {:>13}\n",
        "device",
        "envs",
        "workgroup",
        "kernel",
        "sweeps",
        "contacts",
        "env-steps/s",
        "physics-steps/s",
        "vs rapier",
        "first step s"
    );
    for r in rows {
        let vs = r
            .vs_rapier
            .map_or(String::from("-"), |x| format!("{x:.1}x"));
        let wg = r
            .workgroup_size
            .map_or(String::from("-"), |w| w.to_string());
        let kernel = r.kernel.map_or("-", KernelVariant::name);
        let first = r
            .first_step_seconds
            .map_or(String::from("-"), |t| format!("{t:.1}"));
        let sweeps = r.pgs_sweeps.map_or(String::from("-"), |k| k.to_string());
        let contacts = if r.contacts { "on" } else { "off" };
        s += &format!(
            "{:<44} {:>8} {:>10} {:>12} {:>7} {:>9} {:>14.0} {:>16.0} {:>10} {:>13}\n",
            r.device,
            r.envs,
            wg,
            kernel,
            sweeps,
            contacts,
            r.env_steps_per_s,
            r.physics_steps_per_s,
            vs,
            first
        );
    }
    s += &format!(
        "WGSL memory: {} B per env ({} B state), {} B private workspace per resident invocation; largest N per dispatch {} (workgroup {}), on lavapipe's binding limit {}, on an 80 GB GPU {}\n",
        mem.bytes_per_env,
        mem.state_bytes_per_env,
        mem.workspace_bytes_per_invocation,
        mem.max_envs_dispatch,
        DEFAULT_WORKGROUP,
        mem.max_envs_lavapipe.map_or("n/a".into(), |x| x.to_string()),
        mem.max_envs_80gb
    );
    s
}

/// rapier3d env-steps/s for `n` robots standing on flat ground under the
/// same random PD targets (torques recomputed every 5 ms step): the faster of
/// one world holding every robot and one world per robot stepped on all
/// cores, with the layout that won.
#[cfg(feature = "rapier")]
fn rapier_rate(robot: &Robot, n: usize, seconds: f32) -> Result<(f64, &'static str), String> {
    use crate::rapier::RapierWorld;
    use crate::rng::Rng;
    use rayon::prelude::*;
    let sim = crate::physics::SimParams::default();
    let g = glam::Vec3::from_array(sim.gravity);
    let h = robot.defaults.stand.base_height;
    let acts = robot.actuators();
    let stand = robot.standing_joint_angles();
    let nj = stand.len();
    let steps = ((seconds / (sim.dt * sim.decimation as f32)).round() as usize).max(1);
    let place = |e: usize| {
        let mut s = robot.standing_state(h);
        s.base_pos.x = (e % 64) as f32 * 2.0;
        s.base_pos.y = (e / 64) as f32 * 2.0;
        s
    };
    let draw = |rng: &mut Rng, t: &mut [f32]| {
        t.iter_mut()
            .enumerate()
            .for_each(|(i, x)| *x = stand[i % nj] + rng.range(-0.25, 0.25))
    };
    // One world holding every robot.
    let mut world = RapierWorld::new(sim.dt, g, true);
    for e in 0..n {
        world.add(&robot.model, &place(e), true);
    }
    let mut rng = Rng::new(0);
    let mut targets = vec![0.0; n * nj];
    let t0 = Instant::now();
    for _ in 0..steps {
        draw(&mut rng, &mut targets);
        for _ in 0..sim.decimation {
            world.set_pd_torques(&robot.model, &acts, &targets, sim.dt);
            world.step();
        }
    }
    let one_world = (steps * n) as f64 / t0.elapsed().as_secs_f64();
    drop(world);
    // One world per robot, worlds stepped in parallel.
    let mut worlds: Vec<RapierWorld> = (0..n)
        .map(|e| {
            let mut w = RapierWorld::new(sim.dt, g, true);
            w.add(&robot.model, &place(e), true);
            w
        })
        .collect();
    let t0 = Instant::now();
    for _ in 0..steps {
        draw(&mut rng, &mut targets);
        worlds.par_iter_mut().enumerate().for_each(|(e, w)| {
            for _ in 0..sim.decimation {
                w.set_pd_torques(&robot.model, &acts, &targets[e * nj..(e + 1) * nj], sim.dt);
                w.step();
            }
        });
    }
    let per_env = (steps * n) as f64 / t0.elapsed().as_secs_f64();
    Ok(if per_env > one_world {
        (per_env, "rapier (one world per env, all cores)")
    } else {
        (one_world, "rapier (one world)")
    })
}

#[cfg(not(feature = "rapier"))]
fn rapier_rate(_: &Robot, _: usize, _: f32) -> Result<(f64, &'static str), String> {
    let _ = Instant::now;
    Err("--vs rapier needs a build with the rapier feature: cargo run --release --features rapier -- bench --vs rapier".into())
}
