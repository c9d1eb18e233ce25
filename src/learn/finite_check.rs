//! Whether a network's parameters are all finite: the check a training
//! loop makes before it writes a checkpoint, so that an update that blew
//! up (a NaN or an overflow in a loss or gradient) stops the run and the
//! newest checkpoint stays the last good one.

use burn::module::{Module, ModuleVisitor, Param};
use burn::tensor::{Int, Tensor};

/// Counts, on the device, the parameter tensors holding a NaN or ±inf.
struct NonFinite {
    count: Option<Tensor<1, Int>>,
    tensors: usize,
}

impl ModuleVisitor for NonFinite {
    fn visit_float<const D: usize>(&mut self, p: &Param<Tensor<D>>) {
        // Burn's `is_finite` (not `x == x`, which a driver may fold).
        let bad = p.val().is_finite().bool_not().any().int();
        self.count = Some(match self.count.take() {
            Some(c) => c + bad,
            None => bad,
        });
        self.tensors += 1;
    }
}

/// `(tensors with a non-finite entry, tensors)` of `model`; one read back
/// from the device.
pub fn non_finite_tensors<M: Module>(model: &M) -> (usize, usize) {
    let mut v = NonFinite {
        count: None,
        tensors: 0,
    };
    model.visit(&mut v);
    let bad = v.count.map_or(0, |c| {
        c.into_data()
            .convert::<i64>()
            .try_to_vec::<i64>()
            .expect("i64")[0] as usize
    });
    (bad, v.tensors)
}
