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
        let [lo, hi] = LOG_STD;
        let log_std = out
            .clone()
            .narrow(1, a, a)
            .tanh()
            .add_scalar(1.0)
            .mul_scalar(0.5 * (hi - lo))
            .add_scalar(lo);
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
        let half_log_2pi = 0.5 * (2.0 * std::f32::consts::PI).ln();
        let gauss = eps.square().mul_scalar(-0.5) - log_std.add_scalar(half_log_2pi);
        let squash = (u.clone().neg().add_scalar(std::f32::consts::LN_2)
            - softplus(u.clone().mul_scalar(-2.0), 1.0))
        .mul_scalar(2.0);
        let logp = (gauss - squash).sum_dim(1);
        (u.tanh(), logp)
    }

    /// The deployed action `tanh(μ(s))`, `[B, A]`.
    pub fn deterministic(&self, obs: Tensor<2>) -> Tensor<2> {
        self.gaussian(obs).0.tanh()
    }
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
    /// α on `batch`, then the targets' Polyak step.
    pub fn update(&mut self, batch: &Transitions) -> SacStats {
        let lr = self.cfg.learning_rate;
        let [b, a] = batch.actions.dims();
        let y = self.critic_target(batch, standard_normal(b, a, &batch.obs.device()));
        let (q1, q2) = self
            .nets
            .critic
            .forward(batch.obs.clone(), batch.actions.clone());
        let critic_loss =
            ((q1 - y.clone()).square().mean() + (q2 - y).square().mean()).mul_scalar(0.5);
        let grads = GradientsParams::from_grads(critic_loss.backward(), &self.nets.critic);
        self.nets.critic = self.optims[1].step(lr, self.nets.critic.clone(), grads);

        let alpha = self.alpha();
        let (a, logp) = self.nets.actor.sample(batch.obs.clone());
        let (q1, q2) = self.nets.critic.forward(batch.obs.clone(), a);
        let actor_loss = (logp.clone().mul_scalar(alpha) - q1.min_pair(q2)).mean();
        let grads = GradientsParams::from_grads(actor_loss.backward(), &self.nets.actor);
        self.nets.actor = self.optims[0].step(lr, self.nets.actor.clone(), grads);

        let logp = logp.detach();
        if self.cfg.autotune {
            let la = self.nets.log_alpha.val();
            let loss = (la.reshape([1, 1]) * logp.clone().add_scalar(self.target_entropy))
                .mean()
                .neg();
            let mut grads = GradientsParams::new();
            let g = loss.backward();
            if let Some(d) = self.nets.log_alpha.grad(&g) {
                grads.register(self.nets.log_alpha.id, d);
            }
            self.nets.log_alpha = self.optims[2].step(lr, self.nets.log_alpha.clone(), grads);
        }
        self.polyak();
        let (_, log_std) = self.inference().gaussian(batch.obs.clone());
        SacStats {
            critic_loss: scalar(critic_loss.detach()),
            actor_loss: scalar(actor_loss.detach()),
            entropy: -scalar(logp.mean().without_autodiff()),
            alpha: self.alpha(),
            std: scalar(log_std.exp().mean()),
        }
    }

    /// `target ← τ critic + (1 − τ) target`.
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
