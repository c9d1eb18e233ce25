//! `pronk play` and `pronk eval`: run a trained policy deterministically
//! (the actor's mean, no observation noise, no pushes) under fixed forward
//! velocity commands and measure what it does. `eval` follows Bellegarda et
//! al.'s protocol: trials of a fixed length, success = no fall, distance
//! travelled, plus the tracking error per commanded speed. On runs with
//! gaits (MASQ), `--gait` holds one, and `play` prints each leg's contact
//! timing.

use std::path::{Path, PathBuf};

use burn::tensor::{Tensor, TensorData};

use crate::config::Config;
use crate::gpu::{select, DeviceArg};
use crate::learn::{check_agent_split, checkpoint, Algorithm, Normalizer, Ppo, Sac};
use crate::model::Robot;
use crate::physics::{BatchState, PhysicsEngine, RobotState};
use crate::record::{Recording, VideoRecording};
use crate::task::{Gait, StepResult, VecEnv};
use crate::terrain::TerrainPreset;

/// `--record FILE [--record-envs 0,3]` of `play` and `eval`.
#[derive(Clone, Debug, Default, clap::Args)]
pub struct RecordArgs {
    /// Write an MCAP recording of the trials here (must not exist), for
    /// Foxglove and Rerun: body transforms, the robots as spheres and
    /// links (and as point clouds), the terrain, joint states, commands,
    /// actions and reward terms, stamped with simulation time; the config
    /// and the URDF attached.
    #[arg(long)]
    pub record: Option<PathBuf>,
    /// How `--record` encodes its Foxglove topics: Protobuf opens in
    /// Foxglove and Rerun; JSON opens in Foxglove and reads with any JSON
    /// tool. pronk's own topics (joint states, task) are JSON in both.
    #[arg(long, value_enum, default_value = "protobuf", requires = "record")]
    pub record_encoding: crate::record::Encoding,
    /// A video of the trials, rendered off screen on a GPU or lavapipe:
    /// one tile per recorded env, a camera following each robot.
    /// `FILE.gif`; `FILE.mp4` (or .webm, .mkv) through ffmpeg on PATH; or
    /// a new directory (no extension) of PNG frames. Must not exist.
    #[arg(long)]
    pub video: Option<PathBuf>,
    /// Frames per second of simulation time in `--video`.
    #[arg(long, default_value_t = 25, requires = "video")]
    pub video_fps: u32,
    /// Which envs (one per trial, in the order of the speeds) to record
    /// and film; default all (at most 16 in a video).
    #[arg(long, value_delimiter = ',')]
    pub record_envs: Vec<usize>,
}

impl RecordArgs {
    /// Whether anything is recorded.
    fn any(&self) -> bool {
        self.record.is_some() || self.video.is_some()
    }
}

/// Arguments of `pronk play`.
#[derive(Clone, Debug, clap::Args)]
pub struct PlayArgs {
    /// Run directory written by `pronk train`.
    #[arg(long)]
    pub run: PathBuf,
    /// Which checkpoint (its iteration); default the newest.
    #[arg(long)]
    pub checkpoint: Option<usize>,
    /// Where to run.
    #[arg(long, value_enum, default_value = "auto")]
    pub device: DeviceArg,
    /// Physics engine: pronk's own, or rapier3d (sim-to-sim; CPU only):
    /// the same robot, actuators, observation and policy in a second
    /// engine.
    #[arg(long, value_enum, default_value = "pronk")]
    pub engine: PhysicsEngine,
    /// Forward velocity commands (m/s), one env each.
    #[arg(
        long,
        value_delimiter = ',',
        allow_hyphen_values = true,
        default_value = "0.0,0.5,1.0"
    )]
    pub speeds: Vec<f32>,
    /// Seconds to run.
    #[arg(long, default_value_t = 10.0)]
    pub seconds: f32,
    /// Hold this gait (runs trained with `[gait]`; default: the
    /// curriculum's first).
    #[arg(long, value_enum)]
    pub gait: Option<Gait>,
    /// Ground to run on instead of the run's `terrain` (e.g. a policy
    /// trained on flat ground on `wang_up_down_slope`).
    #[arg(long, value_enum)]
    pub terrain: Option<TerrainPreset>,
    /// An MCAP recording of the run.
    #[command(flatten)]
    pub recording: RecordArgs,
}

/// Arguments of `pronk eval`.
#[derive(Clone, Debug, clap::Args)]
pub struct EvalArgs {
    /// Run directory written by `pronk train`.
    #[arg(long)]
    pub run: PathBuf,
    /// Which checkpoint (its iteration); default the newest.
    #[arg(long)]
    pub checkpoint: Option<usize>,
    /// Where to run.
    #[arg(long, value_enum, default_value = "auto")]
    pub device: DeviceArg,
    /// Physics engine: pronk's own, or rapier3d (sim-to-sim; CPU only):
    /// the same robot, actuators, observation and policy in a second
    /// engine.
    #[arg(long, value_enum, default_value = "pronk")]
    pub engine: PhysicsEngine,
    /// Trials per commanded speed.
    #[arg(long, default_value_t = 10)]
    pub trials: usize,
    /// Seconds per trial.
    #[arg(long, default_value_t = 20.0)]
    pub seconds: f32,
    /// Forward velocity commands (m/s).
    #[arg(
        long,
        value_delimiter = ',',
        allow_hyphen_values = true,
        default_value = "0.5,0.75,1.0"
    )]
    pub speeds: Vec<f32>,
    /// Keep the config's domain randomisation (friction, masses, …) in the
    /// trials; pushes stay off.
    #[arg(long)]
    pub randomize: bool,
    /// A load of this many kg on every trial's base, at the base frame's
    /// origin (Bellegarda's "with a 5 kg load"; replaces the config's
    /// payload draw, with or without `--randomize`).
    #[arg(long, allow_negative_numbers = true)]
    pub payload: Option<f32>,
    /// Write the JSON report here as well as printing it (must not exist;
    /// `-` or `--json` alone: print it only).
    #[arg(long, num_args = 0..=1, default_missing_value = crate::json_file::STDOUT)]
    pub json: Option<PathBuf>,
    /// Hold this gait (runs trained with `[gait]`).
    #[arg(long, value_enum)]
    pub gait: Option<Gait>,
    /// Ground for the trials instead of the run's `terrain` (Wang et al.
    /// train and test on their courses; a legged_gym user tries a flat
    /// policy on stairs).
    #[arg(long, value_enum)]
    pub terrain: Option<TerrainPreset>,
    /// Margolis et al.'s evaluation instead of `--speeds`: `--trials`
    /// trials at the centre of every cell of the run's
    /// `[command_curriculum]` (v_x, ω_z) grid, per-cell tracking errors and
    /// the command area over thresholds (JSON).
    #[arg(long, conflicts_with_all = ["speeds", "record", "video"])]
    pub command_grid: bool,
    /// With `--command-grid`: a heatmap of the cells' errors, as SVG or
    /// PNG by the file's extension (must not exist).
    #[arg(long, requires = "command_grid")]
    pub heatmap: Option<PathBuf>,
    /// An MCAP recording of the trials.
    #[command(flatten)]
    pub recording: RecordArgs,
}

/// What one env did.
#[derive(Clone, Debug, serde::Serialize)]
pub struct Trial {
    /// Commanded forward velocity (m/s).
    pub command: f32,
    /// Mean forward velocity in the base frame after the first second (m/s).
    pub mean_speed: f32,
    /// Mean |command − forward velocity| after the first second (m/s).
    pub tracking_error: f32,
    /// Commanded yaw rate (rad/s; 0 with a held heading).
    pub yaw_command: f32,
    /// Mean base yaw rate after the first second (rad/s).
    pub yaw_rate: f32,
    /// Mean |yaw command − yaw rate| after the first second (rad/s).
    pub yaw_error: f32,
    /// Horizontal distance from the start when the trial ended (m).
    pub distance: f32,
    /// Displacement along world +x, the way every env faces at the start
    /// and a course runs (`wang_*`), when the trial ended (m).
    pub progress: f32,
    /// The farthest the base got along world +x during the trial (m): on a
    /// course, how far into it the robot came.
    pub farthest: f32,
    /// Seconds until a fall, or `None` if it never fell.
    pub fell_at: Option<f32>,
    /// Fraction of the steps after the first second each foot (FL, FR, RL,
    /// RR) touched the ground.
    pub duty_factor: Vec<f32>,
    /// Each foot's contacts over the last second: `#` on the ground, `.`
    /// in the air (a gait diagram).
    pub contact_pattern: Vec<String>,
}

/// How the trials run.
#[derive(Clone, Copy, Debug)]
pub(crate) struct TrialSetup {
    pub checkpoint: Option<usize>,
    pub device: DeviceArg,
    pub engine: PhysicsEngine,
    pub seconds: f32,
    pub randomize: bool,
    pub payload: Option<f32>,
    pub gait: Option<Gait>,
    pub terrain: Option<TerrainPreset>,
}

impl TrialSetup {
    /// The trials `eval` (and `eval --command-grid`) asks for.
    pub fn of_eval(args: &EvalArgs) -> Self {
        Self {
            checkpoint: args.checkpoint,
            device: args.device,
            engine: args.engine,
            seconds: args.seconds,
            randomize: args.randomize,
            payload: args.payload,
            gait: args.gait,
            terrain: args.terrain,
        }
    }
}

/// Largest commanded speed `play` and `eval` accept (m/s): faster than any
/// quadruped of the papers runs (Bellegarda's A1: 4 m/s).
const MAX_SPEED: f32 = 10.0;

/// Largest commanded yaw rate (rad/s; Margolis' Mini Cheetah spun at 5.7).
const MAX_YAW_RATE: f32 = 10.0;

/// The deterministic policy of a checkpoint as deployed, observations
/// `[N, num_obs]` to actions `[N, num_actions]`: PPO's mean (normalised
/// input, recurrent state carried) or SAC's `tanh(μ)`.
fn deployed_policy(
    cfg: &Config,
    ckpt: &Path,
    env: &VecEnv,
) -> Result<Box<dyn FnMut(Tensor<2>) -> Tensor<2>>, String> {
    let sizes = [env.num_obs, env.num_critic_obs, env.num_actions];
    if cfg.ppo.algorithm == Algorithm::Sac {
        let mut sac = Sac::new(&cfg.sac, env.num_obs, env.num_actions, &env.device);
        checkpoint::load_sac(ckpt, &mut sac, sizes)?;
        let actor = sac.inference();
        return Ok(Box::new(move |obs| actor.deterministic(obs)));
    }
    check_agent_split(env.num_obs, env.num_actions, cfg.ppo.agents())?;
    cfg.ppo.policy.check_layout(&env.layout)?;
    let mut ppo = Ppo::new(
        &cfg.ppo,
        env.layout,
        env.num_critic_obs,
        env.num_actions,
        &env.device,
    );
    let state = checkpoint::load(ckpt, &mut ppo, sizes)?;
    let norm = state
        .normalizers
        .map(|[o, _]| Normalizer::from_state(&o, &env.device));
    let policy = ppo.inference();
    let mut hidden = policy.initial_hidden(env.num_envs, &env.device);
    Ok(Box::new(move |obs: Tensor<2>| {
        let obs = match &norm {
            Some(n) => n.normalize(obs),
            None => obs,
        };
        policy.act_inference(obs, &mut hidden)
    }))
}

/// One env per entry of `commands` (forward velocity, m/s), run for
/// `seconds`: with `yaw` (one yaw rate per env, rad/s) under those yaw
/// rate commands, else holding the start heading.
pub(crate) fn run_trials(
    run: &Path,
    commands: &[f32],
    yaw: Option<&[f32]>,
    setup: TrialSetup,
    record: &RecordArgs,
) -> Result<Vec<Trial>, String> {
    let TrialSetup {
        checkpoint,
        device,
        engine,
        seconds,
        randomize,
        payload,
        gait,
        terrain,
    } = setup;
    if commands.is_empty() {
        return Err("give at least one speed".into());
    }
    for p in record.record.iter().chain(&record.video) {
        crate::json_file::check_target(p)?;
    }
    if !record.record_envs.is_empty() && !record.any() {
        return Err("--record-envs chooses the envs of --record or --video; give one".into());
    }
    if let Some(v) = commands
        .iter()
        .find(|v| !(v.is_finite() && v.abs() <= MAX_SPEED))
    {
        return Err(format!(
            "--speeds: {v} is not a forward speed within ±{MAX_SPEED} m/s"
        ));
    }
    if let Some(w) = yaw.and_then(|w| {
        w.iter()
            .find(|w| !(w.is_finite() && w.abs() <= MAX_YAW_RATE))
    }) {
        return Err(format!("yaw rate {w} is not within ±{MAX_YAW_RATE} rad/s"));
    }
    if !(seconds.is_finite() && seconds > 0.0) {
        return Err(format!("--seconds must be positive, got {seconds}"));
    }
    let mut cfg = Config::load(&run.join("config.toml"))?;
    let ckpt = checkpoint::numbered_or_newest(run, checkpoint)?;
    cfg.env.num_envs = commands.len();
    if let Some(t) = terrain {
        cfg.env.terrain = t;
    }
    cfg.env.observations.noise.enabled = false;
    cfg.env.randomization.push_interval_s = 0.0;
    if !randomize {
        let mid = |[lo, hi]: [f32; 2]| [0.5 * (lo + hi); 2];
        let r = &mut cfg.env.randomization;
        r.friction = mid(r.friction);
        r.restitution = mid(r.restitution);
        r.motor_strength = [1.0, 1.0];
        r.mass_scale = [1.0, 1.0];
        r.link_mass_scale = [1.0, 1.0];
        r.payload_mass = [0.0, 0.0];
        r.com_offset = [0.0; 3];
        r.joint_offset = [0.0, 0.0];
        r.gravity_offset = [0.0, 0.0];
    }
    if let Some(kg) = payload {
        if !(kg.is_finite() && (0.0..=100.0).contains(&kg)) {
            return Err(format!("--payload: {kg} is not a load of 0 to 100 kg"));
        }
        let r = &mut cfg.env.randomization;
        r.payload_mass = [kg, kg];
        r.payload_offset = [0.0; 3];
        r.payload_probability = 1.0;
    }
    cfg.env.sim.engine = engine;
    cfg.env.init.joint_pos_scale = [1.0, 1.0];
    cfg.env.init.base_vel = 0.0;
    let lo = commands.iter().copied().fold(f32::INFINITY, f32::min);
    let hi = commands.iter().copied().fold(f32::NEG_INFINITY, f32::max);
    cfg.env.commands.lin_vel_x = [lo, hi];
    cfg.env.commands.lin_vel_y = [0.0, 0.0];
    cfg.env.commands.heading = [0.0, 0.0];
    cfg.env.commands.heading_command = true;
    cfg.env.commands.min_speed = 0.0;
    cfg.env.commands.resampling_time = 1.0e9;
    if let Some(w) = yaw {
        let lo = w.iter().copied().fold(f32::INFINITY, f32::min);
        let hi = w.iter().copied().fold(f32::NEG_INFINITY, f32::max);
        cfg.env.commands.heading_command = false;
        cfg.env.commands.ang_vel_yaw = [lo, hi];
    }
    // Fixed commands: no command curriculum (it would draw its own), no
    // gait curriculum scaling them.
    cfg.env.command_curriculum.enabled = false;
    cfg.env.gait.curriculum_mode = crate::task::gait_curriculum::CurriculumMode::Sequential;
    let steps = (seconds / cfg.policy_dt()).round().max(1.0) as usize;
    cfg.env.terminations.max_episode_steps = steps as i64 + 10;
    let mut env = VecEnv::new(&cfg.env, &select(device)?)?;
    if let Some(g) = gait {
        env.hold_gait(g)?;
        env.reset();
    }
    let n = commands.len();
    let per_env = |v: &[f32]| Tensor::<1>::from_data(TensorData::new(v.to_vec(), [n]), &env.device);
    env.commands.lin_vel_x = per_env(commands);
    let yaw_commands = yaw.map_or(vec![0.0; n], |w| w.to_vec());
    if yaw.is_some() {
        env.commands.ang_vel_yaw = per_env(&yaw_commands);
    }
    let mut act = deployed_policy(&cfg, &ckpt, &env)?;
    // A run with a reference search plays on the path it found.
    if let Some(genome) = checkpoint::read_state(&ckpt)?.reference_genome {
        crate::learn::Environment::set_reference_markers(&mut env, &genome)
            .map_err(|e| format!("{}: {e}", ckpt.display()))?;
    }
    let mut recorder = match record.any() {
        true => Some(EnvRecorder::start(record, &cfg, &env)?),
        false => None,
    };
    let (mut obs, _) = env.observations();
    let host = |t: Tensor<2>| {
        t.into_data()
            .convert::<f32>()
            .try_to_vec::<f32>()
            .expect("f32")
    };
    let xy = |env: &VecEnv| host(env.sim.tensors.state.clone().narrow(0, 0, 2));
    let start = xy(&env);
    let mut last = start.clone();
    let mut farthest = vec![0.0f32; n];
    let mut fell_at = vec![None; n];
    let (mut speed_sum, mut err_sum, mut count) =
        (vec![0.0f32; n], vec![0.0f32; n], vec![0usize; n]);
    let (mut yaw_sum, mut yaw_err_sum) = (vec![0.0f32; n], vec![0.0f32; n]);
    let feet = env.foot_contacts().dims()[1];
    let mut contact_sum = vec![0.0f32; n * feet];
    let mut recent: Vec<Vec<f32>> = Vec::new();
    let warmup = (1.0 / cfg.policy_dt()).round() as usize;
    let lin = env.sim.layout.state_offsets()[3].1 as usize;
    let yaw_row = env.sim.layout.state_offsets()[2].1 as usize + 2;
    for k in 0..steps {
        let actions = act(obs);
        let r = env.step(actions.clone());
        if let Some(rec) = &mut recorder {
            let ns = ((k + 1) as f64 * cfg.policy_dt() as f64 * 1e9).round() as u64;
            rec.step(ns, &env, &actions, &r)?;
        }
        obs = r.obs;
        // Fallen envs are not followed further, so their recurrent state
        // need not be reset.
        let done = host(r.terminated.float().reshape([1, n]));
        let vx = host(env.sim.tensors.state.clone().narrow(0, lin, 1));
        let wz = host(env.sim.tensors.state.clone().narrow(0, yaw_row, 1));
        let contacts = host(env.foot_contacts());
        let now = xy(&env);
        for e in 0..n {
            if fell_at[e].is_some() {
                continue;
            }
            if done[e] != 0.0 {
                fell_at[e] = Some((k + 1) as f32 * cfg.policy_dt());
                continue;
            }
            last[e] = now[e];
            last[n + e] = now[n + e];
            farthest[e] = farthest[e].max(now[e] - start[e]);
            if k >= warmup {
                speed_sum[e] += vx[e];
                err_sum[e] += (commands[e] - vx[e]).abs();
                yaw_sum[e] += wz[e];
                yaw_err_sum[e] += (yaw_commands[e] - wz[e]).abs();
                count[e] += 1;
                for f in 0..feet {
                    contact_sum[e * feet + f] += contacts[e * feet + f];
                }
            }
        }
        if k + warmup >= steps {
            recent.push(contacts);
        }
    }
    if let Some(rec) = recorder {
        rec.finish()?;
    }
    Ok((0..n)
        .map(|e| {
            let c = count[e].max(1) as f32;
            Trial {
                command: commands[e],
                mean_speed: speed_sum[e] / c,
                tracking_error: err_sum[e] / c,
                yaw_command: yaw_commands[e],
                yaw_rate: yaw_sum[e] / c,
                yaw_error: yaw_err_sum[e] / c,
                distance: (last[e] - start[e]).hypot(last[n + e] - start[n + e]),
                progress: last[e] - start[e],
                farthest: farthest[e],
                fell_at: fell_at[e],
                duty_factor: (0..feet).map(|f| contact_sum[e * feet + f] / c).collect(),
                contact_pattern: (0..feet)
                    .map(|f| {
                        let on = |s: &Vec<f32>| if s[e * feet + f] > 0.5 { '#' } else { '.' };
                        recent.iter().map(on).collect()
                    })
                    .collect(),
            }
        })
        .collect())
}

/// `pronk play`: one line per commanded speed.
pub fn play(args: &PlayArgs) -> Result<String, String> {
    let setup = TrialSetup {
        checkpoint: args.checkpoint,
        device: args.device,
        engine: args.engine,
        seconds: args.seconds,
        randomize: false,
        payload: None,
        gait: args.gait,
        terrain: args.terrain,
    };
    let trials = run_trials(&args.run, &args.speeds, None, setup, &args.recording)?;
    let mut s = format!(
        "{:>10} {:>10} {:>10} {:>10} {:>10} {:>8}\n",
        "cmd m/s", "mean m/s", "|err| m/s", "dist m", "max +x m", "fell at"
    );
    for t in &trials {
        let fell = t.fell_at.map_or("-".to_string(), |f| format!("{f:.2} s"));
        s += &format!(
            "{:>10.2} {:>10.3} {:>10.3} {:>10.2} {:>10.2} {:>8}\n",
            t.command, t.mean_speed, t.tracking_error, t.distance, t.farthest, fell
        );
    }
    s += "\nfoot contacts over the last second (# ground, . air) and duty factor:\n";
    for t in &trials {
        s += &format!("cmd {:.2} m/s\n", t.command);
        for (leg, (p, d)) in ["FL", "FR", "RL", "RR"]
            .iter()
            .zip(t.contact_pattern.iter().zip(&t.duty_factor))
        {
            s += &format!("  {leg} {p} {d:.2}\n");
        }
    }
    Ok(s)
}

/// Per commanded speed, over its trials.
#[derive(Clone, Debug, serde::Serialize)]
pub struct SpeedSummary {
    /// Commanded forward velocity (m/s).
    pub command: f32,
    /// Trials without a fall / trials.
    pub success_rate: f32,
    /// Mean distance travelled (m).
    pub mean_distance: f32,
    /// Mean forward velocity (m/s).
    pub mean_speed: f32,
    /// Mean |command − forward velocity| (m/s).
    pub tracking_error: f32,
    /// Each trial: speeds, distance, fall time, per-foot duty factors and
    /// the last second's contact pattern (the gait diagram of `play`).
    pub trials: Vec<Trial>,
}

/// The JSON report of `pronk eval`.
#[derive(Clone, Debug, serde::Serialize)]
pub struct EvalReport {
    /// Run directory.
    pub run: PathBuf,
    /// The engine the trials ran in (`pronk` or `rapier`).
    pub engine: PhysicsEngine,
    /// The fixed load on every base (kg), if `--payload` gave one.
    pub payload: Option<f32>,
    /// The ground of the trials (the run's, or `--terrain`).
    pub terrain: TerrainPreset,
    /// Trials per speed.
    pub trials: usize,
    /// Seconds per trial.
    pub seconds: f32,
    /// Successful trials / all trials.
    pub success_rate: f32,
    /// Mean distance over all trials (m).
    pub mean_distance: f32,
    /// Per commanded speed.
    pub speeds: Vec<SpeedSummary>,
}

/// `pronk eval`.
pub fn eval(args: &EvalArgs) -> Result<EvalReport, String> {
    if args.trials == 0 {
        return Err("--trials must be at least 1".into());
    }
    if let Some(p) = &args.json {
        crate::json_file::check_target(p)?;
    }
    let commands: Vec<f32> = args
        .speeds
        .iter()
        .flat_map(|v| std::iter::repeat_n(*v, args.trials))
        .collect();
    let trials = run_trials(
        &args.run,
        &commands,
        None,
        TrialSetup::of_eval(args),
        &args.recording,
    )?;
    let terrain = match args.terrain {
        Some(t) => t,
        None => Config::load(&args.run.join("config.toml"))?.env.terrain,
    };
    let mean =
        |v: &[&Trial], f: fn(&Trial) -> f32| v.iter().map(|t| f(t)).sum::<f32>() / v.len() as f32;
    let ok = |t: &Trial| if t.fell_at.is_none() { 1.0 } else { 0.0 };
    let all: Vec<&Trial> = trials.iter().collect();
    let report = EvalReport {
        run: args.run.clone(),
        engine: args.engine,
        payload: args.payload,
        terrain,
        trials: args.trials,
        seconds: args.seconds,
        success_rate: mean(&all, ok),
        mean_distance: mean(&all, |t| t.distance),
        speeds: all
            .chunks(args.trials)
            .map(|c| SpeedSummary {
                command: c[0].command,
                success_rate: mean(c, ok),
                mean_distance: mean(c, |t| t.distance),
                mean_speed: mean(c, |t| t.mean_speed),
                tracking_error: mean(c, |t| t.tracking_error),
                trials: c.iter().map(|t| (*t).clone()).collect(),
            })
            .collect(),
    };
    if let Some(p) = &args.json {
        if !crate::json_file::is_stdout(Some(p)) {
            crate::json_file::write(p, &report)?;
        }
    }
    Ok(report)
}

/// An MCAP recording and/or a video of some of the trials' envs.
struct EnvRecorder {
    recording: Option<Recording>,
    video: Option<(VideoRecording, PathBuf)>,
    envs: Vec<usize>,
    batch: BatchState,
}

fn host1(t: Tensor<1>) -> Vec<f32> {
    t.into_data()
        .convert::<f32>()
        .try_to_vec::<f32>()
        .expect("f32")
}

/// The JSON Schema of one env's `/task` entry in a recording (what
/// `EnvRecorder::record` writes): the command `[v_x, v_y, ω_z]`, the
/// action, the step's reward and each reward term by name.
fn task_entry_schema(env: &VecEnv) -> serde_json::Value {
    let numbers = serde_json::json!({"type": "array", "items": {"type": "number"}});
    let terms: serde_json::Map<String, serde_json::Value> = env
        .reward_terms()
        .iter()
        .map(|t| (t.name().to_string(), serde_json::json!({"type": "number"})))
        .collect();
    serde_json::json!({"type": "object", "properties": {
        "env": {"type": "integer", "minimum": 0},
        "command": numbers, "action": numbers,
        "reward": {"type": "number"},
        "reward_terms": {"type": "object", "properties": terms},
    }})
}

impl EnvRecorder {
    /// Start what `args` asks for of `env`'s envs.
    fn start(args: &RecordArgs, cfg: &Config, env: &VecEnv) -> Result<Self, String> {
        let n = env.num_envs;
        if let Some(e) = args.record_envs.iter().find(|e| **e >= n) {
            return Err(format!(
                "--record-envs: there is no env {e} (the trials are envs 0 to {})",
                n - 1
            ));
        }
        let envs = if args.record_envs.is_empty() {
            (0..n).collect()
        } else {
            args.record_envs.clone()
        };
        let robot = Robot::load(&cfg.env.robot).map_err(|e| e.to_string())?;
        let (terrain, _) = cfg.env.terrain.build(cfg.env.seed);
        let video = match &args.video {
            Some(p) => Some((
                VideoRecording::create(p, &robot.model, &terrain, envs.clone(), args.video_fps)?,
                p.clone(),
            )),
            None => None,
        };
        let recording = match &args.record {
            Some(path) => {
                let urdf = std::fs::read(&robot.model.source)
                    .map_err(|e| format!("{}: cannot read: {e}", robot.model.source.display()))?;
                let attachments = [
                    (
                        "config.toml",
                        "application/toml",
                        cfg.to_toml().into_bytes(),
                    ),
                    ("robot.urdf", "application/xml", urdf),
                ];
                Some(Recording::create(
                    path,
                    &robot.model,
                    &terrain,
                    envs.clone(),
                    args.record_encoding,
                    &task_entry_schema(env),
                    &attachments,
                )?)
            }
            None => None,
        };
        let batch = BatchState::new(&robot.model, n, &RobotState::zeros(&robot.model));
        Ok(Self {
            recording,
            video,
            envs,
            batch,
        })
    }

    /// Close the recording and the video (saying where it went and who
    /// rendered it, on stderr).
    fn finish(self) -> Result<(), String> {
        if let Some(r) = self.recording {
            r.finish()?;
        }
        if let Some((v, path)) = self.video {
            let adapter = v.adapter().to_string();
            let frames = v.finish()?;
            eprintln!(
                "video: {frames} frames of {} envs in {} (rendered on {adapter})",
                self.envs.len(),
                path.display()
            );
        }
        Ok(())
    }

    /// Record the step that `actions` (`[N, nj]`) made, at `ns`.
    fn step(
        &mut self,
        ns: u64,
        env: &VecEnv,
        actions: &Tensor<2>,
        r: &StepResult,
    ) -> Result<(), String> {
        let host2 = |t: Tensor<2>| host1(t.flatten(0, 1));
        let sim = &env.sim;
        sim.layout.unpack(
            &host2(sim.tensors.state.clone()),
            &host2(sim.tensors.out.clone()),
            &mut self.batch,
        );
        if let Some((v, _)) = &mut self.video {
            v.record(ns, &self.batch)?;
        }
        let Some(recording) = &mut self.recording else {
            return Ok(());
        };
        let c = &env.commands;
        let (vx, vy, wz) = (
            host1(c.lin_vel_x.clone()),
            host1(c.lin_vel_y.clone()),
            host1(c.ang_vel_yaw.clone()),
        );
        let a = host2(actions.clone());
        let na = env.num_actions;
        let terms: Vec<(&str, Vec<f32>)> = r
            .reward_terms
            .iter()
            .map(|(t, v)| (t.name(), host1(v.clone())))
            .collect();
        let rewards = host1(r.rewards.clone());
        let task = self
            .envs
            .iter()
            .map(|&e| {
                let per_term: serde_json::Map<String, serde_json::Value> = terms
                    .iter()
                    .map(|(k, v)| (k.to_string(), v[e].into()))
                    .collect();
                serde_json::json!({
                    "env": e,
                    "command": [vx[e], vy[e], wz[e]],
                    "action": &a[e * na..(e + 1) * na],
                    "reward": rewards[e],
                    "reward_terms": per_term,
                })
            })
            .collect();
        recording.record(ns, &self.batch, task)
    }
}
