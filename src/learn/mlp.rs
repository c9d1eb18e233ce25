//! A multilayer perceptron with ELU between layers (rsl_rl's default).

use burn::module::Module;
use burn::nn::{Linear, LinearConfig};
use burn::tensor::activation::relu;
use burn::tensor::{Device, Tensor};

/// `input → hidden… → output`, ELU after every layer but the last.
#[derive(Module, Debug)]
pub struct Mlp {
    layers: Vec<Linear>,
}

impl Mlp {
    /// Layers of widths `input, hidden…, output` on `device`.
    pub fn new(input: usize, hidden: &[usize], output: usize, device: &Device) -> Self {
        let mut widths = vec![input];
        widths.extend_from_slice(hidden);
        widths.push(output);
        Self {
            layers: widths
                .windows(2)
                .map(|w| LinearConfig::new(w[0], w[1]).init(device))
                .collect(),
        }
    }

    /// `[B, input] → [B, output]`.
    pub fn forward(&self, mut x: Tensor<2>) -> Tensor<2> {
        let last = self.layers.len() - 1;
        for (i, layer) in self.layers.iter().enumerate() {
            x = layer.forward(x);
            if i < last {
                x = elu(x);
            }
        }
        x
    }
}

/// ELU with α = 1, as `relu(x) + exp(x − relu(x)) − 1`: the same function
/// as Burn's `elu` (and the same gradient, 1 at 0 too), built from ops whose
/// gradients avoid `mask_where` (which took a fifth of a CPU training
/// iteration).
pub fn elu(x: Tensor<2>) -> Tensor<2> {
    let r = relu(x.clone());
    r.clone() + (x - r).exp().sub_scalar(1.0)
}
