//! legged_gym's terrain curriculum on crafted histories, on the CPU `flex`
//! device and on lavapipe: far walkers go up, short walkers go down but not
//! below 0, envs past the top level get their random level, envs that did
//! not reset keep theirs.

mod common;

use burn::tensor::{Bool, Device, Int, Tensor, TensorData};
use common::*;
use pronk::terrain::TerrainCurriculum;

#[test]
fn levels_follow_the_legged_gym_rule() {
    let _guard = gpu_lock();
    let mut devices = vec![Device::flex()];
    devices.extend(lavapipe_or_skip());
    for dev in devices {
        check(&dev);
    }
}

fn check(dev: &Device) {
    let dev = dev.clone();
    let c = TerrainCurriculum {
        num_levels: 10,
        tile_size: 8.0,
        episode_seconds: 20.0,
    };
    // env:                 0 far   1 short  2 short@0  3 far@top  4 far, no reset  5 middling
    let levels = [3i32, 3, 0, 9, 3, 3];
    let distance = [5.0f32, 0.5, 0.5, 6.0, 6.0, 3.0];
    let speed = [1.0f32, 1.0, 1.0, 1.0, 1.0, 0.2]; // needs 10 m (0.5 · 1 m/s · 20 s), or 2 m
    let reset = [true, true, true, true, false, true];
    let random = [7i32, 7, 7, 2, 7, 7];
    let int = |v: &[i32]| Tensor::<1, Int>::from_data(TensorData::new(v.to_vec(), [v.len()]), &dev);
    let float = |v: &[f32]| Tensor::<1>::from_data(TensorData::new(v.to_vec(), [v.len()]), &dev);
    let mask = Tensor::<1, Bool>::from_data(TensorData::new(reset.to_vec(), [6]), &dev);
    let out = c.update(
        int(&levels),
        float(&distance),
        float(&speed),
        mask,
        int(&random),
    );
    let got: Vec<i64> = out.into_data().convert::<i64>().try_to_vec().unwrap();
    assert_eq!(got, vec![4, 2, 0, 2, 3, 3]);
}
