//! The height scan against an analytic incline `z = x tan θ`: every point of
//! the grid, turned by the base's yaw, reads `clip(z_base − 0.5 − h) · 5`;
//! and the scan's width adds to the observation sizes.

use burn::tensor::{Device, Tensor, TensorData};
use pronk::gpu::Selected;
use pronk::task::EnvConfig;
use pronk::task::{HeightScan, HeightScanConfig, VecEnv};
use pronk::terrain::Heightfield;

#[test]
fn scan_matches_an_incline() {
    let d = Device::flex();
    let angle = 0.3f32;
    let terrain = Heightfield::incline_x(angle, 5.0);
    let cfg = HeightScanConfig {
        enabled: true,
        ..HeightScanConfig::default()
    };
    let scan = HeightScan::new(&terrain, &cfg, &d);
    let (bx, by, bz, yaw) = (0.2f32, -0.1f32, 0.9f32, 0.5f32);
    let pos = Tensor::<2>::from_data(TensorData::new(vec![bx, by, bz], [1, 3]), &d);
    let yaw_t = Tensor::<1>::from_data(TensorData::new(vec![yaw], [1]), &d);
    let got: Vec<f32> = scan
        .observe(pos, yaw_t)
        .into_data()
        .convert::<f32>()
        .try_to_vec()
        .unwrap();
    assert_eq!(got.len(), 17 * 11);
    let mut k = 0;
    for x in &cfg.x {
        for y in &cfg.y {
            let wx = bx + yaw.cos() * x - yaw.sin() * y;
            let want = ((bz - 0.5 - wx * angle.tan()).clamp(-1.0, 1.0)) * 5.0;
            assert!(
                (got[k] - want).abs() < 1e-4,
                "point ({x}, {y}): {} vs {want}",
                got[k]
            );
            k += 1;
        }
    }
}

#[test]
fn scan_widens_the_observations() {
    let mut cfg = EnvConfig {
        num_envs: 2,
        ..EnvConfig::default()
    };
    cfg.observations.height_scan.enabled = true;
    let mut env = VecEnv::new(&cfg, &Selected::Cpu).unwrap();
    assert_eq!((env.num_obs, env.num_critic_obs), (48 + 187, 48 + 187));
    let (obs, _) = env.reset();
    // Flat ground, base near its standing height: every point reads
    // (z − 0.5) · 5 up to the noise (0.1 · 5).
    let v: Vec<f32> = obs.into_data().convert::<f32>().try_to_vec().unwrap();
    let z = pronk::model::Robot::load("a1")
        .unwrap()
        .defaults
        .stand
        .base_height;
    for e in 0..2 {
        for p in 0..187 {
            let got = v[e * 235 + 48 + p];
            assert!(
                (got - (z - 0.5) * 5.0).abs() <= 0.5 + 1e-4,
                "env {e} point {p}: {got}"
            );
        }
    }
}
