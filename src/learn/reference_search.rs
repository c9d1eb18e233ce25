//! Wang et al.'s reference trajectory optimiser (Section 3, Algorithm 1;
//! §4.3–4.4): searches the additional vectors `v_a` of the foot path's
//! markers (a genome of `2k` offsets, m) for the highest fitness (an
//! evaluation episode's total reward under the frozen policy), by a
//! genetic algorithm or, as the paper's baselines, by random increments
//! drawn uniformly from `[0, σ]` or normally with std `σ`.
//!
//! The paper sizes a search (10 "episodes" of 40 candidates) but not its
//! operators; pronk's genetic algorithm, where it is silent: generation 0
//! is the incumbent and 39 Gaussian mutations of it; each next generation
//! keeps the best 2 (elitism) and breeds the rest from parents picked by
//! 5-way tournaments, uniform crossover (probability 0.9, else a copy of
//! the first parent) and Gaussian mutation (std `σ`, each gene with
//! probability 0.3); genes are clipped to `±max_offset`. (Of the variants
//! tried on the planted optimum of tests/reference_search.rs — 1 to 4
//! elites, tournaments of 3 to 8, mutation 0.1 to 0.5 — this one left the
//! least distance.) The random
//! baselines draw every candidate of a generation around the best genome
//! so far. All three return the best genome met (the incumbent included),
//! so a search never adopts a worse-scoring path.

use serde::{Deserialize, Serialize};

use crate::rng::Rng;

/// How the reference is updated (`reference.search`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum SearchMethod {
    /// The fixed initial path (Wang's groups 0 and 1).
    #[default]
    None,
    /// The genetic algorithm (groups 2 and 5).
    Genetic,
    /// Random increments from `U[0, σ]` per gene (group 3).
    Uniform,
    /// Random increments from `N(0, σ²)` per gene (group 4).
    Normal,
}

/// The size of a search and its mutation scale.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SearchSize {
    /// Candidates per generation (the paper: 40).
    pub population: usize,
    /// Generations (the paper's 10 "episodes").
    pub generations: usize,
    /// Mutation / increment scale σ (m; the paper's baselines: 0.01).
    pub sigma: f32,
    /// Bound on each gene (m).
    pub max_offset: f32,
}

/// The best genome found and its fitness.
#[derive(Clone, Debug, PartialEq)]
pub struct SearchResult {
    /// Best genome (the incumbent if nothing beat it).
    pub genome: Vec<f32>,
    /// Its fitness.
    pub fitness: f32,
    /// Candidates evaluated.
    pub evaluations: usize,
}

/// Search from `incumbent` with `method`; `evaluate` scores a whole
/// generation at once (one fitness per genome, higher is better).
pub fn search(
    method: SearchMethod,
    size: SearchSize,
    incumbent: &[f32],
    evaluate: &mut dyn FnMut(&[Vec<f32>]) -> Vec<f32>,
    rng: &mut Rng,
) -> SearchResult {
    let clip = |g: Vec<f32>| -> Vec<f32> {
        g.into_iter()
            .map(|x| x.clamp(-size.max_offset, size.max_offset))
            .collect()
    };
    let mut best = SearchResult {
        genome: incumbent.to_vec(),
        fitness: f32::NEG_INFINITY,
        evaluations: 0,
    };
    if method == SearchMethod::None {
        return best;
    }
    let around = |centre: &[f32], rng: &mut Rng| -> Vec<f32> {
        let g = centre
            .iter()
            .map(|x| {
                x + match method {
                    SearchMethod::Uniform => rng.range(0.0, size.sigma),
                    _ => size.sigma * gaussian(rng),
                }
            })
            .collect();
        clip(g)
    };
    let mut pop: Vec<Vec<f32>> = std::iter::once(incumbent.to_vec())
        .chain((1..size.population).map(|_| around(incumbent, rng)))
        .collect();
    for g in 0..size.generations {
        let fit = evaluate(&pop);
        best.evaluations += pop.len();
        for (genome, f) in pop.iter().zip(&fit) {
            if *f > best.fitness {
                best.fitness = *f;
                best.genome = genome.clone();
            }
        }
        if g + 1 == size.generations {
            break;
        }
        pop = match method {
            SearchMethod::Genetic => next_generation(&pop, &fit, size, rng)
                .into_iter()
                .map(clip)
                .collect(),
            _ => (0..size.population)
                .map(|_| around(&best.genome, rng))
                .collect(),
        };
    }
    best
}

/// Elites, then children of tournament-picked parents by uniform
/// crossover and Gaussian mutation.
fn next_generation(
    pop: &[Vec<f32>],
    fit: &[f32],
    size: SearchSize,
    rng: &mut Rng,
) -> Vec<Vec<f32>> {
    const ELITES: usize = 2;
    const TOURNAMENT: usize = 5;
    const CROSSOVER: f32 = 0.9;
    const MUTATION: f32 = 0.3;
    let mut order: Vec<usize> = (0..pop.len()).collect();
    order.sort_by(|&a, &b| fit[b].total_cmp(&fit[a]));
    let pick = |rng: &mut Rng| -> usize {
        (0..TOURNAMENT)
            .map(|_| (rng.next_u64() % pop.len() as u64) as usize)
            .max_by(|&a, &b| fit[a].total_cmp(&fit[b]))
            .expect("a tournament of 3")
    };
    let mut next: Vec<Vec<f32>> = order.iter().take(ELITES).map(|&i| pop[i].clone()).collect();
    while next.len() < size.population {
        let (a, b) = (pick(rng), pick(rng));
        let cross = rng.uniform() < CROSSOVER;
        let child = pop[a]
            .iter()
            .zip(&pop[b])
            .map(|(x, y)| {
                let gene = if cross && rng.uniform() < 0.5 { *y } else { *x };
                if rng.uniform() < MUTATION {
                    gene + size.sigma * gaussian(rng)
                } else {
                    gene
                }
            })
            .collect();
        next.push(child);
    }
    next
}

/// A standard normal draw (Box–Muller).
fn gaussian(rng: &mut Rng) -> f32 {
    let u1 = rng.uniform().max(1e-12);
    let u2 = rng.uniform();
    (-2.0 * u1.ln()).sqrt() * (2.0 * std::f32::consts::PI * u2).cos()
}
