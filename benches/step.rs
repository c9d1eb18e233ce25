//! Criterion benches of the CPU physics: each stage of one substep of one A1
//! standing on flat ground (actuator: joint PD and Cartesian foot PD, kinematics, ABA, contacts, integrate;
//! kinematics + ABA and the contact solve of 8 envs one by one and in lanes),
//! and one full policy step of the batched stepper (4 substeps of 5 ms,
//! contacts on) at 1, 256 and 4096 envs.

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion, Throughput};
use glam::Vec3;
use pronk::model::Robot;
use pronk::physics::aba::aba_passes;
use pronk::physics::integrate::{integrate_position, integrate_velocity};
use pronk::physics::{
    aba, AbaWorkspace, Actuators, BatchState, CartesianPd, ContactLanes, ContactParams,
    ContactSolver, CpuStepper, EnvParams, Kinematics, SimParams, LANES,
};
use pronk::rng::Rng;
use pronk::spatial::{Motion, Pose, Vec3x8, Vector3};
use pronk::terrain::Heightfield;
use wide::f32x8;

fn bench_stages(c: &mut Criterion) {
    let robot = Robot::load("a1").unwrap();
    let m = &robot.model;
    let sim = SimParams::default();
    let g = Vec3::from_array(sim.gravity);
    // A settled standing state, so the four feet are in contact.
    let stepper = CpuStepper::new(
        m.clone(),
        robot.actuators(),
        Heightfield::flat(),
        sim.clone(),
    );
    let mut batch = BatchState::new(
        m,
        1,
        &robot.standing_state(robot.defaults.stand.base_height),
    );
    let params = EnvParams::uniform(1, 1.0);
    let stand = robot.standing_joint_angles();
    for _ in 0..50 {
        stepper.step(&mut batch, &params, &stand);
    }
    let s = batch.env(0);
    let acts = robot.actuators();
    let nj = m.num_joints();
    let (mut tau, mut implicit) = (vec![0.0; nj], vec![0.0; nj]);
    c.bench_function("stage/actuator/a1", |b| {
        b.iter(|| acts.torques(m, &s.q, &s.qd, &stand, 1.0, sim.dt, &mut tau, &mut implicit))
    });
    // Bellegarda's gains; feet held 0.25 m below the hips.
    let cartesian = Actuators {
        cartesian: Some(CartesianPd::new(m, Vec3::splat(500.0), Vec3::splat(10.0), 0.5).unwrap()),
        ..acts.clone()
    };
    let feet = vec![-0.25; nj];
    c.bench_function("stage/actuator_cartesian/a1", |b| {
        b.iter(|| cartesian.torques(m, &s.q, &s.qd, &feet, 1.0, sim.dt, &mut tau, &mut implicit))
    });
    let mut kin = Kinematics::new(m);
    c.bench_function("stage/kinematics/a1", |b| {
        b.iter(|| kin.update(m, std::hint::black_box(&s)))
    });
    let mut ws = AbaWorkspace::new(m);
    let one_aba =
        |ws: &mut AbaWorkspace| aba(m, std::hint::black_box(&s), &tau, &[], &implicit, g, ws);
    c.bench_function("stage/aba/a1", |b| b.iter(|| one_aba(&mut ws)));
    // Kinematics and ABA of 8 envs (the same state in each): one by one,
    // then side by side in lanes.
    c.bench_function("stage/aba/a1_x8", |b| {
        b.iter(|| (0..LANES).for_each(|_| _ = one_aba(&mut ws)))
    });
    let mut aba8 = AbaWorkspace::<Vec3x8>::new(m);
    let [q8, qd8, tau8, implicit8] = [&s.q, &s.qd, &tau, &implicit]
        .map(|x| x.iter().map(|&v| f32x8::splat(v)).collect::<Vec<_>>());
    let (pose, vel) = (
        Pose::from_lanes(&[s.base_pose()]),
        Motion::from_lanes(&[s.base_vel]),
    );
    let g8 = Vec3x8::splat(g.into());
    c.bench_function("stage/aba_lanes/a1_x8", |b| {
        b.iter(|| {
            let lanes = &mut aba8;
            lanes
                .kin
                .update_coords(m, std::hint::black_box(pose), vel, &q8, &qd8);
            aba_passes(m, &qd8, &tau8, &[], &implicit8, g8, lanes)
        })
    });
    aba(m, &s, &tau, &[], &implicit, g, &mut ws);
    let mut free = s.clone();
    integrate_velocity(&mut free, &ws.base_acc.clone(), &ws.qdd.clone(), sim.dt);
    let mut solver = ContactSolver::new(m);
    let mut forces = vec![Vec3::ZERO; m.contacts.len()];
    let mut v = free.clone();
    // The contact stage, and the same without the Gauss–Seidel sweeps
    // (detection, the Delassus factors and the final response alone).
    let no_sweeps = ContactParams {
        iterations: 0,
        ..sim.contact.clone()
    };
    for (name, params) in [("contact", &sim.contact), ("contact_no_sweeps", &no_sweeps)] {
        c.bench_function(&format!("stage/{name}/a1_standing"), |b| {
            b.iter(|| {
                v.base_vel = free.base_vel;
                v.qd.copy_from_slice(&free.qd);
                solver.solve(
                    m,
                    &mut ws,
                    &Heightfield::flat(),
                    params,
                    1.0,
                    0.0,
                    sim.dt,
                    &free.q,
                    &mut v.base_vel,
                    &mut v.qd,
                    &mut forces,
                )
            })
        });
    }
    // The contact solve of 8 envs (the same standing A1 in each: every lane
    // has the same rows, no masked work): one env after another, and side
    // by side in the lanes of the stepper (detection, leg blocks, sweeps
    // and applying response).
    let flat = Heightfield::flat();
    c.bench_function("stage/contact/a1_standing_x8", |b| {
        b.iter(|| {
            for _ in 0..LANES {
                v.base_vel = free.base_vel;
                v.qd.copy_from_slice(&free.qd);
                let (bv, qd) = (&mut v.base_vel, &mut v.qd);
                let p = &sim.contact;
                solver.solve(
                    m,
                    &mut ws,
                    &flat,
                    p,
                    1.0,
                    0.0,
                    sim.dt,
                    &free.q,
                    bv,
                    qd,
                    &mut forces,
                );
            }
        })
    });
    let mut lanes = ContactLanes::new(m);
    aba8.kin.update_coords(m, pose, vel, &q8, &qd8);
    aba_passes(m, &qd8, &tau8, &[], &implicit8, g8, &mut aba8);
    let free_vel = Motion::from_lanes(&[free.base_vel]);
    let free_qd: Vec<f32x8> = free.qd.iter().map(|&v| f32x8::splat(v)).collect();
    let (mu, restitution) = ([1.0; LANES], [0.0; LANES]);
    c.bench_function("stage/contact_lanes/a1_standing_x8", |b| {
        b.iter(|| {
            lanes.detect(LANES, m, &aba8.kin, &flat, &sim.contact, &q8);
            lanes.prepare(m, &mut aba8, &free_vel, &free_qd);
            lanes.gauss_seidel(&sim.contact, [&mu, &restitution], sim.dt);
            lanes.apply_impulses(m, &mut aba8)
        })
    });
    let mut st = s.clone();
    c.bench_function("stage/integrate/a1", |b| {
        b.iter(|| integrate_position(&mut st, sim.dt))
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

criterion_group!(benches, bench_stages, bench_step);
criterion_main!(benches);
