//! Margolis et al.'s teacher–student policy (paper 002, Section III-B) and
//! command-grid evaluation (Section IV):
//! - the encoder's and the adaptation module's shapes;
//! - the student's regression reaches a latent that its history
//!   determines, and cannot reach one that the history does not;
//! - teacher and student checkpoints round-trip, and a checkpoint of one
//!   kind is refused by the other;
//! - end to end on the CLI: a teacher run, `--student-of` it, a resumed
//!   student run equal to an uninterrupted one, play, eval and
//!   `eval --command-grid` with its heatmap, and clear errors for wrong
//!   pairings;
//! - the command area of a crafted error grid.

mod common;

use std::path::{Path, PathBuf};

use burn::tensor::{Bool, Device, Distribution, Tensor};
use common::{metrics, pronk, rng_lock};
use pronk::cli::command_grid::{command_area, GridCell};
use pronk::learn::{checkpoint, Environment, Hidden, PolicyKind, PpoConfig, Trainer};
use pronk::task::{EpisodeLog, PolicyLayout, StepResult};

/// Envs whose policy observation is `[history (6) | x_t (3) | d_t (2)]`,
/// all drawn afresh every step: with `informative`, `d_t` is a fixed
/// nonlinear function of the history's first two columns; without, it is
/// drawn independently of it.
struct HiddenParameter {
    n: usize,
    informative: bool,
    obs: Tensor<2>,
    d: Device,
}

const LAYOUT: PolicyLayout = PolicyLayout {
    history: 6,
    frame: 3,
    privileged: 2,
};

impl HiddenParameter {
    fn new(n: usize, informative: bool) -> Self {
        let d = Device::flex();
        let mut e = Self {
            n,
            informative,
            obs: Tensor::zeros([n, LAYOUT.width()], &d),
            d,
        };
        e.draw();
        e
    }

    fn draw(&mut self) {
        let u =
            |w: usize| Tensor::<2>::random([self.n, w], Distribution::Uniform(-1.0, 1.0), &self.d);
        let history = u(LAYOUT.history);
        let frame = u(LAYOUT.frame);
        let priv_ = if self.informative {
            let h = history.clone().narrow(1, 0, 2);
            (h.clone().mul_scalar(2.0)).tanh() + h.narrow(1, 1, 1).square().expand([self.n, 2])
        } else {
            u(LAYOUT.privileged)
        };
        self.obs = Tensor::cat(vec![history, frame, priv_], 1);
    }
}

impl Environment for HiddenParameter {
    fn num_envs(&self) -> usize {
        self.n
    }
    fn num_obs(&self) -> usize {
        LAYOUT.width()
    }
    fn num_critic_obs(&self) -> usize {
        LAYOUT.width()
    }
    fn num_actions(&self) -> usize {
        2
    }
    fn policy_layout(&self) -> PolicyLayout {
        LAYOUT
    }
    fn device(&self) -> Device {
        self.d.clone()
    }
    fn reset(&mut self) -> (Tensor<2>, Tensor<2>) {
        self.draw();
        (self.obs.clone(), self.obs.clone())
    }
    fn step(&mut self, actions: Tensor<2>) -> StepResult {
        let rewards = actions.square().sum_dim(1).reshape([self.n]).neg();
        self.draw();
        StepResult {
            obs: self.obs.clone(),
            critic_obs: self.obs.clone(),
            rewards,
            terminated: Tensor::<1, Bool>::full([self.n], false, &self.d),
            timed_out: Tensor::<1, Bool>::full([self.n], false, &self.d),
            reward_terms: vec![],
        }
    }
    fn take_episode_log(&mut self) -> EpisodeLog {
        EpisodeLog::default()
    }
    fn snapshot(&self) -> Vec<Tensor<2>> {
        vec![self.obs.clone()]
    }
    fn restore(&mut self, mut v: Vec<Tensor<2>>) -> Result<(), String> {
        self.obs = v.pop().ok_or("empty")?;
        Ok(())
    }
}

fn config(policy: PolicyKind) -> PpoConfig {
    PpoConfig {
        num_steps_per_env: 8,
        num_learning_epochs: 4,
        num_mini_batches: 4,
        actor_hidden_dims: vec![16],
        critic_hidden_dims: vec![16],
        encoder_hidden_dims: vec![16],
        latent_dim: 4,
        adaptation_hidden_dims: vec![64, 64],
        policy,
        ..PpoConfig::default()
    }
}

fn host(t: Tensor<2>) -> Vec<f32> {
    t.into_data().convert::<f32>().try_to_vec::<f32>().unwrap()
}

#[test]
fn encoder_and_adaptation_module_have_the_papers_shapes() {
    let _rng = rng_lock();
    let d = Device::flex();
    for kind in [PolicyKind::Teacher, PolicyKind::Student] {
        let model = config(kind).networks(LAYOUT, 11, 2, &d);
        assert_eq!(model.policy_kind(), kind);
        let l = model.latent.as_ref().expect("a latent input");
        let obs = Tensor::<2>::random([5, LAYOUT.width()], Distribution::Uniform(-1.0, 1.0), &d);
        assert_eq!(l.encoded(&obs).dims(), [5, 4], "z_t = g_d(d_t)");
        assert_eq!(l.latent(&obs).dims(), [5, 4]);
        assert_eq!(l.body_input(obs.clone()).dims(), [5, 3 + 4], "[x_t, z_t]");
        let mean = model.act_inference(obs.clone(), &mut Hidden::default());
        assert_eq!(mean.dims(), [5, 2]);
        // The teacher's actions depend on d_t and not on the history; the
        // student's on the history and not on d_t.
        let changed = |cols: std::ops::Range<usize>| {
            let bump = obs.clone().slice_assign(
                [0..5, cols.clone()],
                obs.clone()
                    .narrow(1, cols.start, cols.len())
                    .add_scalar(0.5),
            );
            let other = model.act_inference(bump, &mut Hidden::default());
            host(mean.clone()) != host(other)
        };
        let student = kind == PolicyKind::Student;
        assert_eq!(changed(0..6), student, "{kind:?}: history");
        assert_eq!(changed(9..11), !student, "{kind:?}: d_t");
        assert!(changed(6..9), "{kind:?}: x_t");
    }
    let l = config(PolicyKind::Student)
        .networks(LAYOUT, 11, 2, &d)
        .latent
        .unwrap();
    assert!(l.adaptation.is_some());
    assert!(PolicyKind::Student
        .check_layout(&PolicyLayout {
            history: 0,
            ..LAYOUT
        })
        .unwrap_err()
        .contains("history_length"));
    assert!(PolicyKind::Teacher
        .check_layout(&PolicyLayout::plain(9))
        .unwrap_err()
        .contains("privileged_policy"));
}

/// The adaptation loss after 40 student iterations as a fraction of the
/// first one's.
fn adaptation_progress(informative: bool) -> (f32, f32) {
    let env = HiddenParameter::new(256, informative);
    let mut t = Trainer::new(env, &config(PolicyKind::Student), 5);
    let body = host(t.ppo.inference().log_std_row());
    let first = t.iterate().update.adaptation_loss;
    let mut last = first;
    for _ in 0..40 {
        last = t.iterate().update.adaptation_loss;
    }
    assert_eq!(host(t.ppo.inference().log_std_row()), body, "noise frozen");
    (first, last / first)
}

/// With the latent a function of the history, the regression takes the
/// loss below 5 % of its start; with a history that says nothing about
/// `d_t`, it cannot get below a third of it (the target's variance stays).
#[test]
fn student_regression_recovers_a_latent_the_history_determines() {
    let _rng = rng_lock();
    let (first, informative) = adaptation_progress(true);
    assert!(first > 1e-3, "a target to learn: first loss {first}");
    assert!(
        informative < 0.05,
        "informative history: loss ratio {informative}"
    );
    let (_, blind) = adaptation_progress(false);
    assert!(blind > 0.33, "history-blind: loss ratio {blind}");
}

fn scratch(name: &str) -> PathBuf {
    let p = std::env::temp_dir().join(format!("pronk_ts_{}_{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&p);
    p
}

/// Teacher and student checkpoints give back the same actions, and a
/// checkpoint is refused by a learner of the other kind.
#[test]
fn teacher_and_student_checkpoints_round_trip_and_refuse_each_other() {
    let _rng = rng_lock();
    let probe = HiddenParameter::new(8, true).obs;
    let mut saved = Vec::new();
    for kind in [PolicyKind::Teacher, PolicyKind::Student] {
        let mut a = Trainer::new(HiddenParameter::new(32, true), &config(kind), 3);
        a.iterate();
        let dir = scratch(kind.name());
        let ck = checkpoint::save(&dir, &a.ppo, &a.checkpoint_state(), &a.snapshot()).unwrap();
        let mut b = Trainer::new(HiddenParameter::new(32, true), &config(kind), 4);
        let sizes = b.sizes();
        checkpoint::load(&ck, &mut b.ppo, sizes).unwrap();
        let act = |t: &Trainer<HiddenParameter>| {
            host(
                t.ppo
                    .inference()
                    .act_inference(probe.clone(), &mut Hidden::default()),
            )
        };
        assert_eq!(act(&a), act(&b), "{kind:?} after loading");
        saved.push((kind, ck, dir));
    }
    for (i, (kind, ck, _)) in saved.iter().enumerate() {
        let (other, _, _) = &saved[1 - i];
        let mut b = Trainer::new(HiddenParameter::new(32, true), &config(*other), 4);
        let sizes = b.sizes();
        let e = checkpoint::load(ck, &mut b.ppo, sizes).unwrap_err();
        assert!(
            e.contains(&format!("holds a {} policy", kind.name())) && e.contains("ppo.policy"),
            "{e}"
        );
    }
    for (_, _, dir) in saved {
        let _ = std::fs::remove_dir_all(dir);
    }
}

const TINY_TEACHER: &str = r#"
robot = "mini_cheetah"
num_envs = 6
seed = 3

[command_curriculum]
enabled = true
vx_range = [-0.5, 0.5]
wz_range = [-0.5, 0.5]
initial_vx = [-0.5, 0.5]
initial_wz = [-0.5, 0.5]

[commands]
heading_command = false
lin_vel_y = [0.0, 0.0]
resampling_time = 20.0

[observations]
preset = "margolis"
privileged = true
privileged_policy = true

[randomization]
friction = [0.5, 1.25]
motor_strength = [0.9, 1.1]
payload_mass = [0.0, 2.0]

[ppo]
policy = "teacher"
num_steps_per_env = 4
num_learning_epochs = 2
num_mini_batches = 2
actor_hidden_dims = [16]
critic_hidden_dims = [16]
encoder_hidden_dims = [8]
latent_dim = 4
adaptation_hidden_dims = [16]
adaptation_history = 3

[runner]
max_iterations = 2
save_interval = 1
"#;

#[test]
fn student_of_a_teacher_run_trains_resumes_exactly_and_evaluates() {
    let base = scratch("cli");
    std::fs::create_dir_all(&base).unwrap();
    let cfg = base.join("teacher.toml");
    std::fs::write(&cfg, TINY_TEACHER).unwrap();
    let s = |p: &Path| p.to_str().unwrap().to_string();
    let teacher = base.join("teacher");
    let (code, _, err) = pronk(&[
        "train",
        "--config",
        &s(&cfg),
        "--device",
        "cpu",
        "--run-dir",
        &s(&teacher),
        "--quiet",
    ]);
    assert_eq!(code, 0, "{err}");
    let student = |dir: &Path, its: &str| {
        pronk(&[
            "train",
            "--student-of",
            &s(&teacher),
            "--device",
            "cpu",
            "--iterations",
            its,
            "--run-dir",
            &s(dir),
            "--quiet",
        ])
    };
    let (whole, part) = (base.join("whole"), base.join("part"));
    let (code, _, err) = student(&whole, "4");
    assert_eq!(code, 0, "{err}");
    let (code, _, err) = student(&part, "2");
    assert_eq!(code, 0, "{err}");
    let (code, _, err) = pronk(&[
        "train",
        "--resume",
        &s(&part),
        "--iterations",
        "4",
        "--device",
        "cpu",
        "--quiet",
    ]);
    assert_eq!(code, 0, "{err}");
    assert_eq!(
        metrics(&whole),
        metrics(&part),
        "resumed student = uninterrupted"
    );
    let m = metrics(&whole);
    assert_eq!(m.len(), 5);
    let header: Vec<&str> = m[0].split(',').collect();
    let loss_col = header.iter().position(|h| *h == "adaptation_loss").unwrap();
    let losses: Vec<f32> = m[1..]
        .iter()
        .map(|l| l.split(',').nth(loss_col).unwrap().parse().unwrap())
        .collect();
    assert!(
        losses.iter().all(|x| x.is_finite() && *x >= 0.0),
        "{losses:?}"
    );
    let toml = std::fs::read_to_string(whole.join("config.toml")).unwrap();
    assert!(
        toml.contains("policy = \"student\"") && toml.contains("history_length = 4"),
        "{toml}"
    );
    assert!(std::fs::read_to_string(whole.join("teacher.txt"))
        .unwrap()
        .contains("model_000002"));

    // Wrong pairings: a student of a student, a student with another latent.
    let (code, _, err) = pronk(&[
        "train",
        "--student-of",
        &s(&whole),
        "--device",
        "cpu",
        "--run-dir",
        &s(&base.join("x")),
    ]);
    assert_eq!(code, 1);
    assert!(
        err.contains("needs a teacher run") && err.contains("student run"),
        "{err}"
    );
    let (code, _, err) = pronk(&[
        "train",
        "--student-of",
        &s(&teacher),
        "--set",
        "ppo.latent_dim=2",
        "--device",
        "cpu",
        "--run-dir",
        &s(&base.join("x")),
    ]);
    assert_eq!(code, 1);
    assert!(err.contains("ppo.latent_dim"), "{err}");
    assert!(
        !base.join("x").exists(),
        "nothing written for a refused run"
    );

    // Play, eval and the command grid on both kinds.
    for run in [&teacher, &whole] {
        let (code, out, err) = pronk(&[
            "play",
            "--run",
            &s(run),
            "--device",
            "cpu",
            "--seconds",
            "0.5",
        ]);
        assert_eq!(code, 0, "{err}");
        assert!(out.contains("cmd m/s"), "{out}");
        let (code, _, err) = pronk(&[
            "eval",
            "--run",
            &s(run),
            "--device",
            "cpu",
            "--seconds",
            "0.5",
            "--trials",
            "1",
        ]);
        assert_eq!(code, 0, "{err}");
    }
    let svg = base.join("grid.svg");
    let (code, out, err) = pronk(&[
        "eval",
        "--run",
        &s(&whole),
        "--device",
        "cpu",
        "--command-grid",
        "--trials",
        "2",
        "--seconds",
        "1.5",
        "--heatmap",
        &s(&svg),
    ]);
    assert_eq!(code, 0, "{err}");
    let r: serde_json::Value = serde_json::from_str(&out).unwrap();
    let cells = r["cells"].as_array().unwrap();
    assert_eq!(cells.len(), 2 * 2, "the curriculum's 2 x 2 cells of 0.5");
    assert_eq!(r["thresholds"].as_array().unwrap().len(), 20);
    let area: Vec<f64> = r["command_area"]
        .as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_f64().unwrap())
        .collect();
    assert!(
        area.windows(2).all(|w| w[0] <= w[1]) && area[19] <= 1.0,
        "{area:?}"
    );
    let text = std::fs::read_to_string(&svg).unwrap();
    assert!(
        text.contains("commanded v_x (m/s)")
            && text.contains("commanded ω_z (rad/s)")
            && text.matches("<rect x=").count() >= 4
    );
    let (code, _, err) = pronk(&[
        "eval",
        "--run",
        &s(&whole),
        "--device",
        "cpu",
        "--command-grid",
        "--heatmap",
        &s(&svg),
    ]);
    assert_eq!(code, 1, "an existing heatmap is not overwritten");
    assert!(err.contains("grid.svg"), "{err}");
    let jpg = base.join("grid.jpg");
    let (code, _, err) = pronk(&[
        "eval",
        "--run",
        &s(&whole),
        "--device",
        "cpu",
        "--command-grid",
        "--heatmap",
        &s(&jpg),
    ]);
    assert_eq!(code, 1, "a heatmap format pronk cannot write is refused");
    assert!(err.contains("grid.jpg") && err.contains(".png"), "{err}");
    let _ = std::fs::remove_dir_all(&base);
}

#[test]
fn command_area_counts_cells_within_each_threshold() {
    let cell = |vx_error, wz_error, fall_rate| GridCell {
        vx: 0.0,
        wz: 0.0,
        vx_error,
        wz_error,
        fall_rate,
    };
    let cells = [
        cell(0.05, 0.02, 0.0),
        cell(0.1, 0.3, 0.0),
        cell(0.5, 0.1, 0.0),
        cell(0.0, 0.0, 0.5),
    ];
    // 0.5 × 0.5 cells: 0.25 each; a cell counts at max(e_vx, e_ωz) <= τ and
    // never after a fall.
    let a = command_area(&cells, 0.5, &[0.01, 0.05, 0.3, 0.5, 10.0]);
    assert_eq!(a, vec![0.0, 0.25, 0.5, 0.75, 0.75]);
}
