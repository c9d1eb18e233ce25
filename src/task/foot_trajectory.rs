//! A foot's periodic reference path as Wang et al. parametrise it
//! (Section 3, Fig. 3): `k` markers spread uniformly over the cycle, each
//! an offset `(dx, dz)` (m, forward and up, base axes) from the foot's
//! standing position below its hip, the path a closed Catmull-Rom spline
//! through them. The genetic algorithm moves the markers by its "additional
//! vectors" `v_a`. The paper draws its initial path "by experience" without
//! numbers; pronk's is a stance stroke of `step_length` on the ground for
//! `duty` of the cycle and a half-sine swing of `swing_height` back.

/// Markers of the initial path: `k` offsets `(dx, dz)` at phases `i/k`.
pub fn initial_markers(k: usize, step_length: f32, swing_height: f32, duty: f32) -> Vec<[f32; 2]> {
    (0..k)
        .map(|i| {
            let psi = i as f32 / k as f32;
            if psi < duty {
                [step_length * (0.5 - psi / duty), 0.0]
            } else {
                let s = (psi - duty) / (1.0 - duty);
                [
                    step_length * (s - 0.5),
                    swing_height * (std::f32::consts::PI * s).sin(),
                ]
            }
        })
        .collect()
}

/// The point of the closed Catmull-Rom spline through `markers` (at phases
/// `i/k`) at phase `psi` (cycles, any real: taken mod 1).
pub fn point_at(markers: &[[f32; 2]], psi: f32) -> [f32; 2] {
    let k = markers.len();
    let u = psi.rem_euclid(1.0) * k as f32;
    let i = (u.floor() as usize).min(k - 1);
    let t = u - i as f32;
    let p = |o: usize| markers[(i + k + o - 1) % k];
    let (p0, p1, p2, p3) = (p(0), p(1), p(2), p(3));
    let (t2, t3) = (t * t, t * t * t);
    std::array::from_fn(|c| {
        0.5 * (2.0 * p1[c]
            + (p2[c] - p0[c]) * t
            + (2.0 * p0[c] - 5.0 * p1[c] + 4.0 * p2[c] - p3[c]) * t2
            + (3.0 * p1[c] - p0[c] - 3.0 * p2[c] + p3[c]) * t3)
    })
}
