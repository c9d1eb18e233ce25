//! Tests of the spatial algebra ([`super`]).

use super::*;

fn pose() -> Pose {
    Pose::from_xyz_rpy([0.3, -0.2, 0.5], [0.4, -0.7, 1.1])
}

#[test]
fn motion_round_trip_and_power_is_frame_invariant() {
    let p = pose();
    let m = Motion::new(Vec3::new(0.1, 2.0, -0.3), Vec3::new(1.0, -0.5, 0.2));
    let f = Force::new(Vec3::new(-1.0, 0.4, 2.0), Vec3::new(0.3, 0.3, -4.0));
    let back = p.motion_from_parent(&p.motion_to_parent(&m));
    assert!((back.ang - m.ang).length() < 1e-5 && (back.lin - m.lin).length() < 1e-5);
    let power_b = m.dot(&f);
    let power_a = p.motion_to_parent(&m).dot(&p.force_to_parent(&f));
    assert!((power_a - power_b).abs() < 1e-4);
}

#[test]
fn inertia_transform_matches_force_of_transformed_motion() {
    let p = pose();
    let rigid = ArticulatedInertia::rigid(
        2.0,
        Vec3::new(0.1, 0.05, -0.2),
        Mat3::from_diagonal(Vec3::new(0.1, 0.2, 0.15)),
    );
    // An articulated inertia too (ABA's projection): `lin` no longer a
    // multiple of the identity, `cross` no longer skew.
    let u = Force::new(Vec3::new(0.3, -0.2, 0.1), Vec3::new(0.4, 0.6, -0.5));
    let articulated = rigid.sub_outer(&u, 0.9);
    for i_b in [rigid, articulated] {
        let i_a = p.inertia_to_parent(&i_b);
        let m_a = Motion::new(Vec3::new(0.3, -1.0, 0.2), Vec3::new(0.5, 0.1, -0.7));
        let f_a = i_a.mul_motion(&m_a);
        let f_a2 = p.force_to_parent(&i_b.mul_motion(&p.motion_from_parent(&m_a)));
        let err = (f_a.ang - f_a2.ang).length() + (f_a.lin - f_a2.lin).length();
        assert!(err < 1e-4, "{err}");
        // The result stays symmetric.
        let m = i_a.to_mat6();
        for r in 0..6 {
            for c in 0..6 {
                assert!((m[r][c] - m[c][r]).abs() < 1e-5, "({r}, {c})");
            }
        }
    }
}

#[test]
fn cholesky_solves_inertia() {
    let i = ArticulatedInertia::rigid(
        3.0,
        Vec3::new(0.1, -0.2, 0.05),
        Mat3::from_diagonal(Vec3::new(0.1, 0.3, 0.2)),
    );
    let ch = Cholesky6::factor(&i.to_mat6()).unwrap();
    let f = Force::new(Vec3::new(1.0, 2.0, 3.0), Vec3::new(-1.0, 0.5, 2.0));
    let a = ch.solve_force(&f);
    let f2 = i.mul_motion(&a);
    assert!((f2.ang - f.ang).length() < 1e-4 && (f2.lin - f.lin).length() < 1e-4);
}
