//! PPO's pieces against closed forms and hand computations (Gaussian
//! log-density, entropy and KL; GAE with a termination and a bootstrapped
//! time-out; the clipped surrogate and value losses; global-norm gradient
//! clipping; a bit-exact checkpoint round trip), and PPO solving a small
//! continuous-control task in seconds.

mod common;

use burn::optim::GradientsParams;
use burn::tensor::{Bool, Device, Distribution, Tensor, TensorData};
use common::rng_lock;
use pronk::learn::actor_critic::{ActorInput, Sequences};
use pronk::learn::gaussian::{entropy, kl, log_prob};
use pronk::learn::grad_clip::clip_global_norm;
use pronk::learn::ppo::{mappo_surrogate_loss, surrogate_loss, value_loss};
use pronk::learn::PolicyKind;
use pronk::learn::{
    checkpoint, gae, ActorCritic, Algorithm, Environment, Hidden, MemoryShape, PpoConfig, RnnType,
    Trainer,
};
use pronk::task::{EpisodeLog, PolicyLayout, StepResult};

fn t1(v: &[f32], d: &Device) -> Tensor<1> {
    Tensor::<1>::from_data(TensorData::new(v.to_vec(), [v.len()]), d)
}

fn t2(v: &[f32], cols: usize, d: &Device) -> Tensor<2> {
    Tensor::<2>::from_data(TensorData::new(v.to_vec(), [v.len() / cols, cols]), d)
}

fn host<const D: usize>(t: Tensor<D>) -> Vec<f32> {
    t.into_data().convert::<f32>().try_to_vec().unwrap()
}

fn close(got: &[f32], want: &[f64], tol: f64, what: &str) {
    assert_eq!(got.len(), want.len(), "{what}");
    for (g, w) in got.iter().zip(want) {
        assert!((*g as f64 - w).abs() < tol, "{what}: {got:?} vs {want:?}");
    }
}

#[test]
fn gaussian_log_prob_entropy_and_kl_match_closed_forms() {
    let _rng = rng_lock();
    let d = Device::flex();
    let mean = [0.5f64, -1.0, 0.0, 2.0];
    let log_std = [0.2f64, -0.7];
    let a = [1.0f64, -1.5, -0.3, 2.2];
    let f = |v: &[f64]| v.iter().map(|x| *x as f32).collect::<Vec<_>>();
    let lp = host(log_prob(
        t2(&f(&mean), 2, &d),
        t2(&f(&log_std), 2, &d),
        t2(&f(&a), 2, &d),
    ));
    let want: Vec<f64> = (0..2)
        .map(|b| {
            (0..2)
                .map(|k| {
                    let s = log_std[k].exp();
                    let z = (a[b * 2 + k] - mean[b * 2 + k]) / s;
                    -0.5 * z * z - s.ln() - 0.5 * (2.0 * std::f64::consts::PI).ln()
                })
                .sum()
        })
        .collect();
    close(&lp, &want, 1e-5, "log_prob");
    let h = host(entropy(t2(&f(&log_std), 2, &d)));
    let hw: f64 = log_std
        .iter()
        .map(|l| 0.5 + 0.5 * (2.0 * std::f64::consts::PI).ln() + l)
        .sum();
    close(&h, &[hw], 1e-5, "entropy");
    // KL of N(0, 1) from N(1, 2²): ln 2 + (1 + 1) / 8 − ½.
    let k = host(kl(
        t2(&[0.0], 1, &d),
        t2(&[0.0], 1, &d),
        t2(&[1.0], 1, &d),
        t2(&[2f32.ln()], 1, &d),
    ));
    close(&k, &[2f64.ln() + 2.0 / 8.0 - 0.5], 1e-6, "kl");
    let same = host(kl(
        t2(&[0.3], 1, &d),
        t2(&[0.1], 1, &d),
        t2(&[0.3], 1, &d),
        t2(&[0.1], 1, &d),
    ));
    close(&same, &[0.0], 1e-7, "kl of equal Gaussians");
}

#[test]
fn gae_matches_a_hand_computed_trajectory() {
    let _rng = rng_lock();
    let d = Device::flex();
    // One env, three steps; the episode ends after step 1 (a termination).
    let (g, l) = (0.9f32, 0.8f32);
    let rewards = t2(&[1.0, 2.0, 3.0], 1, &d);
    let values = t2(&[0.5, 0.6, 0.7], 1, &d);
    let dones = t2(&[0.0, 1.0, 0.0], 1, &d);
    let (adv, ret) = gae(rewards, values, dones, t1(&[0.8], &d), g, l);
    let a2 = 3.0 + 0.9 * 0.8 - 0.7;
    let a1 = 2.0 - 0.6;
    let a0 = 1.0 + 0.9 * 0.6 - 0.5 + 0.9 * 0.8 * a1;
    close(&host(adv), &[a0, a1, a2], 1e-5, "advantages");
    close(&host(ret), &[a0 + 0.5, a1 + 0.6, a2 + 0.7], 1e-5, "returns");
}

#[test]
fn clipped_losses_on_crafted_ratios() {
    let _rng = rng_lock();
    let d = Device::flex();
    let s = surrogate_loss(
        t1(&[0.5, 1.0, 1.5, 1.5], &d),
        t1(&[1.0, 1.0, 1.0, -1.0], &d),
        0.2,
    );
    // max(−A r, −A clip(r)): −0.5, −1, −1.2, 1.5.
    close(
        &host(s),
        &[(-0.5 - 1.0 - 1.2 + 1.5) / 4.0],
        1e-6,
        "surrogate",
    );
    let v = |clip| {
        host(value_loss(
            t1(&[1.0, 2.0], &d),
            t1(&[0.5, 2.0], &d),
            t1(&[1.5, 1.0], &d),
            clip,
        ))
    };
    close(
        &v(Some(0.2)),
        &[(0.64 + 1.0) / 2.0],
        1e-6,
        "clipped value loss",
    );
    close(&v(None), &[(0.25 + 1.0) / 2.0], 1e-6, "plain value loss");
    // MAPPO (MASQ eq. 7): two agents (columns), two samples (rows).
    // Agent 0: r 1.5, A 1 → −1.2; r 1.0, A −2 → 2; mean 0.4.
    // Agent 1: r 0.5, A 1 → −0.5; r 0.9, A −1 → 0.9; mean 0.2.
    let m = mappo_surrogate_loss(
        t2(&[1.5, 0.5, 1.0, 0.9], 2, &d),
        t2(&[1.0, 1.0, -2.0, -1.0], 2, &d),
        0.2,
    );
    close(&host(m), &[0.4 + 0.2], 1e-6, "MAPPO summed surrogate");
}

#[test]
fn global_norm_clipping_bounds_the_gradient_norm() {
    let _rng = rng_lock();
    let d = Device::flex().autodiff();
    d.seed(5);
    let m = pronk::learn::mlp::Mlp::new(3, &[8], 2, &d);
    let x = Tensor::<2>::random([16, 3], Distribution::Normal(0.0, 1.0), &d);
    let loss = m.forward(x).sum().mul_scalar(100.0);
    let mut grads = GradientsParams::from_grads(loss.backward(), &m);
    let before = host(clip_global_norm(&m, &mut grads, 1.0).unwrap())[0];
    assert!(
        before > 1.0,
        "the test needs a large gradient, got {before}"
    );
    let after = host(clip_global_norm(&m, &mut grads, 1e9).unwrap())[0];
    assert!((after - 1.0).abs() < 1e-4, "norm after clipping {after}");
}

/// MAPPO's actor and critic gradients are clipped apart: a critic gradient
/// far over the limit is brought to the limit without shrinking the
/// actor's, which stays as it was when under the limit.
#[test]
fn mappo_clips_actor_and_critic_gradients_apart() {
    use pronk::learn::grad_clip::clip_two_groups;
    let _rng = rng_lock();
    let d = Device::flex().autodiff();
    let m = ActorCritic::mappo(
        12,
        7,
        8,
        4,
        ActorInput::Own,
        &[16],
        &[16],
        0.5,
        MemoryShape::NONE,
        &d,
    );
    let obs = Tensor::<2>::random([5, 12], Distribution::Uniform(-1.0, 1.0), &d);
    let cobs = Tensor::<2>::random([5, 7], Distribution::Uniform(-1.0, 1.0), &d);
    let actions = Tensor::<2>::zeros([5, 8], &d);
    // A tiny actor loss and a huge critic loss.
    let grads = || {
        let ev = m.evaluate(obs.clone(), cobs.clone(), actions.clone(), None);
        let loss = ev.mean.sum().mul_scalar(1e-4) + ev.value.sum().mul_scalar(1e4);
        GradientsParams::from_grads(loss.backward(), &m)
    };
    let ids = m.critic_param_ids();
    assert!(!ids.is_empty());
    let mut g = grads();
    let [critic, actor] = clip_two_groups(&m, &mut g, 1.0, &ids).map(|n| host(n.unwrap())[0]);
    assert!(
        critic > 1.0 && actor < 1.0,
        "critic {critic}, actor {actor}"
    );
    let [critic_after, actor_after] =
        clip_two_groups(&m, &mut g, 1e9, &ids).map(|n| host(n.unwrap())[0]);
    assert!(
        (critic_after - 1.0).abs() < 1e-4,
        "critic clipped to {critic_after}"
    );
    assert!(
        (actor_after - actor).abs() < 1e-6 * actor.max(1e-6),
        "actor gradient changed {actor} -> {actor_after}"
    );
    // Clipped together, the actor's would have shrunk by critic / 1.
    let mut g = grads();
    let total = host(clip_global_norm(&m, &mut g, 1.0).unwrap())[0];
    assert!(total >= critic);
}

/// MAPPO's value normalisation: the debiased moments of what was folded
/// in, normalise and denormalise inverse to each other, a variance floor
/// of 1e-2.
#[test]
fn value_normalization_tracks_the_returns_moments() {
    use pronk::learn::ValueNorm;
    let d = Device::flex();
    let mut vn = ValueNorm::default();
    let r = t2(&[1.0, 3.0, 5.0, 7.0], 2, &d);
    vn.update(&r);
    let (m, s) = vn.mean_std();
    assert!((m - 4.0).abs() < 1e-3, "mean {m}");
    assert!((s - 5.0f32.sqrt()).abs() < 1e-3, "std {s}");
    // A second batch: the EMA weights the two almost equally (β ≈ 1).
    vn.update(&t2(&[14.0, 14.0], 2, &d));
    let (m, _) = vn.mean_std();
    assert!((m - 9.0).abs() < 1e-3, "mean {m}");
    let x = t2(&[-2.0, 0.5, 10.0, 30.0], 2, &d);
    let back = host(vn.denormalize(vn.normalize(x.clone())));
    close(&back, &[-2.0, 0.5, 10.0, 30.0], 1e-4, "round trip");
    let mut flat = ValueNorm::default();
    flat.update(&t2(&[2.0, 2.0], 2, &d));
    assert!((flat.mean_std().1 - 0.1).abs() < 1e-6, "variance floor");
}

/// `N` independent one-step problems: observe `x ∈ U(−1, 1)²`, act `a`,
/// reward `1 − (a − (x₀ − ½ x₁))²`; every step ends an episode.
struct Regression {
    n: usize,
    obs: Tensor<2>,
    d: Device,
}

impl Regression {
    fn target(&self) -> Tensor<1> {
        let x0 = self.obs.clone().narrow(1, 0, 1).reshape([self.n]);
        let x1 = self.obs.clone().narrow(1, 1, 1).reshape([self.n]);
        x0 - x1.mul_scalar(0.5)
    }
    fn draw(&mut self) {
        self.obs = Tensor::<2>::random([self.n, 2], Distribution::Uniform(-1.0, 1.0), &self.d);
    }
}

impl Environment for Regression {
    fn num_envs(&self) -> usize {
        self.n
    }
    fn num_obs(&self) -> usize {
        2
    }
    fn num_critic_obs(&self) -> usize {
        2
    }
    fn num_actions(&self) -> usize {
        1
    }
    fn device(&self) -> Device {
        self.d.clone()
    }
    fn reset(&mut self) -> (Tensor<2>, Tensor<2>) {
        self.draw();
        (self.obs.clone(), self.obs.clone())
    }
    fn step(&mut self, actions: Tensor<2>) -> StepResult {
        let err = actions.reshape([self.n]) - self.target();
        let rewards = err.square().neg().add_scalar(1.0);
        self.draw();
        StepResult {
            obs: self.obs.clone(),
            critic_obs: self.obs.clone(),
            rewards,
            terminated: Tensor::<1, Bool>::full([self.n], true, &self.d),
            timed_out: Tensor::<1, Bool>::full([self.n], false, &self.d),
            reward_terms: vec![],
        }
    }
    fn take_episode_log(&mut self) -> EpisodeLog {
        EpisodeLog::default()
    }
    fn snapshot(&self) -> Vec<Tensor<2>> {
        vec![self.obs.clone()]
    }
    fn restore(&mut self, mut v: Vec<Tensor<2>>) -> Result<(), String> {
        self.obs = v.pop().ok_or("empty")?;
        Ok(())
    }
}

fn small_ppo() -> PpoConfig {
    PpoConfig {
        num_steps_per_env: 4,
        actor_hidden_dims: vec![32, 32],
        critic_hidden_dims: vec![32, 32],
        entropy_coef: 0.0,
        ..PpoConfig::default()
    }
}

/// Mean squared error of the deterministic policy on fresh inputs.
fn policy_error(tr: &Trainer<Regression>) -> f32 {
    let d = tr.env.d.clone();
    let mut probe = Regression {
        n: 512,
        obs: Tensor::zeros([1, 2], &d),
        d,
    };
    probe.draw();
    let a = tr
        .ppo
        .inference()
        .act_inference(probe.obs.clone(), &mut Hidden::default())
        .reshape([512]);
    host((a - probe.target()).square().mean())[0]
}

#[test]
fn ppo_learns_a_small_regression_task_quickly() {
    let _rng = rng_lock();
    let d = Device::flex();
    let env = Regression {
        n: 256,
        obs: Tensor::zeros([1, 2], &d),
        d,
    };
    let mut tr = Trainer::new(env, &small_ppo(), 7);
    let before = policy_error(&tr);
    let mut std = 1.0;
    for _ in 0..40 {
        std = tr.iterate().update.noise_std;
    }
    let after = policy_error(&tr);
    println!("policy MSE {before:.4} -> {after:.4}, noise std {std:.3}");
    assert!(after < 0.02, "PPO did not learn: MSE {before} -> {after}");
    assert!(
        std < 0.8,
        "the noise should shrink as the policy improves, std {std}"
    );
}

#[test]
fn checkpoints_round_trip_bit_exactly() {
    let _rng = rng_lock();
    round_trip(small_ppo(), "mlp");
}

#[test]
fn recurrent_checkpoints_round_trip_bit_exactly() {
    let _rng = rng_lock();
    let gru = PpoConfig {
        rnn_type: RnnType::Gru,
        rnn_hidden_dim: 8,
        ..small_ppo()
    };
    round_trip(gru, "gru");
}

/// Value normalisation's statistics come back with a checkpoint (the next
/// update is the same only then), and a checkpoint trained with it does
/// not load into a learner without it.
#[test]
fn value_normalization_round_trips_in_checkpoints() {
    let _rng = rng_lock();
    let cfg = PpoConfig {
        value_normalization: true,
        ..small_ppo()
    };
    round_trip(cfg.clone(), "valuenorm");
    let d = Device::flex();
    let env = || Regression {
        n: 16,
        obs: Tensor::zeros([1, 2], &d),
        d: d.clone(),
    };
    let mut a = Trainer::new(env(), &cfg, 1);
    a.iterate();
    assert!(a.ppo.value_norm.as_ref().unwrap().debiasing_term > 0.0);
    let dir = std::env::temp_dir().join(format!("pronk_ckpt_vn_{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let ck = checkpoint::save(&dir, &a.ppo, &a.checkpoint_state(), &a.snapshot()).unwrap();
    let mut plain = Trainer::new(env(), &small_ppo(), 1);
    let e = checkpoint::load(&ck, &mut plain.ppo, [2, 2, 1]).unwrap_err();
    assert!(e.contains("value_normalization"), "{e}");
    let _ = std::fs::remove_dir_all(&dir);
}

/// Save after 3 iterations, load into a trainer built with another seed:
/// same weights, and the same weights again after one more update each
/// (Adam's state, the learning rate and the recurrent states came back).
fn round_trip(cfg: PpoConfig, tag: &str) {
    let d = Device::flex();
    let mk = |seed| {
        let env = Regression {
            n: 64,
            obs: Tensor::zeros([1, 2], &d),
            d: d.clone(),
        };
        Trainer::new(env, &cfg, seed)
    };
    let mut a = mk(1);
    for _ in 0..3 {
        a.iterate();
    }
    let dir = std::env::temp_dir().join(format!("pronk_ckpt_{tag}_{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let state = a.checkpoint_state();
    assert_eq!(
        [state.num_obs, state.num_critic_obs, state.num_actions],
        [2, 2, 1]
    );
    let ck = checkpoint::save(&dir, &a.ppo, &state, &a.snapshot()).unwrap();
    assert_eq!(checkpoint::newest(&dir).unwrap(), ck);
    let mut b = mk(2);
    checkpoint::load(&ck, &mut b.ppo, [2, 2, 1]).unwrap();
    b.restore(checkpoint::load_env(&ck, &d).unwrap()).unwrap();
    b.iteration = a.iteration;
    b.seed = a.seed;
    let states =
        |t: &Trainer<Regression>| t.hidden.tensors().into_iter().map(host).collect::<Vec<_>>();
    assert_eq!(states(&a), states(&b), "recurrent states after loading");
    let probe = Tensor::<2>::random([8, 2], Distribution::Uniform(-1.0, 1.0), &d);
    let out = |t: &Trainer<Regression>| {
        host(
            t.ppo
                .inference()
                .act_inference(probe.clone(), &mut Hidden::default()),
        )
    };
    assert_eq!(out(&a), out(&b), "weights after loading");
    assert_eq!(a.ppo.value_norm, b.ppo.value_norm, "return statistics");
    // One more iteration each: the same only if Adam's state came back too.
    a.iterate();
    b.iterate();
    assert_eq!(out(&a), out(&b), "after an update from the loaded state");
    // Wrong sizes and a corrupt file are refused.
    let e = checkpoint::load(&ck, &mut mk(3).ppo, [3, 2, 1]).unwrap_err();
    assert!(e.contains("[2, 2, 1]") && e.contains("[3, 2, 1]"), "{e}");
    std::fs::write(ck.join("model.bpk"), b"not a model").unwrap();
    let e = checkpoint::load(&ck, &mut mk(3).ppo, [2, 2, 1]).unwrap_err();
    assert!(e.contains("model.bpk"), "{e}");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn elu_matches_burns_elu_and_its_gradient() {
    let _rng = rng_lock();
    let d = Device::flex().autodiff();
    let v = [-3.0f32, -0.5, -1e-3, 0.0, 1e-3, 0.7, 4.0];
    let x = t2(&v, 7, &d).require_grad();
    let ours = pronk::learn::mlp::elu(x.clone());
    let burns = burn::tensor::activation::elu(x.clone().detach(), 1.0);
    let (a, b) = (host(ours.clone()), host(burns));
    close(
        &a,
        &b.iter().map(|x| *x as f64).collect::<Vec<_>>(),
        1e-6,
        "elu",
    );
    let g = host(x.grad(&ours.sum().backward()).unwrap());
    let want: Vec<f64> = v
        .iter()
        .map(|x| if *x > 0.0 { 1.0 } else { (*x as f64).exp() })
        .collect();
    close(&g, &want, 1e-5, "elu gradient");
}

#[test]
fn normaliser_statistics_match_the_whole_data() {
    let _rng = rng_lock();
    let d = Device::flex();
    let rows: Vec<f32> = (0..30)
        .map(|i| ((i * 7) % 11) as f32 * 0.5 - (i % 3) as f32)
        .collect();
    let mut n = pronk::learn::Normalizer::new(3, &d);
    n.update(t2(&rows[..12], 3, &d));
    n.update(t2(&rows[12..], 3, &d));
    let s = n.state();
    assert_eq!(s.count, 10.0);
    for k in 0..3 {
        let col: Vec<f64> = (0..10).map(|r| rows[r * 3 + k] as f64).collect();
        let mean = col.iter().sum::<f64>() / 10.0;
        let var = col.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / 10.0;
        assert!(
            (s.mean[k] as f64 - mean).abs() < 1e-5,
            "mean {k}: {} vs {mean}",
            s.mean[k]
        );
        assert!(
            (s.var[k] as f64 - var).abs() < 1e-4,
            "var {k}: {} vs {var}",
            s.var[k]
        );
    }
    let z = host(n.normalize(t2(&rows[..3], 3, &d)));
    for k in 0..3 {
        let want = (rows[k] - s.mean[k]) / (s.var[k].sqrt() + 0.01);
        assert!((z[k] - want).abs() < 1e-5);
    }
    let back = pronk::learn::Normalizer::from_state(&s, &d);
    assert_eq!(back.state(), s, "state round trip");
}

/// MAPPO's `[N, agents · k]` observation through a normaliser of one
/// agent's width: statistics over the `[agents · N, k]` rows, so each
/// agent's constant identifier column keeps a distinct value (per column of
/// the wide observation it would normalise to 0 for every agent).
#[test]
fn normaliser_of_agent_rows_keeps_each_agents_identifier() {
    let _rng = rng_lock();
    let d = Device::flex();
    let (n, agents) = (6, 4);
    // Per agent: one varying value and its id l / 3.
    let wide: Vec<f32> = (0..n)
        .flat_map(|e| {
            (0..agents).flat_map(move |l| [(e * agents + l) as f32 * 0.1, l as f32 / 3.0])
        })
        .collect();
    let mut norm = pronk::learn::Normalizer::new(2, &d);
    norm.update(t2(&wide, 2 * agents, &d));
    let s = norm.state();
    assert_eq!(s.count, (n * agents) as f64, "one row per agent");
    let mean_id = 0.5;
    assert!((s.mean[1] - mean_id).abs() < 1e-6, "{:?}", s.mean);
    let z = host(norm.normalize(t2(&wide, 2 * agents, &d)));
    assert_eq!(z.len(), wide.len());
    let ids: Vec<f32> = (0..agents).map(|l| z[2 * l + 1]).collect();
    for l in 0..agents {
        let want = (l as f32 / 3.0 - s.mean[1]) / (s.var[1].sqrt() + 0.01);
        assert!((ids[l] - want).abs() < 1e-5, "{ids:?}");
    }
    assert!(ids.windows(2).all(|w| w[1] > w[0] + 0.5), "{ids:?}");
}

/// Step a recurrent policy through `T` steps with resets, then replay the
/// same inputs as stored sequences: the update must see exactly what the
/// rollout saw (the carried state, zeroed after each episode end).
fn check_replay(kind: RnnType) {
    let d = Device::flex();
    let shape = MemoryShape {
        kind,
        hidden: 8,
        layers: 2,
    };
    check_replay_of(
        ActorCritic::new(4, 5, 2, &[16], &[16], 1.0, shape, &d),
        [4, 5, 2],
    );
}

/// [`check_replay`] for networks `m` of (obs, critic obs, action) widths `w`.
fn check_replay_of(m: ActorCritic, w: [usize; 3]) {
    let d = Device::flex();
    let (t, b) = (6, 3);
    let obs = Tensor::<3>::random([t, b, w[0]], Distribution::Uniform(-1.0, 1.0), &d);
    let cobs = Tensor::<3>::random([t, b, w[1]], Distribution::Uniform(-1.0, 1.0), &d);
    // env 1 ends an episode after step 2, env 2 after steps 0 and 4.
    let mut dones = vec![0.0f32; t * b];
    for (k, e) in [(2, 1), (0, 2), (4, 2)] {
        dones[k * b + e] = 1.0;
    }
    // A non-zero starting state: two warm-up steps.
    let mut h = m.initial_hidden(b, &d);
    for k in 0..2 {
        m.act_inference(obs.clone().narrow(0, k, 1).reshape([b, w[0]]), &mut h);
        m.value(cobs.clone().narrow(0, k, 1).reshape([b, w[1]]), &mut h);
    }
    let h0 = h.clone();
    let (mut means, mut values) = (Vec::new(), Vec::new());
    for k in 0..t {
        let o = obs.clone().narrow(0, k, 1).reshape([b, w[0]]);
        means.push(m.act_inference(o, &mut h));
        values.push(m.value(cobs.clone().narrow(0, k, 1).reshape([b, w[1]]), &mut h));
        h.reset(t1(&dones[k * b..(k + 1) * b], &d));
    }
    let seq = Sequences {
        steps: t,
        hidden: h0,
        dones: t1(&dones, &d),
    };
    let ev = m.evaluate(
        obs.clone().reshape([t * b, w[0]]),
        cobs.reshape([t * b, w[1]]),
        Tensor::zeros([t * b, w[2]], &d),
        Some(&seq),
    );
    let want_means = host(Tensor::cat(means.clone(), 0));
    let got = host(ev.mean);
    close(
        &got,
        &want_means.iter().map(|x| *x as f64).collect::<Vec<_>>(),
        1e-5,
        "means",
    );
    let want_values = host(Tensor::cat(values, 0));
    close(
        &host(ev.value),
        &want_values.iter().map(|x| *x as f64).collect::<Vec<_>>(),
        1e-5,
        "values",
    );
    // After its episode ended at step 2, env 1 acts at step 3 as from a
    // fresh state.
    let fresh = m.act_inference(
        obs.narrow(0, 3, 1).narrow(1, 1, 1).reshape([1, w[0]]),
        &mut m.initial_hidden(1, &d),
    );
    let step3 = host(means[3].clone().narrow(0, 1, 1));
    close(
        &step3,
        &host(fresh).iter().map(|x| *x as f64).collect::<Vec<_>>(),
        1e-6,
        "reset state",
    );
}

#[test]
fn gru_policy_replays_its_rollout_in_the_update() {
    let _rng = rng_lock();
    check_replay(RnnType::Gru);
}

#[test]
fn lstm_policy_replays_its_rollout_in_the_update() {
    let _rng = rng_lock();
    check_replay(RnnType::Lstm);
}

/// A memory task: a cue `c = ±1` is shown at the first of an episode's
/// three steps only; every step rewards `1 − (a − c)²`. A feed-forward
/// policy sees zeros on steps 2 and 3 and cannot do better than a squared
/// error of 1 there; the critic sees the cue throughout.
struct Recall {
    n: usize,
    cue: Tensor<1>,
    step: usize,
    d: Device,
}

impl Recall {
    const LEN: usize = 3;
    fn obs(&self) -> (Tensor<2>, Tensor<2>) {
        let n = self.n;
        let cue = self.cue.clone().reshape([n, 1]);
        let shown = if self.step == 0 { 1.0 } else { 0.0 };
        let flag = Tensor::<2>::full([n, 1], shown, &self.d);
        let phase = Tensor::<2>::full([n, 1], self.step as f32 / Self::LEN as f32, &self.d);
        (
            Tensor::cat(vec![cue.clone().mul_scalar(shown), flag], 1),
            Tensor::cat(vec![cue, phase], 1),
        )
    }
    fn draw(&mut self) {
        let u = Tensor::<1>::random([self.n], Distribution::Uniform(0.0, 1.0), &self.d);
        self.cue = u.greater_elem(0.5).float().mul_scalar(2.0).sub_scalar(1.0);
        self.step = 0;
    }
}

impl Environment for Recall {
    fn num_envs(&self) -> usize {
        self.n
    }
    fn num_obs(&self) -> usize {
        2
    }
    fn num_critic_obs(&self) -> usize {
        2
    }
    fn num_actions(&self) -> usize {
        1
    }
    fn device(&self) -> Device {
        self.d.clone()
    }
    fn reset(&mut self) -> (Tensor<2>, Tensor<2>) {
        self.draw();
        self.obs()
    }
    fn step(&mut self, actions: Tensor<2>) -> StepResult {
        let err = actions.reshape([self.n]) - self.cue.clone();
        let rewards = err.square().neg().add_scalar(1.0);
        self.step += 1;
        let end = self.step == Self::LEN;
        if end {
            self.draw();
        }
        let (obs, critic_obs) = self.obs();
        StepResult {
            obs,
            critic_obs,
            rewards,
            terminated: Tensor::<1, Bool>::full([self.n], end, &self.d),
            timed_out: Tensor::<1, Bool>::full([self.n], false, &self.d),
            reward_terms: vec![],
        }
    }
    fn take_episode_log(&mut self) -> EpisodeLog {
        EpisodeLog::default()
    }
    fn snapshot(&self) -> Vec<Tensor<2>> {
        vec![]
    }
    fn restore(&mut self, _: Vec<Tensor<2>>) -> Result<(), String> {
        Ok(())
    }
}

/// Squared error of the deterministic policy on the steps after the cue,
/// over one fresh episode per env.
fn recall_error(tr: &Trainer<Recall>) -> f32 {
    let d = tr.env.d.clone();
    let mut env = Recall {
        n: 256,
        cue: Tensor::zeros([256], &d),
        step: 0,
        d: d.clone(),
    };
    let policy = tr.ppo.inference();
    let mut h = policy.initial_hidden(256, &d);
    let (mut obs, _) = env.reset();
    let cue = env.cue.clone();
    let mut err = 0.0;
    for k in 0..Recall::LEN {
        let a = policy.act_inference(obs, &mut h).reshape([256]);
        if k > 0 {
            err += host((a - cue.clone()).square().mean())[0] / (Recall::LEN - 1) as f32;
        }
        obs = env.step(Tensor::zeros([256, 1], &d)).obs;
    }
    err
}

#[test]
fn recurrent_ppo_learns_a_memory_task() {
    let _rng = rng_lock();
    let d = Device::flex();
    let env = Recall {
        n: 128,
        cue: Tensor::zeros([128], &d),
        step: 0,
        d: d.clone(),
    };
    let cfg = PpoConfig {
        num_steps_per_env: 12,
        actor_hidden_dims: vec![32],
        critic_hidden_dims: vec![32],
        entropy_coef: 0.0,
        rnn_type: RnnType::Gru,
        rnn_hidden_dim: 16,
        ..PpoConfig::default()
    };
    let mut tr = Trainer::new(env, &cfg, 3);
    let before = recall_error(&tr);
    for _ in 0..60 {
        tr.iterate();
    }
    let after = recall_error(&tr);
    println!(
        "recall squared error after the cue {before:.4} -> {after:.4} (feed-forward bound: 1)"
    );
    assert!(
        after < 0.25,
        "the GRU policy did not learn to remember: {before} -> {after}"
    );
}

/// MASQ's networks: the GRU after the MLP base, one state per agent,
/// replayed exactly over stored sequences with the resets of the rollout.
#[test]
fn mappo_recurrent_policy_replays_its_rollout_in_the_update() {
    let _rng = rng_lock();
    let d = Device::flex();
    let gru = MemoryShape {
        kind: RnnType::Gru,
        hidden: 8,
        layers: 1,
    };
    for input in [ActorInput::Own, ActorInput::AllAgents] {
        let m = ActorCritic::mappo(16, 5, 8, 4, input, &[16, 16], &[16], 1.0, gru, &d);
        assert!(m.memory_c.is_some(), "the critic has its GRU too");
        check_replay_of(m, [16, 5, 8]);
    }
}

/// MASQ's concatenated actor input: agent `i`'s row is every agent's
/// observation with its own block first and the others in agent order, so
/// each agent's action is the shared layers applied to that row, and every
/// agent's action moves when any agent's observation does.
#[test]
fn mappo_all_agents_input_rows_put_each_agent_first() {
    let _rng = rng_lock();
    let d = Device::flex();
    let (w, a) = (3, 4);
    let m = ActorCritic::mappo(
        w * a,
        7,
        8,
        a,
        ActorInput::AllAgents,
        &[16],
        &[16],
        0.5,
        MemoryShape::NONE,
        &d,
    );
    let obs = Tensor::<2>::random([5, w * a], Distribution::Uniform(-1.0, 1.0), &d);
    let act = m.act_inference(obs.clone(), &mut Hidden::default());
    let l = m.mappo.as_ref().unwrap();
    let blk = |t: &Tensor<2>, i: usize| t.clone().narrow(1, i * w, w);
    for i in 0..a {
        let mut parts = vec![blk(&obs, i)];
        parts.extend((0..a).filter(|j| *j != i).map(|j| blk(&obs, j)));
        let row = Tensor::cat(parts, 1);
        let want = l.head.forward(l.actor_out.forward(pronk::learn::mlp::elu(
            m.actor.forward(l.actor_in.forward(row)),
        )));
        let got = act.clone().narrow(1, 2 * i, 2);
        close(
            &host(got),
            &host(want).iter().map(|x| *x as f64).collect::<Vec<_>>(),
            1e-5,
            "agent row",
        );
    }
    // Moving one agent's observation moves every agent's action.
    let bumped = obs
        .clone()
        .slice_assign([0..5, 0..1], Tensor::<2>::full([5, 1], 3.0, &d));
    let moved = host(m.act_inference(bumped, &mut Hidden::default()) - act);
    for i in 0..a {
        let change: f32 = moved
            .chunks(8)
            .map(|r| r[2 * i].abs() + r[2 * i + 1].abs())
            .sum();
        assert!(change > 1e-6, "agent {i} ignores agent 0's observation");
    }
}

/// One actor for all agents: swapping two agents' observations swaps their
/// actions and log-probabilities; per-agent log-probabilities add up to the
/// joint one, and the critic gives one value per agent.
#[test]
fn mappo_agents_share_one_actor() {
    let _rng = rng_lock();
    let d = Device::flex();
    let m = ActorCritic::mappo(
        12,
        7,
        8,
        4,
        ActorInput::Own,
        &[16],
        &[16],
        0.5,
        MemoryShape::NONE,
        &d,
    );
    let obs = Tensor::<2>::random([5, 12], Distribution::Uniform(-1.0, 1.0), &d);
    let swap = |t: Tensor<2>, w: usize| {
        let blk = |i: usize| t.clone().narrow(1, i * w, w);
        Tensor::cat(vec![blk(2), blk(1), blk(0), blk(3)], 1)
    };
    let a = m.act_inference(obs.clone(), &mut Hidden::default());
    let b = m.act_inference(swap(obs.clone(), 3), &mut Hidden::default());
    assert_eq!(a.dims(), [5, 8]);
    let want = host(swap(a.clone(), 2));
    close(
        &host(b),
        &want.iter().map(|x| *x as f64).collect::<Vec<_>>(),
        1e-6,
        "swapped",
    );
    let actions = Tensor::<2>::random([5, 8], Distribution::Uniform(-1.0, 1.0), &d);
    let cobs = Tensor::<2>::random([5, 7], Distribution::Uniform(-1.0, 1.0), &d);
    let ev = m.evaluate(obs.clone(), cobs.clone(), actions.clone(), None);
    assert_eq!(ev.value.dims(), [5, 4]);
    assert_eq!(ev.log_prob.dims(), [5, 4]);
    let joint = host(log_prob(a, m.log_std_row(), actions.clone()));
    let summed = host(ev.log_prob.clone().sum_dim(1));
    close(
        &summed,
        &joint.iter().map(|x| *x as f64).collect::<Vec<_>>(),
        1e-4,
        "sum",
    );
    let ev2 = m.evaluate(swap(obs, 3), cobs, swap(actions, 2), None);
    let want = host(swap(ev.log_prob, 1));
    close(
        &host(ev2.log_prob),
        &want.iter().map(|x| *x as f64).collect::<Vec<_>>(),
        1e-4,
        "lp",
    );
}

/// Four agents, one shared reward: agent `i` sees `(x₀, x₁, i/3, 1, −1)`
/// of its own draw and should act `x₀ + (2i/3 − 1) x₁`; the reward is
/// `1 − mean_i (a_i − target_i)²`, and every step ends an episode. (The
/// constants keep the information through the actor's input layer norm,
/// which takes away a row's mean and scale.)
struct AgentRegression {
    n: usize,
    x: Tensor<3>,
    d: Device,
}

impl AgentRegression {
    fn ids(&self) -> Tensor<3> {
        let v: Vec<f32> = (0..self.n)
            .flat_map(|_| (0..4).map(|i| i as f32 / 3.0))
            .collect();
        Tensor::<1>::from_data(TensorData::new(v, [self.n * 4]), &self.d).reshape([self.n, 4, 1])
    }
    fn obs(&self) -> Tensor<2> {
        let one = Tensor::<3>::ones([self.n, 4, 1], &self.d);
        Tensor::cat(vec![self.x.clone(), self.ids(), one.clone(), one.neg()], 2)
            .reshape([self.n, 20])
    }
    fn target(&self) -> Tensor<2> {
        let x0 = self.x.clone().narrow(2, 0, 1);
        let x1 = self.x.clone().narrow(2, 1, 1);
        (x0 + x1 * self.ids().mul_scalar(2.0).sub_scalar(1.0)).reshape([self.n, 4])
    }
    fn draw(&mut self) {
        self.x = Tensor::random([self.n, 4, 2], Distribution::Uniform(-1.0, 1.0), &self.d);
    }
}

impl Environment for AgentRegression {
    fn num_envs(&self) -> usize {
        self.n
    }
    fn num_obs(&self) -> usize {
        20
    }
    fn num_critic_obs(&self) -> usize {
        20
    }
    fn num_actions(&self) -> usize {
        4
    }
    fn device(&self) -> Device {
        self.d.clone()
    }
    fn reset(&mut self) -> (Tensor<2>, Tensor<2>) {
        self.draw();
        (self.obs(), self.obs())
    }
    fn step(&mut self, actions: Tensor<2>) -> StepResult {
        let err = (actions - self.target())
            .square()
            .mean_dim(1)
            .reshape([self.n]);
        self.draw();
        StepResult {
            obs: self.obs(),
            critic_obs: self.obs(),
            rewards: err.neg().add_scalar(1.0),
            terminated: Tensor::<1, Bool>::full([self.n], true, &self.d),
            timed_out: Tensor::<1, Bool>::full([self.n], false, &self.d),
            reward_terms: vec![],
        }
    }
    fn take_episode_log(&mut self) -> EpisodeLog {
        EpisodeLog::default()
    }
    fn snapshot(&self) -> Vec<Tensor<2>> {
        vec![self.x.clone().reshape([self.n, 8])]
    }
    fn restore(&mut self, mut v: Vec<Tensor<2>>) -> Result<(), String> {
        self.x = v.pop().ok_or("empty")?.reshape([self.n, 4, 2]);
        Ok(())
    }
}

/// MAPPO (shared actor, 4-value critic, summed objective) solves the
/// per-agent regression: each agent must read its identifier.
#[test]
fn mappo_learns_a_per_agent_task() {
    let _rng = rng_lock();
    let d = Device::flex();
    let env = AgentRegression {
        n: 256,
        x: Tensor::zeros([1, 4, 2], &d),
        d: d.clone(),
    };
    let cfg = PpoConfig {
        algorithm: Algorithm::Mappo,
        ..small_ppo()
    };
    let mut tr = Trainer::new(env, &cfg, 5);
    let error = |tr: &Trainer<AgentRegression>| {
        let mut probe = AgentRegression {
            n: 512,
            x: Tensor::zeros([1, 4, 2], &d),
            d: d.clone(),
        };
        probe.draw();
        let a = tr
            .ppo
            .inference()
            .act_inference(probe.obs(), &mut Hidden::default());
        host((a - probe.target()).square().mean())[0]
    };
    let before = error(&tr);
    for _ in 0..60 {
        tr.iterate();
    }
    let after = error(&tr);
    println!("MAPPO per-agent MSE {before:.4} -> {after:.4}");
    assert!(after < 0.05, "MAPPO did not learn: MSE {before} -> {after}");
}

/// Every parameter's gradient in `a` and `b`, flattened, by parameter.
struct GradPairs<'a> {
    a: &'a GradientsParams,
    b: &'a GradientsParams,
    pairs: Vec<(Vec<f32>, Vec<f32>)>,
}

impl burn::module::ModuleVisitor for GradPairs<'_> {
    fn visit_float<const D: usize>(&mut self, p: &burn::module::Param<Tensor<D>>) {
        let get = |g: &GradientsParams| g.get::<D>(p.id).map(host).unwrap_or_default();
        self.pairs.push((get(self.a), get(self.b)));
    }
}

/// The written-out PPO gradient of the feed-forward update equals Burn's
/// autodiff of the same loss (the path every update took before it), for
/// every parameter, whole or split into row shards, on a batch whose ratios
/// and values fall on both sides of their clip ranges; so do the losses and
/// the KL; for a plain policy and for a teacher (Margolis et al.), whose
/// encoder's gradient comes through the actor's input. Tolerance: 1e-4 of
/// each parameter's largest gradient entry (f32 sums over 512 rows in
/// another order).
#[test]
fn written_out_ppo_gradient_matches_autodiff() {
    use pronk::learn::ppo_gradient::{ppo_loss_gradients, MiniBatch};
    let _rng = rng_lock();
    let d = Device::flex();
    d.seed(11);
    for (clipped_value, teacher) in [(true, false), (false, false), (true, true)] {
        let cfg = PpoConfig {
            actor_hidden_dims: vec![32, 16],
            critic_hidden_dims: vec![24, 16],
            use_clipped_value_loss: clipped_value,
            init_noise_std: 0.7,
            policy: if teacher {
                PolicyKind::Teacher
            } else {
                PolicyKind::Plain
            },
            encoder_hidden_dims: vec![8],
            latent_dim: 5,
            ..PpoConfig::default()
        };
        // A teacher reads x_t (7 columns) and d_t (the last 3).
        let layout = match teacher {
            true => PolicyLayout {
                history: 0,
                frame: 7,
                privileged: 3,
            },
            false => PolicyLayout::plain(10),
        };
        let ppo = pronk::learn::Ppo::new(&cfg, layout, 14, 4, &d);
        let b = 512;
        let normal = |shape: [usize; 2], s: f64| {
            Tensor::<2>::random(shape, Distribution::Normal(0.0, s), &d)
        };
        let obs = normal([b, 10], 1.0);
        let critic_obs = normal([b, 14], 1.0);
        let policy = ppo.inference();
        let mut h = Hidden::default();
        let (actions, lp, means) = policy.act(obs.clone(), &mut h);
        let values = policy.value(critic_obs.clone(), &mut h);
        let old_log_std = policy.log_std_row().add_scalar(0.1);
        // Old log-probabilities, means and values moved off the current
        // ones, so ratios leave [0.8, 1.2], values the clip range, and the
        // KL is not zero.
        let mb = MiniBatch {
            obs,
            critic_obs,
            actions,
            means: means + normal([b, 4], 0.2),
            log_probs: lp + normal([b, 1], 0.3),
            values: values + normal([b, 1], 0.3),
            returns: normal([b, 1], 1.0),
            advantages: normal([b, 1], 1.0),
        };
        let (ga, sa) = ppo.autodiff_loss_gradients(&mb, &old_log_std, None);
        let rows = |r: std::ops::Range<usize>| (mb.rows(r), None);
        for shards in [vec![rows(0..b)], vec![rows(0..200), rows(200..b)]] {
            let (gw, sw) = ppo_loss_gradients(&policy, &shards, &old_log_std, &cfg);
            let what = format!(
                "{} shards, clipped value loss {clipped_value}",
                shards.len()
            );
            let encoder = if teacher { 2 * 2 } else { 0 };
            let params = 3 * 2 + 3 * 2 + 1 + encoder; // weights, biases, log std, encoder
            assert_same_gradients(
                &ppo,
                (&ga, host(sa.clone())),
                (&gw, host(sw)),
                params,
                &what,
            );
        }
    }
}

/// Autodiff's and the written-out pass's statistics (within 1e-5, the KL
/// not zero) and gradients (within 1e-4 of each parameter's largest
/// entry, every one of the `params` parameters with a gradient) agree.
fn assert_same_gradients(
    ppo: &pronk::learn::Ppo,
    (ga, sa): (&GradientsParams, Vec<f32>),
    (gw, sw): (&GradientsParams, Vec<f32>),
    params: usize,
    what: &str,
) {
    use burn::module::Module;
    assert!(sa[3] > 1e-3, "KL {sa:?}");
    for (x, y) in sa.iter().zip(&sw) {
        assert!(
            (x - y).abs() <= 1e-5 * x.abs().max(1.0),
            "{what}: stats {sa:?} vs {sw:?}"
        );
    }
    let mut v = GradPairs {
        a: ga,
        b: gw,
        pairs: vec![],
    };
    ppo.model.visit(&mut v);
    assert_eq!(v.pairs.len(), params, "{what}: parameters");
    for (i, (a, w)) in v.pairs.iter().enumerate() {
        assert!(!a.is_empty() && a.len() == w.len(), "{what}: parameter {i}");
        let scale = a.iter().fold(0.0f32, |m, x| m.max(x.abs()));
        assert!(scale > 0.0, "{what}: parameter {i} has no gradient");
        let err = a
            .iter()
            .zip(w)
            .fold(0.0f32, |m, (x, y)| m.max((x - y).abs()));
        assert!(
            err <= 1e-4 * scale,
            "{what}: parameter {i}: error {err} of {scale}"
        );
    }
}

/// The written-out gradient of recurrent PPO (two stacked GRU layers
/// before each MLP) and of MAPPO (four agents sharing an actor of layer
/// norms, an MLP and a GRU, each agent's rows reading all four blocks or
/// its own; a recurrent and a feed-forward centralised critic) equals
/// Burn's autodiff of the same loss, replayed over sequences of 5 steps
/// of 6 envs from non-zero states with episodes ending inside them, whole
/// or with the envs in two shards. Tolerances as
/// [`assert_same_gradients`]: f32 sums in another order, through time.
#[test]
fn written_out_recurrent_and_mappo_gradients_match_autodiff() {
    let _rng = rng_lock();
    check_recurrent_and_mappo_gradients(&Device::flex());
}

/// [`written_out_recurrent_and_mappo_gradients_match_autodiff`] on
/// lavapipe, where the GRU's gate math runs as Burn's ops (the path every
/// GPU takes) rather than the CPU's host pass.
#[test]
fn written_out_recurrent_and_mappo_gradients_match_autodiff_on_lavapipe() {
    let Some(d) = common::lavapipe_or_skip() else {
        return;
    };
    let _rng = rng_lock();
    let _g = common::gpu_lock();
    check_recurrent_and_mappo_gradients(&d);
}

fn check_recurrent_and_mappo_gradients(d: &Device) {
    use pronk::learn::ppo::sequence_rows;
    use pronk::learn::ppo_gradient::{ppo_loss_gradients, MiniBatch};
    let d = d.clone();
    d.seed(12);
    let cases = [
        (
            "MAPPO, GRU, all agents' input",
            Algorithm::Mappo,
            RnnType::Gru,
            ActorInput::AllAgents,
            1,
        ),
        (
            "MAPPO, GRU, own input",
            Algorithm::Mappo,
            RnnType::Gru,
            ActorInput::Own,
            1,
        ),
        (
            "MAPPO, feed-forward",
            Algorithm::Mappo,
            RnnType::None,
            ActorInput::AllAgents,
            1,
        ),
        (
            "PPO, two GRU layers",
            Algorithm::Ppo,
            RnnType::Gru,
            ActorInput::AllAgents,
            2,
        ),
    ];
    for (what, algorithm, rnn_type, input, layers) in cases {
        let agents = if algorithm == Algorithm::Mappo { 4 } else { 1 };
        let cfg = PpoConfig {
            algorithm,
            num_agents: agents,
            rnn_type,
            rnn_hidden_dim: 8,
            rnn_num_layers: layers,
            mappo_actor_input: input,
            actor_hidden_dims: vec![16, 12],
            critic_hidden_dims: vec![20, 12],
            init_noise_std: 0.7,
            ..PpoConfig::default()
        };
        let (wo, wc, wa) = (4 * 5, 13, 4 * 3);
        let ppo = pronk::learn::Ppo::new(&cfg, PolicyLayout::plain(wo), wc, wa, &d);
        let policy = ppo.inference();
        let (t, m) = (5, 6);
        let b = t * m;
        let normal = |shape: [usize; 2], s: f64| {
            Tensor::<2>::random(shape, Distribution::Normal(0.0, s), &d)
        };
        let (obs, critic_obs) = (normal([b, wo], 1.0), normal([b, wc], 1.0));
        // Non-zero states: two steps from zero.
        let mut h0 = policy.initial_hidden(m, &d);
        for _ in 0..2 {
            policy.act_inference(normal([m, wo], 1.0), &mut h0);
            policy.value(normal([m, wc], 1.0), &mut h0);
        }
        // Env 1 ends an episode after step 1, env 4 after steps 0 and 3.
        let mut dones = vec![0.0f32; b];
        for (k, e) in [(1, 1), (0, 4), (3, 4)] {
            dones[k * m + e] = 1.0;
        }
        let seq = |envs: &[i64]| Sequences {
            steps: t,
            hidden: h0.select(ints(envs, &d)),
            dones: t1(&dones, &d).select(0, ints(&sequence_rows(envs, t, m), &d)),
        };
        let all: Vec<i64> = (0..m as i64).collect();
        let ev = policy.evaluate(
            obs.clone(),
            critic_obs.clone(),
            normal([b, wa], 1.0),
            Some(&seq(&all)),
        );
        let actions = ev.mean.clone() + normal([b, wa], 0.7);
        let ev = policy.evaluate(
            obs.clone(),
            critic_obs.clone(),
            actions.clone(),
            Some(&seq(&all)),
        );
        let old_log_std = policy.log_std_row().add_scalar(0.1);
        // Old log-probabilities, means and values moved off the current
        // ones, so ratios leave [0.8, 1.2], values the clip range, and the
        // KL is not zero.
        let mb = MiniBatch {
            obs,
            critic_obs,
            actions,
            means: ev.mean + normal([b, wa], 0.2),
            log_probs: ev.log_prob + normal([b, agents], 0.3),
            values: ev.value + normal([b, agents], 0.3),
            returns: normal([b, agents], 1.0),
            advantages: normal([b, agents], 1.0),
        };
        let (ga, sa) = ppo.autodiff_loss_gradients(&mb, &old_log_std, Some(&seq(&all)));
        let part = |envs: &[i64]| {
            (
                mb.select(ints(&sequence_rows(envs, t, m), &d)),
                Some(seq(envs)),
            )
        };
        let gru = |l: usize| l * 3 * 2 * 2; // per layer: 3 gates × 2 transforms × weight, bias
        let params = match (algorithm, rnn_type) {
            // MLP bases of 2 layers each, log std, 4 layer norms, 2 heads, 2 GRUs
            (Algorithm::Mappo, RnnType::Gru) => 2 * 2 + 2 * 2 + 1 + 4 * 2 + 2 * 2 + 2 * gru(1),
            // actor base 2 layers, critic MLP 3, log std, 3 layer norms, a head
            (Algorithm::Mappo, _) => 2 * 2 + 3 * 2 + 1 + 3 * 2 + 2,
            _ => 3 * 2 + 3 * 2 + 1 + 2 * gru(layers),
        };
        for shards in [vec![part(&all)], vec![part(&all[..2]), part(&all[2..])]] {
            let (gw, sw) = ppo_loss_gradients(&policy, &shards, &old_log_std, &cfg);
            let what = format!("{what}, {} shards", shards.len());
            assert_same_gradients(
                &ppo,
                (&ga, host(sa.clone())),
                (&gw, host(sw)),
                params,
                &what,
            );
        }
    }
}

/// The GRU replay's gate math in one host pass (the CPU path) and in
/// Burn's ops (every other device) give the same outputs (1e-5) and
/// parameter and input gradients (1e-4 of each one's largest entry) over
/// 7 steps of 5 rows with pre-activations out to ±8 and a state reset.
#[test]
fn gru_gate_math_on_host_matches_burns_ops() {
    use burn::module::Module;
    use burn::nn::GruConfig;
    use pronk::learn::gru_gradient::{gru_backward, gru_sequence_taped_with, GateMath};
    use pronk::learn::param_grads::ParamGrads;
    let _rng = rng_lock();
    let d = Device::flex();
    d.seed(13);
    let cell = GruConfig::new(6, 9, true).init(&d);
    let (t, b) = (7, 5);
    let x = Tensor::<2>::random([t * b, 6], Distribution::Normal(0.0, 3.0), &d);
    let s0 = Tensor::<2>::random([b, 9], Distribution::Uniform(-1.0, 1.0), &d);
    let keep: Vec<Tensor<2>> = (1..t)
        .map(|k| t2(&[1.0, if k == 3 { 0.0 } else { 1.0 }, 1.0, 1.0, 1.0], 1, &d))
        .collect();
    let d_out = Tensor::<2>::random([t * b, 9], Distribution::Normal(0.0, 1.0), &d);
    let run = |math| {
        let (y, tape) = gru_sequence_taped_with(&cell, x.clone(), s0.clone(), keep.clone(), math);
        let mut g = ParamGrads::default();
        let dx = gru_backward(&cell, tape, d_out.clone(), true, &mut g).expect("asked");
        let mut grads = GradientsParams::new();
        g.register(&mut grads);
        (host(y), host(dx), grads)
    };
    let (y_h, dx_h, g_h) = run(GateMath::Host);
    let (y_t, dx_t, g_t) = run(GateMath::Tensors);
    close(
        &y_h,
        &y_t.iter().map(|v| *v as f64).collect::<Vec<_>>(),
        1e-5,
        "outputs",
    );
    let mut pairs = vec![(dx_h, dx_t)];
    let mut v = GradPairs {
        a: &g_h,
        b: &g_t,
        pairs: vec![],
    };
    cell.visit(&mut v);
    pairs.extend(v.pairs);
    assert_eq!(
        pairs.len(),
        1 + 12,
        "input, 3 gates × 2 transforms × weight, bias"
    );
    for (i, (a, w)) in pairs.iter().enumerate() {
        let scale = w.iter().fold(0.0f32, |m, x| m.max(x.abs()));
        assert!(scale > 0.0 && a.len() == w.len(), "gradient {i}");
        let err = a
            .iter()
            .zip(w)
            .fold(0.0f32, |m, (x, y)| m.max((x - y).abs()));
        assert!(err <= 1e-4 * scale, "gradient {i}: error {err} of {scale}");
    }
}

/// An index tensor of `v`.
fn ints(v: &[i64], d: &Device) -> Tensor<1, burn::tensor::Int> {
    Tensor::from_data(TensorData::new(v.to_vec(), [v.len()]), d)
}

/// The taped MLP forward (the one-pass ELU and tanh on the CPU) gives the
/// plain forward's outputs to rounding, and the one-pass ELU, tanh,
/// sigmoid and derivatives match the exact functions across their range.
#[test]
fn taped_mlp_forward_and_one_pass_elu_match_the_plain_ones() {
    use pronk::learn::activation_kernel::{elu_in_place, exp_nonpositive, sigmoid, tanh_in_place};
    use pronk::learn::mlp::Activation;
    let _rng = rng_lock();
    let d = Device::flex();
    d.seed(5);
    let mlp = pronk::learn::mlp::Mlp::new(9, &[33, 17], 3, &d);
    let x = Tensor::<2>::random([64, 9], Distribution::Normal(0.0, 2.0), &d);
    let (y, _) = mlp.forward_taped(x.clone());
    let (a, b) = (host(y), host(mlp.forward(x)));
    let err = a
        .iter()
        .zip(&b)
        .fold(0.0f32, |m, (p, q)| m.max((p - q).abs()));
    assert!(err <= 1e-5, "taped forward differs by {err}");
    // exp within 2 ulp of std's over [-87, 0].
    for i in 0..=200_000 {
        let x = -87.0 * i as f32 / 200_000.0;
        let (got, want) = (exp_nonpositive(x), x.exp());
        let ulp = (got.to_bits() as i64 - want.to_bits() as i64).abs();
        assert!(ulp <= 2, "exp({x}) = {got}, std {want}: {ulp} ulp");
    }
    assert!(exp_nonpositive(f32::NAN).is_nan());
    let v: Vec<f32> = (0..1000).map(|i| (i as f32 - 700.0) * 0.03).collect();
    let (mut y, mut e) = (v.clone(), vec![0.0; v.len()]);
    elu_in_place(&mut y, &mut e);
    for ((x, y), e) in v.iter().zip(&y).zip(&e) {
        let (want_y, want_e) = if *x > 0.0 {
            (*x, 1.0)
        } else {
            (x.exp() - 1.0, x.exp())
        };
        assert!(
            (y - want_y).abs() <= 2e-7 * want_y.abs().max(1.0),
            "elu({x}) = {y}"
        );
        assert!((e - want_e).abs() <= 2e-7, "elu'({x}) = {e}");
    }
    let mut nan = [f32::NAN];
    elu_in_place(&mut nan, &mut [0.0]);
    assert!(nan[0].is_nan(), "NaN stays NaN");
    // tanh and its derivative within 3e-7 of std's over ±20 (saturated at
    // both ends), NaN kept; sigmoid likewise.
    let v: Vec<f32> = (0..=4000).map(|i| (i as f32 - 2000.0) * 0.01).collect();
    let (mut y, mut dy) = (v.clone(), vec![0.0; v.len()]);
    tanh_in_place(&mut y, &mut dy);
    for ((x, y), dy) in v.iter().zip(&y).zip(&dy) {
        let want = (*x as f64).tanh();
        assert!((*y as f64 - want).abs() <= 3e-7, "tanh({x}) = {y}");
        assert!(
            (*dy as f64 - (1.0 - want * want)).abs() <= 6e-7,
            "tanh'({x}) = {dy}"
        );
        let s = 1.0 / (1.0 + (-*x as f64).exp());
        assert!((sigmoid(*x) as f64 - s).abs() <= 3e-7, "sigmoid({x})");
    }
    let mut nan = [f32::NAN];
    tanh_in_place(&mut nan, &mut [0.0]);
    assert!(nan[0].is_nan(), "NaN stays NaN in tanh");
    // A tanh MLP's taped forward matches its plain one too.
    let mlp = pronk::learn::mlp::Mlp::with_activation(9, &[33, 17], 3, Activation::Tanh, &d);
    let x = Tensor::<2>::random([64, 9], Distribution::Normal(0.0, 2.0), &d);
    let (y, _) = mlp.forward_taped(x.clone());
    let (a, b) = (host(y), host(mlp.forward(x.clone())));
    let burn_tanh = {
        let mut x = x;
        for (i, layer) in mlp.layers().iter().enumerate() {
            x = layer.forward(x);
            if i + 1 < mlp.layers().len() {
                x = x.tanh();
            }
        }
        host(x)
    };
    for ((p, q), r) in a.iter().zip(&b).zip(&burn_tanh) {
        assert!(
            (p - q).abs() <= 1e-5 && (p - r).abs() <= 1e-5,
            "tanh MLP: {p} {q} {r}"
        );
    }
    // With autodiff the forward keeps its graph: every layer gets a gradient.
    let ad = d.clone().autodiff();
    let mlp = pronk::learn::mlp::Mlp::new(9, &[33, 17], 3, &ad);
    let x = Tensor::<2>::random([64, 9], Distribution::Normal(0.0, 2.0), &ad);
    let grads = GradientsParams::from_grads(mlp.forward(x).sum().backward(), &mlp);
    assert_eq!(grads.len(), 6, "weights and biases of three layers");
}

/// Checkpoint floats kept in f64 (the return statistics, the learning
/// rate) read back bit for bit, where serde_json's default number parser
/// can be one ulp off (the value below, seen in a run); older files with
/// plain numbers still load.
#[test]
fn checkpoint_f64s_round_trip_exactly() {
    use pronk::learn::ValueNorm;
    let mut rng = pronk::rng::Rng::new(5);
    let mut values = vec![
        0.0017588108778105397,
        1e-300,
        5e-324,
        f64::MAX,
        -0.0,
        1.0 / 3.0,
    ];
    values.extend((0..20_000).map(|_| {
        let bits = rng.next_u64();
        let v = f64::from_bits(bits);
        if v.is_finite() {
            v
        } else {
            0.5
        }
    }));
    for v in values {
        let n = ValueNorm {
            running_mean: v,
            running_mean_sq: v * 0.5,
            debiasing_term: -v,
        };
        let back: ValueNorm = serde_json::from_str(&serde_json::to_string(&n).unwrap()).unwrap();
        assert_eq!(back.running_mean.to_bits(), v.to_bits(), "{v:e}");
        assert_eq!(back.running_mean_sq.to_bits(), (v * 0.5).to_bits(), "{v:e}");
    }
    let old: ValueNorm = serde_json::from_str(
        r#"{"running_mean": 0.25, "running_mean_sq": 1, "debiasing_term": 0.5}"#,
    )
    .unwrap();
    assert_eq!(old.running_mean_sq, 1.0);
}
