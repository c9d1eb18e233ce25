//! `pronk soak` finds every injected fault contained: on the CPU stepper
//! 10⁶ env steps (1000 envs on legged_gym's terrain grid with pushes,
//! randomised dynamics and 4 faults per 10 policy steps), and on the WGSL
//! stepper on lavapipe a smaller run; each env is compared bit for bit with
//! a fault-free twin, so "contained" means no other env changed by a
//! single bit. The CLI exits 1 and says so when a fault is not contained.

mod common;

use common::{gpu_lock, lavapipe_or_skip, pronk};
use pronk::bench::soak::{run, SoakReport, SoakRun};
use pronk::gpu::DeviceArg;
use pronk::terrain::TerrainPreset;

fn soak(envs: usize, env_steps: u64, device: DeviceArg) -> SoakReport {
    run(&SoakRun {
        robot: "a1".into(),
        envs,
        env_steps,
        device,
        seed: 7,
        terrain: TerrainPreset::Grid,
        check_every: 10,
        faults_per_check: 4,
    })
    .unwrap()
}

fn assert_contained(r: &SoakReport) {
    let k = &r.faults_by_kind;
    assert!(
        k.nan_target > 0 && k.absurd_target > 0 && k.poisoned_param > 0,
        "every kind injected: {r:?}"
    );
    assert_eq!(r.flagged + r.absorbed, r.faults_injected, "{r:?}");
    assert!(r.flagged > 0, "NaN targets are flagged: {r:?}");
    assert!(r.pushes > 0 && r.resets > 0, "{r:?}");
    assert_eq!(r.uncontained, 0, "{r:?}");
}

#[test]
fn a_million_cpu_env_steps_contain_every_fault() {
    let r = soak(1000, 1_000_000, DeviceArg::Cpu);
    eprintln!("{}", pronk::bench::soak::report_text(&r));
    assert!(r.env_steps >= 1_000_000);
    assert_contained(&r);
}

#[test]
fn lavapipe_contains_every_fault() {
    let Some(_) = lavapipe_or_skip() else {
        return;
    };
    let _g = gpu_lock();
    let r = soak(64, 64 * 100, DeviceArg::Lavapipe);
    eprintln!("{}", pronk::bench::soak::report_text(&r));
    assert_contained(&r);
}

#[test]
fn the_cli_reports_and_refuses_bad_arguments() {
    let (code, out, err) = pronk(&[
        "soak",
        "--envs",
        "8",
        "--steps",
        "800",
        "--device",
        "cpu",
        "--terrain",
        "rough",
    ]);
    assert_eq!(code, 0, "{out}{err}");
    assert!(out.trim_end().ends_with("uncontained faults: 0"), "{out}");
    for (flag, value) in [("--envs", "0"), ("--steps", "0"), ("--check-every", "0")] {
        let (code, _, err) = pronk(&["soak", "--device", "cpu", flag, value]);
        assert_eq!(code, 1, "{flag} {value}");
        assert!(err.contains(flag), "{flag}: {err}");
    }
}
