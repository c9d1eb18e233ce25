//! Soft actor-critic (Haarnoja et al. 2018, as Stable-Baselines3 and
//! CleanRL build it; Wang et al.'s learner, Section 2.2): a tanh-squashed
//! Gaussian actor, twin Q critics with Polyak-averaged targets, a fixed or
//! learned temperature α, Adam on each. Networks live on the autodiff
//! device; the target critics on the simulation's own.

use burn::module::{Module, ModuleMapper, ModuleVisitor, Param};
use burn::optim::{AdamConfig, GradientsParams, ModuleOptimizer};
use burn::tensor::activation::softplus;
use burn::tensor::{Device, Distribution, Tensor};

use super::mlp::{Activation, Mlp};
use super::replay_buffer::Transitions;
use super::sac_config::SacConfig;

/// Bounds of the actor's log-std (CleanRL's −5 and 2), reached through a
/// tanh so the bound has a gradient.
const LOG_STD: [f32; 2] = [-5.0, 2.0];

/// The policy `a = tanh(μ(s) + σ(s) ε)`: one MLP `[B, obs] → [B, 2A]`
/// (mean, then the log-std before its bound).
#[derive(Module, Debug)]
pub struct SacActor {
    net: Mlp,
}

impl SacActor {
    /// A fresh actor on `device`.
    pub fn new(obs: usize, actions: usize, hidden: &[usize], device: &Device) -> Self {
        Self {
            net: Mlp::with_activation(obs, hidden, 2 * actions, Activation::Tanh, device),
        }
    }

    /// Mean and bounded log-std of the pre-squash Gaussian, `[B, A]` each.
    pub fn gaussian(&self, obs: Tensor<2>) -> (Tensor<2>, Tensor<2>) {
        let out = self.net.forward(obs);
        let a = out.dims()[1] / 2;
        let log_std = bounded_log_std(out.clone().narrow(1, a, a).tanh());
        (out.narrow(1, 0, a), log_std)
    }

    /// A sampled action `[B, A]` in (−1, 1) and its log-density `[B, 1]`
    /// (the Gaussian's, less `Σ log(1 − tanh²u)`, written stably as
    /// `2(log 2 − u − softplus(−2u))`).
    pub fn sample(&self, obs: Tensor<2>) -> (Tensor<2>, Tensor<2>) {
        let eps = standard_normal(obs.dims()[0], self.num_actions(), &obs.device());
        self.sample_with(obs, eps)
    }

    /// The MLP `[B, obs] → [B, 2A]` (mean, then the log-std before its
    /// bound).
    pub fn net(&self) -> &Mlp {
        &self.net
    }

    /// Action width `A`.
    pub fn num_actions(&self) -> usize {
        self.net.output_width() / 2
    }

    /// [`Self::sample`] with the standard normal draw `eps` `[B, A]` given:
    /// `u = μ + σ ε`.
    pub fn sample_with(&self, obs: Tensor<2>, eps: Tensor<2>) -> (Tensor<2>, Tensor<2>) {
        let (mean, log_std) = self.gaussian(obs);
        let u = mean + log_std.clone().exp() * eps.clone();
        let logp = squashed_log_density(&u, eps, log_std);
        (u.tanh(), logp)
    }

    /// The deployed action `tanh(μ(s))`, `[B, A]`.
    pub fn deterministic(&self, obs: Tensor<2>) -> Tensor<2> {
        self.gaussian(obs).0.tanh()
    }
}

/// `log_std ∈ [LOG_STD]` from `tanh` of the network's raw output, `[B, A]`.
fn bounded_log_std(tanh_raw: Tensor<2>) -> Tensor<2> {
    let [lo, hi] = LOG_STD;
    tanh_raw
        .add_scalar(1.0)
        .mul_scalar(0.5 * (hi - lo))
        .add_scalar(lo)
}

/// `log π(tanh u)` for `u = μ + σ ε`: `Σ log N(ε) − log σ − log(1 − tanh²u)`,
/// the squash term as `2 (ln 2 − u − softplus(−2u))` (SB3's stable form),
/// `[B, 1]`.
fn squashed_log_density(u: &Tensor<2>, eps: Tensor<2>, log_std: Tensor<2>) -> Tensor<2> {
    let half_log_2pi = 0.5 * (2.0 * std::f32::consts::PI).ln();
    let gauss = eps.square().mul_scalar(-0.5) - log_std.add_scalar(half_log_2pi);
    let squash = (u.clone().neg().add_scalar(std::f32::consts::LN_2)
        - softplus(u.clone().mul_scalar(-2.0), 1.0))
    .mul_scalar(2.0);
    (gauss - squash).sum_dim(1)
}

/// A standard normal draw `[b, a]` on `device`.
pub fn standard_normal(b: usize, a: usize, device: &Device) -> Tensor<2> {
    Tensor::random([b, a], Distribution::Normal(0.0, 1.0), device)
}

/// Two Q networks `[B, obs + A] → [B, 1]`.
#[derive(Module, Debug)]
pub struct TwinQ {
    q1: Mlp,
    q2: Mlp,
}

impl TwinQ {
    /// Fresh critics on `device`.
    pub fn new(obs: usize, actions: usize, hidden: &[usize], device: &Device) -> Self {
        let q = || Mlp::with_activation(obs + actions, hidden, 1, Activation::Tanh, device);
        Self { q1: q(), q2: q() }
    }

    /// Both values of `(obs, actions)`, `[B, 1]` each.
    pub fn forward(&self, obs: Tensor<2>, actions: Tensor<2>) -> (Tensor<2>, Tensor<2>) {
        let x = Tensor::cat(vec![obs, actions], 1);
        (self.q1.forward(x.clone()), self.q2.forward(x))
    }
}

/// The trainable networks (one record in a checkpoint).
#[derive(Module, Debug)]
pub struct SacNetworks {
    /// The policy.
    pub actor: SacActor,
    /// The twin critics.
    pub critic: TwinQ,
    /// `log α`, `[1]`.
    pub log_alpha: Param<Tensor<1>>,
}

/// What one update did (means over its gradient steps).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct SacStats {
    /// `½ Σ_i mean((Q_i − y)²)`.
    pub critic_loss: f32,
    /// `mean(α log π − min Q)`.
    pub actor_loss: f32,
    /// `−mean(log π)`: the policy's entropy estimate.
    pub entropy: f32,
    /// α after the update.
    pub alpha: f32,
    /// Mean std of the pre-squash Gaussian.
    pub std: f32,
}

/// The learner.
pub struct Sac {
    /// Hyper-parameters.
    pub cfg: SacConfig,
    /// Networks, trainable (autodiff device).
    pub nets: SacNetworks,
    /// Target critics (simulation device).
    pub target: TwinQ,
    /// Adam of the actor, of the critics and of `log α`.
    pub optims: [ModuleOptimizer; 3],
    target_entropy: f32,
}

fn scalar(t: Tensor<1>) -> f32 {
    t.into_data()
        .convert::<f32>()
        .try_to_vec::<f32>()
        .expect("f32")[0]
}

fn adam() -> ModuleOptimizer {
    AdamConfig::new().with_epsilon(1e-8).init()
}

impl Sac {
    /// Fresh networks for observations of width `obs` and `actions`
    /// actions on `device` (made autodiff here for the trainable ones).
    pub fn new(cfg: &SacConfig, obs: usize, actions: usize, device: &Device) -> Self {
        let ad = device.clone().autodiff();
        let h = &cfg.hidden_dims;
        let critic = TwinQ::new(obs, actions, h, &ad);
        let target = critic.valid();
        let log_alpha = Tensor::<1>::from_floats([cfg.alpha.ln()], &ad);
        Self {
            cfg: cfg.clone(),
            nets: SacNetworks {
                actor: SacActor::new(obs, actions, h, &ad),
                critic,
                log_alpha: Param::from_tensor(log_alpha),
            },
            target,
            optims: [adam(), adam(), adam()],
            target_entropy: -(actions as f32),
        }
    }

    /// The actor without autodiff, for rollouts and play.
    pub fn inference(&self) -> SacActor {
        self.nets.actor.valid()
    }

    /// α now (read off the parameter without autodiff: an op on the
    /// trainable leaf would add a node to its graph that no backward pass
    /// frees, and SAC's updates slowed by half over 1,200 of them).
    pub fn alpha(&self) -> f32 {
        scalar(self.nets.log_alpha.valid().val().exp())
    }

    /// The critics' regression target `r + γ (1 − d) (min Q̄(s', a') − α log π(a'|s'))`,
    /// `a' = tanh(μ(s') + σ(s') ε)` for the standard normal draw `eps`
    /// `[B, A]`, `[B, 1]`, without a gradient.
    pub fn critic_target(&self, t: &Transitions, eps: Tensor<2>) -> Tensor<2> {
        let (a2, logp2) = self.inference().sample_with(t.next_obs.clone(), eps);
        let (t1, t2) = self.target.forward(t.next_obs.clone(), a2);
        let v = t1.min_pair(t2) - logp2.mul_scalar(self.alpha());
        let keep = t.terminated.clone().neg().add_scalar(1.0);
        t.rewards.clone() + (keep * v).mul_scalar(self.cfg.gamma)
    }

    /// One gradient step of the critics, the actor and (with `autotune`)
    /// α on `batch`, then the targets' Polyak step. The gradients are
    /// written out ([`Self::critic_gradients`], [`Self::actor_gradients`]).
    pub fn update(&mut self, batch: &Transitions) -> SacStats {
        let lr = self.cfg.learning_rate;
        let [b, a] = batch.actions.dims();
        let device = batch.obs.device();
        let y = self.critic_target(batch, standard_normal(b, a, &device));
        let (grads, critic_loss) = self.critic_gradients(batch, y);
        self.nets.critic = self.optims[1].step(lr, self.nets.critic.clone(), grads);

        let alpha = self.alpha();
        let eps = standard_normal(b, a, &device);
        let (grads, actor_loss, logp) = self.actor_gradients(batch.obs.clone(), eps, alpha);
        self.nets.actor = self.optims[0].step(lr, self.nets.actor.clone(), grads);

        if self.cfg.autotune {
            // α's loss −mean(log α · (log π + H̄)): its gradient in log α.
            let mut grads = GradientsParams::new();
            let d = logp.clone().add_scalar(self.target_entropy).mean().neg();
            grads.register(self.nets.log_alpha.id, d);
            self.nets.log_alpha = self.optims[2].step(lr, self.nets.log_alpha.clone(), grads);
        }
        self.polyak();
        let (_, log_std) = self.inference().gaussian(batch.obs.clone());
        SacStats {
            critic_loss: scalar(critic_loss),
            actor_loss: scalar(actor_loss),
            entropy: -scalar(logp.mean()),
            alpha: self.alpha(),
            std: scalar(log_std.exp().mean()),
        }
    }

    /// The critics' loss `½ (mean (Q₁ − y)² + mean (Q₂ − y)²)` on `batch`
    /// against targets `y` `[B, 1]`, `[1]`, and its gradient with respect
    /// to the critics' parameters (`∂/∂Qᵢ = (Qᵢ − y)/B`), written out.
    pub fn critic_gradients(
        &self,
        batch: &Transitions,
        y: Tensor<2>,
    ) -> (GradientsParams, Tensor<1>) {
        let critic = self.nets.critic.valid();
        let x = Tensor::cat(vec![batch.obs.clone(), batch.actions.clone()], 1);
        let b = x.dims()[0] as f32;
        let mut grads = GradientsParams::new();
        let mut loss = Tensor::zeros([1], &x.device());
        for q in [&critic.q1, &critic.q2] {
            let (v, tape) = q.forward_taped(x.clone());
            let err = v - y.clone();
            loss = loss + err.clone().square().mean().mul_scalar(0.5);
            q.register(q.backward(tape, err.div_scalar(b)), &mut grads);
        }
        (grads, loss)
    }

    /// [`Self::critic_gradients`] through Burn's autodiff (the reference
    /// the written-out pass is tested against).
    pub fn critic_gradients_autodiff(
        &self,
        batch: &Transitions,
        y: Tensor<2>,
    ) -> (GradientsParams, Tensor<1>) {
        let (q1, q2) = self
            .nets
            .critic
            .forward(batch.obs.clone(), batch.actions.clone());
        let loss = ((q1 - y.clone()).square().mean() + (q2 - y).square().mean()).mul_scalar(0.5);
        let grads = GradientsParams::from_grads(loss.backward(), &self.nets.critic);
        (grads, loss.detach().without_autodiff())
    }

    /// The actor's loss `mean(α log π(a|s) − min(Q₁, Q₂)(s, a))` for
    /// `a = tanh(μ + σ ε)` with the standard normal draw `eps` `[B, A]`
    /// (the critics held fixed), `[1]`; its gradient with respect to the
    /// actor's parameters, written out; and `log π` `[B, 1]`. With
    /// `u = μ + σ ε`: `∂ log π/∂u = 2 tanh u`, `∂ log π/∂ log σ = −1` per
    /// dimension (beside the path through `u`), `∂a/∂u = 1 − a²`.
    pub fn actor_gradients(
        &self,
        obs: Tensor<2>,
        eps: Tensor<2>,
        alpha: f32,
    ) -> (GradientsParams, Tensor<1>, Tensor<2>) {
        let (actor, critic) = (self.nets.actor.valid(), self.nets.critic.valid());
        let (out, tape) = actor.net.forward_taped(obs.clone());
        let [b, w] = out.dims();
        let k = w / 2;
        let tanh_raw = out.clone().narrow(1, k, k).tanh();
        let log_std = bounded_log_std(tanh_raw.clone());
        let std = log_std.clone().exp();
        let u = out.narrow(1, 0, k) + std.clone() * eps.clone();
        let logp = squashed_log_density(&u, eps.clone(), log_std);
        let a = u.tanh();
        let x = Tensor::cat(vec![obs.clone(), a.clone()], 1);
        let (q1, t1) = critic.q1.forward_taped(x.clone());
        let (q2, t2) = critic.q2.forward_taped(x);
        let first = q1.clone().lower_equal(q2.clone()).float(); // where Q₁ is the min
        let q_min = q1 * first.clone() + q2 * first.clone().neg().add_scalar(1.0);
        let loss = (logp.clone().mul_scalar(alpha) - q_min).mean();
        let inv_b = 1.0 / b as f32;
        let d_q1 = first.clone().mul_scalar(-inv_b);
        let d_q2 = first.neg().add_scalar(1.0).mul_scalar(-inv_b);
        let d_x = critic.q1.input_gradient(t1, d_q1) + critic.q2.input_gradient(t2, d_q2);
        let d_a = d_x.narrow(1, obs.dims()[1], k);
        let d_u =
            d_a * a.clone().square().neg().add_scalar(1.0) + a.mul_scalar(2.0 * alpha * inv_b);
        let [lo, hi] = LOG_STD;
        let d_log_std = (d_u.clone() * std * eps).sub_scalar(alpha * inv_b);
        let d_raw = d_log_std
            * tanh_raw
                .square()
                .neg()
                .add_scalar(1.0)
                .mul_scalar(0.5 * (hi - lo));
        let mut grads = GradientsParams::new();
        let d_out = Tensor::cat(vec![d_u, d_raw], 1);
        actor
            .net
            .register(actor.net.backward(tape, d_out), &mut grads);
        (grads, loss, logp)
    }

    /// [`Self::actor_gradients`] through Burn's autodiff (the reference).
    pub fn actor_gradients_autodiff(
        &self,
        obs: Tensor<2>,
        eps: Tensor<2>,
        alpha: f32,
    ) -> (GradientsParams, Tensor<1>, Tensor<2>) {
        let (a, logp) = self.nets.actor.sample_with(obs.clone(), eps);
        let (q1, q2) = self.nets.critic.forward(obs, a);
        let loss = (logp.clone().mul_scalar(alpha) - q1.min_pair(q2)).mean();
        let grads = GradientsParams::from_grads(loss.backward(), &self.nets.actor);
        (
            grads,
            loss.detach().without_autodiff(),
            logp.detach().without_autodiff(),
        )
    }

    fn polyak(&mut self) {
        let mut src = Collect(Vec::new());
        self.nets.critic.valid().visit(&mut src);
        let mut mix = Mix {
            src: src.0.into_iter(),
            tau: self.cfg.tau,
        };
        self.target = self.target.clone().map(&mut mix);
    }
}

/// The float parameters of a module, flattened, in visiting order.
struct Collect(Vec<Tensor<1>>);

impl ModuleVisitor for Collect {
    fn visit_float<const D: usize>(&mut self, p: &Param<Tensor<D>>) {
        self.0.push(p.val().flatten(0, D - 1));
    }
}

/// Polyak mixing of another module's [`Collect`]ed parameters into a module
/// of the same structure.
struct Mix<I: Iterator<Item = Tensor<1>>> {
    src: I,
    tau: f32,
}

impl<I: Iterator<Item = Tensor<1>>> ModuleMapper for Mix<I> {
    fn map_float<const D: usize>(&mut self, p: Param<Tensor<D>>) -> Param<Tensor<D>> {
        let s = self.src.next().expect("same structure");
        let tau = self.tau;
        p.map(|t| {
            let dims = t.dims();
            t.mul_scalar(1.0 - tau) + s.reshape(dims).mul_scalar(tau)
        })
    }
}
