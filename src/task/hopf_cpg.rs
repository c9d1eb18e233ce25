//! The Hopf oscillator that Wang et al. use as their central pattern
//! generator (Section 3): per env a state `ρ = (x, y)` with
//! `ẋ = α(μ − r²)x − ωy`, `ẏ = α(μ − r²)y + ωx`, `r² = x² + y²`, whose
//! stable limit cycle is the circle of radius `√μ` run at `ω = 2π/T`. The
//! paper gives only `T = 2` (s: their Fig. 6 shows one cycle in 2 s);
//! `μ = 1` and the convergence rate `α` are pronk's.

use burn::tensor::{Tensor, TensorData};

/// The oscillator's constants.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Hopf {
    /// Squared amplitude `μ` of the limit cycle.
    pub mu: f32,
    /// Convergence rate `α` onto the limit cycle (1/s).
    pub alpha: f32,
    /// Angular frequency `ω = 2π/T` (rad/s).
    pub omega: f32,
}

impl Hopf {
    /// Explicit-Euler substeps per call of [`Self::advance`].
    const SUBSTEPS: usize = 10;

    /// The oscillator of period `period` (s), amplitude 1, rate `alpha`.
    pub fn new(period: f32, alpha: f32) -> Self {
        Self {
            mu: 1.0,
            alpha,
            omega: 2.0 * std::f32::consts::PI / period,
        }
    }

    /// The states `[N, 2]` after `dt` seconds from `rho` `[N, 2]`, in
    /// explicit-Euler substeps of `dt / 10`.
    pub fn advance(&self, mut rho: Tensor<2>, dt: f32) -> Tensor<2> {
        let h = dt / Self::SUBSTEPS as f32;
        let [n, _] = rho.dims();
        let rot = Tensor::<2>::from_data(
            TensorData::new(vec![0.0, self.omega, -self.omega, 0.0], [2, 2]),
            &rho.device(),
        );
        for _ in 0..Self::SUBSTEPS {
            let r2 = rho.clone().square().sum_dim(1).reshape([n, 1]);
            let radial = r2.neg().add_scalar(self.mu).mul_scalar(self.alpha);
            let d = rho.clone() * radial + rho.clone().matmul(rot.clone());
            rho = rho + d.mul_scalar(h);
        }
        rho
    }

    /// The limit cycle's point `√μ (cos ωt, sin ωt)` at times `t` (s,
    /// `[N]`), `[N, 2]`: the state of an oscillator started at `(√μ, 0)`.
    pub fn on_cycle(&self, t: Tensor<1>) -> Tensor<2> {
        let n = t.dims()[0];
        let a = t.mul_scalar(self.omega).reshape([n, 1]);
        Tensor::cat(vec![a.clone().cos(), a.sin()], 1).mul_scalar(self.mu.sqrt())
    }
}
