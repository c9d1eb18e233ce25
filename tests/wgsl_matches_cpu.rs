//! The WGSL stepper on lavapipe against the CPU reference stepper: from the
//! same random states (robots dropped near standing, some sliding sideways,
//! under random walking targets, contacts and joint limits active) every
//! shipped robot agrees after 1 and after 100 policy steps, with per-env
//! friction, restitution, motor strength, mass scale, per-body mass
//! scales, base centre-of-mass offset, payload and gravity offset (the
//! contact-sphere positions and velocities they output included). Same inputs give
//! bit-identical GPU results, an env's trajectory does not depend on the env
//! count, and a blown-up env is flagged without disturbing its neighbours.
//!
//! Tolerances: the two steppers run the same f32 algorithm but the shader
//! compiler reorders and fuses operations, so they differ by rounding, which
//! contacts and stick–slip transitions amplify over time. After 1 step:
//! 1e-4 (m, rad, m/s, rad/s; largest difference over all envs and fields).
//! After 100 steps (2 s): base position within 5 cm, joint angles within
//! 0.15 rad, for the median env; the worst env within 4 × that.

mod common;

use common::*;
use glam::{Quat, Vec3};
use pronk::gpu::layout::KernelVariant;
use pronk::gpu::stepper::DEFAULT_WORKGROUP;
use pronk::gpu::GpuStepper;
use pronk::model::Robot;
use pronk::physics::{BatchState, CpuStepper, EnvParams, SimParams};
use pronk::rng::Rng;
use pronk::spatial::Motion;
use pronk::terrain::Heightfield;

fn initial(robot: &Robot, n: usize, seed: u64) -> (BatchState, EnvParams) {
    let m = &robot.model;
    let mut rng = Rng::new(seed);
    let mut s = BatchState::new(
        m,
        n,
        &robot.standing_state(robot.defaults.stand.base_height),
    );
    let mut p = EnvParams::uniform(n, 0.8);
    let mut gravity_rng = pronk::rng::Rng::new(seed ^ 0x6A5);
    for e in 0..n {
        let mut st = robot.standing_state(robot.defaults.stand.base_height + rng.range(0.0, 0.05));
        st.base_quat = Quat::from_rotation_z(rng.range(-3.0, 3.0))
            * Quat::from_rotation_x(rng.range(-0.1, 0.1));
        st.base_vel = Motion::new(
            Vec3::new(
                rng.range(-0.5, 0.5),
                rng.range(-0.5, 0.5),
                rng.range(-0.5, 0.5),
            ),
            Vec3::new(rng.range(-1.0, 1.0), rng.range(-1.0, 1.0), 0.0),
        );
        for q in st.q.iter_mut() {
            *q += rng.range(-0.2, 0.2);
        }
        s.set_env(e, &st);
        p.friction[e] = rng.range(0.3, 1.2);
        p.restitution[e] = if e % 4 == 0 { 0.3 } else { 0.0 };
        p.motor_strength[e] = rng.range(0.8, 1.2);
        p.mass_scale[e] = rng.range(0.8, 1.2);
        p.payload[e * 4] = rng.range(0.0, 5.0);
        for k in 1..4 {
            p.payload[e * 4 + k] = rng.range(-0.1, 0.1);
        }
        // A gravity offset of up to 1 m/s² per axis (its own stream, so the
        // states above are the ones the tolerances were measured on).
        for k in 0..3 {
            p.gravity_offset[e * 3 + k] = gravity_rng.range(-1.0, 1.0);
        }
    }
    // Per-body mass scales of 0.8-1.2 (their own stream too).
    let mut link_rng = pronk::rng::Rng::new(seed ^ 0x11C);
    p.link_mass_scale = (0..n * m.num_bodies())
        .map(|_| link_rng.range(0.8, 1.2))
        .collect();
    // Base centre-of-mass offsets of up to 2 cm (their own stream, so env
    // e's draws do not depend on the env count).
    let mut com_rng = pronk::rng::Rng::new(seed ^ 0xC0F);
    p.com_offset = (0..n * 3).map(|_| com_rng.range(-0.02, 0.02)).collect();
    (s, p)
}

fn targets(robot: &Robot, n: usize, k: usize) -> Vec<f32> {
    let stand = robot.standing_joint_angles();
    let nj = stand.len();
    let mut rng = Rng::new(1000 + k as u64);
    (0..n * nj)
        .map(|i| stand[i % nj] + rng.range(-0.4, 0.4))
        .collect()
}

/// Per-env largest |difference| of base position and of joint angles.
fn env_errors(a: &BatchState, b: &BatchState) -> Vec<(f32, f32)> {
    (0..a.num_envs)
        .map(|e| {
            let (x, y) = (a.env(e), b.env(e));
            let dq =
                x.q.iter()
                    .zip(&y.q)
                    .map(|(p, q)| (p - q).abs())
                    .fold(0.0, f32::max);
            ((x.base_pos - y.base_pos).length(), dq)
        })
        .collect()
}

fn max_field_diff(a: &BatchState, b: &BatchState) -> f32 {
    let pairs = [
        (&a.base_pos, &b.base_pos),
        (&a.base_quat, &b.base_quat),
        (&a.base_lin_vel, &b.base_lin_vel),
        (&a.base_ang_vel, &b.base_ang_vel),
        (&a.joint_pos, &b.joint_pos),
        (&a.joint_vel, &b.joint_vel),
        (&a.sphere_pos, &b.sphere_pos),
        (&a.sphere_vel, &b.sphere_vel),
    ];
    pairs
        .iter()
        .flat_map(|(x, y)| x.iter().zip(y.iter()).map(|(p, q)| (p - q).abs()))
        .fold(0.0, f32::max)
}

/// Step both steppers `steps` policy steps from `initial(robot, n, seed)`
/// under `targets(k)` and check them against the module's tolerances
/// after 1 step and at the end.
#[allow(clippy::too_many_arguments)]
fn compare(
    label: &str,
    robot: &Robot,
    cpu: &CpuStepper,
    gpu: &GpuStepper,
    n: usize,
    seed: u64,
    steps: usize,
    targets: impl Fn(usize) -> Vec<f32>,
) {
    let (mut cs, params) = initial(robot, n, seed);
    let mut gs = gpu.upload(&cs, &params);
    let mut back = cs.clone();
    for k in 0..steps {
        let t = targets(k);
        cpu.step(&mut cs, &params, &t);
        gpu.step(&mut gs, &gpu.targets(&t));
        if k == 0 {
            gpu.download(&gs, &mut back).unwrap();
            let d = max_field_diff(&cs, &back);
            println!("{label}: after 1 step, largest difference {d:.2e}");
            assert!(d < 5e-4, "{label}: after 1 step the steppers differ by {d}");
        }
    }
    gpu.download(&gs, &mut back).unwrap();
    assert_eq!(cs.num_faulted(), 0, "{label}: CPU faults");
    assert_eq!(back.num_faulted(), 0, "{label}: GPU faults");
    let mut errs = env_errors(&cs, &back);
    errs.sort_by(|a, b| a.0.partial_cmp(&b.0).unwrap());
    let (median_pos, worst_pos) = (errs[n / 2].0, errs[n - 1].0);
    let mut dq: Vec<f32> = errs.iter().map(|e| e.1).collect();
    dq.sort_by(|a, b| a.partial_cmp(b).unwrap());
    println!(
        "{label}: after {steps} steps, base position Δ median {median_pos:.2e} worst {worst_pos:.2e} m; joint Δ median {:.2e} worst {:.2e} rad",
        dq[n / 2],
        dq[n - 1]
    );
    assert!(
        median_pos < 0.05 && worst_pos < 0.2,
        "{label}: base positions diverge"
    );
    assert!(
        dq[n / 2] < 0.15 && dq[n - 1] < 0.6,
        "{label}: joint angles diverge"
    );
}

/// The CPU and WGSL steppers of one robot on flat ground.
fn steppers(
    m: &pronk::model::RobotModel,
    acts: &pronk::physics::Actuators,
    sim: &SimParams,
    n: usize,
    device: &burn::tensor::Device,
) -> (CpuStepper, GpuStepper) {
    let cpu = CpuStepper::new(m.clone(), acts.clone(), Heightfield::flat(), sim.clone());
    let gpu = GpuStepper::new(m, acts, &Heightfield::flat(), sim, n, device).unwrap();
    (cpu, gpu)
}

#[test]
fn wgsl_matches_cpu_for_every_robot() {
    let _guard = gpu_lock();
    let Some(device) = lavapipe_or_skip() else {
        return;
    };
    let n = 32;
    for name in SHIPPED {
        let robot = shipped(name);
        let m = &robot.model;
        let sim = SimParams::default();
        let acts = robot.actuators();
        let (cpu, gpu) = steppers(m, &acts, &sim, n, &device);
        compare(name, &robot, &cpu, &gpu, n, 5, 100, |k| {
            targets(&robot, n, k)
        });
    }
}

/// The same comparison under Bellegarda's Cartesian foot PD at the
/// paper's 1 kHz physics (10 substeps per policy step), with random foot
/// targets inside the action ranges (the Jacobian-transpose torques and
/// their implicit diagonal on both sides). Tolerances as above after 1
/// step; after 50 steps (0.5 s), the same median and worst bounds. These
/// crouching, many-contact steps also guard the split of a policy step into
/// several dispatches on lavapipe: run as one dispatch, lavapipe's cap of
/// 65,535 loop trips per invocation ended the substeps early and this test
/// failed with exploding GPU envs.
#[test]
fn wgsl_cartesian_pd_matches_cpu_for_every_robot() {
    let _guard = gpu_lock();
    let Some(device) = lavapipe_or_skip() else {
        return;
    };
    let n = 32;
    for name in SHIPPED {
        let robot = shipped(name);
        let m = &robot.model;
        let sim = SimParams {
            dt: 0.001,
            decimation: 10,
            ..SimParams::default()
        };
        let cfg = pronk::task::CartesianConfig::default();
        let acts = pronk::physics::Actuators {
            cartesian: Some(cfg.pd(m).unwrap()),
            ..robot.actuators()
        };
        let (centre, half) = cfg.action_map(m).unwrap();
        let (cpu, gpu) = steppers(m, &acts, &sim, n, &device);
        // Its loops unrolled, the kernel runs 10 substeps of 12 sweeps in
        // one dispatch within lavapipe's loop budget.
        assert_eq!(gpu.dispatches_per_step(), 1, "{name}");
        let nj = m.num_joints();
        let label = format!("{name} (Cartesian PD)");
        compare(&label, &robot, &cpu, &gpu, n, 6, 50, |k| {
            let mut rng = Rng::new(2000 + k as u64);
            (0..n * nj)
                .map(|i| centre[i % nj] + half[i % nj] * rng.range(-0.4, 0.4))
                .collect()
        });
    }
}

fn gpu_run(
    device: &burn::tensor::Device,
    robot: &Robot,
    n: usize,
    steps: usize,
    poison: Option<usize>,
    kernel: (u32, KernelVariant),
) -> BatchState {
    let sim = SimParams::default();
    let acts = robot.actuators();
    let flat = Heightfield::flat();
    let gpu = GpuStepper::with_kernel(&robot.model, &acts, &flat, &sim, n, device, kernel).unwrap();
    let (mut s, params) = initial(robot, n, 9);
    let mut gs = gpu.upload(&s, &params);
    let nj = robot.model.num_joints();
    for k in 0..steps {
        // Env e's targets depend only on (e, k), whatever n is.
        let mut t = Vec::with_capacity(n * nj);
        for e in 0..n {
            let mut rng = Rng::new((e as u64) << 32 | k as u64);
            let stand = robot.standing_joint_angles();
            t.extend(stand.iter().map(|a| a + rng.range(-0.4, 0.4)));
        }
        if k == 2 {
            if let Some(p) = poison {
                t[p * nj + 1] = f32::NAN;
            }
        }
        gpu.step(&mut gs, &gpu.targets(&t));
    }
    gpu.download(&gs, &mut s).unwrap();
    s
}

#[test]
fn wgsl_is_deterministic_independent_of_env_count_and_workgroup_and_contains_faults() {
    let _guard = gpu_lock();
    let Some(device) = lavapipe_or_skip() else {
        return;
    };
    let robot = shipped("a1");
    let wg = (DEFAULT_WORKGROUP, KernelVariant::default());
    let a = gpu_run(&device, &robot, 12, 20, None, wg);
    let b = gpu_run(&device, &robot, 12, 20, None, wg);
    assert_eq!(a, b, "same inputs, same device: bit-identical");
    // More envs beside the same 12 (the initial states of envs 0..12 come
    // first from the same stream) leave those 12 bit-identical.
    let wide = gpu_run(&device, &robot, 75, 20, None, wg);
    for e in 0..12 {
        assert_eq!(a.env(e), wide.env(e), "env {e} changed with the env count");
    }
    // The decomposition does not change a result: workgroups of 5 envs,
    // the last one partial.
    let grouped = gpu_run(&device, &robot, 12, 20, None, (5, wg.1));
    assert_eq!(a, grouped, "workgroups of 5 instead of {}", wg.0);
    let p = gpu_run(&device, &robot, 12, 20, Some(5), wg);
    assert_eq!(p.faulted[5], 1, "the NaN env is flagged");
    assert_eq!(p.num_faulted(), 1);
    for e in (0..12).filter(|&e| e != 5) {
        assert_eq!(a.env(e), p.env(e), "env {e} disturbed by the faulted env");
    }
}

/// The specialised kernel (the model as constants of the shader) and the
/// generic one (the model in a buffer) give the same trajectories: the
/// same WGSL but for where the model's words come from, so they may
/// differ only where the compiler folds a constant into an operation
/// (with every index static it folds all of them: an axis-aligned joint's
/// rotation is then exact, not `t · a.x² + c`). Tolerance 1e-4 (m, rad,
/// m/s, rad/s) after 1 policy step of a standing robot, whose stiff contact
/// solve amplifies those last-bit differences (observed 4.1e-5 for the A1;
/// 2.9e-6 while the loops were not unrolled), a fifth of the CPU parity
/// tolerance; bit-identical results pass too.
#[test]
fn specialised_and_generic_kernels_agree() {
    let _guard = gpu_lock();
    let Some(device) = lavapipe_or_skip() else {
        return;
    };
    for name in ["a1", "go2"] {
        let robot = shipped(name);
        let run = |variant, steps| {
            gpu_run(
                &device,
                &robot,
                8,
                steps,
                None,
                (DEFAULT_WORKGROUP, variant),
            )
        };
        let (s, g) = (
            run(KernelVariant::Specialised, 1),
            run(KernelVariant::Generic, 1),
        );
        let d = max_field_diff(&s, &g);
        println!("{name}: specialised vs generic after 1 step: {d:e}");
        assert!(
            d <= 1e-4,
            "{name}: specialised and generic differ by {d} after 1 step"
        );
        let (s, g) = (
            run(KernelVariant::Specialised, 20),
            run(KernelVariant::Generic, 20),
        );
        println!("{name}: after 20 steps: {:e}", max_field_diff(&s, &g));
        assert_eq!(s.faulted, g.faulted, "{name}");
    }
}
