//! Terrain generators make the heights and slopes asked for, and are
//! deterministic per seed: rough noise stays in its band and on its
//! quantisation; pyramid slopes have the asked gradient off the platform
//! (checked through the heightfield's own normal) and a flat platform;
//! stairs step by the asked height; the Bellegarda boxes stay under 2 cm
//! between walls; courses of flat, slope and stair segments climb, step and
//! join as asked, and Wang's terrains have the paper's dimensions; the legged_gym grid
//! gets steeper with the row.

use pronk::rng::Rng;
use pronk::terrain::course::{course, Segment};
use pronk::terrain::generators::*;
use pronk::terrain::{terrain_grid, TileKind};

#[test]
fn random_uniform_is_banded_quantised_and_seeded() {
    let tile = Tile::default();
    let a = random_uniform(&tile, [0.0, 0.0], &mut Rng::new(1), -0.05, 0.05, 0.005);
    let b = random_uniform(&tile, [0.0, 0.0], &mut Rng::new(1), -0.05, 0.05, 0.005);
    let c = random_uniform(&tile, [0.0, 0.0], &mut Rng::new(2), -0.05, 0.05, 0.005);
    assert_eq!(a, b, "same seed, same terrain");
    assert_ne!(a, c, "another seed, another terrain");
    for h in &a.heights {
        assert!((-0.05..=0.05 + 1e-6).contains(h), "{h}");
        let k = (h + 0.05) / 0.005;
        assert!((k - k.round()).abs() < 1e-3, "{h} is not on the 5 mm grid");
    }
    let spread = a.heights.iter().cloned().fold(f32::MIN, f32::max)
        - a.heights.iter().cloned().fold(f32::MAX, f32::min);
    assert!(spread > 0.09, "uses the whole band");
}

#[test]
fn pyramid_slope_has_the_asked_gradient_and_a_flat_platform() {
    let tile = Tile::default();
    for (slope, up) in [(0.2f32, true), (0.35, false)] {
        let hf = pyramid_slope(&tile, [0.0, 0.0], slope, up);
        // Midway between the platform edge (x = 5.5) and the tile edge (x = 8), on y = 4.
        let (_, n) = hf.height_and_normal(6.7, 4.0);
        let grad = (n.x / n.z).abs();
        assert!((grad - slope).abs() < 1e-3, "gradient {grad} vs {slope}");
        let (h_center, n_c) = hf.height_and_normal(4.0, 4.0);
        assert!(n_c.z > 0.9999, "platform is flat");
        let (h_edge, _) = hf.height_and_normal(0.0, 4.0);
        let rise = slope * 0.5 * (tile.size - tile.platform);
        assert!(((h_center - h_edge) - if up { rise } else { -rise }).abs() < 1e-4);
    }
}

#[test]
fn stairs_step_by_the_asked_height() {
    let tile = Tile::default();
    let hf = pyramid_stairs(&tile, [0.0, 0.0], 0.31, 0.12, true);
    let row: Vec<f32> = (0..hf.nx)
        .map(|ix| hf.heights[(hf.ny / 2) * hf.nx + ix])
        .collect();
    let mut steps: Vec<f32> = row
        .windows(2)
        .map(|w| w[1] - w[0])
        .filter(|d| d.abs() > 1e-6)
        .collect();
    steps.dedup_by(|a, b| (*a - *b).abs() < 1e-6);
    assert!(!steps.is_empty());
    for d in &steps {
        assert!((d.abs() - 0.12).abs() < 1e-5, "step {d}");
    }
    let top = row.iter().cloned().fold(f32::MIN, f32::max);
    assert!(
        (top - 0.12 * (2.5f32 / 0.31).floor()).abs() < 1e-4,
        "top {top}"
    );
}

#[test]
fn bellegarda_boxes_are_low_and_walled() {
    let hf = random_boxes(&mut Rng::new(3), 20.0, 6.0, 0.05, 100, 0.02, 1.0, 1.0);
    let interior: Vec<f32> = (1..hf.ny - 1)
        .flat_map(|iy| hf.heights[iy * hf.nx..(iy + 1) * hf.nx].to_vec())
        .collect();
    assert!(interior.iter().all(|h| (0.0..=0.02).contains(h)));
    assert!(
        interior.iter().filter(|h| **h > 0.0).count() > 1000,
        "boxes cover ground"
    );
    let (h_wall, _) = hf.height_and_normal(5.0, 3.0);
    assert!((h_wall - 1.0).abs() < 1e-5, "wall at y = +3 m");
    assert_eq!(
        hf,
        random_boxes(&mut Rng::new(3), 20.0, 6.0, 0.05, 100, 0.02, 1.0, 1.0)
    );
}

#[test]
fn course_segments_climb_step_and_join_up() {
    let unit = [
        Segment::Flat(1.0),
        Segment::Slope {
            run: 2.0,
            rise: 0.5,
        },
        Segment::Stairs {
            run: 1.5,
            rise: -0.3,
            steps: 3,
        },
    ];
    let hf = course(0.05, 2.0, 1.0, &unit, 2);
    let h = |x: f32| hf.height_and_normal(x, 0.3).0;
    // Lead-in, first flat, the slope's gradient (through the normal).
    assert!(h(-0.8).abs() < 1e-6 && h(0.5).abs() < 1e-6);
    let (_, n) = hf.height_and_normal(2.0, 0.0);
    assert!(
        ((n.x / n.z).abs() - 0.25).abs() < 1e-3,
        "slope {}",
        n.x / n.z
    );
    assert!((h(2.0) - 0.25).abs() < 1e-4);
    // Stairs down from 0.5: risers of 0.1 at the start of each 0.5 m tread.
    for (x, want) in [(3.2, 0.4), (3.7, 0.3), (4.2, 0.2)] {
        assert!((h(x) - want).abs() < 1e-5, "h({x}) = {} not {want}", h(x));
    }
    // The second unit starts where the first ended (0.2 m), and beyond the
    // course the ground stays at the last height.
    assert!((h(4.7) - 0.2).abs() < 1e-5);
    assert!((h(9.2) - 0.4).abs() < 1e-5);
    assert!((h(9.9) - 0.4).abs() < 1e-5);
    assert_eq!(hf.origin, [-1.0, -1.0]);
    assert_eq!(hf.nx, ((2.0 * 4.5 + 2.0) / 0.05f32).round() as usize + 1);
}

#[test]
fn wang_terrains_have_the_papers_dimensions() {
    use pronk::terrain::TerrainPreset as T;
    let rise15 = 1.65 * 15f32.to_radians().tan();
    let unit = 1.0 + 1.65 + 1.0 + 1.65;
    // (preset, height on the first top, height after the first unit).
    let cases = [
        (T::WangSlope15, rise15, rise15),
        (
            T::WangSlope20,
            1.65 * 20f32.to_radians().tan(),
            1.65 * 20f32.to_radians().tan(),
        ),
        (T::WangStairs, 0.45, 0.45),
        (T::WangUpDownSlope, rise15, 0.0),
        (T::WangUpDownStairs, 0.45, 0.0),
        (T::WangUpslopeDownstairs, rise15, 0.0),
    ];
    for (preset, top, after) in cases {
        let (hf, starts) = preset.build(1);
        let h = |x: f32| hf.height_and_normal(x, 0.0).0;
        assert_eq!(starts, vec![[0.5, 0.0]], "{preset:?}");
        let (h0, n0) = hf.height_and_normal(0.5, 0.0);
        assert!(
            h0.abs() < 1e-6 && (n0.z - 1.0).abs() < 1e-6,
            "{preset:?} starts level"
        );
        assert!(
            (h(1.0 + 1.65 + 0.5) - top).abs() < 1e-4,
            "{preset:?} top {}",
            h(3.15)
        );
        if matches!(
            preset,
            T::WangUpDownSlope | T::WangUpDownStairs | T::WangUpslopeDownstairs
        ) {
            assert!(
                (h(unit + 0.5) - after).abs() < 1e-4,
                "{preset:?} after a unit"
            );
            assert!(
                h(10.0 * unit + 0.5).abs() < 1e-4,
                "{preset:?} after ten units"
            );
        } else {
            // Base terrains: ten climbs between landings, 1 m then 1 m.
            let landing = 1.0 + 1.65 + 1.0;
            assert!(
                (h(landing + 0.5) - after).abs() < 1e-4,
                "{preset:?} second landing"
            );
            assert!(
                (h(10.0 * landing + 0.5) - 10.0 * top).abs() < 1e-3,
                "{preset:?} ten climbs"
            );
        }
    }
    // A stair riser is 0.15 m: the treads either side of the first one.
    let (hf, _) = T::WangStairs.build(1);
    let tread = |x: f32| hf.height_and_normal(x, 0.0).0;
    assert!((tread(1.3) - 0.15).abs() < 1e-5 && (tread(1.85) - 0.30).abs() < 1e-5);
}

#[test]
fn grid_gets_harder_by_row_and_follows_proportions() {
    let tile = Tile {
        size: 4.0,
        spacing: 0.1,
        platform: 1.0,
    };
    let g = terrain_grid(5, 10, &tile, [0.2, 0.1, 0.3, 0.2, 0.2], 7);
    assert_eq!(
        g.kinds.iter().filter(|k| **k == TileKind::StairsUp).count(),
        3
    );
    assert_eq!(
        g.kinds
            .iter()
            .filter(|k| **k == TileKind::SmoothSlope)
            .count(),
        2
    );
    let col = g
        .kinds
        .iter()
        .position(|k| *k == TileKind::SmoothSlope)
        .unwrap();
    let mut last = -1.0f32;
    for row in 0..5 {
        let [cx, cy] = g.tile_center(row, col);
        let (_, n) = g.heightfield.height_and_normal(cx + 1.0, cy);
        let grad = (n.x / n.z).abs();
        assert!(
            (grad - 0.4 * row as f32 / 5.0).abs() < 1e-3,
            "row {row}: gradient {grad}"
        );
        assert!(grad >= last);
        last = grad;
    }
    assert_eq!(
        g.heightfield,
        terrain_grid(5, 10, &tile, [0.2, 0.1, 0.3, 0.2, 0.2], 7).heightfield
    );
}
