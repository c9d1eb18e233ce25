//! Margolis et al.'s teacher–student policy (paper 002, Section III-B, the
//! formulation of RMA): a teacher `π_T(x_t, d_t) = π_b(x_t, g_d(d_t))`
//! whose encoder `g_d` compresses the privileged parameters `d_t` into a
//! latent `z_t` that the policy body `π_b` reads beside `x_t`, trained by
//! PPO; and a student `π_S = π_b(x_t, h_a(x_[t−h:t−1]))` whose adaptation
//! module `h_a` estimates `z_t` from the previous `h` frames, regressed to
//! the frozen encoder's `z_t` by `(ẑ − z)²` on its own rollouts.
//!
//! The policy observation is laid out as [`PolicyLayout`] says:
//! `[x_[t−h:t−1] (history) | x_t (frame) | d_t (privileged)]`.

use burn::module::Module;
use burn::optim::GradientsParams;
use burn::tensor::{Device, Tensor};
use serde::{Deserialize, Serialize};

use super::actor_critic::ActorCritic;
use super::mlp::{LayerGrad, Mlp, MlpTape};
use crate::task::PolicyLayout;

/// What the actor's body reads beside `x_t`.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum PolicyKind {
    /// No latent: the actor reads the whole policy observation.
    #[default]
    Plain,
    /// The encoder's `z_t = g_d(d_t)` (trained with the body by PPO).
    Teacher,
    /// The adaptation module's `ẑ_t = h_a(x_[t−h:t−1])` (trained by
    /// regression to the teacher's `z_t`; body and encoder frozen).
    Student,
}

impl PolicyKind {
    /// The name used in configs (`ppo.policy`).
    pub fn name(self) -> &'static str {
        match self {
            PolicyKind::Plain => "plain",
            PolicyKind::Teacher => "teacher",
            PolicyKind::Student => "student",
        }
    }

    /// Whether an env's policy observation `layout` has what this kind
    /// reads (an error names the config key that is missing).
    pub fn check_layout(self, layout: &PolicyLayout) -> Result<(), String> {
        let needs_privileged = "needs `observations.privileged_policy = true` (the encoder's d_t)";
        match self {
            PolicyKind::Plain => Ok(()),
            _ if layout.privileged == 0 => Err(format!(
                "key `ppo.policy = \"{}\"` {needs_privileged}",
                self.name()
            )),
            PolicyKind::Student if layout.history == 0 => Err(
                "key `ppo.policy = \"student\"` needs `observations.history_length` of at least 2 \
                 (the adaptation module reads the frames before x_t)"
                    .into(),
            ),
            _ => Ok(()),
        }
    }
}

/// The encoder and (for a student) the adaptation module, and where their
/// inputs sit in the policy observation.
#[derive(Module, Debug)]
pub struct LatentInput {
    /// `g_d`: `d_t` `[B, privileged]` → `z_t` `[B, latent]` (ELU MLP).
    pub encoder: Mlp,
    /// `h_a`: `x_[t−h:t−1]` `[B, history]` → `ẑ_t` `[B, latent]` (a
    /// student's; ELU MLP, as RMA's and walk-these-ways').
    pub adaptation: Option<Mlp>,
    /// Columns before `x_t`.
    pub history: usize,
    /// Columns of `x_t`.
    pub frame: usize,
    /// Columns of `d_t`.
    pub privileged: usize,
}

impl LatentInput {
    /// A teacher's (`adaptation_hidden` `None`) or a student's modules for
    /// observations laid out as `layout`.
    pub fn new(
        layout: &PolicyLayout,
        encoder_hidden: &[usize],
        latent: usize,
        adaptation_hidden: Option<&[usize]>,
        device: &Device,
    ) -> Self {
        Self {
            encoder: Mlp::new(layout.privileged, encoder_hidden, latent, device),
            adaptation: adaptation_hidden.map(|h| Mlp::new(layout.history, h, latent, device)),
            history: layout.history,
            frame: layout.frame,
            privileged: layout.privileged,
        }
    }

    /// Teacher or student.
    pub fn kind(&self) -> PolicyKind {
        match self.adaptation {
            Some(_) => PolicyKind::Student,
            None => PolicyKind::Teacher,
        }
    }

    /// `x_t` `[B, frame]` of policy observations `[B, width]`.
    fn frame_of(&self, obs: &Tensor<2>) -> Tensor<2> {
        obs.clone().narrow(1, self.history, self.frame)
    }

    /// `d_t` `[B, privileged]`.
    fn privileged_of(&self, obs: &Tensor<2>) -> Tensor<2> {
        obs.clone()
            .narrow(1, self.history + self.frame, self.privileged)
    }

    /// `x_[t−h:t−1]` `[B, history]`.
    fn history_of(&self, obs: &Tensor<2>) -> Tensor<2> {
        obs.clone().narrow(1, 0, self.history)
    }

    /// The encoder's `z_t` `[B, latent]`: a teacher's latent and a
    /// student's regression target.
    pub fn encoded(&self, obs: &Tensor<2>) -> Tensor<2> {
        self.encoder.forward(self.privileged_of(obs))
    }

    /// The latent the body reads: the teacher's `z_t`, the student's `ẑ_t`.
    pub fn latent(&self, obs: &Tensor<2>) -> Tensor<2> {
        match &self.adaptation {
            Some(a) => a.forward(self.history_of(obs)),
            None => self.encoded(obs),
        }
    }

    /// The body's input `[x_t, latent]` `[B, frame + latent]`.
    pub fn body_input(&self, obs: Tensor<2>) -> Tensor<2> {
        let z = self.latent(&obs);
        Tensor::cat(vec![self.frame_of(&obs), z], 1)
    }

    /// [`Self::body_input`], keeping the encoder's tape for
    /// [`Self::encoder_backward`] (a teacher's; a student's latent is a
    /// constant of the PPO loss: `None`).
    pub fn body_input_taped(&self, obs: Tensor<2>) -> (Tensor<2>, Option<MlpTape>) {
        if self.adaptation.is_some() {
            return (self.body_input(obs), None);
        }
        let (z, tape) = self.encoder.forward_taped(self.privileged_of(&obs));
        (Tensor::cat(vec![self.frame_of(&obs), z], 1), Some(tape))
    }

    /// The encoder's gradients from the gradient of a loss with respect to
    /// the body's input `[B, frame + latent]`.
    pub fn encoder_backward(&self, tape: MlpTape, d_input: Tensor<2>) -> Vec<LayerGrad> {
        let latent = d_input.dims()[1] - self.frame;
        let d_z = d_input.narrow(1, self.frame, latent);
        self.encoder.backward(tape, d_z)
    }

    /// The adaptation loss `mean((ẑ − z)²)` over rows and latent
    /// dimensions of policy observations `obs` `[B, width]`, `[1]`, and its
    /// gradient with respect to the adaptation module's parameters (keyed
    /// by parameter id; `z` is the encoder's, held fixed). Panics on a
    /// teacher, which has no adaptation module.
    pub fn adaptation_gradients(&self, obs: &Tensor<2>) -> (GradientsParams, Tensor<1>) {
        let a = self
            .adaptation
            .as_ref()
            .expect("a student's adaptation module");
        let target = self.encoded(obs);
        let (z_hat, tape) = a.forward_taped(self.history_of(obs));
        let err = z_hat - target;
        let [b, l] = err.dims();
        let loss = err.clone().square().mean();
        let mut grads = GradientsParams::new();
        a.register(
            a.backward(tape, err.mul_scalar(2.0 / (b * l) as f32)),
            &mut grads,
        );
        (grads, loss)
    }
}

/// A student built from `student` (fresh) and a trained `teacher`: the
/// teacher's body, critic, noise and encoder with the student's
/// adaptation module and layout.
pub fn teach(student: ActorCritic, teacher: ActorCritic) -> Result<ActorCritic, String> {
    let (Some(mine), Some(theirs)) = (student.latent, teacher.latent) else {
        return Err("a student is made from a teacher's networks".into());
    };
    Ok(ActorCritic {
        actor: teacher.actor,
        critic: teacher.critic,
        log_std: teacher.log_std,
        latent: Some(LatentInput {
            encoder: theirs.encoder,
            ..mine
        }),
        ..student
    })
}
