//! Clipping of all gradients together by their global L2 norm (PyTorch's
//! `clip_grad_norm_`; Burn's own clipping is per tensor), on the device;
//! or of two groups of parameters apart (MAPPO's actor and critic, each
//! with its own optimiser and clip in its reference implementation).

use std::collections::HashSet;

use burn::module::{Module, ModuleVisitor, Param, ParamId};
use burn::optim::GradientsParams;
use burn::tensor::Tensor;

/// Which parameters a visitor works on: all, or those in (or out of) a set.
#[derive(Clone, Copy)]
enum Group<'a> {
    All,
    In(&'a HashSet<ParamId>),
    Out(&'a HashSet<ParamId>),
}

impl Group<'_> {
    fn has(&self, id: &ParamId) -> bool {
        match self {
            Group::All => true,
            Group::In(s) => s.contains(id),
            Group::Out(s) => !s.contains(id),
        }
    }
}

struct SquaredSum<'a> {
    grads: &'a GradientsParams,
    group: Group<'a>,
    sum: Option<Tensor<1>>,
}

impl ModuleVisitor for SquaredSum<'_> {
    fn visit_float<const D: usize>(&mut self, p: &Param<Tensor<D>>) {
        if !self.group.has(&p.id) {
            return;
        }
        if let Some(g) = self.grads.get::<D>(p.id) {
            let s = g.square().sum();
            self.sum = Some(match self.sum.take() {
                Some(a) => a + s,
                None => s,
            });
        }
    }
}

struct Scale<'a> {
    grads: &'a mut GradientsParams,
    group: Group<'a>,
    factor: Tensor<1>,
}

impl ModuleVisitor for Scale<'_> {
    fn visit_float<const D: usize>(&mut self, p: &Param<Tensor<D>>) {
        if !self.group.has(&p.id) {
            return;
        }
        if let Some(g) = self.grads.remove::<D>(p.id) {
            let f = self.factor.clone().reshape([1; D]);
            self.grads.register::<D>(p.id, g * f);
        }
    }
}

/// Scale `grads` so their global norm is at most `max_norm`; returns the
/// norm before clipping, `[1]`.
pub fn clip_global_norm<M: Module>(
    model: &M,
    grads: &mut GradientsParams,
    max_norm: f32,
) -> Option<Tensor<1>> {
    clip_group(model, grads, max_norm, Group::All)
}

/// Clip the gradients of the parameters in `ids` and those of the others
/// each to a global norm of at most `max_norm`, apart; returns the two
/// norms before clipping (in `ids`, then the rest).
pub fn clip_two_groups<M: Module>(
    model: &M,
    grads: &mut GradientsParams,
    max_norm: f32,
    ids: &HashSet<ParamId>,
) -> [Option<Tensor<1>>; 2] {
    [
        clip_group(model, grads, max_norm, Group::In(ids)),
        clip_group(model, grads, max_norm, Group::Out(ids)),
    ]
}

fn clip_group<M: Module>(
    model: &M,
    grads: &mut GradientsParams,
    max_norm: f32,
    group: Group,
) -> Option<Tensor<1>> {
    let mut sq = SquaredSum {
        grads,
        group,
        sum: None,
    };
    model.visit(&mut sq);
    let norm = sq.sum?.sqrt();
    let factor = norm
        .clone()
        .add_scalar(1e-6)
        .recip()
        .mul_scalar(max_norm)
        .clamp_max(1.0);
    model.visit(&mut Scale {
        grads,
        group,
        factor,
    });
    Some(norm)
}
