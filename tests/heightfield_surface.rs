//! The heightfield's surface as contacts see it: the normal returned with
//! each height is the surface normal of that height function, inside the
//! grid and beyond its edges (where the edge heights extend, flat across
//! the edge); and a robot standing beyond the edge of a terrain whose last
//! cell is a stair riser stands as on flat ground, on the CPU stepper and
//! on the WGSL one (lavapipe).
//!
//! This is the defect `pronk soak` found on the legged_gym grid (2e7 env
//! steps, 26 envs flagged with no fault): the normal beyond an edge kept
//! the last cell's slope, so a robot that walked off the grid stood on a
//! constant height with a steep normal, slid and sank through the ground
//! and was launched tens of metres below it.
//!
//! Tolerances: the normal against central differences of the height
//! (step 1e-3 m, points at least 1e-2 cells from a cell line, where the
//! bilinear surface has kinks): 1e-3, the f32 rounding of the differences.
//! Standing: the base within 5 mm of the same robot on flat ground after 3
//! s (both settle to the same pose; only rounding and the settling differ).

mod common;

use common::*;
use glam::Vec3;
use pronk::gpu::GpuStepper;
use pronk::physics::{BatchState, CpuStepper, EnvParams, SimParams};
use pronk::rng::Rng;
use pronk::terrain::Heightfield;

/// A random `nx × ny` heightfield with heights within ±0.5 m.
fn random_field(rng: &mut Rng) -> Heightfield {
    let (nx, ny) = (
        3 + (rng.next_u64() % 4) as usize,
        3 + (rng.next_u64() % 4) as usize,
    );
    let heights = (0..nx * ny).map(|_| rng.range(-0.5, 0.5)).collect();
    Heightfield::from_heights([-0.4, 0.7], 0.3, nx, ny, heights).unwrap()
}

#[test]
fn the_normal_is_the_surface_normal_of_the_height_inside_and_beyond_the_grid() {
    let mut rng = Rng::new(17);
    let eps = 1e-3f32;
    let mut beyond = 0;
    for _ in 0..50 {
        let t = random_field(&mut rng);
        for _ in 0..200 {
            // Cell coordinates from 2 cells before the grid to 2 after it.
            let cell = |n: usize, rng: &mut Rng| loop {
                let c = rng.range(-2.0, n as f32 + 1.0);
                let f = c - c.floor();
                if f > 0.01 && f < 0.99 {
                    return c;
                }
            };
            let (cx, cy) = (cell(t.nx, &mut rng), cell(t.ny, &mut rng));
            let (x, y) = (t.origin[0] + cx * t.spacing, t.origin[1] + cy * t.spacing);
            let h = |x: f32, y: f32| t.height_and_normal(x, y).0;
            let dhdx = (h(x + eps, y) - h(x - eps, y)) / (2.0 * eps);
            let dhdy = (h(x, y + eps) - h(x, y - eps)) / (2.0 * eps);
            let expected = Vec3::new(-dhdx, -dhdy, 1.0).normalize();
            let (_, n) = t.height_and_normal(x, y);
            assert!(
                (n - expected).length() < 1e-3,
                "at cell ({cx:.2}, {cy:.2}) of a {}×{} grid: normal {n} vs {expected}",
                t.nx,
                t.ny
            );
            if cx < 0.0 || cy < 0.0 || cx > (t.nx - 1) as f32 || cy > (t.ny - 1) as f32 {
                beyond += 1;
            }
        }
    }
    assert!(beyond > 2000, "{beyond} points beyond an edge");
}

/// Flat ground at 0 for x ≤ 1.9 m with a 0.2 m riser in the grid's last
/// cell (x from 1.9 to 2.0 m), like the legged_gym grid's stairs at its
/// edge; beyond x = 2 m the ground is the edge's, 0 m.
fn riser_at_the_edge() -> Heightfield {
    let (nx, ny) = (21, 21);
    let heights = (0..nx * ny)
        .map(|i| if i % nx == nx - 2 { 0.2 } else { 0.0 })
        .collect();
    Heightfield::from_heights([0.0, 0.0], 0.1, nx, ny, heights).unwrap()
}

#[test]
fn a_robot_beyond_the_edge_stands_as_on_flat_ground() {
    let robot = shipped("a1");
    let model = robot.model.clone();
    let sim = SimParams::default();
    let policy_dt = sim.dt * sim.decimation as f32;
    let steps = (3.0 / policy_dt).round() as usize;
    let targets = robot.standing_joint_angles();
    let params = EnvParams::uniform(1, 1.0);
    // Standing 1 m beyond the edge, and on flat ground at the same place.
    let mut start = robot.standing_state(0.32);
    start.base_pos.x = 3.0;
    start.base_pos.y = 1.0;
    let mut ends = Vec::new();
    for terrain in [riser_at_the_edge(), Heightfield::flat()] {
        let cpu = CpuStepper::new(
            model.clone(),
            robot.actuators(),
            terrain.clone(),
            sim.clone(),
        );
        let mut s = BatchState::new(&model, 1, &start);
        for _ in 0..steps {
            cpu.step(&mut s, &params, &targets);
        }
        assert_eq!(s.num_faulted(), 0);
        ends.push(s.env(0).base_pos);
        if let Some(device) = lavapipe_or_skip() {
            let _g = gpu_lock();
            let gpu =
                GpuStepper::new(&model, &robot.actuators(), &terrain, &sim, 1, &device).unwrap();
            let mut g = gpu.upload(&BatchState::new(&model, 1, &start), &params);
            let t = gpu.targets(&targets);
            for _ in 0..steps {
                gpu.step(&mut g, &t);
            }
            let mut back = BatchState::new(&model, 1, &start);
            gpu.download(&g, &mut back).unwrap();
            assert_eq!(back.num_faulted(), 0);
            ends.push(back.env(0).base_pos);
        }
    }
    let flat = ends[ends.len() / 2];
    for (k, p) in ends.iter().enumerate() {
        println!("run {k}: base at {p}");
        assert!(
            (*p - flat).length() < 5e-3,
            "run {k}: base at {p}, on flat ground at {flat}"
        );
    }
}
