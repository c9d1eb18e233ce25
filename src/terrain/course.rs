//! Courses along +x built from flat, slope and stair segments: Wang et al.'s
//! base and combined terrains (paper 003, Section 4, Fig. 4).
//!
//! A course is a lead-in behind the start (x < 0), then `repeats` copies of
//! a unit of segments from x = 0, then level ground at the last height. The
//! height is a function of x alone; each segment starts at the height the
//! previous one ended at.

use super::Heightfield;

/// One piece of a course along +x; rises are signed (negative: down).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Segment {
    /// Level ground this long (m).
    Flat(f32),
    /// A constant slope.
    Slope {
        /// Length along x (m).
        run: f32,
        /// Height gained (m).
        rise: f32,
    },
    /// Equal steps; the first riser is at the segment's start, the last
    /// tread ends at its end.
    Stairs {
        /// Length along x (m).
        run: f32,
        /// Height gained over all steps (m).
        rise: f32,
        /// Number of steps.
        steps: u32,
    },
}

impl Segment {
    /// Length along x (m).
    pub fn run(&self) -> f32 {
        match *self {
            Segment::Flat(l) => l,
            Segment::Slope { run, .. } | Segment::Stairs { run, .. } => run,
        }
    }

    /// Height change over the segment (m).
    pub fn rise(&self) -> f32 {
        match *self {
            Segment::Flat(_) => 0.0,
            Segment::Slope { rise, .. } | Segment::Stairs { rise, .. } => rise,
        }
    }

    /// Height `p` m into the segment, relative to its start.
    fn height_at(&self, p: f32) -> f32 {
        match *self {
            Segment::Flat(_) => 0.0,
            Segment::Slope { run, rise } => rise * (p / run).clamp(0.0, 1.0),
            Segment::Stairs { run, rise, steps } => {
                let n = steps.max(1) as f32;
                let k = ((p / run * n).floor() + 1.0).min(n);
                rise * k / n
            }
        }
    }
}

/// The heights of a course: `lead_in` m of level ground behind x = 0, then
/// `repeats` × `unit` from x = 0, then level ground to `lead_in` m past the
/// last unit; `width` m wide, centred on y = 0, sampled every `spacing` m.
pub fn course(
    spacing: f32,
    width: f32,
    lead_in: f32,
    unit: &[Segment],
    repeats: usize,
) -> Heightfield {
    let segments: Vec<Segment> = (0..repeats).flat_map(|_| unit.iter().copied()).collect();
    let length: f32 = segments.iter().map(Segment::run).sum();
    let nx = ((length + 2.0 * lead_in) / spacing).round() as usize + 1;
    let ny = (width / spacing).round() as usize + 1;
    let row: Vec<f32> = (0..nx)
        .map(|ix| profile(&segments, ix as f32 * spacing - lead_in))
        .collect();
    Heightfield {
        origin: [-lead_in, -0.5 * width],
        spacing,
        nx,
        ny,
        heights: row.repeat(ny),
    }
}

/// Height at `x` of `segments` laid end to end from x = 0 at height 0.
fn profile(segments: &[Segment], x: f32) -> f32 {
    let (mut start, mut base) = (0.0, 0.0);
    for s in segments {
        if x < start + s.run() {
            return if x < start {
                base
            } else {
                base + s.height_at(x - start)
            };
        }
        start += s.run();
        base += s.rise();
    }
    base
}

/// Wang et al.'s terrains (Section 4, Fig. 4; Fig. 5a lists them), read as
/// one set of dimensions: a unit starts with `l_0 = 1` m of level ground,
/// climbs over `l_2 = 1.65` m, keeps `l_1 = 1` m of level top and (combined
/// terrains) comes down over `l_2` again, `N = 10` units in a row. Stairs
/// have risers of `h = 0.15` m, three per flight (1.65 m at 15° rises
/// 0.44 m ≈ 3 h, so a flight and the 15° slope climb alike); treads are
/// 0.55 m. The fig. 4 drawing itself is not in the text we have, so this
/// pairing of the four lengths with the segments is our reading.
pub mod wang {
    use super::Segment;

    /// `l_0` of Fig. 4: level ground before a climb (m).
    pub const L0: f32 = 1.0;
    /// `l_1`: the level top (m).
    pub const L1: f32 = 1.0;
    /// `l_2`: a climb's or descent's length along x (m).
    pub const L2: f32 = 1.65;
    /// `h`: a stair riser (m).
    pub const H: f32 = 0.15;
    /// `N`: units in a row.
    pub const UNITS: usize = 10;
    /// Course width (m; not in the paper: wide enough that a robot that
    /// drifts sideways for an episode stays on the course).
    pub const WIDTH: f32 = 4.0;
    /// Sample spacing (m; not in the paper: a riser is one sample wide).
    pub const SPACING: f32 = 0.05;

    /// A climb over `l_2` at `deg` degrees (negative: down).
    pub fn slope(deg: f32) -> Segment {
        Segment::Slope {
            run: L2,
            rise: L2 * deg.to_radians().tan(),
        }
    }

    /// A flight of three `h` steps over `l_2` (`up` false: down).
    pub fn stairs(up: bool) -> Segment {
        flight(if up { 3.0 * H } else { -3.0 * H })
    }

    /// A flight of three equal steps over `l_2` rising `rise` in all (the
    /// upslope-downstairs unit comes down what its 15° slope climbed,
    /// 0.442 m: risers of 0.147 m rather than `h`, so the units line up).
    pub fn flight(rise: f32) -> Segment {
        Segment::Stairs {
            run: L2,
            rise,
            steps: 3,
        }
    }

    /// A combined unit: level `l_0`, `up`, level top `l_1`, `down`.
    pub fn combined(up: Segment, down: Segment) -> [Segment; 4] {
        [Segment::Flat(L0), up, Segment::Flat(L1), down]
    }
}
