//! MASQ's gait director: `T_i(t) = sin(2π(k t + Δ_i))` per leg, with the
//! gait's offsets — pronk legs in phase, trot diagonals in phase and the two
//! pairs in antiphase, per env.

use burn::tensor::{Device, Tensor, TensorData};
use pronk::task::gait::offsets_tensor;
use pronk::task::{gait_director, Gait};

#[test]
fn director_values_and_gait_phases() {
    let dev = Device::flex();
    let gaits = [Gait::Pronk, Gait::Trot, Gait::Pace, Gait::Bound];
    let t = Tensor::<1>::from_data(TensorData::new(vec![0.125f32, 0.125, 0.3, 0.0], [4]), &dev);
    let k = Tensor::<1>::from_data(TensorData::new(vec![2.0f32, 2.0, 1.0, 1.5], [4]), &dev);
    let d: Vec<f32> = gait_director(t, k, offsets_tensor(&gaits, &dev))
        .into_data()
        .convert::<f32>()
        .try_to_vec()
        .unwrap();
    let expect = |e: usize, leg: usize, t: f32, k: f32| {
        (2.0 * std::f32::consts::PI * (k * t + gaits[e].offsets()[leg])).sin()
    };
    for (e, (t, k)) in [(0.125f32, 2.0f32), (0.125, 2.0), (0.3, 1.0), (0.0, 1.5)]
        .iter()
        .enumerate()
    {
        for leg in 0..4 {
            assert!(
                (d[e * 4 + leg] - expect(e, leg, *t, *k)).abs() < 1e-5,
                "env {e} leg {leg}"
            );
        }
    }
    // Pronk at k t = 0.25: all legs at +1.
    assert!(d[0..4].iter().all(|x| (x - 1.0).abs() < 1e-5));
    // Trot at k t = 0.25: FL, RR at +1; FR, RL at −1.
    assert!((d[4] - 1.0).abs() < 1e-5 && (d[7] - 1.0).abs() < 1e-5);
    assert!((d[5] + 1.0).abs() < 1e-5 && (d[6] + 1.0).abs() < 1e-5);
    // Pace pairs the left legs (FL, RL) and the right legs (FR, RR).
    assert!(
        (d[8] - d[10]).abs() < 1e-6 && (d[9] - d[11]).abs() < 1e-6 && (d[8] + d[9]).abs() < 1e-5
    );
    // Bound pairs the front legs and the rear legs.
    assert!((d[12] - d[13]).abs() < 1e-6 && (d[14] - d[15]).abs() < 1e-6);
}
