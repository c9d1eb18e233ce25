//! Wang et al.'s reference action generator (Section 3, Algorithm 2): a
//! Hopf CPG per env drives an RBF network whose output is the reference
//! joint targets `q_ref` `[N, nj]` the policy's actions are residuals on
//! (Eq. 10: `q̂ = q_ref + Δq`). The network is fitted to joint angles from
//! the legs' inverse kinematics along each foot's marker path, the legs
//! phase-shifted by the gait's offsets; every env has its own weights so
//! that a population of paths can be evaluated in one batched rollout.

use burn::tensor::{Bool, Device, Tensor};
use glam::Vec3;
use serde::{Deserialize, Serialize};

use super::foot_trajectory::{initial_markers, point_at};
use super::gait::Gait;
use super::hopf_cpg::Hopf;
use super::rbf_network::{weights_tensor, RbfNetwork};
use crate::learn::reference_search::SearchMethod;
use crate::model::{Leg, RobotModel};
use crate::physics::kinematics::{leg_foot, leg_inverse_kinematics};

/// `[reference]`: the CPG + RBFN reference trajectory.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ReferenceConfig {
    /// Make joint actions residuals on the generated reference.
    pub enabled: bool,
    /// CPG period `T` (s; Wang §3: `T = 2`).
    pub period: f32,
    /// RBF kernels `H` (Wang §3: 20).
    pub kernels: usize,
    /// Kernel variance `σ²` (Wang §3: 0.04).
    pub sigma2: f32,
    /// Hopf convergence rate `α` (1/s; not in the paper).
    pub convergence: f32,
    /// Legs' phase offsets (the paper's Fig. 6 shows diagonal pairs: trot).
    pub gait: Gait,
    /// Fraction of the cycle each foot is on the ground in the initial path.
    pub duty: f32,
    /// Stance stroke of the initial path (m; not in the paper).
    pub step_length: f32,
    /// Swing height of the initial path (m; not in the paper).
    pub swing_height: f32,
    /// Markers `k` along each foot's path (the genetic algorithm's genes
    /// are their `2k` offsets; not in the paper).
    pub markers: usize,
    /// How SAC runs update the path: `none` (fixed; groups 0/1),
    /// `genetic` (groups 2/5), `uniform` (group 3), `normal` (group 4).
    pub search: SearchMethod,
    /// Training env steps before the first search (§4.3: 10,000).
    pub first_update: usize,
    /// Training env steps between searches (§4.3: 50,000).
    pub update_interval: usize,
    /// Candidates per generation (§4.3: 40).
    pub population: usize,
    /// Generations per search (§4.3: 10 "episodes").
    pub generations: usize,
    /// Policy steps of each evaluation episode (not in the paper).
    pub eval_steps: usize,
    /// Envs per candidate, whose returns are averaged (not in the paper).
    pub envs_per_candidate: usize,
    /// Mutation std / random increment scale σ (m; §4.4: 0.01).
    pub sigma: f32,
    /// Bound on each marker offset (m; not in the paper).
    pub max_offset: f32,
    /// Put the evaluation rollouts into SAC's replay buffer (§3).
    pub share_replay: bool,
}

impl Default for ReferenceConfig {
    fn default() -> Self {
        Self {
            enabled: false,
            period: 2.0,
            kernels: 20,
            sigma2: 0.04,
            convergence: 10.0,
            gait: Gait::Trot,
            duty: 0.5,
            step_length: 0.1,
            swing_height: 0.06,
            markers: 12,
            search: SearchMethod::None,
            first_update: 10_000,
            update_interval: 50_000,
            population: 40,
            generations: 10,
            eval_steps: 150,
            envs_per_candidate: 2,
            sigma: 0.01,
            max_offset: 0.05,
            share_replay: true,
        }
    }
}

impl ReferenceConfig {
    /// Reject values the generator cannot use, naming the key.
    pub fn validate(&self) -> Result<(), String> {
        let pos = [
            ("period", self.period),
            ("sigma2", self.sigma2),
            ("convergence", self.convergence),
        ];
        for (k, v) in pos {
            if !(v.is_finite() && v > 0.0) {
                return Err(format!("key `reference.{k}` must be positive, got {v}"));
            }
        }
        for (k, v) in [
            ("step_length", self.step_length),
            ("swing_height", self.swing_height),
        ] {
            if !(v.is_finite() && (0.0..=0.5).contains(&v)) {
                return Err(format!(
                    "key `reference.{k}` must be in [0, 0.5] m, got {v}"
                ));
            }
        }
        if !(self.duty > 0.0 && self.duty < 1.0) {
            return Err(format!(
                "key `reference.duty` must be in (0, 1), got {}",
                self.duty
            ));
        }
        if self.kernels < 2 {
            return Err(format!(
                "key `reference.kernels` must be at least 2, got {}",
                self.kernels
            ));
        }
        if self.markers < 3 {
            return Err(format!(
                "key `reference.markers` must be at least 3, got {}",
                self.markers
            ));
        }
        let counts = [
            ("update_interval", self.update_interval),
            ("population", self.population),
            ("generations", self.generations),
            ("eval_steps", self.eval_steps),
            ("envs_per_candidate", self.envs_per_candidate),
        ];
        for (k, v) in counts {
            if v == 0 {
                return Err(format!("key `reference.{k}` must be at least 1"));
            }
        }
        for (k, v) in [("sigma", self.sigma), ("max_offset", self.max_offset)] {
            if !(v.is_finite() && v > 0.0 && v <= 0.5) {
                return Err(format!(
                    "key `reference.{k}` must be in (0, 0.5] m, got {v}"
                ));
            }
        }
        if self.search != SearchMethod::None && !self.enabled {
            return Err("key `reference.search` needs `reference.enabled = true`".into());
        }
        Ok(())
    }
}

/// The generator of every env: CPG states and per-env network weights.
pub struct ReferenceGait {
    /// Settings.
    pub cfg: ReferenceConfig,
    hopf: Hopf,
    rbf: RbfNetwork,
    model: RobotModel,
    legs: Vec<Leg>,
    stand: Vec<f32>,
    /// Each foot's standing position relative to its hip (m, base axes).
    stand_feet: Vec<Vec3>,
    /// The initial path's markers (offsets from the standing foot, m).
    pub base_markers: Vec<[f32; 2]>,
    /// CPG states `ρ`, `[N, 2]`.
    pub rho: Tensor<2>,
    /// Network weights `[W; b]` per env, `[N, H + 1, nj]`.
    pub weights: Tensor<3>,
}

impl ReferenceGait {
    /// The generator of `cfg` for `n` envs of `model` standing at `stand`
    /// (`[nj]`), every env on the initial path, CPGs at phase 0.
    pub fn new(
        cfg: &ReferenceConfig,
        model: &RobotModel,
        stand: &[f32],
        n: usize,
        device: &Device,
    ) -> Result<Self, String> {
        let legs = model.legs()?;
        if legs.len() != 4 {
            return Err(format!(
                "key `reference.enabled` needs a quadruped with 4 legs; robot `{}` has {}",
                model.name,
                legs.len()
            ));
        }
        let stand_feet = legs.iter().map(|l| leg_foot(model, l, stand).0).collect();
        let base_markers =
            initial_markers(cfg.markers, cfg.step_length, cfg.swing_height, cfg.duty);
        let hopf = Hopf::new(cfg.period, cfg.convergence);
        let mut g = Self {
            cfg: cfg.clone(),
            hopf,
            rbf: RbfNetwork::new(cfg.kernels, cfg.sigma2),
            model: model.clone(),
            legs,
            stand: stand.to_vec(),
            stand_feet,
            base_markers,
            rho: hopf.on_cycle(Tensor::zeros([n], device)),
            weights: Tensor::zeros([n, cfg.kernels + 1, stand.len()], device),
        };
        let w = g.fit(&vec![[0.0; 2]; cfg.markers])?;
        g.set_weights(&vec![w.as_slice(); n]);
        Ok(g)
    }

    /// Markers `k`.
    pub fn num_markers(&self) -> usize {
        self.base_markers.len()
    }

    /// Network weights (`(H + 1) × nj`, row-major) for the path whose
    /// markers are the initial ones plus `added` (`k` offsets `v_a`, m): the
    /// joint angles along it from the legs' inverse kinematics at 200
    /// phases of the cycle, fitted by [`RbfNetwork::fit`]. An error if a
    /// marker is out of a leg's reach (by more than 1 mm).
    pub fn fit(&self, added: &[[f32; 2]]) -> Result<Vec<f32>, String> {
        const SAMPLES: usize = 200;
        let markers: Vec<[f32; 2]> = self
            .base_markers
            .iter()
            .zip(added)
            .map(|(m, a)| [m[0] + a[0], m[1] + a[1]])
            .collect();
        let offsets = self.cfg.gait.offsets();
        let mut q = self.stand.clone();
        let mut states = Vec::with_capacity(SAMPLES);
        let mut targets = Vec::with_capacity(SAMPLES);
        for m in 0..SAMPLES {
            let phase = m as f32 / SAMPLES as f32;
            let a = 2.0 * std::f32::consts::PI * phase;
            states.push([a.cos(), a.sin()]);
            for (l, leg) in self.legs.iter().enumerate() {
                let [dx, dz] = point_at(&markers, phase + offsets[l]);
                let target = self.stand_feet[l] + Vec3::new(dx, 0.0, dz);
                let (ql, residual) = leg_inverse_kinematics(&self.model, leg, target, &q);
                if residual > 1e-3 {
                    return Err(format!(
                        "reference foot path out of reach: leg {l} misses ({dx:.3}, {dz:.3}) m from its standing foot by {residual:.3} m"
                    ));
                }
                for (k, &j) in leg.joints.iter().enumerate() {
                    q[j] = ql[k];
                }
            }
            targets.push(q.clone());
        }
        Ok(self.rbf.fit(&states, &targets))
    }

    /// Give env `e` the weights `per_env[e]` (each from [`Self::fit`]).
    pub fn set_weights(&mut self, per_env: &[&[f32]]) {
        let [_, p, k] = self.weights.dims();
        self.weights = weights_tensor(per_env, p, k, &self.weights.device());
    }

    /// The reference joint targets at the CPGs' current states, `[N, nj]`.
    pub fn targets(&self) -> Tensor<2> {
        let [n, p, k] = self.weights.dims();
        let f = self.rbf.features_batch(self.rho.clone()).reshape([n, p, 1]);
        (f * self.weights.clone()).sum_dim(1).reshape([n, k])
    }

    /// Advance every CPG by `dt` seconds.
    pub fn advance(&mut self, dt: f32) {
        self.rho = self.hopf.advance(self.rho.clone(), dt);
    }

    /// Put the CPGs of the envs in `mask` `[N]` on the limit cycle at their
    /// episode times `t` (s, `[N]`): phase 0 at an episode's start.
    pub fn reset(&mut self, mask: Tensor<1, Bool>, t: Tensor<1>) {
        let n = t.dims()[0];
        let m = mask.reshape([n, 1]).expand([n, 2]);
        self.rho = self.rho.clone().mask_where(m, self.hopf.on_cycle(t));
    }

    /// The weights as `[N, (H + 1) · nj]` (for snapshots).
    pub fn weights_flat(&self) -> Tensor<2> {
        let [n, p, k] = self.weights.dims();
        self.weights.clone().reshape([n, p * k])
    }

    /// Put back [`Self::rho`] and [`Self::weights_flat`].
    pub fn restore(&mut self, rho: Tensor<2>, weights: Tensor<2>) {
        let [n, p, k] = self.weights.dims();
        self.rho = rho;
        self.weights = weights.reshape([n, p, k]);
    }
}
