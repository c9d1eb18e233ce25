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
        0.8,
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
        0.8
    )
    .is_err());
}
