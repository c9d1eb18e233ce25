//! Criterion benches of the PPO update on the CPU (flex): one mini-batch's
//! loss and gradient written out (`ppo_loss_gradients`, as the update runs
//! it, in the CPU's shards) and through Burn's autodiff (the path those
//! updates took before), and a whole update (5 epochs × 4 mini-batches,
//! Adam steps included) on a random batch. Presets: `a1_flat_cpu` (a
//! quarter of a 24 × 1024 rollout, [128, 128, 128] MLPs), `masq_go2_flat`
//! (MAPPO, four agents, layer norms, GRU-128 actor and critic; 256 envs as
//! benches/README.md's MASQ runs: a mini-batch is 64 envs' 24-step
//! sequences) and `ppo_go2_flat` (its recurrent PPO baseline, 256 envs).

use burn::tensor::{Device, Distribution, Int, Tensor, TensorData};
use criterion::{criterion_group, criterion_main, Criterion};
use pronk::config::Config;
use pronk::gpu::Selected;
use pronk::learn::actor_critic::Sequences;
use pronk::learn::ppo::sequence_rows;
use pronk::learn::ppo_gradient::{ppo_loss_gradients, shards_for, MiniBatch, ShardInput};
use pronk::learn::{Batch, Ppo};
use pronk::rng::Rng;
use pronk::task::VecEnv;

/// A random batch of `steps × envs` transitions (time-major) for `ppo`'s
/// networks of these widths, from zero states, no episode ending.
fn batch(ppo: &Ppo, envs: usize, steps: usize, w: [usize; 3], d: &Device) -> Batch {
    let rows = envs * steps;
    let agents = ppo.model.agents;
    let normal = |shape: [usize; 2]| Tensor::<2>::random(shape, Distribution::Normal(0.0, 1.0), d);
    let (obs, critic_obs) = (normal([rows, w[0]]), normal([rows, w[1]]));
    let policy = ppo.inference();
    let mut h = policy.initial_hidden(rows, d);
    let (actions, log_probs, means) = policy.act(obs.clone(), &mut h);
    let values = policy.value(critic_obs.clone(), &mut h);
    Batch {
        steps,
        hidden: policy.initial_hidden(envs, d),
        dones: Tensor::zeros([rows], d),
        obs,
        critic_obs,
        actions,
        means,
        log_probs,
        values,
        advantages: normal([rows, agents]),
        returns: normal([rows, agents]),
    }
}

fn ints(v: &[i64], d: &Device) -> Tensor<1, Int> {
    Tensor::from_data(TensorData::new(v.to_vec(), [v.len()]), d)
}

/// The first mini-batch of `b` (`envs` envs × `steps`): for a recurrent
/// policy its first envs' sequences, else its first rows; in `shards`
/// parts.
fn first_minibatch(
    b: &Batch,
    recurrent: bool,
    envs: usize,
    minibatches: usize,
    shards: usize,
) -> Vec<ShardInput> {
    let d = b.advantages.device();
    let all = MiniBatch::whole(b);
    let units = if recurrent { envs } else { envs * b.steps };
    let per = units / minibatches;
    let part = per.div_ceil(shards);
    (0..shards)
        .map(|k| {
            let unit: Vec<i64> = ((k * part) as i64..((k + 1) * part).min(per) as i64).collect();
            if !recurrent {
                return (all.select(ints(&unit, &d)), None);
            }
            let rows = sequence_rows(&unit, b.steps, envs);
            let seq = Sequences {
                steps: b.steps,
                hidden: b.hidden.select(ints(&unit, &d)),
                dones: b.dones.clone().select(0, ints(&rows, &d)),
            };
            (all.select(ints(&rows, &d)), Some(seq))
        })
        .collect()
}

fn bench_preset(c: &mut Criterion, preset: &str, envs: Option<usize>) {
    let path = format!("{}/configs/{preset}.toml", env!("CARGO_MANIFEST_DIR"));
    let mut cfg = Config::load(std::path::Path::new(&path)).unwrap();
    if let Some(n) = envs {
        cfg.env.num_envs = n;
    }
    let env = VecEnv::new(&cfg.env, &Selected::Cpu).unwrap();
    let w = [env.num_obs, env.num_critic_obs, env.num_actions];
    let d = Device::flex();
    d.seed(1);
    let mut ppo = Ppo::new(&cfg.ppo, env.layout, w[1], w[2], &d);
    let (steps, n) = (cfg.ppo.num_steps_per_env, cfg.env.num_envs);
    let b = batch(&ppo, n, steps, w, &d);
    let recurrent = ppo.model.is_recurrent();
    let old_log_std = ppo.inference().log_std_row();
    let mbs = cfg.ppo.num_mini_batches;
    let split = first_minibatch(&b, recurrent, n, mbs, shards_for(&d));
    let mut whole = first_minibatch(&b, recurrent, n, mbs, 1);
    let (whole, seq) = whole.pop().expect("one shard");
    let mut group = c.benchmark_group(format!("ppo_update/{preset}"));
    group.sample_size(10);
    group.bench_function("minibatch_written_out", |bench| {
        bench.iter(|| ppo_loss_gradients(&ppo.inference(), &split, &old_log_std, &cfg.ppo))
    });
    group.bench_function("minibatch_autodiff", |bench| {
        bench.iter(|| ppo.autodiff_loss_gradients(&whole, &old_log_std, seq.as_ref()))
    });
    let mut rng = Rng::new(1);
    group.bench_function("update_5_epochs_x_4_minibatches", |bench| {
        bench.iter(|| ppo.update(&b, &mut rng))
    });
    group.finish();
}

fn bench_update(c: &mut Criterion) {
    bench_preset(c, "a1_flat_cpu", None);
    bench_preset(c, "masq_go2_flat", Some(256));
    bench_preset(c, "ppo_go2_flat", Some(256));
}

criterion_group!(benches, bench_update);
criterion_main!(benches);
