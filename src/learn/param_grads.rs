//! Gradients of a written-out backward pass, keyed by parameter id in the
//! order the pass produced them, so that the shares of a mini-batch's row
//! shards add entry by entry before they become Burn's
//! [`GradientsParams`].

use burn::module::ParamId;
use burn::nn::{LayerNorm, Linear};
use burn::optim::GradientsParams;
use burn::tensor::Tensor;

use super::mlp::LayerGrad;

/// Matrix (`[in, out]` weights) and vector (biases, scales) gradients.
#[derive(Default)]
pub struct ParamGrads {
    matrices: Vec<(ParamId, Tensor<2>)>,
    vectors: Vec<(ParamId, Tensor<1>)>,
}

impl ParamGrads {
    /// A weight's or other matrix's gradient.
    pub fn matrix(&mut self, id: ParamId, g: Tensor<2>) {
        self.matrices.push((id, g));
    }

    /// A bias's or other vector's gradient.
    pub fn vector(&mut self, id: ParamId, g: Tensor<1>) {
        self.vectors.push((id, g));
    }

    /// A linear layer's weight and bias gradients.
    pub fn linear(&mut self, layer: &Linear, g: LayerGrad) {
        self.matrix(layer.weight.id, g.weight);
        if let (Some(b), Some(gb)) = (&layer.bias, g.bias) {
            self.vector(b.id, gb);
        }
    }

    /// A layer norm's scale `[d]` and shift `[d]` gradients.
    pub fn layer_norm(&mut self, ln: &LayerNorm, d_gamma: Tensor<1>, d_beta: Tensor<1>) {
        self.vector(ln.gamma.id, d_gamma);
        if let Some(b) = &ln.beta {
            self.vector(b.id, d_beta);
        }
    }

    /// Entry-by-entry sum with the gradients of the same pass on other
    /// rows (same parameters, same order).
    pub fn add(self, other: ParamGrads) -> ParamGrads {
        fn zip<T: std::ops::Add<Output = T>>(
            a: Vec<(ParamId, T)>,
            b: Vec<(ParamId, T)>,
        ) -> Vec<(ParamId, T)> {
            assert_eq!(a.len(), b.len(), "shards of one pass");
            a.into_iter()
                .zip(b)
                .map(|((id, x), (other, y))| {
                    assert_eq!(id, other, "shards of one pass");
                    (id, x + y)
                })
                .collect()
        }
        ParamGrads {
            matrices: zip(self.matrices, other.matrices),
            vectors: zip(self.vectors, other.vectors),
        }
    }

    /// Into Burn's gradients, keyed by id.
    pub fn register(self, into: &mut GradientsParams) {
        for (id, g) in self.matrices {
            into.register(id, g);
        }
        for (id, g) in self.vectors {
            into.register(id, g);
        }
    }
}
