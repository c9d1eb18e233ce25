//! `pronk bench --task`: env-steps/s of whole task steps (`VecEnv::step`:
//! physics, commands, pushes, terminations, rewards, resets, observations)
//! under uniform random actions drawn on the device, for a run config.

use std::time::Instant;

use burn::tensor::{Distribution, Tensor};

use crate::config::Config;
use crate::gpu::select;
use crate::gpu::DeviceArg;
use crate::task::VecEnv;

/// Env-steps/s of `n` envs of `cfg` on `device` over `seconds` of
/// simulated time (after one warm-up step that compiles the kernels), and
/// the device's label.
pub fn task_rate(
    cfg: &Config,
    n: usize,
    device: DeviceArg,
    seconds: f32,
) -> Result<(String, f64), String> {
    let mut cfg = cfg.clone();
    cfg.env.num_envs = n;
    let sel = select(device)?;
    let mut env = VecEnv::new(&cfg.env, &sel)?;
    let steps = ((seconds / cfg.policy_dt()).round() as usize).max(1);
    let step = |env: &mut VecEnv| {
        let a = Tensor::<2>::random(
            [n, env.num_actions],
            Distribution::Uniform(-1.0, 1.0),
            &env.device,
        );
        env.step(a);
    };
    step(&mut env);
    let _ = env.device.sync();
    let t0 = Instant::now();
    for _ in 0..steps {
        step(&mut env);
    }
    let _ = env.device.sync();
    Ok((sel.label(), (steps * n) as f64 / t0.elapsed().as_secs_f64()))
}
