//! Checkpoints survive what kills runs: `pronk train` killed with SIGKILL
//! at random moments (some during a checkpoint write) always resumes from
//! its newest checkpoint, and the resumed run is the uninterrupted one
//! (its metrics identical, the CPU path being deterministic); a disk that fills during a
//! checkpoint write (a small tmpfs) stops the run with an error that says
//! so and leaves the previous checkpoint intact and loadable.
//! `PRONK_KILL_TRIALS` sets the number of kills (default 8).

mod common;

use common::{metrics, pronk};

use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::Instant;

use pronk::rng::Rng;

/// A small run that checkpoints every iteration.
const SMALL: &str = r#"
robot = "a1"
num_envs = 16
seed = 3

[ppo]
num_steps_per_env = 8
num_learning_epochs = 1
num_mini_batches = 2
actor_hidden_dims = [32, 32]
critic_hidden_dims = [32, 32]

[runner]
max_iterations = 100
save_interval = 1
"#;

fn scratch(name: &str) -> PathBuf {
    let p = std::env::temp_dir().join(format!("pronk_ckpt_{}_{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&p);
    p
}

fn checkpoints(run: &Path) -> Vec<String> {
    let mut v: Vec<String> = std::fs::read_dir(run.join("checkpoints"))
        .map(|d| {
            d.filter_map(|e| e.ok())
                .map(|e| e.file_name().to_string_lossy().into_owned())
                .collect()
        })
        .unwrap_or_default();
    v.sort();
    v
}

/// The iteration of the newest complete checkpoint (0: none yet).
fn newest(run: &Path) -> usize {
    checkpoints(run)
        .iter()
        .filter_map(|n| n.strip_prefix("model_")?.parse().ok())
        .max()
        .unwrap_or(0)
}

fn train(cfg: &Path, run: &Path) -> Command {
    let mut c = Command::new(env!("CARGO_BIN_EXE_pronk"));
    c.args(["train", "--device", "cpu", "--quiet", "--config"])
        .arg(cfg)
        .arg("--run-dir")
        .arg(run)
        .stdout(Stdio::null())
        .stderr(Stdio::null());
    c
}

#[test]
fn runs_killed_at_random_moments_resume_to_the_uninterrupted_run() {
    let trials: usize = std::env::var("PRONK_KILL_TRIALS")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(8);
    let cfg = scratch("kill.toml");
    std::fs::write(&cfg, SMALL).unwrap();
    // The uninterrupted run: its metrics, and how long a run takes.
    let reference = scratch("kill_reference");
    let t0 = Instant::now();
    assert!(train(&cfg, &reference).status().unwrap().success());
    let whole = t0.elapsed();
    let expected = metrics(&reference);
    let mut rng = Rng::new(21);
    let (mut resumed, mut before_first, mut mid_write, mut finished) = (0, 0, 0, 0);
    for trial in 0..trials {
        let run = scratch(&format!("kill_{trial}"));
        let mut child = train(&cfg, &run).spawn().unwrap();
        // A random moment of the run, start-up and checkpoint writes
        // included, placed by the run's own progress rather than by a clock
        // (the machine's load changes how long a run takes): wait for the
        // checkpoint of a random iteration (0: none, the kill lands in
        // start-up), then up to one iteration's time more.
        let after = (rng.next_u64() % 90) as usize;
        let iteration = whole / 100;
        let delay = iteration.mul_f64((rng.next_u64() % 1000) as f64 / 1000.0);
        while newest(&run) < after && child.try_wait().unwrap().is_none() {
            std::thread::sleep(std::time::Duration::from_millis(1));
        }
        std::thread::sleep(delay);
        if child.try_wait().unwrap().is_some() {
            finished += 1;
            let _ = std::fs::remove_dir_all(&run);
            continue;
        }
        child.kill().unwrap(); // SIGKILL
        child.wait().unwrap();
        let names = checkpoints(&run);
        if names.iter().any(|n| n.ends_with(".tmp")) {
            mid_write += 1;
        }
        if !names.iter().any(|n| !n.ends_with(".tmp")) {
            before_first += 1;
            let _ = std::fs::remove_dir_all(&run);
            continue;
        }
        let (code, out, err) = pronk(&[
            "train",
            "--device",
            "cpu",
            "--quiet",
            "--resume",
            run.to_str().unwrap(),
        ]);
        assert_eq!(
            code, 0,
            "trial {trial} (killed {delay:?} after checkpoint {after}): {out}{err}"
        );
        // Resumed from whatever the kill left, the run is the uninterrupted one.
        assert_eq!(
            metrics(&run),
            expected,
            "trial {trial} (killed {delay:?} after checkpoint {after}, checkpoints {names:?})"
        );
        resumed += 1;
        let _ = std::fs::remove_dir_all(&run);
    }
    eprintln!(
        "{trials} trials: {resumed} killed and resumed to the uninterrupted run, {before_first} \
         killed before the first checkpoint, {mid_write} killed during a checkpoint write (a .tmp \
         left behind), {finished} finished before their kill"
    );
    assert!(
        resumed * 2 > trials,
        "too few kills landed after a checkpoint: {resumed} of {trials}"
    );
}

/// Whether this process may mount a tmpfs (root), or must
/// (`PRONK_REQUIRE_TMPFS=1`, as `.ci/run` sets).
fn can_mount() -> bool {
    let root = Command::new("id")
        .arg("-u")
        .output()
        .is_ok_and(|o| String::from_utf8_lossy(&o.stdout).trim() == "0");
    let required = std::env::var("PRONK_REQUIRE_TMPFS").is_ok_and(|v| v == "1");
    if !root && !required {
        eprintln!(
            "skipped: mounting a tmpfs needs root (PRONK_REQUIRE_TMPFS=1 makes this a failure)"
        );
    }
    root || required
}

fn du_bytes(dir: &Path) -> u64 {
    let out = Command::new("du").args(["-sb"]).arg(dir).output().unwrap();
    String::from_utf8_lossy(&out.stdout)
        .split_whitespace()
        .next()
        .unwrap()
        .parse()
        .unwrap()
}

#[test]
fn a_full_disk_during_a_checkpoint_write_keeps_the_previous_one() {
    if !can_mount() {
        return;
    }
    let cfg = scratch("full.toml");
    std::fs::write(&cfg, SMALL).unwrap();
    let run = scratch("full_run");
    let (code, out, err) = pronk(&[
        "train",
        "--device",
        "cpu",
        "--quiet",
        "--iterations",
        "2",
        "--config",
        cfg.to_str().unwrap(),
        "--run-dir",
        run.to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{out}{err}");
    let one = du_bytes(&run.join("checkpoints/model_000002"));
    // A tmpfs holding the run with room for less than one more checkpoint.
    let mnt = scratch("tmpfs");
    std::fs::create_dir_all(&mnt).unwrap();
    let pages = (du_bytes(&run) + 16 * 4096 + one / 2).div_ceil(4096);
    let st = Command::new("mount")
        .args([
            "-t",
            "tmpfs",
            "-o",
            &format!("size={}", pages * 4096),
            "tmpfs",
        ])
        .arg(&mnt)
        .status()
        .unwrap();
    assert!(st.success(), "mount -t tmpfs failed");
    let full = mnt.join("run");
    let cp = Command::new("cp")
        .arg("-a")
        .arg(&run)
        .arg(&full)
        .status()
        .unwrap();
    let (code, out, err) = pronk(&[
        "train",
        "--device",
        "cpu",
        "--quiet",
        "--iterations",
        "10",
        "--resume",
        full.to_str().unwrap(),
    ]);
    let names = checkpoints(&full);
    let replay = scratch("replay");
    let _ = Command::new("cp")
        .arg("-a")
        .arg(&full)
        .arg(&replay)
        .status();
    let _ = Command::new("umount").arg(&mnt).status();
    assert!(cp.success(), "copying the run into the tmpfs failed");
    assert_ne!(code, 0, "the run should stop on a full disk: {out}{err}");
    assert!(
        err.contains("No space left on device") && err.contains("is intact"),
        "{err}"
    );
    assert_eq!(err.trim_end().lines().count(), 1, "{err}");
    assert!(
        names.iter().all(|n| !n.ends_with(".tmp")),
        "partial copy left: {names:?}"
    );
    // The newest checkpoint left behind loads and the run resumes from it.
    let newest = names.last().unwrap().clone();
    assert!(newest.as_str() >= "model_000002", "{names:?}");
    let (code, out, err) = pronk(&[
        "train",
        "--device",
        "cpu",
        "--quiet",
        "--iterations",
        "12",
        "--resume",
        replay.to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "resuming the copy from {newest}: {out}{err}");
}
