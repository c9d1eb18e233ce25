//! SAC: the squashed Gaussian's log-density, the critics' target and the
//! Polyak step on crafted batches, the replay buffer's ring, and SAC
//! learning a small control task that a random policy cannot do.

use burn::module::Module;
use burn::tensor::{Bool, Device, Distribution, Tensor, TensorData};
use pronk::learn::{Environment, ReplayBuffer, Sac, SacConfig, SacTrainer, Transitions};
use pronk::rng::Rng;
use pronk::task::{EpisodeLog, StepResult};

fn host(t: Tensor<2>) -> Vec<f32> {
    t.into_data().convert::<f32>().try_to_vec::<f32>().unwrap()
}

fn t2(v: Vec<f32>, k: usize, d: &Device) -> Tensor<2> {
    let n = v.len() / k;
    Tensor::from_data(TensorData::new(v, [n, k]), d)
}

fn small() -> SacConfig {
    SacConfig {
        batch_size: 128,
        learning_starts: 500,
        buffer_size: 20_000,
        hidden_dims: vec![64, 64],
        num_steps_per_env: 25,
        ..SacConfig::default()
    }
}

/// The sampled actions' log-density is that of `tanh(u)` with `u ~
/// N(μ, σ)`: `log N(u) − Σ log(1 − tanh²u)`, recomputed here from the
/// action itself (`u = atanh a`), to 1e-3 (f32 rounding of atanh near ±1).
#[test]
fn squashed_gaussian_log_density() {
    let d = Device::flex();
    d.seed(7);
    let sac = Sac::new(&small(), 3, 2, &d);
    let actor = sac.inference();
    let obs = Tensor::<2>::random([64, 3], Distribution::Uniform(-1.0, 1.0), &d);
    let (a, logp) = actor.sample(obs.clone());
    let (mean, log_std) = actor.gaussian(obs);
    let (a, logp, mean, log_std) = (host(a), host(logp), host(mean), host(log_std));
    for r in 0..64 {
        let mut want = 0.0f64;
        for k in 0..2 {
            let i = 2 * r + k;
            let x = a[i] as f64;
            if x.abs() > 0.999 {
                want = f64::NAN;
                break;
            }
            let u = x.atanh();
            let s = (log_std[i] as f64).exp();
            let z = (u - mean[i] as f64) / s;
            want += -0.5 * z * z
                - s.ln()
                - 0.5 * (2.0 * std::f64::consts::PI).ln()
                - (1.0 - x * x).ln();
        }
        if want.is_finite() {
            assert!(
                (logp[r] as f64 - want).abs() < 1e-3,
                "row {r}: {} vs {want}",
                logp[r]
            );
        }
    }
}

/// The critics' target: `r` where the episode terminated, else `r + γ
/// (min Q̄(s', a') − α log π(a'|s'))` for a given draw of `a'`, to rounding.
#[test]
fn critic_target_on_a_crafted_batch() {
    let d = Device::flex();
    let cfg = SacConfig {
        gamma: 0.9,
        alpha: 0.5,
        ..small()
    };
    let sac = Sac::new(&cfg, 2, 1, &d);
    let batch = Transitions {
        obs: t2(vec![0.1, 0.2, -0.3, 0.4, 0.5, -0.6], 2, &d),
        actions: t2(vec![0.5, -0.5, 0.0], 1, &d),
        rewards: t2(vec![1.0, 2.0, -1.0], 1, &d),
        next_obs: t2(vec![0.2, 0.1, -0.1, 0.0, 0.9, 0.9], 2, &d),
        terminated: t2(vec![0.0, 1.0, 0.0], 1, &d),
    };
    let eps = t2(vec![0.3, -1.2, 0.7], 1, &d);
    let y = host(sac.critic_target(&batch, eps.clone()));
    let (a2, logp2) = sac.inference().sample_with(batch.next_obs.clone(), eps);
    let (q1, q2) = sac.target.forward(batch.next_obs.clone(), a2);
    let (q1, q2, logp2) = (host(q1), host(q2), host(logp2));
    let r = [1.0f32, 2.0, -1.0];
    for i in 0..3 {
        let want = if i == 1 {
            r[i]
        } else {
            r[i] + 0.9 * (q1[i].min(q2[i]) - 0.5 * logp2[i])
        };
        assert!((y[i] - want).abs() < 1e-5, "row {i}: {} vs {want}", y[i]);
    }
}

/// With τ = 1 the target critics equal the critics after an update; with
/// τ = 0 they stay as they were; and α stays fixed without `autotune` but
/// moves with it.
#[test]
fn polyak_step_and_temperature() {
    let d = Device::flex();
    let batch = |d: &Device| Transitions {
        obs: Tensor::random([32, 2], Distribution::Uniform(-1.0, 1.0), d),
        actions: Tensor::random([32, 1], Distribution::Uniform(-1.0, 1.0), d),
        rewards: Tensor::random([32, 1], Distribution::Uniform(-1.0, 1.0), d),
        next_obs: Tensor::random([32, 2], Distribution::Uniform(-1.0, 1.0), d),
        terminated: Tensor::zeros([32, 1], d),
    };
    let probe = t2(vec![0.3, -0.2], 2, &d);
    let act = t2(vec![0.1], 1, &d);
    let values = |s: &Sac, target: bool| {
        let (a, b) = match target {
            true => s.target.forward(probe.clone(), act.clone()),
            false => s.nets.critic.valid().forward(probe.clone(), act.clone()),
        };
        [host(a)[0], host(b)[0]]
    };
    let mut full = Sac::new(
        &SacConfig {
            tau: 1.0,
            ..small()
        },
        2,
        1,
        &d,
    );
    full.update(&batch(&d));
    assert_eq!(values(&full, true), values(&full, false));
    let mut none = Sac::new(
        &SacConfig {
            tau: 0.0,
            ..small()
        },
        2,
        1,
        &d,
    );
    let before = values(&none, true);
    let s = none.update(&batch(&d));
    assert_eq!(values(&none, true), before);
    assert_ne!(values(&none, false), before);
    assert!((s.alpha - 0.2).abs() < 1e-6, "fixed α moved: {}", s.alpha);
    let mut auto = Sac::new(
        &SacConfig {
            autotune: true,
            ..small()
        },
        2,
        1,
        &d,
    );
    let s = auto.update(&batch(&d));
    assert!((s.alpha - 0.2).abs() > 1e-6, "learned α did not move");
}

/// Every parameter's gradient in `a` and `b` of `m`, flattened.
fn grad_pairs<M: Module>(
    m: &M,
    a: &burn::optim::GradientsParams,
    b: &burn::optim::GradientsParams,
) -> Vec<(Vec<f32>, Vec<f32>)> {
    struct Pairs<'a> {
        a: &'a burn::optim::GradientsParams,
        b: &'a burn::optim::GradientsParams,
        out: Vec<(Vec<f32>, Vec<f32>)>,
    }
    impl burn::module::ModuleVisitor for Pairs<'_> {
        fn visit_float<const D: usize>(&mut self, p: &burn::module::Param<Tensor<D>>) {
            let get = |g: &burn::optim::GradientsParams| {
                g.get::<D>(p.id)
                    .map(|t| t.into_data().convert::<f32>().try_to_vec::<f32>().unwrap())
                    .unwrap_or_default()
            };
            self.out.push((get(self.a), get(self.b)));
        }
    }
    let mut v = Pairs { a, b, out: vec![] };
    m.visit(&mut v);
    v.out
}

/// SAC's written-out gradients equal Burn's autodiff of the same losses:
/// the critics' on a batch against fixed targets, and the actor's through
/// both (fixed) critics, the smaller taken per row, with the same standard
/// normal draw and log stds pushed towards both bounds. Every parameter
/// within 1e-4 of its largest gradient entry (f32 sums in another order),
/// the losses and `log π` within 1e-5 (relative).
#[test]
fn written_out_sac_gradients_match_autodiff() {
    let d = Device::flex();
    d.seed(21);
    let sac = Sac::new(&small(), 5, 3, &d);
    let uniform =
        |shape: [usize; 2], s: f64| Tensor::<2>::random(shape, Distribution::Uniform(-s, s), &d);
    let b = 200;
    let batch = Transitions {
        obs: uniform([b, 5], 3.0),
        actions: uniform([b, 3], 1.0),
        rewards: uniform([b, 1], 1.0),
        next_obs: uniform([b, 5], 3.0),
        terminated: Tensor::zeros([b, 1], &d),
    };
    let y = uniform([b, 1], 2.0);
    let (gw, lw) = sac.critic_gradients(&batch, y.clone());
    let (ga, la) = sac.critic_gradients_autodiff(&batch, y);
    let close = |x: f32, y: f32| (x - y).abs() <= 1e-5 * x.abs().max(1.0);
    let (lw, la) = (host(lw.unsqueeze()), host(la.unsqueeze()));
    assert!(close(lw[0], la[0]), "critic loss {lw:?} vs {la:?}");
    let check = |pairs: Vec<(Vec<f32>, Vec<f32>)>, n: usize, what: &str| {
        assert_eq!(pairs.len(), n, "{what}: parameters");
        for (i, (w, a)) in pairs.iter().enumerate() {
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
    };
    check(grad_pairs(&sac.nets.critic, &gw, &ga), 2 * 3 * 2, "critics");
    let eps = Tensor::<2>::random([b, 3], Distribution::Normal(0.0, 1.0), &d);
    // Inputs of ±3 drive some raw log stds into tanh's flat ends.
    let (gw, lw, pw) = sac.actor_gradients(batch.obs.clone(), eps.clone(), 0.3);
    let (ga, la, pa) = sac.actor_gradients_autodiff(batch.obs.clone(), eps, 0.3);
    let (lw, la) = (host(lw.unsqueeze()), host(la.unsqueeze()));
    assert!(close(lw[0], la[0]), "actor loss {lw:?} vs {la:?}");
    for (x, y) in host(pw).iter().zip(host(pa)) {
        assert!(close(*x, y), "log π {x} vs {y}");
    }
    check(grad_pairs(&sac.nets.actor, &gw, &ga), 3 * 2, "actor");
}

/// A ring of 5: after 3 + 4 rows it holds the last 5 (rows 2 to 6), and
/// every sample is one of them.
#[test]
fn replay_buffer_wraps_around() {
    let d = Device::flex();
    let mut b = ReplayBuffer::new(5, 1, 1, &d);
    let push = |b: &mut ReplayBuffer, v: Vec<f32>| {
        let k = v.len();
        let col = t2(v, 1, &d);
        b.push(&Transitions {
            obs: col.clone(),
            actions: col.clone(),
            rewards: col.clone(),
            next_obs: col.clone(),
            terminated: Tensor::zeros([k, 1], &d),
        });
    };
    push(&mut b, vec![0.0, 1.0, 2.0]);
    assert_eq!(b.len(), 3);
    push(&mut b, vec![3.0, 4.0, 5.0, 6.0]);
    assert_eq!(b.len(), 5);
    let mut rng = Rng::new(1);
    let s = b.sample(400, &mut rng);
    let mut seen: Vec<f32> = host(s.obs.clone());
    assert_eq!(host(s.rewards), seen);
    seen.sort_by(f32::total_cmp);
    seen.dedup();
    assert_eq!(seen, vec![2.0, 3.0, 4.0, 5.0, 6.0]);
}

/// Reach a goal on a line: observe `(x, g)`, move `x ← clip(x + 0.25 a)`,
/// reward `−|x − g|` per step, 10-step episodes that time out (so the
/// time-out bootstrap is in play). A random policy averages about −0.75 per
/// step; steering to the goal and staying there about −0.2.
struct Reach {
    n: usize,
    x: Tensor<2>,
    step: usize,
    d: Device,
}

impl Reach {
    const LEN: usize = 10;
    fn draw(&mut self) {
        self.x = Tensor::random([self.n, 2], Distribution::Uniform(-1.0, 1.0), &self.d);
        self.step = 0;
    }
}

impl Environment for Reach {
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
        (self.x.clone(), self.x.clone())
    }
    fn step(&mut self, actions: Tensor<2>) -> StepResult {
        let n = self.n;
        let pos = (self.x.clone().narrow(1, 0, 1) + actions.clamp(-1.0, 1.0).mul_scalar(0.25))
            .clamp(-2.0, 2.0);
        let goal = self.x.clone().narrow(1, 1, 1);
        let rewards = (pos.clone() - goal.clone()).abs().neg().reshape([n]);
        self.x = Tensor::cat(vec![pos, goal], 1);
        self.step += 1;
        let over = self.step == Self::LEN;
        if over {
            self.draw();
        }
        StepResult {
            obs: self.x.clone(),
            critic_obs: self.x.clone(),
            rewards,
            terminated: Tensor::<1, Bool>::full([n], false, &self.d),
            timed_out: Tensor::<1, Bool>::full([n], over, &self.d),
            reward_terms: vec![],
        }
    }
    fn take_episode_log(&mut self) -> EpisodeLog {
        EpisodeLog::default()
    }
    fn snapshot(&self) -> Vec<Tensor<2>> {
        vec![self.x.clone()]
    }
    fn restore(&mut self, mut v: Vec<Tensor<2>>) -> Result<(), String> {
        self.x = v.pop().ok_or("empty")?;
        Ok(())
    }
}

/// Mean per-step reward of `act` over 20 fresh episodes of 16 envs.
fn score(act: &mut dyn FnMut(Tensor<2>) -> Tensor<2>, d: &Device) -> f32 {
    let mut env = Reach {
        n: 16,
        x: Tensor::zeros([16, 2], d),
        step: 0,
        d: d.clone(),
    };
    d.seed(99);
    let (mut obs, _) = env.reset();
    let mut sum = 0.0;
    for _ in 0..20 * Reach::LEN {
        let r = env.step(act(obs));
        sum += host(r.rewards.reshape([16, 1])).iter().sum::<f32>() / 16.0;
        obs = r.obs;
    }
    sum / (20 * Reach::LEN) as f32
}

/// 24,000 env steps (16 envs) of SAC with 1.5k gradient steps take the
/// deterministic policy from a random one's ≈ −0.75 per step to better
/// than −0.35 (an optimal one gets ≈ −0.2).
#[test]
fn sac_learns_to_reach_a_goal() {
    let d = Device::flex();
    let env = Reach {
        n: 16,
        x: Tensor::zeros([16, 2], &d),
        step: 0,
        d: d.clone(),
    };
    let mut trainer = SacTrainer::new(env, &small(), 3);
    let mut random = |o: Tensor<2>| {
        Tensor::random(
            [o.dims()[0], 1],
            Distribution::Uniform(-1.0, 1.0),
            &o.device(),
        )
    };
    let random_score = score(&mut random, &d);
    for _ in 0..60 {
        trainer.iterate();
    }
    let actor = trainer.sac.inference();
    let learned = score(&mut |o| actor.deterministic(o), &d);
    assert!(random_score < -0.6, "random policy scored {random_score}");
    assert!(
        learned > -0.35,
        "SAC scored {learned} per step (random {random_score})"
    );
}

/// Each iteration reports α after its last update: NaN while the buffer
/// fills (no update), then the learner's α; with autotune it moves.
#[test]
fn iterations_report_alpha() {
    let d = Device::flex();
    let env = Reach {
        n: 16,
        x: Tensor::zeros([16, 2], &d),
        step: 0,
        d: d.clone(),
    };
    let cfg = SacConfig {
        autotune: true,
        ..small()
    };
    let mut trainer = SacTrainer::new(env, &cfg, 3);
    // 16 envs × 25 steps = 400 < learning_starts (500): no update yet.
    assert!(trainer.iterate().update.alpha.is_nan());
    let alphas: Vec<f32> = (0..3).map(|_| trainer.iterate().update.alpha).collect();
    assert_eq!(*alphas.last().unwrap(), trainer.sac.alpha());
    assert!(
        alphas.iter().all(|a| a.is_finite() && *a > 0.0),
        "{alphas:?}"
    );
    assert_ne!(alphas[0], alphas[2], "learned α moves");
}
