//! A multilayer perceptron with ELU between layers (rsl_rl's default; tanh
//! for SAC as Wang et al.'s Table 4), with a hand-written backward pass
//! ([`Mlp::forward_taped`], [`Mlp::backward`]) for the written-out PPO and
//! MAPPO update, which needs no autodiff graph.

use burn::module::Module;
use burn::nn::{Linear, LinearConfig};
use burn::optim::GradientsParams;
use burn::tensor::activation::relu;
use burn::tensor::{DType, Device, Tensor, TensorData};

use super::activation_kernel::{
    elu_in_place, elu_values_in_place, tanh_in_place, tanh_values_in_place,
};

/// The nonlinearity between an [`Mlp`]'s layers.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Activation {
    /// ELU with α = 1 (rsl_rl).
    #[default]
    Elu,
    /// tanh.
    Tanh,
}

/// `input → hidden… → output`, the activation after every layer but the
/// last.
#[derive(Module, Debug)]
pub struct Mlp {
    layers: Vec<Linear>,
    #[module(skip)]
    activation: Activation,
}

/// What [`Mlp::forward_taped`] keeps for [`Mlp::backward`]: each layer's
/// input `[B, in_l]` and each hidden layer's activation derivative `[B, out_l]`.
pub struct MlpTape {
    inputs: Vec<Tensor<2>>,
    act_grads: Vec<Tensor<2>>,
}

impl Mlp {
    /// The linear layers, input first (weights `[in, out]`).
    pub fn layers(&self) -> &[Linear] {
        &self.layers
    }

    /// The nonlinearity between the layers.
    pub fn activation(&self) -> Activation {
        self.activation
    }

    /// Layers of widths `input, hidden…, output` on `device`.
    pub fn new(input: usize, hidden: &[usize], output: usize, device: &Device) -> Self {
        Self::with_activation(input, hidden, output, Activation::Elu, device)
    }

    /// [`Self::new`] with `activation` between the layers.
    pub fn with_activation(
        input: usize,
        hidden: &[usize],
        output: usize,
        activation: Activation,
        device: &Device,
    ) -> Self {
        let mut widths = vec![input];
        widths.extend_from_slice(hidden);
        widths.push(output);
        Self {
            layers: widths
                .windows(2)
                .map(|w| LinearConfig::new(w[0], w[1]).init(device))
                .collect(),
            activation,
        }
    }

    /// Output width.
    pub fn output_width(&self) -> usize {
        self.layers.last().map_or(0, |l| l.weight.dims()[1])
    }

    /// `[B, input] → [B, output]`. Without autodiff on the CPU (rollouts,
    /// play) the ELU is one pass ([`elu_values_in_place`]); otherwise
    /// [`elu`].
    pub fn forward(&self, mut x: Tensor<2>) -> Tensor<2> {
        let last = self.layers.len() - 1;
        for (i, layer) in self.layers.iter().enumerate() {
            x = layer.forward(x);
            if i < last {
                x = match (self.activation, on_host(&x)) {
                    (Activation::Tanh, true) => in_host_memory(x, tanh_values_in_place),
                    (Activation::Tanh, false) => x.tanh(),
                    (Activation::Elu, true) => in_host_memory(x, elu_values_in_place),
                    (Activation::Elu, false) => elu(x),
                };
            }
        }
        x
    }

    /// [`Self::forward`] (to rounding), keeping what [`Self::backward`]
    /// needs: `[B, input] → [B, output]` and the tape. Meant for networks
    /// without autodiff.
    pub fn forward_taped(&self, mut x: Tensor<2>) -> (Tensor<2>, MlpTape) {
        let last = self.layers.len() - 1;
        let mut tape = MlpTape {
            inputs: Vec::with_capacity(last + 1),
            act_grads: Vec::with_capacity(last),
        };
        for (i, layer) in self.layers.iter().enumerate() {
            tape.inputs.push(x.clone());
            x = layer.forward(x);
            if i < last {
                let (y, dy) = match self.activation {
                    Activation::Elu => elu_with_derivative(x),
                    Activation::Tanh => tanh_with_derivative(x),
                };
                tape.act_grads.push(dy);
                x = y;
            }
        }
        (x, tape)
    }

    /// The gradients of a loss with respect to every weight `[in, out]` and
    /// bias `[out]`, last layer first, given its gradient `d_out`
    /// `[B, output]` with respect to the output of the pass that made
    /// `tape`. The input's gradient is not formed.
    pub fn backward(&self, tape: MlpTape, d_out: Tensor<2>) -> Vec<LayerGrad> {
        self.backward_layers(tape, d_out, false).0
    }

    /// Only the gradient with respect to the input `[B, input]` (no weight
    /// gradients formed), for a network held fixed inside another's loss
    /// (SAC's critics in its actor loss).
    pub fn input_gradient(&self, tape: MlpTape, d_out: Tensor<2>) -> Tensor<2> {
        let mut dz = d_out;
        let mut act_grads = tape.act_grads;
        for layer in self.layers.iter().rev() {
            dz = dz.matmul(layer.weight.val().transpose());
            if let Some(e) = act_grads.pop() {
                dz = dz * e;
            }
        }
        dz
    }

    /// [`Self::backward`] and the gradient with respect to the input
    /// `[B, input]` (for a module in front of this one).
    pub fn backward_to_input(
        &self,
        tape: MlpTape,
        d_out: Tensor<2>,
    ) -> (Vec<LayerGrad>, Tensor<2>) {
        let (grads, d_in) = self.backward_layers(tape, d_out, true);
        (grads, d_in.expect("formed on request"))
    }

    fn backward_layers(
        &self,
        tape: MlpTape,
        d_out: Tensor<2>,
        to_input: bool,
    ) -> (Vec<LayerGrad>, Option<Tensor<2>>) {
        let mut dz = d_out;
        let mut act_grads = tape.act_grads;
        let mut out = Vec::with_capacity(self.layers.len());
        for (layer, x) in self.layers.iter().zip(tape.inputs).rev() {
            out.push(LayerGrad {
                weight: x.transpose().matmul(dz.clone()),
                bias: layer
                    .bias
                    .as_ref()
                    .map(|_| dz.clone().sum_dim(0).squeeze_dim::<1>(0)),
            });
            let w_t = layer.weight.val().transpose();
            match act_grads.pop() {
                Some(e) => dz = dz.matmul(w_t) * e,
                None => return (out, to_input.then(|| dz.matmul(w_t))),
            }
        }
        (out, None)
    }

    /// Register [`Self::backward`]'s gradients under the parameters' ids.
    pub fn register(&self, grads: Vec<LayerGrad>, into: &mut GradientsParams) {
        for (layer, g) in self.layers.iter().rev().zip(grads) {
            into.register(layer.weight.id, g.weight);
            if let (Some(b), Some(gb)) = (&layer.bias, g.bias) {
                into.register(b.id, gb);
            }
        }
    }
}

/// One layer's gradients: weight `[in, out]`, bias `[out]`.
pub struct LayerGrad {
    /// Weight gradient.
    pub weight: Tensor<2>,
    /// Bias gradient (a layer without bias has none).
    pub bias: Option<Tensor<1>>,
}

/// Whether `x` is an f32 tensor of the CPU (flex) backend without autodiff,
/// whose data the one-pass kernels can work on in place.
pub fn on_host(x: &Tensor<2>) -> bool {
    !x.is_autodiff() && x.device() == Device::flex() && x.dtype() == DType::F32
}

/// `f` applied to the data of `x` (an [`on_host`] tensor) in place: no copy
/// where `x` holds its buffer alone, as a layer's fresh output does.
fn in_host_memory(x: Tensor<2>, f: impl FnOnce(&mut [f32])) -> Tensor<2> {
    let device = x.device();
    let mut data = x.into_data();
    f(data.as_mut_slice::<f32>().expect("f32 data"));
    Tensor::from_data(data, &device)
}

/// ELU with α = 1, as `relu(x) + exp(x − relu(x)) − 1`: the same function
/// as Burn's `elu` (and the same gradient, 1 at 0 too), built from ops whose
/// gradients avoid `mask_where` (which took a fifth of a CPU training
/// iteration).
pub fn elu(x: Tensor<2>) -> Tensor<2> {
    let r = relu(x.clone());
    r.clone() + (x - r).exp().sub_scalar(1.0)
}

/// `tanh` and its derivative `1 − tanh²`, shapes as `x`: on the CPU (flex)
/// backend one pass over the data ([`tanh_in_place`]), elsewhere Burn's ops.
pub fn tanh_with_derivative(x: Tensor<2>) -> (Tensor<2>, Tensor<2>) {
    if on_host(&x) {
        let (shape, device) = (x.dims(), x.device());
        let mut d = vec![0.0f32; shape[0] * shape[1]];
        let y = in_host_memory(x, |v| tanh_in_place(v, &mut d));
        return (y, Tensor::from_data(TensorData::new(d, shape), &device));
    }
    let y = x.tanh();
    (y.clone(), y.square().neg().add_scalar(1.0))
}

/// [`elu`] and its derivative `e = exp(min(x, 0))` (1 where `x > 0`, `eˣ`
/// elsewhere), `elu(x) = relu(x) + (e − 1)`, shapes as `x`. On the CPU
/// (flex) backend one pass over the data ([`elu_in_place`]); elsewhere
/// Burn's ops. Both are [`elu`]'s values to rounding.
pub fn elu_with_derivative(x: Tensor<2>) -> (Tensor<2>, Tensor<2>) {
    if on_host(&x) {
        let (shape, device) = (x.dims(), x.device());
        let mut d = vec![0.0f32; shape[0] * shape[1]];
        let y = in_host_memory(x, |v| elu_in_place(v, &mut d));
        return (y, Tensor::from_data(TensorData::new(d, shape), &device));
    }
    let e = x.clone().clamp_max(0.0).exp();
    (relu(x) + e.clone().sub_scalar(1.0), e)
}
