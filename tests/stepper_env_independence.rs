//! The batched CPU stepper treats envs independently: the same seed gives
//! bit-identical results; an env's trajectory does not depend on how many
//! envs run beside it (nor on which envs share its lanes of the contact
//! sweeps: 3 envs fill 3 of 8 lanes, 41 fill five groups and one of 1); an env driven to a non-finite state is flagged, held
//! at its last good state, and does not disturb its neighbours.

mod common;

use common::*;
use pronk::physics::{BatchState, CpuStepper, EnvParams, SimParams};
use pronk::rng::Rng;
use pronk::terrain::Heightfield;

/// Run `n` envs for `steps` policy steps with seeded random targets per env;
/// env `poison` (if any) gets a NaN target at step 3.
fn run(n: usize, steps: usize, poison: Option<usize>) -> BatchState {
    let robot = shipped("a1");
    let model = robot.model.clone();
    let stepper = CpuStepper::new(
        model.clone(),
        robot.actuators(),
        Heightfield::flat(),
        SimParams::default(),
    );
    let mut state = BatchState::new(&model, n, &robot.standing_state(0.35));
    let mut params = EnvParams::uniform(n, 0.8);
    for e in 0..n {
        params.friction[e] = 0.5 + 0.1 * (e % 5) as f32;
        params.motor_strength[e] = 0.9 + 0.05 * (e % 3) as f32;
    }
    let stand = robot.standing_joint_angles();
    let nj = stand.len();
    let mut targets = vec![0.0; n * nj];
    for k in 0..steps {
        for e in 0..n {
            // Each env draws from its own stream, so env e sees the same targets whatever n is.
            let mut rng = Rng::new((e as u64) << 32 | k as u64);
            for j in 0..nj {
                targets[e * nj + j] = stand[j] + rng.range(-0.4, 0.4);
            }
        }
        if k == 3 {
            if let Some(p) = poison {
                targets[p * nj] = f32::NAN;
            }
        }
        stepper.step(&mut state, &params, &targets);
    }
    state
}

fn env_bits(s: &BatchState, e: usize) -> Vec<u32> {
    let st = s.env(e);
    let mut v: Vec<f32> = st.base_pos.to_array().to_vec();
    v.extend(st.base_quat.to_array());
    v.extend(st.base_vel.ang.to_array());
    v.extend(st.base_vel.lin.to_array());
    v.extend(&st.q);
    v.extend(&st.qd);
    v.iter().map(|x| x.to_bits()).collect()
}

#[test]
fn same_inputs_give_bit_identical_results() {
    let a = run(20, 30, None);
    let b = run(20, 30, None);
    assert_eq!(a, b);
    assert_eq!(a.num_faulted(), 0);
}

#[test]
fn env_trajectory_does_not_depend_on_env_count() {
    let small = run(3, 30, None);
    let large = run(41, 30, None);
    for e in 0..3 {
        assert_eq!(env_bits(&small, e), env_bits(&large, e), "env {e}");
    }
}

#[test]
fn blown_up_env_is_flagged_and_contained() {
    let clean = run(10, 20, None);
    let poisoned = run(10, 20, Some(4));
    assert_eq!(poisoned.faulted[4], 1);
    assert_eq!(poisoned.num_faulted(), 1);
    assert!(
        poisoned.env(4).is_finite(),
        "the faulted env is held at a finite state"
    );
    for e in (0..10).filter(|&e| e != 4) {
        assert_eq!(
            env_bits(&clean, e),
            env_bits(&poisoned, e),
            "env {e} disturbed"
        );
    }
}
