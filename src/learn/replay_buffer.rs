//! SAC's replay buffer on the simulation's device: a ring of transitions
//! `(s, a, r, s', terminated)` in preallocated `[capacity, k]` tensors,
//! written a batch of envs at a time, sampled uniformly.

use burn::tensor::{Device, Int, Tensor, TensorData};

use crate::rng::Rng;

/// One batch of transitions, `[B, k]` each (`reward`, `terminated` `[B, 1]`).
#[derive(Clone, Debug)]
pub struct Transitions {
    /// Observations `s`.
    pub obs: Tensor<2>,
    /// Actions `a` (the policy's, in [−1, 1]).
    pub actions: Tensor<2>,
    /// Rewards `r`.
    pub rewards: Tensor<2>,
    /// Next observations `s'` (for a time-out, `s` itself: see
    /// `SacTrainer`).
    pub next_obs: Tensor<2>,
    /// 1 where the episode ended by a termination (no bootstrap).
    pub terminated: Tensor<2>,
}

/// A ring of at most `capacity` transitions.
pub struct ReplayBuffer {
    data: [Tensor<2>; 5],
    capacity: usize,
    /// Next row to write.
    pos: usize,
    /// Rows holding transitions.
    len: usize,
}

impl ReplayBuffer {
    /// An empty buffer of `capacity` rows for observations of width `obs`
    /// and actions of width `actions`.
    pub fn new(capacity: usize, obs: usize, actions: usize, device: &Device) -> Self {
        let z = |k: usize| Tensor::<2>::zeros([capacity, k], device);
        Self {
            data: [z(obs), z(actions), z(1), z(obs), z(1)],
            capacity,
            pos: 0,
            len: 0,
        }
    }

    /// Transitions held.
    pub fn len(&self) -> usize {
        self.len
    }

    /// Whether nothing is held.
    pub fn is_empty(&self) -> bool {
        self.len == 0
    }

    /// Append the rows of `t` (the oldest rows are overwritten once full).
    pub fn push(&mut self, t: &Transitions) {
        let parts = [&t.obs, &t.actions, &t.rewards, &t.next_obs, &t.terminated];
        let b = t.obs.dims()[0];
        let mut done = 0;
        while done < b {
            let k = (b - done).min(self.capacity - self.pos);
            for (d, p) in self.data.iter_mut().zip(parts) {
                let w = d.dims()[1];
                let rows = p.clone().narrow(0, done, k);
                // Taken out of its slot so that the buffer is the tensor's
                // only owner and the write happens in place (a shared
                // tensor is copied whole: 200 MB a step at 10⁶ rows).
                let held = std::mem::replace(d, Tensor::zeros([1, 1], &rows.device()));
                *d = held.slice_assign([self.pos..self.pos + k, 0..w], rows);
            }
            done += k;
            self.pos = (self.pos + k) % self.capacity;
            self.len = (self.len + k).min(self.capacity);
        }
    }

    /// `b` transitions drawn uniformly (with replacement) from those held.
    pub fn sample(&self, b: usize, rng: &mut Rng) -> Transitions {
        let idx: Vec<i64> = (0..b)
            .map(|_| (rng.next_u64() % self.len as u64) as i64)
            .collect();
        let device = self.data[0].device();
        let idx = Tensor::<1, Int>::from_data(TensorData::new(idx, [b]), &device);
        let [obs, actions, rewards, next_obs, terminated] =
            std::array::from_fn(|i| self.data[i].clone().select(0, idx.clone()));
        Transitions {
            obs,
            actions,
            rewards,
            next_obs,
            terminated,
        }
    }
}
