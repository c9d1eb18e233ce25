//! Wang et al.'s reference optimiser on crafted fitness functions: the
//! genetic algorithm finds a planted optimum better than the paper's random
//! baselines with the same budget, never returns worse than the incumbent,
//! and `none` keeps the incumbent.

use pronk::learn::reference_search::{search, SearchMethod, SearchSize};
use pronk::rng::Rng;

const SIZE: SearchSize = SearchSize {
    population: 40,
    generations: 10,
    sigma: 0.01,
    max_offset: 0.05,
};

/// `−|g − g*|²` for a planted `g*` of 24 genes in ±0.03.
fn planted(seed: u64) -> Vec<f32> {
    let mut rng = Rng::new(seed);
    (0..24).map(|_| rng.range(-0.03, 0.03)).collect()
}

fn distance2(g: &[f32], target: &[f32]) -> f32 {
    g.iter().zip(target).map(|(a, b)| (a - b).powi(2)).sum()
}

/// Mean over 5 planted optima of the squared distance left after one search
/// from the zero genome (400 evaluations each).
fn left(method: SearchMethod) -> f32 {
    let mut sum = 0.0;
    for seed in 0..5 {
        let target = planted(100 + seed);
        let mut evaluate = |pop: &[Vec<f32>]| {
            pop.iter()
                .map(|g| -distance2(g, &target))
                .collect::<Vec<_>>()
        };
        let mut rng = Rng::new(seed);
        let r = search(method, SIZE, &vec![0.0; 24], &mut evaluate, &mut rng);
        assert_eq!(r.evaluations, 400);
        assert!((r.fitness + distance2(&r.genome, &target)).abs() < 1e-9);
        assert!(r.genome.iter().all(|g| g.abs() <= 0.05));
        sum += distance2(&r.genome, &target);
    }
    sum / 5.0
}

#[test]
fn genetic_algorithm_beats_random_increments_on_a_planted_optimum() {
    let start: f32 = (0..5)
        .map(|s| distance2(&vec![0.0; 24], &planted(100 + s)))
        .sum::<f32>()
        / 5.0;
    let ga = left(SearchMethod::Genetic);
    let normal = left(SearchMethod::Normal);
    let uniform = left(SearchMethod::Uniform);
    println!(
        "squared distance: start {start:.5}, GA {ga:.5}, normal {normal:.5}, uniform {uniform:.5}"
    );
    assert!(ga < 0.6 * start, "GA {ga} from {start}");
    assert!(
        ga < 0.8 * normal && ga < 0.8 * uniform,
        "GA {ga}, normal {normal}, uniform {uniform}"
    );
}

/// With a fitness that every move makes worse, every method returns the
/// incumbent (generation 0 holds it) with its fitness; `none` evaluates
/// nothing.
#[test]
fn a_search_never_returns_worse_than_the_incumbent() {
    let incumbent = vec![0.01; 8];
    for method in [
        SearchMethod::Genetic,
        SearchMethod::Normal,
        SearchMethod::Uniform,
    ] {
        let mut evaluate = |pop: &[Vec<f32>]| {
            pop.iter()
                .map(|g| -distance2(g, &[0.01; 8]))
                .collect::<Vec<_>>()
        };
        let r = search(method, SIZE, &incumbent, &mut evaluate, &mut Rng::new(1));
        assert_eq!(r.genome, incumbent, "{method:?}");
        assert_eq!(r.fitness, 0.0);
    }
    let mut never = |_: &[Vec<f32>]| -> Vec<f32> { panic!("`none` evaluates nothing") };
    let r = search(
        SearchMethod::None,
        SIZE,
        &incumbent,
        &mut never,
        &mut Rng::new(1),
    );
    assert_eq!((r.genome, r.evaluations), (incumbent, 0));
}
