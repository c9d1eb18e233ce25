//! Criterion benches: one ABA call, and one full policy step of the batched
//! CPU stepper (4 substeps of 5 ms, contacts on) at 1, 256 and 4096 envs.

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion, Throughput};
use glam::Vec3;
use pronk::model::Robot;
use pronk::physics::{aba, AbaWorkspace, BatchState, CpuStepper, EnvParams, SimParams};
use pronk::rng::Rng;
use pronk::terrain::Heightfield;

fn bench_aba(c: &mut Criterion) {
    let robot = Robot::load("a1").unwrap();
    let m = &robot.model;
    let s = robot.standing_state(0.3);
    let tau = vec![1.0; m.num_joints()];
    let mut ws = AbaWorkspace::new(m);
    c.bench_function("aba/a1", |b| {
        b.iter(|| {
            aba(
                m,
                std::hint::black_box(&s),
                &tau,
                &[],
                &[],
                Vec3::new(0.0, 0.0, -9.81),
                &mut ws,
            )
        })
    });
}

fn bench_step(c: &mut Criterion) {
    let robot = Robot::load("a1").unwrap();
    let m = robot.model.clone();
    let stand = robot.standing_joint_angles();
    let stepper = CpuStepper::new(
        m.clone(),
        robot.actuators(),
        Heightfield::flat(),
        SimParams::default(),
    );
    let mut group = c.benchmark_group("policy_step/a1");
    group.sample_size(10);
    for n in [1usize, 256, 4096] {
        let mut state = BatchState::new(
            &m,
            n,
            &robot.standing_state(robot.defaults.stand.base_height),
        );
        let params = EnvParams::uniform(n, 1.0);
        let mut rng = Rng::new(1);
        let targets: Vec<f32> = (0..n * stand.len())
            .map(|i| stand[i % stand.len()] + rng.range(-0.25, 0.25))
            .collect();
        // Land first so the bench measures steady contact.
        for _ in 0..25 {
            stepper.step(&mut state, &params, &targets);
        }
        group.throughput(Throughput::Elements(n as u64));
        group.bench_with_input(BenchmarkId::from_parameter(n), &n, |b, _| {
            b.iter(|| stepper.step(&mut state, &params, &targets))
        });
    }
    group.finish();
}

criterion_group!(benches, bench_aba, bench_step);
criterion_main!(benches);
