//! Criterion bench of one SAC update on the CPU (flex) at Wang et al.'s
//! sizes (`configs/go1_wang_group1.toml`: the 49-dim observation, 12
//! actions, 2 × 256 tanh networks, batches of 256): the written-out
//! gradients (`Sac::update`, Adam and Polyak steps included) and the two
//! losses' gradients through Burn's autodiff (what the update ran before).

use burn::tensor::{Device, Distribution, Tensor};
use criterion::{criterion_group, criterion_main, Criterion};
use pronk::config::Config;
use pronk::learn::sac::standard_normal;
use pronk::learn::{Sac, Transitions};

fn bench_sac(c: &mut Criterion) {
    let path = format!(
        "{}/configs/go1_wang_group1.toml",
        env!("CARGO_MANIFEST_DIR")
    );
    let cfg = Config::load(std::path::Path::new(&path)).unwrap();
    let (obs, actions, b) = (49, 12, cfg.sac.batch_size);
    let d = Device::flex();
    d.seed(1);
    let mut sac = Sac::new(&cfg.sac, obs, actions, &d);
    let uniform =
        |shape: [usize; 2]| Tensor::<2>::random(shape, Distribution::Uniform(-1.0, 1.0), &d);
    let batch = Transitions {
        obs: uniform([b, obs]),
        actions: uniform([b, actions]),
        rewards: uniform([b, 1]),
        next_obs: uniform([b, obs]),
        terminated: Tensor::zeros([b, 1], &d),
    };
    let mut group = c.benchmark_group("sac_update/go1_wang_group1");
    group.sample_size(20);
    group.bench_function("update_written_out", |bench| {
        bench.iter(|| sac.update(&batch))
    });
    group.bench_function("gradients_autodiff", |bench| {
        bench.iter(|| {
            let y = sac.critic_target(&batch, standard_normal(b, actions, &d));
            let critic = sac.critic_gradients_autodiff(&batch, y);
            let eps = standard_normal(b, actions, &d);
            (
                critic,
                sac.actor_gradients_autodiff(batch.obs.clone(), eps, 0.2),
            )
        })
    });
    group.bench_function("gradients_written_out", |bench| {
        bench.iter(|| {
            let y = sac.critic_target(&batch, standard_normal(b, actions, &d));
            let critic = sac.critic_gradients(&batch, y);
            let eps = standard_normal(b, actions, &d);
            (critic, sac.actor_gradients(batch.obs.clone(), eps, 0.2))
        })
    });
    group.finish();
}

criterion_group!(benches, bench_sac);
criterion_main!(benches);
