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
    use pronk::task::gait_curriculum::{CurriculumMode, GaitCurriculum};
    let mut c = GaitCurriculum::new(
        Gait::ALL.to_vec(),
        CurriculumMode::Sequential,
        0.8,
        [0.5, 1.0],
        0.1,
    )
    .unwrap();
    assert_eq!(c.scales(), &[1.0; 4], "sequential never scales commands");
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
    let seq = CurriculumMode::Sequential;
    assert!(GaitCurriculum::new(vec![], seq, 0.5, [0.5, 1.0], 0.1).is_err());
    assert!(GaitCurriculum::new(Gait::ALL.to_vec(), seq, 0.5, [0.0, 1.0], 0.1).is_err());
    assert!(GaitCurriculum::new(Gait::ALL.to_vec(), seq, 0.5, [0.5, 1.0], 0.0).is_err());
}

/// The simultaneous reading: every gait is open from the start, and each
/// gait's command scale rises on its own episodes' scores only, by the step
/// and up to the end of the range; a snapshot's state goes back in.
#[test]
fn simultaneous_curriculum_advances_each_gait_on_its_own_scores() {
    use pronk::task::gait_curriculum::{CurriculumMode, GaitCurriculum};
    let mut c = GaitCurriculum::new(
        Gait::ALL.to_vec(),
        CurriculumMode::Simultaneous,
        0.8,
        [0.5, 0.75],
        0.1,
    )
    .unwrap();
    assert_eq!(c.available(), &Gait::ALL, "all gaits from the start");
    assert_eq!(c.scales(), &[0.5; 4]);
    assert!(!c.update(&[]));
    // Pace passes, trot does not, bound and pronk had no episodes.
    assert!(c.update(&[(Gait::Pace, 0.85), (Gait::Trot, 0.7)]));
    assert_eq!(c.scales(), &[0.6, 0.5, 0.5, 0.5]);
    // Two gaits pass at once; a mean over several entries of one gait.
    assert!(c.update(&[(Gait::Trot, 0.9), (Gait::Trot, 0.75), (Gait::Pronk, 0.8)]));
    let s = c.scales();
    assert!((s[0] - 0.6).abs() < 1e-6 && (s[1] - 0.6).abs() < 1e-6);
    assert!((s[2] - 0.5).abs() < 1e-6 && (s[3] - 0.6).abs() < 1e-6);
    // Capped at the end of the range; no change once there.
    assert!(c.update(&[(Gait::Pace, 1.0)]));
    assert!(c.update(&[(Gait::Pace, 1.0)]));
    assert!((c.scales()[0] - 0.75).abs() < 1e-6);
    assert!(!c.update(&[(Gait::Pace, 1.0)]));
    // A checkpoint's state restores; a wrong one is refused.
    let mut d = GaitCurriculum::new(
        Gait::ALL.to_vec(),
        CurriculumMode::Simultaneous,
        0.8,
        [0.5, 0.75],
        0.1,
    )
    .unwrap();
    d.set_state(4, c.scales()).unwrap();
    assert_eq!(d, c);
    assert!(d.set_state(4, &[0.5; 3]).is_err());
    assert!(d.set_state(4, &[0.5, 0.5, f32::NAN, 0.5]).is_err());
}

fn host(t: Tensor<2>) -> Vec<f32> {
    t.into_data().convert::<f32>().try_to_vec().unwrap()
}

/// The smoothed stance indicator: ~1 mid-stance (φ = ¼), ~0 mid-swing
/// (φ = ¾), ½ at the two switches, within the normal CDF's tails.
#[test]
fn desired_contact_is_the_smoothed_stance_indicator() {
    use pronk::task::gait_schedule::desired_contact;
    let dev = Device::flex();
    let phases =
        Tensor::<2>::from_data(TensorData::new(vec![0.25f32, 0.75, 0.5, 0.0], [1, 4]), &dev);
    let c = host(desired_contact(phases, 0.5, 0.07));
    // Φ(0.25 / 0.07) ≈ 0.99982: the tails at a quarter cycle.
    assert!((c[0] - 1.0).abs() < 1e-3, "mid-stance {}", c[0]);
    assert!(c[1].abs() < 1e-3, "mid-swing {}", c[1]);
    assert!((c[2] - 0.5).abs() < 1e-3, "lift-off {}", c[2]);
    assert!((c[3] - 0.5).abs() < 1e-3, "touch-down {}", c[3]);
}

/// Per-env gaits: held on one gait every env has its offsets; phases are
/// `(k t + Δ) mod 1`, the director agrees with them, and the command holds
/// the frequency and walk-these-ways' (phase, offset, bound) =
/// (Δ_RR, Δ_FR, Δ_RL).
#[test]
fn gait_state_phases_director_and_command() {
    use pronk::task::{GaitConfig, GaitState};
    let dev = Device::flex();
    let cfg = GaitConfig {
        enabled: true,
        frequency: [2.0, 2.0],
        ..GaitConfig::default()
    };
    let mut g = GaitState::new(&cfg, 2, &dev);
    g.hold(1); // trot, the curriculum's second gait
    let t = Tensor::<1>::from_data(TensorData::new(vec![0.1f32, 0.3], [2]), &dev);
    let phases = host(g.phases(t.clone()));
    let director = host(g.director(t));
    let trot = Gait::Trot.offsets();
    for (e, t) in [0.1f32, 0.3].iter().enumerate() {
        for leg in 0..4 {
            let want = (2.0 * t + trot[leg]).fract();
            let got = phases[e * 4 + leg];
            assert!(
                (got - want).abs() < 1e-5,
                "phase env {e} leg {leg}: {got} vs {want}"
            );
            let d = (2.0 * std::f32::consts::PI * got).sin();
            assert!((director[e * 4 + leg] - d).abs() < 1e-5);
        }
    }
    let cmd = host(g.command(&cfg));
    assert_eq!(cmd.len(), 24);
    assert_eq!(&cmd[1..5], &[2.0, trot[3], trot[1], trot[2]]);
    assert_eq!(cmd[5], cfg.duration);
    assert_eq!(&cmd[9..11], &[cfg.stance_width, cfg.stance_length]);
}
