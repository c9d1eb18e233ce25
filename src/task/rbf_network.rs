//! Wang et al.'s radial basis function network (Section 3, Eqs. 7–9):
//! kernels `R_i = exp(−|ρ − μ_i|² / σ²)` over the CPG state `ρ`, centred
//! on the limit cycle at `H` equally spaced times of one period (Eq. 8:
//! `μ_i = ρ((i − 1) T / (H − 1))`, so the first and last coincide), and a
//! linear output `a = W R + b` (the paper's Algorithm 2). The output
//! weights are fitted by least squares to a target trajectory (the paper
//! iterates "until the distance is under δ" without naming the method; a
//! ridge least-squares solve meets any δ the basis can).
//!
//! `ρ` is the oscillator's 2-D state: the paper's four per-leg channels of
//! one oscillator are rotations of it, which only rescale `σ²`, and a
//! single channel (e.g. `x` alone) cannot tell a cycle's halves apart.

use burn::tensor::{Device, Tensor, TensorData};

/// Centres and width of the kernels.
#[derive(Clone, Debug, PartialEq)]
pub struct RbfNetwork {
    /// Kernel centres `μ_i` on the unit limit cycle, `[H]`.
    pub centres: Vec<[f32; 2]>,
    /// Common variance `σ²`.
    pub sigma2: f32,
}

impl RbfNetwork {
    /// `kernels` centres at the cycle's phases `2π(i − 1)/(H − 1)`.
    pub fn new(kernels: usize, sigma2: f32) -> Self {
        let h = kernels.max(2);
        let centres = (0..h)
            .map(|i| {
                let a = 2.0 * std::f32::consts::PI * i as f32 / (h - 1) as f32;
                [a.cos(), a.sin()]
            })
            .collect();
        Self { centres, sigma2 }
    }

    /// Kernels `H`.
    pub fn kernels(&self) -> usize {
        self.centres.len()
    }

    /// `[R_1 … R_H, 1]` at one state `ρ` (the trailing 1 carries `b`).
    pub fn features(&self, rho: [f32; 2]) -> Vec<f32> {
        let mut f: Vec<f32> = self
            .centres
            .iter()
            .map(|c| {
                let d2 = (rho[0] - c[0]).powi(2) + (rho[1] - c[1]).powi(2);
                (-d2 / self.sigma2).exp()
            })
            .collect();
        f.push(1.0);
        f
    }

    /// [`Self::features`] of states `rho` `[N, 2]`, `[N, H + 1]`.
    pub fn features_batch(&self, rho: Tensor<2>) -> Tensor<2> {
        let [n, _] = rho.dims();
        let device = rho.device();
        let h = self.kernels();
        let mu: Vec<f32> = self.centres.iter().flatten().copied().collect();
        let mu = Tensor::<3>::from_data(TensorData::new(mu, [1, h, 2]), &device);
        let d2 = (rho.reshape([n, 1, 2]) - mu)
            .square()
            .sum_dim(2)
            .reshape([n, h]);
        let r = d2.div_scalar(-self.sigma2).exp();
        Tensor::cat(vec![r, Tensor::ones([n, 1], &device)], 1)
    }

    /// Output weights `[W; b]` (`(H + 1) × k`, row-major) that fit outputs
    /// `targets` (`M` rows of `k`) at states `states` (`M`) in the least
    /// squares sense, with a ridge of 1e-6 (the coincident first and last
    /// kernels make the plain system singular).
    pub fn fit(&self, states: &[[f32; 2]], targets: &[Vec<f32>]) -> Vec<f32> {
        let p = self.kernels() + 1;
        let k = targets.first().map_or(0, Vec::len);
        let mut ata = vec![0.0f64; p * p];
        let mut atb = vec![0.0f64; p * k];
        for (s, t) in states.iter().zip(targets) {
            let f = self.features(*s);
            for i in 0..p {
                for j in 0..p {
                    ata[i * p + j] += (f[i] * f[j]) as f64;
                }
                for c in 0..k {
                    atb[i * k + c] += (f[i] * t[c]) as f64;
                }
            }
        }
        for i in 0..p {
            ata[i * p + i] += 1e-6;
        }
        solve_spd(&mut ata, &mut atb, p, k);
        atb.into_iter().map(|v| v as f32).collect()
    }
}

/// Solve `A X = B` in place for a symmetric positive definite `A` (`p × p`)
/// and `B` (`p × k`) by Cholesky; `B` becomes `X`.
fn solve_spd(a: &mut [f64], b: &mut [f64], p: usize, k: usize) {
    for j in 0..p {
        let mut d = a[j * p + j];
        for m in 0..j {
            d -= a[j * p + m] * a[j * p + m];
        }
        let d = d.max(1e-300).sqrt();
        a[j * p + j] = d;
        for i in j + 1..p {
            let mut s = a[i * p + j];
            for m in 0..j {
                s -= a[i * p + m] * a[j * p + m];
            }
            a[i * p + j] = s / d;
        }
    }
    for c in 0..k {
        for i in 0..p {
            let mut s = b[i * k + c];
            for m in 0..i {
                s -= a[i * p + m] * b[m * k + c];
            }
            b[i * k + c] = s / a[i * p + i];
        }
        for i in (0..p).rev() {
            let mut s = b[i * k + c];
            for m in i + 1..p {
                s -= a[m * p + i] * b[m * k + c];
            }
            b[i * k + c] = s / a[i * p + i];
        }
    }
}

/// Weights `[W; b]` of one network per env as a tensor `[N, H + 1, k]`
/// from each env's row-major `(H + 1) × k` weights.
pub fn weights_tensor(per_env: &[&[f32]], p: usize, k: usize, device: &Device) -> Tensor<3> {
    let v: Vec<f32> = per_env.iter().flat_map(|w| w.iter().copied()).collect();
    Tensor::<3>::from_data(TensorData::new(v, [per_env.len(), p, k]), device)
}
