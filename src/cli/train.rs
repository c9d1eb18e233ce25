//! `pronk train`: PPO, MAPPO or SAC on the configured task, with a run directory of the
//! resolved config, per-iteration metrics (`metrics.csv` and TensorBoard
//! event files in `tensorboard/`), checkpoints, `learning_curve.png` and
//! `learning_curve.svg` (labelled axes);
//! `--resume DIR` continues a run from its newest checkpoint.

use std::io::Write;
use std::path::{Path, PathBuf};

use crate::config::Config;
use crate::gpu::{select, DeviceArg, Selected};
use crate::host_memory::{available_bytes, check_fits};
use crate::learn::checkpoint;
use crate::learn::reference_evaluation::ReferenceSearch;
use crate::learn::reference_search::SearchMethod;
use crate::learn::teacher_student::teach;
use crate::learn::{
    check_agent_split, non_finite_tensors, Algorithm, IterationStats, Normalizer, PolicyKind, Ppo,
    SacTrainer, Trainer, UpdateStats,
};
use crate::record::{write_band_plot_svg, write_learning_curve, Band, EventWriter, PlotText};
use crate::task::{EpisodeLog, PolicyLayout, VecEnv};

/// Arguments of `pronk train`.
#[derive(Clone, Debug, clap::Args)]
pub struct TrainArgs {
    /// Run configuration: a TOML file or a preset's name (`a1_flat`,
    /// `a1_flat_cpu`, `a1_rough`); default: legged_gym-style A1 on flat
    /// ground (`a1_flat` on a GPU, `a1_flat_cpu` on the CPU). legged_gym's
    /// `--task` is accepted for it.
    #[arg(long, visible_alias = "task")]
    pub config: Option<PathBuf>,
    /// Override one config key, `key.path=value` (repeatable, applied in
    /// order, before --seed/--envs/--iterations): e.g. `--set
    /// ppo.learning_rate=3e-4 --set sim.contact.iterations=8`. Checked as
    /// the TOML is: unknown keys and bad values are refused.
    #[arg(long = "set", value_name = "KEY=VALUE")]
    pub set: Vec<String>,
    /// Where simulation and learning run.
    #[arg(long, value_enum, default_value = "auto")]
    pub device: DeviceArg,
    /// Robot (overrides the config's `robot`): a name in robots/ or a URDF
    /// path, as in `info`, `sim` and `bench`.
    #[arg(long, conflicts_with = "resume")]
    pub robot: Option<String>,
    /// Ground (overrides the config's `terrain`; the same as `--set
    /// 'terrain="…"'`).
    #[arg(long, value_enum)]
    pub terrain: Option<crate::terrain::TerrainPreset>,
    /// Seed (overrides the config's).
    #[arg(long)]
    pub seed: Option<u64>,
    /// Parallel envs (overrides `num_envs`; legged_gym's `--num_envs`).
    #[arg(long, visible_alias = "num_envs")]
    pub envs: Option<usize>,
    /// Iterations (overrides `runner.max_iterations`; with `--resume`, the
    /// total; legged_gym's `--max_iterations`).
    #[arg(long, visible_alias = "max_iterations")]
    pub iterations: Option<usize>,
    /// Run directory (must not exist); default `runs/<config>_<seed>_<time>`.
    #[arg(long)]
    pub run_dir: Option<PathBuf>,
    /// Continue the run in this directory from its newest checkpoint
    /// (legged_gym's `--load_run`, given as the run's directory).
    #[arg(long, visible_alias = "load_run", conflicts_with_all = ["config", "run_dir", "set"])]
    pub resume: Option<PathBuf>,
    /// Train a student of this teacher run (Margolis et al.'s adaptation
    /// module, regressed to the teacher's latent on the student's own
    /// rollouts; body and encoder from the teacher's newest checkpoint,
    /// frozen): the teacher's config with `ppo.policy = "student"` and a
    /// history of `ppo.adaptation_history` frames; `--set`, `--seed`,
    /// `--envs`, `--iterations` (default: the teacher's) and `--run-dir`
    /// apply. Default run directory `<teacher dir>_student_<seed>_<time>`.
    #[arg(long, conflicts_with_all = ["config", "resume", "robot"])]
    pub student_of: Option<PathBuf>,
    /// Stop after the iteration that passes this many minutes of wall time
    /// (a checkpoint is written there).
    #[arg(long)]
    pub minutes: Option<f64>,
    /// Print nothing per iteration.
    #[arg(long)]
    pub quiet: bool,
}

/// The configuration of a fresh run or of the run being resumed, with the
/// command-line overrides applied.
fn resolve(args: &TrainArgs, on_cpu: bool) -> Result<(Config, PathBuf), String> {
    let default = if on_cpu { "a1_flat_cpu" } else { "a1_flat" };
    let (mut cfg, dir) = match &args.resume {
        Some(dir) => (Config::load(&dir.join("config.toml"))?, dir.clone()),
        None => {
            let cfg = match (&args.student_of, &args.config) {
                (Some(t), _) => student_config(t, &args.set)?,
                (None, Some(p)) => Config::load_or_preset(p)?.with_overrides(&args.set)?,
                (None, None) => Config::preset(default)?.with_overrides(&args.set)?,
            };
            let dir = match &args.run_dir {
                Some(d) => d.clone(),
                None => {
                    let stem = match &args.student_of {
                        Some(t) => format!(
                            "{}_student",
                            t.file_name().and_then(|s| s.to_str()).unwrap_or("teacher")
                        ),
                        None => args
                            .config
                            .as_ref()
                            .and_then(|p| p.file_stem())
                            .and_then(|s| s.to_str())
                            .unwrap_or(default)
                            .to_string(),
                    };
                    let secs = std::time::SystemTime::now()
                        .duration_since(std::time::UNIX_EPOCH)
                        .map_or(0, |d| d.as_secs());
                    let seed = args.seed.unwrap_or(cfg.env.seed);
                    PathBuf::from("runs").join(format!("{stem}_{seed}_{secs}"))
                }
            };
            if dir.exists() {
                return Err(format!(
                    "{}: run directory already exists; pass --resume {} to continue it, or choose another --run-dir",
                    dir.display(),
                    dir.display()
                ));
            }
            (cfg, dir)
        }
    };
    if args.resume.is_none() {
        if let Some(r) = &args.robot {
            cfg.env.robot = r.clone();
        }
        if let Some(t) = args.terrain {
            cfg.env.terrain = t;
        }
        if let Some(s) = args.seed {
            cfg.env.seed = s;
        }
        if let Some(n) = args.envs {
            cfg.env.num_envs = n;
        }
    } else if args.seed.is_some() || args.envs.is_some() || args.terrain.is_some() {
        return Err("--seed, --envs and --terrain cannot change a run being resumed".into());
    }
    if let Some(i) = args.iterations {
        cfg.runner.max_iterations = i;
    }
    cfg.validate().map_err(|e| format!("command line: {e}"))?;
    Ok((cfg, dir))
}

/// A student's config from the teacher run `teacher`'s: `ppo.policy =
/// "student"`, `observations.history_length = ppo.adaptation_history + 1`
/// (the adaptation module's frames, then `x_t`), then `overrides`, which
/// may not change the networks the student takes from its teacher.
fn student_config(teacher: &Path, overrides: &[String]) -> Result<Config, String> {
    let t = Config::load(&teacher.join("config.toml"))?;
    if t.ppo.policy != PolicyKind::Teacher {
        return Err(format!(
            "{}: --student-of needs a teacher run (`ppo.policy = \"teacher\"`), but this is a {} run",
            teacher.display(),
            t.ppo.policy.name()
        ));
    }
    if t.ppo.empirical_normalization {
        return Err(format!(
            "{}: --student-of does not support a teacher trained with `ppo.empirical_normalization`",
            teacher.display()
        ));
    }
    let mut s = t.clone();
    s.ppo.policy = PolicyKind::Student;
    let mut s = s.with_overrides(overrides)?;
    s.env.observations.history_length = s.ppo.adaptation_history + 1;
    let same = [
        (
            "ppo.actor_hidden_dims",
            s.ppo.actor_hidden_dims == t.ppo.actor_hidden_dims,
        ),
        (
            "ppo.critic_hidden_dims",
            s.ppo.critic_hidden_dims == t.ppo.critic_hidden_dims,
        ),
        (
            "ppo.encoder_hidden_dims",
            s.ppo.encoder_hidden_dims == t.ppo.encoder_hidden_dims,
        ),
        ("ppo.latent_dim", s.ppo.latent_dim == t.ppo.latent_dim),
        ("ppo.policy", s.ppo.policy == PolicyKind::Student),
        ("observations", {
            let mut o = s.env.observations.clone();
            o.history_length = t.env.observations.history_length;
            o == t.env.observations
        }),
    ];
    for (key, ok) in same {
        if !ok {
            return Err(format!(
                "--set: key `{key}` of a student must be its teacher's ({})",
                teacher.display()
            ));
        }
    }
    Ok(s)
}

/// The CSV header for a run whose episode logs look like `e` (its reward
/// terms, and with gaits the curriculum's columns).
fn csv_header(e: &EpisodeLog) -> String {
    let mut h = String::from(
        "iteration,env_steps,sim_seconds,learn_seconds,steps_per_s,mean_return,mean_length,episodes,terminated,faulted,value_loss,surrogate_loss,entropy,kl,learning_rate,noise_std,terrain_level,total_env_steps,adaptation_loss,alpha",
    );
    for (t, _) in &e.terms {
        h.push_str(&format!(",rew_{t}"));
    }
    if e.command_area.is_some() {
        h.push_str(",command_area");
    }
    if e.reward_factor.is_some() {
        h.push_str(",reward_factor");
    }
    if !e.gait_scores.is_empty() {
        h.push_str(",gaits_unlocked");
        for (g, _) in &e.gait_scores {
            h.push_str(&format!(",gait_score_{g}"));
        }
        for (g, _) in &e.gait_scores {
            h.push_str(&format!(",gait_scale_{g}"));
        }
    }
    h
}

fn csv_row(s: &IterationStats) -> String {
    let e = &s.episodes;
    let u = &s.update;
    let mut r = format!(
        "{},{},{:.4},{:.4},{:.1},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{}",
        s.iteration,
        s.env_steps,
        s.sim_seconds,
        s.learn_seconds,
        s.steps_per_s(),
        e.mean_return,
        e.mean_length,
        e.episodes,
        e.terminated,
        e.faulted,
        u.value_loss,
        u.surrogate_loss,
        u.entropy,
        u.kl,
        u.learning_rate,
        u.noise_std,
        e.terrain_level,
        s.iteration * s.env_steps,
        u.adaptation_loss,
        u.alpha
    );
    for (_, v) in &e.terms {
        r.push_str(&format!(",{v}"));
    }
    if let Some(a) = e.command_area {
        r.push_str(&format!(",{a}"));
    }
    if let Some(f) = e.reward_factor {
        r.push_str(&format!(",{f}"));
    }
    if !e.gait_scores.is_empty() {
        r.push_str(&format!(",{}", e.gaits_unlocked));
        for (_, v) in &e.gait_scores {
            r.push_str(&format!(",{v}"));
        }
        for v in &e.gait_scales {
            r.push_str(&format!(",{v}"));
        }
    }
    r
}

/// rsl_rl's TensorBoard tags for one iteration.
fn scalars(s: &IterationStats) -> Vec<(String, f32)> {
    let e = &s.episodes;
    let u = &s.update;
    let mut v: Vec<(String, f32)> = [
        ("Loss/value_function", u.value_loss),
        ("Loss/surrogate", u.surrogate_loss),
        ("Loss/entropy", u.entropy),
        ("Loss/kl", u.kl),
        ("Loss/learning_rate", u.learning_rate as f32),
        ("Policy/mean_noise_std", u.noise_std),
        ("Train/mean_reward", e.mean_return),
        ("Train/mean_episode_length", e.mean_length),
        ("Episode/terrain_level", e.terrain_level),
        ("Perf/total_fps", s.steps_per_s() as f32),
        ("Perf/collection_time", s.sim_seconds as f32),
        ("Perf/learning_time", s.learn_seconds as f32),
    ]
    .iter()
    .map(|(k, x)| (k.to_string(), *x))
    .collect();
    v.extend(
        e.terms
            .iter()
            .map(|(t, x)| (format!("Episode/rew_{t}"), *x)),
    );
    if let Some(a) = e.command_area {
        v.push(("Curriculum/command_area".into(), a));
    }
    if let Some(f) = e.reward_factor {
        v.push(("Episode/reward_factor".into(), f));
    }
    if u.adaptation_loss.is_finite() {
        v.push(("Loss/adaptation".into(), u.adaptation_loss));
    }
    if u.alpha.is_finite() {
        v.push(("Loss/alpha".into(), u.alpha));
    }
    if !e.gait_scores.is_empty() {
        v.push(("Curriculum/gaits_unlocked".into(), e.gaits_unlocked as f32));
        v.extend(
            e.gait_scores
                .iter()
                .map(|(g, x)| (format!("Curriculum/gait_score_{g}"), *x)),
        );
        v.extend(
            e.gait_scores
                .iter()
                .zip(&e.gait_scales)
                .map(|((g, _), x)| (format!("Curriculum/gait_scale_{g}"), *x)),
        );
    }
    v
}

/// Plot mean return and episode length over the iterations of `metrics.csv`.
fn plot(metrics: &Path, png: &Path) -> Result<Vec<(f64, f64)>, String> {
    let text =
        std::fs::read_to_string(metrics).map_err(|e| format!("{}: {e}", metrics.display()))?;
    let rows: Vec<Vec<f64>> = text
        .lines()
        .skip(1)
        .map(|l| {
            l.split(',')
                .map(|f| f.parse().unwrap_or(f64::NAN))
                .collect()
        })
        .collect();
    let series = |col: usize| rows.iter().map(|r| (r[0], r[col])).collect::<Vec<_>>();
    let svg = png.with_extension("svg");
    let band = |col: usize| {
        let y: Vec<f64> = rows.iter().map(|r| r[col]).collect();
        Band {
            x: rows.iter().map(|r| r[0]).collect(),
            mean: y.clone(),
            lo: y.clone(),
            hi: y,
        }
    };
    let title = format!(
        "{}: mean return per iteration",
        metrics
            .parent()
            .and_then(|d| d.file_name())
            .map_or("run".into(), |n| n.to_string_lossy())
    );
    write_band_plot_svg(
        &svg,
        &[band(5)],
        &PlotText {
            title: &title,
            x_label: "iteration",
            y_label: "mean return of the episodes ended",
            labels: &["mean return".to_string()],
        },
    )?;
    let ranges = write_learning_curve(
        png,
        &title.replace("mean return", "mean return and episode length"),
        "iteration",
        ("mean return", &series(5)),
        ("mean episode length (steps)", &series(6)),
    )?;
    Ok(ranges.to_vec())
}

/// `h:mm:ss` (or `m:ss` under an hour) of a number of seconds.
pub fn clock(seconds: f64) -> String {
    let t = seconds.max(0.0).round() as u64;
    let (h, m, s) = (t / 3600, t / 60 % 60, t % 60);
    if h > 0 {
        format!("{h}:{m:02}:{s:02}")
    } else {
        format!("{m}:{s:02}")
    }
}

/// Where a run stands after an iteration, for the progress line.
pub struct Progress {
    /// Iterations the run is to reach.
    pub total: usize,
    /// Env steps simulated so far in the run.
    pub env_steps: u64,
    /// Wall time of this invocation so far (s).
    pub elapsed: f64,
    /// Estimated wall time left (s): the mean iteration time of this
    /// invocation times the iterations left, capped by `--minutes`.
    pub eta: f64,
}

/// One progress line (rsl_rl's: iteration, throughput and its split, total
/// env steps, elapsed time and ETA, return, losses).
pub fn progress_line(s: &IterationStats, p: &Progress) -> String {
    let or_dash = |x: f32, d: usize| {
        if x.is_finite() {
            format!("{x:.d$}")
        } else {
            "-".into()
        }
    };
    let losses = if s.update.adaptation_loss.is_finite() {
        format!("adaptation loss {:.5}", s.update.adaptation_loss)
    } else {
        format!("vloss {:.4} | kl {:.4}", s.update.value_loss, s.update.kl)
    };
    format!(
        "it {:>5}/{} | {:>7.0} steps/s (sim {:.2} s, learn {:.2} s) | {:.2} M steps | {} elapsed, ETA {} | return {:>7} | len {:>6} | {losses} | lr {:.1e} | std {:.3}",
        s.iteration,
        p.total,
        s.steps_per_s(),
        s.sim_seconds,
        s.learn_seconds,
        p.env_steps as f64 / 1e6,
        clock(p.elapsed),
        clock(p.eta),
        or_dash(s.episodes.mean_return, 3),
        or_dash(s.episodes.mean_length, 1),
        s.update.learning_rate,
        s.update.noise_std
    )
}

/// What a finished `pronk train` reports.
#[derive(Clone, Debug, serde::Serialize)]
pub struct TrainReport {
    /// The run directory.
    pub run_dir: PathBuf,
    /// Iterations completed.
    pub iterations: usize,
    /// The newest checkpoint.
    pub checkpoint: PathBuf,
    /// Wall time of this invocation (s).
    pub seconds: f64,
}

/// Drop the rows of `metrics.csv` after `iteration` (written by a run that
/// was stopped after its newest checkpoint), so that a resumed run does not
/// repeat them. The file is replaced whole (written beside, then renamed).
fn keep_metrics_until(metrics: &Path, iteration: usize) -> Result<(), String> {
    let Ok(text) = std::fs::read_to_string(metrics) else {
        return Ok(());
    };
    let kept: Vec<&str> = text
        .lines()
        .enumerate()
        .filter(|(i, l)| {
            *i == 0
                || l.split(',')
                    .next()
                    .and_then(|f| f.parse::<usize>().ok())
                    .is_some_and(|k| k <= iteration)
        })
        .map(|(_, l)| l)
        .collect();
    if kept.len() == text.lines().count() {
        return Ok(());
    }
    let tmp = metrics.with_extension("csv.tmp");
    let err = |e: std::io::Error| format!("{}: {e}", metrics.display());
    std::fs::write(&tmp, kept.join("\n") + "\n").map_err(err)?;
    std::fs::rename(&tmp, metrics).map_err(err)
}

/// The columns of `metrics.csv` for rows of `header`'s: a new file gets
/// `header`; a resumed run's file keeps its columns, and when this binary
/// writes columns the file lacks (a run from an older pronk), they are added
/// at the end with `nan` in the old rows (the file replaced whole: written
/// beside, then renamed), so every row has every column.
fn metrics_columns(metrics: &Path, header: &str) -> Result<Vec<String>, String> {
    let err = |e: std::io::Error| format!("{}: {e}", metrics.display());
    let new: Vec<String> = header.split(',').map(String::from).collect();
    let text = match std::fs::read_to_string(metrics) {
        Ok(t) if !t.trim().is_empty() => t,
        _ => {
            std::fs::write(metrics, format!("{header}\n")).map_err(err)?;
            return Ok(new);
        }
    };
    let mut lines = text.lines();
    let mut cols: Vec<String> = lines
        .next()
        .unwrap_or("")
        .split(',')
        .map(String::from)
        .collect();
    let added: Vec<String> = new.iter().filter(|c| !cols.contains(c)).cloned().collect();
    if added.is_empty() {
        return Ok(cols);
    }
    let pad = ",nan".repeat(added.len());
    cols.extend(added);
    let mut out = cols.join(",") + "\n";
    for l in lines.filter(|l| !l.is_empty()) {
        out += &format!("{l}{pad}\n");
    }
    let tmp = metrics.with_extension("csv.tmp");
    std::fs::write(&tmp, out).map_err(err)?;
    std::fs::rename(&tmp, metrics).map_err(err)?;
    Ok(cols)
}

/// `row` (in `header`'s columns) laid out in `columns`, `nan` where
/// `header` has no such column.
fn row_in_columns(header: &str, row: &str, columns: &[String]) -> String {
    if header.split(',').eq(columns.iter().map(String::as_str)) {
        return row.to_string();
    }
    let values: std::collections::HashMap<&str, &str> =
        header.split(',').zip(row.split(',')).collect();
    columns
        .iter()
        .map(|c| values.get(c.as_str()).copied().unwrap_or("nan"))
        .collect::<Vec<_>>()
        .join(",")
}

/// Drop the rows of a run's `reference_search.csv` from searches at or
/// after `env_steps` (run after the checkpoint a resume starts from: they
/// run again).
fn keep_search_rows_before(path: &Path, env_steps: usize) -> Result<(), String> {
    let err = |e: std::io::Error| format!("{}: {e}", path.display());
    let text = std::fs::read_to_string(path).map_err(err)?;
    let kept: Vec<&str> = text
        .lines()
        .enumerate()
        .filter(|(i, l)| {
            *i == 0
                || l.split(',')
                    .next()
                    .and_then(|s| s.parse::<usize>().ok())
                    .is_some_and(|s| s < env_steps)
        })
        .map(|(_, l)| l)
        .collect();
    let tmp = path.with_extension("csv.tmp");
    std::fs::write(&tmp, kept.join("\n") + "\n").map_err(err)?;
    std::fs::rename(&tmp, path).map_err(err)
}

/// Put the teacher run's newest checkpoint (body, critic, noise, encoder)
/// into a fresh student, and start the student's command curriculum where
/// the teacher's stood (so the student learns on the teacher's final
/// command distribution); returns the checkpoint.
fn adopt_teacher(
    trainer: &mut Trainer<VecEnv>,
    teacher: &Path,
    device: &Selected,
) -> Result<PathBuf, String> {
    let t = Config::load(&teacher.join("config.toml"))?;
    let ckpt = checkpoint::newest(teacher)?;
    if trainer.env.command_curriculum_weights().is_some() {
        let mut taught = Trainer::new(VecEnv::new(&t.env, device)?, &t.ppo, t.env.seed);
        taught
            .restore(checkpoint::load_env(&ckpt, &taught.env.device)?)
            .map_err(|e| format!("{}: {e}", ckpt.display()))?;
        let w = taught.env.command_curriculum_weights();
        trainer
            .env
            .set_command_curriculum_weights(w.unwrap_or_default())?;
    }
    let env = &trainer.env;
    let layout = PolicyLayout {
        history: 0,
        ..env.layout
    };
    let mut ppo = Ppo::new(
        &t.ppo,
        layout,
        env.num_critic_obs,
        env.num_actions,
        &env.device,
    );
    checkpoint::load(
        &ckpt,
        &mut ppo,
        [layout.width(), env.num_critic_obs, env.num_actions],
    )?;
    trainer.ppo.model = teach(trainer.ppo.model.clone(), ppo.model)?;
    Ok(ckpt)
}

/// What the training loop needs of a learner: PPO's [`Trainer`] or
/// [`SacTrainer`].
trait Learner {
    /// One iteration.
    fn iterate(&mut self) -> IterationStats;
    /// Iterations completed.
    fn iteration(&self) -> usize;
    /// Write a checkpoint into `run_dir`; returns its directory.
    fn save(&self, run_dir: &Path) -> Result<PathBuf, String>;
    /// `(tensors with a NaN or inf, tensors)` of the trained networks.
    fn non_finite_parameters(&self) -> (usize, usize);
    /// The losses of an update that must be finite, by name.
    fn losses(&self, u: &UpdateStats) -> Vec<(&'static str, f32)>;
    /// Rows for `reference_search.csv` since the last call (SAC runs with
    /// a reference search).
    fn take_search_rows(&mut self) -> Vec<String> {
        Vec::new()
    }
}

/// The comment heading a run's `config.toml`: the pronk version, seed and
/// device it was started with (the seed is also `env.seed` below it).
fn run_header(cfg: &Config, device: &Selected) -> String {
    format!(
        "# pronk {} run: seed {}, device {}{}\n",
        env!("CARGO_PKG_VERSION"),
        cfg.env.seed,
        device.label(),
        match device {
            Selected::Cpu => format!(" ({} threads)", rayon::current_num_threads()),
            Selected::Wgpu(..) => String::new(),
        }
    )
}

/// An error naming the iteration when its update's loss was not finite or
/// it left a parameter NaN or infinite (an overflowing reward, loss or
/// gradient); checked before the iteration's checkpoint, so `newest`, the
/// last one written, stays the newest and good.
fn check_finite(
    learner: &dyn Learner,
    s: &IterationStats,
    newest: Option<&Path>,
) -> Result<(), String> {
    let (bad, tensors) = learner.non_finite_parameters();
    let losses = learner.losses(&s.update);
    let bad_losses: Vec<String> = losses
        .iter()
        .filter(|(_, v)| !v.is_finite())
        .map(|(name, v)| format!("{name} {v}"))
        .collect();
    if bad == 0 && bad_losses.is_empty() {
        return Ok(());
    }
    let what = if bad > 0 {
        format!("the update left {bad} of {tensors} parameter tensors NaN or infinite")
    } else {
        format!("the update's {} not finite", bad_losses.join(", "))
    };
    let all: Vec<String> = losses.iter().map(|(n, v)| format!("{n} {v}")).collect();
    Err(format!(
        "iteration {}: {what} ({}); stopped without checkpointing it, {}; \
         a lower learning rate or max_grad_norm, or smaller reward scales, may help",
        s.iteration,
        all.join(", "),
        newest.map_or("no checkpoint was written yet".to_string(), |p| format!(
            "the newest checkpoint {} is the last good one (--resume continues from it)",
            p.display()
        ))
    ))
}

/// Header of a run's `reference_search.csv`: one row per search (training
/// env steps when it ran, the best and the previous path's fitness, the
/// candidates and env steps it evaluated, the best genome's `2k` offsets in
/// m separated by spaces).
const SEARCH_HEADER: &str =
    "env_steps,best_fitness,incumbent_fitness,evaluations,eval_env_steps,genome";

impl Learner for Trainer<VecEnv> {
    fn iterate(&mut self) -> IterationStats {
        Trainer::iterate(self)
    }
    fn iteration(&self) -> usize {
        self.iteration
    }
    fn save(&self, run_dir: &Path) -> Result<PathBuf, String> {
        checkpoint::save(
            run_dir,
            &self.ppo,
            &self.checkpoint_state(),
            &self.snapshot(),
        )
    }
    fn non_finite_parameters(&self) -> (usize, usize) {
        non_finite_tensors(&self.ppo.model)
    }
    fn losses(&self, u: &UpdateStats) -> Vec<(&'static str, f32)> {
        if self.ppo.model.policy_kind() == PolicyKind::Student {
            return vec![("adaptation loss", u.adaptation_loss)];
        }
        vec![
            ("value loss", u.value_loss),
            ("surrogate loss", u.surrogate_loss),
            ("entropy", u.entropy),
            ("kl", u.kl),
        ]
    }
}

impl Learner for SacTrainer<VecEnv> {
    fn iterate(&mut self) -> IterationStats {
        SacTrainer::iterate(self)
    }
    fn iteration(&self) -> usize {
        self.iteration
    }
    fn save(&self, run_dir: &Path) -> Result<PathBuf, String> {
        checkpoint::save_sac(
            run_dir,
            &self.sac,
            &self.checkpoint_state(),
            &self.snapshot(),
        )
    }
    fn non_finite_parameters(&self) -> (usize, usize) {
        non_finite_tensors(&self.sac.nets)
    }
    fn losses(&self, u: &UpdateStats) -> Vec<(&'static str, f32)> {
        // NaN until the buffer is ready: no update ran.
        if !self.ready() {
            return Vec::new();
        }
        vec![
            ("critic loss", u.value_loss),
            ("actor loss", u.surrogate_loss),
        ]
    }
    fn take_search_rows(&mut self) -> Vec<String> {
        self.take_searches()
            .into_iter()
            .map(|r| {
                let genome: Vec<String> =
                    r.result.genome.iter().map(|g| format!("{g:.5}")).collect();
                format!(
                    "{},{},{},{},{},{}",
                    r.env_steps,
                    r.result.fitness,
                    r.incumbent_fitness,
                    r.result.evaluations,
                    r.eval_env_steps,
                    genome.join(" ")
                )
            })
            .collect()
    }
}

/// A learner set up for the run: fresh, a student of a teacher run, or
/// resumed; with the checkpoint it resumed from or its teacher's.
struct Prepared {
    learner: Box<dyn Learner>,
    resumed: Option<(PathBuf, usize)>,
    taught: Option<PathBuf>,
}

/// PPO or MAPPO (a student too), fresh or resumed.
fn prepare_ppo(
    args: &TrainArgs,
    cfg: &Config,
    env: VecEnv,
    device: &Selected,
) -> Result<Prepared, String> {
    check_agent_split(env.num_obs, env.num_actions, cfg.ppo.agents())?;
    cfg.ppo.policy.check_layout(&env.layout)?;
    let mut trainer = Trainer::new(env, &cfg.ppo, cfg.env.seed);
    let taught = match &args.student_of {
        Some(teacher) => Some(adopt_teacher(&mut trainer, teacher, device)?),
        None => None,
    };
    trainer.env.randomize_episode_starts();
    let mut resumed = None;
    if let Some(run) = &args.resume {
        let ckpt = checkpoint::newest(run)?;
        let sizes = trainer.sizes();
        let st = checkpoint::load(&ckpt, &mut trainer.ppo, sizes)?;
        let env = checkpoint::load_env(&ckpt, &trainer.env.device)?;
        trainer
            .restore(env)
            .map_err(|e| format!("{}: {e}", ckpt.display()))?;
        trainer.iteration = st.iteration;
        if let Some([o, c]) = &st.normalizers {
            let d = trainer.env.device.clone();
            trainer.normalizers =
                Some([Normalizer::from_state(o, &d), Normalizer::from_state(c, &d)]);
        }
        resumed = Some((ckpt, st.iteration));
    }
    Ok(Prepared {
        learner: Box::new(trainer),
        resumed,
        taught,
    })
}

/// SAC, fresh or resumed (networks, targets and optimisers restored; the
/// replay buffer refilled by the restored policy).
fn prepare_sac(
    args: &TrainArgs,
    cfg: &Config,
    env: VecEnv,
    device: &Selected,
) -> Result<Prepared, String> {
    if args.student_of.is_some() {
        return Err("--student-of needs a PPO teacher run, not `ppo.algorithm = \"sac\"`".into());
    }
    if matches!(device, Selected::Cpu) {
        // s, a, r, s', terminated per row, f32.
        let row = 4 * (2 * env.num_obs + env.num_actions + 2) as u64;
        check_fits(
            "sac.buffer_size",
            cfg.sac.buffer_size,
            row,
            available_bytes(),
        )?;
    }
    let mut trainer = SacTrainer::new(env, &cfg.sac, cfg.env.seed);
    if cfg.env.reference.search != SearchMethod::None {
        trainer.search = Some(ReferenceSearch::new(&cfg.env, device)?);
    }
    trainer.env.randomize_episode_starts();
    let mut resumed = None;
    if let Some(run) = &args.resume {
        let ckpt = checkpoint::newest(run)?;
        let e = &trainer.env;
        let sizes = [e.num_obs, e.num_critic_obs, e.num_actions];
        let st = checkpoint::load_sac(&ckpt, &mut trainer.sac, sizes)?;
        let env = checkpoint::load_env(&ckpt, &trainer.env.device)?;
        trainer
            .restore(env)
            .map_err(|e| format!("{}: {e}", ckpt.display()))?;
        trainer.iteration = st.iteration;
        if let (Some(s), Some(g), Some(next)) = (
            &mut trainer.search,
            st.reference_genome,
            st.reference_next_update,
        ) {
            s.resume(g, next)
                .map_err(|e| format!("{}: {e}", ckpt.display()))?;
        }
        resumed = Some((ckpt, st.iteration));
    }
    Ok(Prepared {
        learner: Box::new(trainer),
        resumed,
        taught: None,
    })
}

/// Train.
pub fn run(args: &TrainArgs) -> Result<TrainReport, String> {
    if let Some(m) = args.minutes {
        if !(m.is_finite() && m > 0.0) {
            return Err(format!("--minutes must be positive, got {m}"));
        }
    }
    let device = select(args.device)?;
    let (cfg, dir) = resolve(args, matches!(device, Selected::Cpu))?;
    let env = VecEnv::new(&cfg.env, &device)?;
    let Prepared {
        mut learner,
        resumed,
        taught,
    } = match cfg.ppo.algorithm {
        Algorithm::Sac => prepare_sac(args, &cfg, env, &device)?,
        Algorithm::Ppo | Algorithm::Mappo => prepare_ppo(args, &cfg, env, &device)?,
    };
    let metrics = dir.join("metrics.csv");
    let io = |p: &Path, e: std::io::Error| format!("{}: {e}", p.display());
    if let Some((ckpt, iteration)) = &resumed {
        keep_metrics_until(&metrics, *iteration)?;
        let searches = dir.join("reference_search.csv");
        if searches.exists() {
            let steps = iteration * cfg.env.num_envs * cfg.sac.num_steps_per_env;
            keep_search_rows_before(&searches, steps)?;
        }
        if !args.quiet {
            println!("resuming {} at iteration {iteration}", ckpt.display());
        }
    } else {
        std::fs::create_dir_all(&dir).map_err(|e| io(&dir, e))?;
        let c = dir.join("config.toml");
        std::fs::write(&c, run_header(&cfg, &device) + &cfg.to_toml()).map_err(|e| io(&c, e))?;
        if let Some(t) = &taught {
            let p = dir.join("teacher.txt");
            std::fs::write(&p, format!("{}\n", t.display())).map_err(|e| io(&p, e))?;
            if !args.quiet {
                println!("student of {}", t.display());
            }
        }
    }
    if !args.quiet {
        println!(
            "training {} × {} envs on {} into {}",
            cfg.env.robot,
            cfg.env.num_envs,
            device.label(),
            dir.display()
        );
    }
    let mut events = EventWriter::create(&dir.join("tensorboard"))?;
    let started = std::time::Instant::now();
    let total = cfg.runner.max_iterations;
    let first = learner.iteration();
    let steps_per_env = match cfg.ppo.algorithm {
        Algorithm::Sac => cfg.sac.num_steps_per_env,
        _ => cfg.ppo.num_steps_per_env,
    };
    let steps_per_iteration = (cfg.env.num_envs * steps_per_env) as u64;
    let mut last = checkpoint::newest(&dir).ok();
    let mut columns: Option<Vec<String>> = None;
    while learner.iteration() < total {
        let s = learner.iterate();
        let header = csv_header(&s.episodes);
        if columns.is_none() {
            columns = Some(metrics_columns(&metrics, &header)?);
        }
        let row = row_in_columns(&header, &csv_row(&s), columns.as_deref().unwrap_or(&[]));
        let mut f = std::fs::OpenOptions::new()
            .append(true)
            .open(&metrics)
            .map_err(|e| io(&metrics, e))?;
        writeln!(f, "{row}").map_err(|e| io(&metrics, e))?;
        let rows = learner.take_search_rows();
        if !rows.is_empty() {
            let p = dir.join("reference_search.csv");
            let header = if p.exists() { "" } else { SEARCH_HEADER };
            let mut f = std::fs::OpenOptions::new()
                .create(true)
                .append(true)
                .open(&p)
                .map_err(|e| io(&p, e))?;
            if !header.is_empty() {
                writeln!(f, "{header}").map_err(|e| io(&p, e))?;
            }
            for r in &rows {
                writeln!(f, "{r}").map_err(|e| io(&p, e))?;
                if !args.quiet {
                    println!("reference search: {r}");
                }
            }
        }
        events.scalars(s.iteration as i64, &scalars(&s))?;
        check_finite(learner.as_ref(), &s, last.as_deref())?;
        if !args.quiet {
            let elapsed = started.elapsed().as_secs_f64();
            let done = learner.iteration();
            let per_iteration = elapsed / (done - first) as f64;
            let mut eta = per_iteration * (total - done) as f64;
            if let Some(m) = args.minutes {
                eta = eta.min((60.0 * m - elapsed).max(0.0));
            }
            let p = Progress {
                total,
                env_steps: done as u64 * steps_per_iteration,
                elapsed,
                eta,
            };
            println!("{}", progress_line(&s, &p));
        }
        let out_of_time = args
            .minutes
            .is_some_and(|m| started.elapsed().as_secs_f64() >= 60.0 * m);
        let done = learner.iteration();
        if done % cfg.runner.save_interval == 0 || done == total || out_of_time {
            last = Some(learner.save(&dir)?);
        }
        if out_of_time {
            break;
        }
    }
    let png = dir.join("learning_curve.png");
    if metrics.exists() {
        let r = plot(&metrics, &png)?;
        if !args.quiet && r[0].0 > r[0].1 {
            println!(
                "learning curve {}: empty, no episode ended yet",
                png.display()
            );
        } else if !args.quiet {
            println!(
                "learning curve {}: mean return (blue) {:.3} … {:.3}, episode length (red) {:.1} … {:.1} steps",
                png.display(),
                r[0].0,
                r[0].1,
                r[1].0,
                r[1].1
            );
        }
    }
    Ok(TrainReport {
        run_dir: dir,
        iterations: learner.iteration(),
        checkpoint: last.ok_or("no iterations were run")?,
        seconds: started.elapsed().as_secs_f64(),
    })
}
