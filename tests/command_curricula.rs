//! Margolis' adaptive command curricula on crafted histories: samples stay
//! in the weighted bins; a success opens the 4-connected neighbours (grid)
//! or the marginal neighbours (box), a failure on either reward opens
//! nothing, and the domain edges are respected.

use pronk::rng::Rng;
use pronk::task::{CommandCurriculum, CurriculumRule};

/// vx ∈ [-1, 3], ωz ∈ [-2, 2], 0.5 bins, γ = 0.8; starting with
/// vx ∈ [-0.5, 0.5], ωz ∈ [-0.5, 0.5].
fn curriculum(rule: CurriculumRule) -> CommandCurriculum {
    CommandCurriculum::new(
        rule,
        [-1.0, 3.0],
        [-2.0, 2.0],
        0.5,
        [-0.5, 0.5],
        [-0.5, 0.5],
        [0.8, 0.8],
    )
    .unwrap()
}

fn grid() -> CommandCurriculum {
    curriculum(CurriculumRule::Grid)
}

#[test]
fn samples_start_in_the_initial_region() {
    let c = grid();
    assert_eq!(c.bins, [8, 8]);
    assert_eq!(c.weights.iter().filter(|w| **w > 0.0).count(), 4);
    for [vx, wz] in c.sample(&mut Rng::new(1), 2000) {
        assert!(
            (-0.5..=0.5).contains(&vx) && (-0.5..=0.5).contains(&wz),
            "({vx}, {wz})"
        );
    }
}

#[test]
fn grid_success_opens_the_four_neighbours_only() {
    let mut c = grid();
    // Success in bin vx ∈ [0, 0.5), ωz ∈ [0, 0.5): bins (2, 4).
    c.update(&[0.3], &[0.2], &[0.9], &[0.85]);
    let open: Vec<(usize, usize)> = (0..64)
        .filter(|b| c.weights[*b] > 0.0)
        .map(|b| (b / 8, b % 8))
        .collect();
    for n in [(3, 4), (2, 5)] {
        assert!(open.contains(&n), "{n:?} opened");
    }
    assert!(!open.contains(&(3, 5)), "no diagonal");
    assert_eq!(open.len(), 6);
    // A failure on either reward opens nothing.
    let before = c.weights.clone();
    c.update(&[0.7], &[0.2], &[0.9], &[0.5]);
    c.update(&[0.7], &[0.2], &[0.1], &[0.9]);
    assert_eq!(c.weights, before);
    // Samples now reach the new bins.
    let s = c.sample(&mut Rng::new(2), 4000);
    assert!(
        s.iter().any(|[vx, _]| *vx >= 0.5),
        "vx bin [0.5, 1) is sampled"
    );
}

/// rapid-locomotion-rl's thresholds: 0.8 on the v_x term, 0.5 on ω_z's.
#[test]
fn yaw_threshold_gates_apart_from_the_forward_one() {
    let mut c = CommandCurriculum::new(
        CurriculumRule::Grid,
        [-1.0, 3.0],
        [-2.0, 2.0],
        0.5,
        [-0.5, 0.5],
        [-0.5, 0.5],
        [0.8, 0.5],
    )
    .unwrap();
    let before = c.weights.clone();
    c.update(&[0.3], &[0.2], &[0.9], &[0.45]);
    c.update(&[0.3], &[0.2], &[0.75], &[0.9]);
    assert_eq!(c.weights, before, "under either threshold opens nothing");
    c.update(&[0.3], &[0.2], &[0.85], &[0.55]);
    assert_eq!(c.weights.iter().filter(|w| **w > 0.0).count(), 6);
}

#[test]
fn box_success_opens_each_marginal_and_respects_edges() {
    let mut c = curriculum(CurriculumRule::Box);
    c.update(&[2.9], &[-1.9], &[1.0], &[1.0]);
    let (vx, wz) = c.weights.split_at(8);
    assert_eq!(
        vx.iter().filter(|w| **w > 0.0).count(),
        4,
        "two initial vx bins, the top bin and its neighbour"
    );
    assert!(vx[7] > 0.0 && vx[6] > 0.0);
    assert!(wz[0] > 0.0 && wz[1] > 0.0);
    assert!(CommandCurriculum::new(
        CurriculumRule::Grid,
        [0.0, 1.0],
        [0.0, 1.0],
        0.5,
        [5.0, 6.0],
        [0.0, 1.0],
        [0.8, 0.8]
    )
    .is_err());
}

fn host(t: burn::tensor::Tensor<1>) -> Vec<f32> {
    t.into_data().convert::<f32>().try_to_vec().unwrap()
}

/// The env's device-side draws: from the weights' device copy, every
/// command lands in an open bin (grid: the joint bins; box: each marginal),
/// and `joint_bin` names the bin a command is in.
#[test]
fn device_draws_land_in_open_bins() {
    let d = burn::tensor::Device::flex();
    let mut g = grid();
    // Open only bin (vx bin 5, ωz bin 2): vx ∈ [1.5, 2), ωz ∈ [−1, −0.5).
    g.weights.iter_mut().for_each(|w| *w = 0.0);
    g.weights[5 * g.bins[1] + 2] = 1.0;
    let (vx, wz) = g.draw(&g.weights_tensor(&d), 500);
    let (vx, wz) = (host(vx), host(wz));
    assert!(vx.iter().all(|v| (1.5..2.0).contains(v)), "{vx:?}");
    assert!(wz.iter().all(|w| (-1.0..-0.5).contains(w)), "{wz:?}");
    let k = host(g.joint_bin(
        burn::tensor::Tensor::from_data(burn::tensor::TensorData::new(vec![1.7f32, -5.0], [2]), &d),
        burn::tensor::Tensor::from_data(burn::tensor::TensorData::new(vec![-0.7f32, 9.0], [2]), &d),
    ));
    assert_eq!(
        k,
        vec![(5 * g.bins[1] + 2) as f32, (g.bins[1] - 1) as f32],
        "edges clamp"
    );
    // A success there opens its four neighbours.
    let mut successes = vec![0.0; g.weights.len()];
    successes[k[0] as usize] = 1.0;
    g.open_around(&successes);
    assert_eq!(g.weights.iter().filter(|w| **w > 0.0).count(), 5);
    // Box: the marginals are drawn independently from their open bins.
    let b = curriculum(CurriculumRule::Box);
    let (vx, wz) = b.draw(&b.weights_tensor(&d), 500);
    assert!(host(vx).iter().all(|v| (-0.5..0.5).contains(v)));
    assert!(host(wz).iter().all(|w| (-0.5..0.5).contains(w)));
    assert!((b.open_fraction() - (2.0 / 8.0) * (2.0 / 8.0)).abs() < 1e-6);
}

/// Inside the env: episodes that track well open the neighbours of their
/// bins (never with γ above the scores' maximum), and the next episodes'
/// commands are drawn from the open bins.
#[test]
fn env_curriculum_opens_bins_on_successful_episodes() {
    use pronk::gpu::Selected;
    use pronk::task::EnvConfig;
    use pronk::task::VecEnv;
    let mut cfg = EnvConfig {
        num_envs: 16,
        seed: 2,
        ..EnvConfig::default()
    };
    cfg.commands.heading_command = false;
    cfg.terminations.max_episode_steps = 3;
    cfg.command_curriculum.enabled = true;
    let start = cfg.command_curriculum.build().unwrap().open_fraction();
    // The yaw-rate threshold, when given, gates on its own.
    for (threshold, yaw, grows) in [
        (-1.0, None, true),
        (2.0, None, false),
        (-1.0, Some(2.0), false),
    ] {
        cfg.command_curriculum.threshold = threshold;
        cfg.command_curriculum.yaw_threshold = yaw;
        let mut env = VecEnv::new(&cfg, &Selected::Cpu).unwrap();
        let zeros = burn::tensor::Tensor::<2>::zeros([16, 12], &env.device);
        for _ in 0..4 {
            env.step(zeros.clone());
        }
        let area = env.take_episode_log().command_area.unwrap();
        assert_eq!(
            area > start,
            grows,
            "γ {threshold}, {yaw:?}: area {start} -> {area}"
        );
        // Draws follow the (grown) region: within one bin of the start box.
        for _ in 0..4 {
            env.step(zeros.clone());
        }
        let vx = host(env.commands.lin_vel_x.clone());
        let lim = if grows { 1.0 } else { 0.5 };
        assert!(
            vx.iter().all(|v| v.abs() <= lim),
            "γ {threshold}, {yaw:?}: {vx:?}"
        );
    }
    // The curriculum needs a yaw-rate command.
    cfg.commands.heading_command = true;
    let e = cfg.validate().unwrap_err();
    assert!(e.contains("heading_command"), "{e}");
}

/// A student starts from its teacher's curriculum: weights set on an env
/// (another env's) redraw every env's command from them, and a weight
/// vector of another grid is refused.
#[test]
fn env_curriculum_weights_carry_over_and_redraw_the_commands() {
    use pronk::gpu::Selected;
    use pronk::task::{EnvConfig, VecEnv};
    let mut cfg = EnvConfig {
        num_envs: 64,
        seed: 4,
        ..EnvConfig::default()
    };
    cfg.commands.heading_command = false;
    cfg.commands.resampling_time = 20.0;
    cfg.command_curriculum.enabled = true;
    let mut env = VecEnv::new(&cfg, &Selected::Cpu).unwrap();
    let mut w = env.command_curriculum_weights().unwrap();
    // Only the last bin (the fastest v_x, the largest ω_z) open.
    let last = w.len() - 1;
    w.iter_mut().for_each(|x| *x = 0.0);
    w[last] = 1.0;
    env.set_command_curriculum_weights(w.clone()).unwrap();
    assert_eq!(env.command_curriculum_weights().unwrap(), w);
    let c = &cfg.command_curriculum;
    let (vx, wz) = (
        host(env.commands.lin_vel_x.clone()),
        host(env.commands.ang_vel_yaw.clone()),
    );
    assert!(
        vx.iter().all(|v| *v >= c.vx_range[1] - c.resolution),
        "{vx:?}"
    );
    assert!(
        wz.iter().all(|v| *v >= c.wz_range[1] - c.resolution),
        "{wz:?}"
    );
    let e = env
        .set_command_curriculum_weights(vec![1.0; 3])
        .unwrap_err();
    assert!(e.contains("3 weights"), "{e}");
}
