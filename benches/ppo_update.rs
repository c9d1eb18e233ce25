//! Criterion benches of the PPO update of the `a1_flat_cpu` preset on the
//! CPU (flex): one mini-batch's loss and gradient (a quarter of a 24 × 1024
//! rollout, the preset's [128, 128, 128] networks) written out
//! (`ppo_loss_gradients`, as the update runs it, in the CPU's row shards)
//! and through Burn's autodiff (the path every update took before), and a
//! whole update (5 epochs × 4 mini-batches, Adam steps included) on a random
//! batch.

use burn::tensor::{Device, Distribution, Tensor};
use criterion::{criterion_group, criterion_main, Criterion};
use pronk::config::Config;
use pronk::gpu::Selected;
use pronk::learn::ppo_gradient::{ppo_loss_gradients, shards_for, MiniBatch};
use pronk::learn::{Batch, Hidden, Ppo};
use pronk::rng::Rng;
use pronk::task::VecEnv;

/// A random batch of `rows` transitions for networks of these widths.
fn batch(ppo: &Ppo, rows: usize, steps: usize, w: [usize; 3], d: &Device) -> Batch {
    let normal = |shape: [usize; 2]| Tensor::<2>::random(shape, Distribution::Normal(0.0, 1.0), d);
    let (obs, critic_obs) = (normal([rows, w[0]]), normal([rows, w[1]]));
    let policy = ppo.inference();
    let mut h = Hidden::default();
    let (actions, log_probs, means) = policy.act(obs.clone(), &mut h);
    let values = policy.value(critic_obs.clone(), &mut h);
    Batch {
        steps,
        hidden: Hidden::default(),
        dones: Tensor::zeros([rows], d),
        obs,
        critic_obs,
        actions,
        means,
        log_probs,
        values,
        advantages: normal([rows, 1]),
        returns: normal([rows, 1]),
    }
}

fn bench_update(c: &mut Criterion) {
    let cfg = Config::preset("a1_flat_cpu").unwrap();
    let env = VecEnv::new(&cfg.env, &Selected::Cpu).unwrap();
    let w = [env.num_obs, env.num_critic_obs, env.num_actions];
    let d = Device::flex();
    d.seed(1);
    let mut ppo = Ppo::new(&cfg.ppo, env.layout, w[1], w[2], &d);
    let steps = cfg.ppo.num_steps_per_env;
    let rows = cfg.env.num_envs * steps;
    let b = batch(&ppo, rows, steps, w, &d);
    let mb = rows / cfg.ppo.num_mini_batches;
    let old_log_std = ppo.inference().log_std_row();
    let shards = shards_for(&d);
    let part = mb.div_ceil(shards);
    let all = MiniBatch::whole(&b);
    let split: Vec<MiniBatch> = (0..shards)
        .map(|k| all.rows(k * part..((k + 1) * part).min(mb)))
        .collect();
    let mut group = c.benchmark_group("ppo_update/a1_flat_cpu");
    group.sample_size(10);
    group.bench_function("minibatch_written_out", |bench| {
        bench.iter(|| ppo_loss_gradients(&ppo.inference(), &split, &old_log_std, &cfg.ppo))
    });
    let whole = all.rows(0..mb);
    group.bench_function("minibatch_autodiff", |bench| {
        bench.iter(|| ppo.autodiff_loss_gradients(&whole, &old_log_std, None))
    });
    let mut rng = Rng::new(1);
    group.bench_function("update_5_epochs_x_4_minibatches", |bench| {
        bench.iter(|| ppo.update(&b, &mut rng))
    });
    group.finish();
}

criterion_group!(benches, bench_update);
criterion_main!(benches);
