//! MASQ's gait director: `T_i(t) = sin(2π(k t + Δ_i))` per leg, with the
//! gait's offsets — pronk legs in phase, trot diagonals in phase and the two
//! pairs in antiphase, per env; and the multi-gait curriculum, which unlocks
//! gaits in order on the newest one's episode scores.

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

#[test]
fn gait_curriculum_unlocks_in_order_on_the_newest_gaits_scores() {
    use pronk::task::gait_curriculum::GaitCurriculum;
    let mut c = GaitCurriculum::new(Gait::ALL.to_vec(), 0.8).unwrap();
    assert_eq!(c.available(), &[Gait::Pace]);
    assert!(!c.update(&[]), "no episodes, no change");
    assert!(
        !c.update(&[(Gait::Pace, 0.9), (Gait::Pace, 0.6)]),
        "mean 0.75 < 0.8"
    );
    assert!(
        c.update(&[(Gait::Pace, 0.9), (Gait::Pace, 0.8)]),
        "mean 0.85 passes"
    );
    assert_eq!(c.available(), &[Gait::Pace, Gait::Trot]);
    // Only the newest gait's episodes count now.
    assert!(!c.update(&[(Gait::Pace, 1.0), (Gait::Trot, 0.5)]));
    assert!(c.update(&[(Gait::Pace, 0.0), (Gait::Trot, 0.85)]));
    assert!(c.update(&[(Gait::Bound, 0.81)]));
    assert_eq!(c.available(), &Gait::ALL);
    assert!(
        !c.update(&[(Gait::Pronk, 1.0)]),
        "nothing past the last gait"
    );
    // Draws spread over the open gaits.
    assert_eq!(
        c.assign(&[0.0, 0.3, 0.6, 0.99]),
        vec![Gait::Pace, Gait::Trot, Gait::Bound, Gait::Pronk]
    );
    assert!(GaitCurriculum::new(vec![], 0.5).is_err());
}
