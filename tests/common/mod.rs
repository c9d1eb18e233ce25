//! Helpers shared by the integration tests.
#![allow(dead_code)]

use std::path::PathBuf;

use glam::{Quat, Vec3};
use pronk::model::{Robot, RobotModel};
use pronk::physics::RobotState;
use pronk::rng::Rng;
use pronk::spatial::Motion;

/// The robots shipped in robots/.
pub const SHIPPED: [&str; 4] = ["a1", "go1", "go2", "mini_cheetah"];

/// `../shared` beside the repository, or `None` (with a printed notice) when
/// it is absent.
pub fn shared_dir() -> Option<PathBuf> {
    let p = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../shared");
    if p.is_dir() {
        Some(p)
    } else {
        println!(
            "NOTICE: {} is absent; skipping the checks that read it",
            p.display()
        );
        None
    }
}

/// Load a shipped robot by name.
pub fn shipped(name: &str) -> Robot {
    Robot::load(name).unwrap_or_else(|e| panic!("loading {name}: {e}"))
}

/// Load a robot from `../shared/robots/<rel>`, if shared/ exists.
pub fn shared_robot(rel: &str) -> Option<Robot> {
    let p = shared_dir()?.join("robots").join(rel);
    Some(Robot::load(p.to_str().unwrap()).unwrap_or_else(|e| panic!("loading {rel}: {e}")))
}

/// A random state: base anywhere near the origin with any orientation,
/// joints within ±1 rad, velocities within ±2 (rad/s, m/s).
pub fn random_state(model: &RobotModel, rng: &mut Rng) -> RobotState {
    let mut v3 = |s: f32| Vec3::new(rng.range(-s, s), rng.range(-s, s), rng.range(-s, s));
    let base_pos = v3(1.0);
    let axis = v3(1.0).normalize_or(Vec3::Z);
    let ang = v3(2.0);
    let lin = v3(2.0);
    let angle = rng.range(-3.0, 3.0);
    let n = model.num_joints();
    RobotState {
        base_pos,
        base_quat: Quat::from_axis_angle(axis, angle),
        base_vel: Motion::new(ang, lin),
        q: (0..n).map(|_| rng.range(-1.0, 1.0)).collect(),
        qd: (0..n).map(|_| rng.range(-2.0, 2.0)).collect(),
    }
}

/// Largest absolute difference, relative to `1 + |b|`.
pub fn max_rel_err(a: &[f32], b: &[f32]) -> f32 {
    assert_eq!(a.len(), b.len());
    a.iter()
        .zip(b)
        .map(|(x, y)| (x - y).abs() / (1.0 + y.abs()))
        .fold(0.0, f32::max)
}

/// The lavapipe device, or `None` with a printed notice where there is no
/// adapter; with `PRONK_REQUIRE_GPU=1` a missing adapter fails the test.
pub fn lavapipe_or_skip() -> Option<burn::tensor::Device> {
    match pronk::gpu::lavapipe_device() {
        Ok(d) => Some(d),
        Err(e) if std::env::var("PRONK_REQUIRE_GPU").as_deref() == Ok("1") => {
            panic!("PRONK_REQUIRE_GPU=1 but the WGSL path cannot run: {e}")
        }
        Err(e) => {
            println!("NOTICE: skipping the WGSL check: {e}");
            None
        }
    }
}

/// Serialises the tests of one binary that use the shared wgpu device
/// (concurrent submissions from several test threads slow lavapipe down by
/// two orders of magnitude).
pub fn gpu_lock() -> std::sync::MutexGuard<'static, ()> {
    static LOCK: std::sync::Mutex<()> = std::sync::Mutex::new(());
    LOCK.lock().unwrap_or_else(|e| e.into_inner())
}

/// Serialises the tests of one binary that draw from Burn's random number
/// generator, which is one per process (flex keeps it in a global): a test
/// that seeds it and expects a reproducible sequence fails when another
/// test thread draws in between. Take it first, before [`gpu_lock`].
pub fn rng_lock() -> std::sync::MutexGuard<'static, ()> {
    static LOCK: std::sync::Mutex<()> = std::sync::Mutex::new(());
    LOCK.lock().unwrap_or_else(|e| e.into_inner())
}

/// Run the `pronk` binary with `args`: (exit code, stdout, stderr).
pub fn pronk(args: &[&str]) -> (i32, String, String) {
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_pronk"))
        .args(args)
        .output()
        .expect("run pronk");
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&out.stdout).into(),
        String::from_utf8_lossy(&out.stderr).into(),
    )
}

/// A run's `metrics.csv` lines without the wall-clock columns (3–5), for
/// comparing runs that should be identical.
pub fn metrics(run: &std::path::Path) -> Vec<String> {
    let text = std::fs::read_to_string(run.join("metrics.csv")).unwrap();
    text.lines()
        .map(|l| {
            let f: Vec<&str> = l.split(',').collect();
            [&f[..2], &f[5..]].concat().join(",")
        })
        .collect()
}

/// `v` is what the JSON Schema `schema` describes, in the subset
/// Foxglove's JSON Schema parser reads: an object names every field it
/// has, an array its items' schema. Panics naming the path otherwise.
pub fn conforms(v: &serde_json::Value, schema: &serde_json::Value, path: &str) {
    match schema["type"]
        .as_str()
        .unwrap_or_else(|| panic!("{path}: no type"))
    {
        "object" => {
            let props = schema["properties"]
                .as_object()
                .unwrap_or_else(|| panic!("{path}: an object schema without properties"));
            for (k, x) in v
                .as_object()
                .unwrap_or_else(|| panic!("{path}: not an object"))
            {
                let p = props
                    .get(k)
                    .unwrap_or_else(|| panic!("{path}.{k}: not in the schema"));
                conforms(x, p, &format!("{path}.{k}"));
            }
        }
        "array" => {
            let items = &schema["items"];
            assert!(items.is_object(), "{path}: an array schema without items");
            for (i, x) in v
                .as_array()
                .unwrap_or_else(|| panic!("{path}: not an array"))
                .iter()
                .enumerate()
            {
                conforms(x, items, &format!("{path}[{i}]"));
            }
        }
        "number" => assert!(v.is_number(), "{path}: {v} is not a number"),
        "integer" => assert!(v.is_i64() || v.is_u64(), "{path}: {v} is not an integer"),
        "string" => assert!(v.is_string(), "{path}: {v} is not a string"),
        "boolean" => assert!(v.is_boolean(), "{path}: {v} is not a boolean"),
        t => panic!("{path}: type {t}"),
    }
}
