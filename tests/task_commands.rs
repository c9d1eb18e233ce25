//! Velocity commands: samples stay in their ranges and cover them; slow
//! planar commands are zeroed; resampling touches only the masked envs and
//! happens when the period runs out; the heading controller gives
//! `clip(0.5 · wrap(heading − yaw), −1, 1)`; bad ranges name their key.

use burn::tensor::{Bool, Device, Tensor, TensorData};
use pronk::task::commands::wrap_to_pi;
use pronk::task::{CommandRanges, Commands};

fn v(t: Tensor<1>) -> Vec<f32> {
    t.into_data().convert::<f32>().try_to_vec().unwrap()
}

#[test]
fn samples_cover_their_ranges_and_slow_ones_are_zeroed() {
    let dev = Device::flex();
    dev.seed(1);
    let r = CommandRanges {
        lin_vel_x: [0.7, 4.0],
        ..CommandRanges::default()
    };
    let c = Commands::sample(&r, 4000, &dev);
    let vx = v(c.lin_vel_x);
    assert!(
        vx.iter().all(|x| (0.7..4.0).contains(x)),
        "Bellegarda's forward range"
    );
    let mean = vx.iter().sum::<f32>() / vx.len() as f32;
    assert!((mean - 2.35).abs() < 0.1, "uniform: mean {mean}");
    let r2 = CommandRanges::default();
    let c2 = Commands::sample(&r2, 4000, &dev);
    let (x, y) = (v(c2.lin_vel_x), v(c2.lin_vel_y));
    let zeroed = x
        .iter()
        .zip(&y)
        .filter(|(a, b)| **a == 0.0 && **b == 0.0)
        .count();
    // P(|v| < 0.2) for v uniform on [-1, 1]² is π·0.04/4 ≈ 3.1 %.
    assert!((60..200).contains(&zeroed), "{zeroed} zeroed");
    assert!(x
        .iter()
        .zip(&y)
        .all(|(a, b)| *a == 0.0 && *b == 0.0 || (a * a + b * b).sqrt() > 0.2));
}

#[test]
fn resampling_touches_only_masked_or_due_envs() {
    let dev = Device::flex();
    let r = CommandRanges {
        resampling_time: 1.0,
        ..CommandRanges::default()
    };
    let c = Commands::sample(&r, 4, &dev);
    let before = v(c.heading.clone());
    let mask =
        Tensor::<1, Bool>::from_data(TensorData::new(vec![false, true, false, false], [4]), &dev);
    let c = c.resample(&r, mask, &dev);
    let after = v(c.heading.clone());
    assert_eq!(
        (before[0], before[2], before[3]),
        (after[0], after[2], after[3])
    );
    assert_ne!(before[1], after[1]);
    let c = c.tick(&r, 0.6, &dev).0;
    assert_eq!(v(c.heading.clone()), after, "not due yet");
    let c = c.tick(&r, 0.6, &dev).0;
    assert!(
        v(c.heading.clone()).iter().zip(&after).all(|(a, b)| a != b),
        "all due after 1.2 s"
    );
    assert!(v(c.time_left).iter().all(|t| (*t - 1.0).abs() < 1e-6));
}

#[test]
fn heading_controller_and_wrap() {
    let dev = Device::flex();
    let r = CommandRanges::default();
    let mut c = Commands::sample(&r, 3, &dev);
    c.heading = Tensor::<1>::from_data(TensorData::new(vec![0.5f32, 3.0, -3.0], [3]), &dev);
    let yaw = Tensor::<1>::from_data(TensorData::new(vec![0.0f32, -3.0, 0.0], [3]), &dev);
    let w = v(c.apply_heading(&r, yaw).ang_vel_yaw);
    let e1 = 6.0 - 2.0 * std::f32::consts::PI; // 3 − (−3) wrapped
    assert!((w[0] - 0.25).abs() < 1e-6);
    assert!((w[1] - 0.5 * e1).abs() < 1e-5, "{}", w[1]);
    assert!((w[2] + 1.0).abs() < 1e-6, "clipped");
    let x = Tensor::<1>::from_data(TensorData::new(vec![7.0f32, -7.0, 3.0], [3]), &dev);
    let wrapped = v(wrap_to_pi(x));
    assert!((wrapped[0] - (7.0 - 2.0 * std::f32::consts::PI)).abs() < 1e-5);
    assert!(wrapped
        .iter()
        .all(|a| (-std::f32::consts::PI..std::f32::consts::PI).contains(a)));
}

#[test]
fn bad_ranges_name_the_key() {
    let r = CommandRanges {
        lin_vel_y: [1.0, -1.0],
        ..CommandRanges::default()
    };
    assert!(r.validate().unwrap_err().contains("commands.lin_vel_y"));
    let r = CommandRanges {
        resampling_time: 0.0,
        ..CommandRanges::default()
    };
    assert!(r.validate().unwrap_err().contains("resampling_time"));
    assert!(CommandRanges::default().validate().is_ok());
}
