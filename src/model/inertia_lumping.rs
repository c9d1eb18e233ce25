//! Lumping links into one rigid body: mass, first and second moments
//! summed in f64 about the body origin (exact to rounding), then the body's
//! mass, centre of mass and inertia about it, checked positive definite.

use glam::{DMat3, DVec3};

use super::robot_model::Body;
use crate::spatial::ArticulatedInertia;

/// Mass, first moment and second moment about the body origin, accumulated
/// in f64 so lumping is exact to rounding.
#[derive(Clone, Copy)]
pub(super) struct InertiaSum {
    mass: f64,
    first: DVec3,
    /// Σ (R I Rᵀ + m (|c|² 1 − c cᵀ)) about the body origin.
    second: DMat3,
}

impl Default for InertiaSum {
    // Not derived: glam's matrices default to the identity.
    fn default() -> Self {
        Self {
            mass: 0.0,
            first: DVec3::ZERO,
            second: DMat3::ZERO,
        }
    }
}

impl InertiaSum {
    pub(super) fn add(&mut self, mass: f64, com: DVec3, inertia: DMat3) {
        self.mass += mass;
        self.first += mass * com;
        self.second +=
            inertia + mass * (DMat3::from_diagonal(DVec3::splat(com.dot(com))) - douter(com, com));
    }
}

fn douter(a: DVec3, b: DVec3) -> DMat3 {
    DMat3::from_cols(a * b.x, a * b.y, a * b.z)
}

/// Sylvester's criterion on a symmetric 3×3 matrix.
fn positive_definite(m: &DMat3) -> bool {
    let a = m.x_axis.x;
    let minor2 = m.x_axis.x * m.y_axis.y - m.x_axis.y * m.y_axis.x;
    a > 0.0 && minor2 > 0.0 && m.determinant() > 0.0 && m.is_finite()
}

/// All principal minors non-negative, to a round-off tolerance.
pub(super) fn positive_semidefinite(m: &DMat3) -> bool {
    let (a, b, c) = (m.x_axis.x, m.y_axis.y, m.z_axis.z);
    let (ab, ac, bc) = (m.y_axis.x, m.z_axis.x, m.z_axis.y);
    let scale = a.abs().max(b.abs()).max(c.abs());
    let eps = 1e-9 * scale;
    m.is_finite()
        && a >= -eps
        && b >= -eps
        && c >= -eps
        && a * b - ab * ab >= -eps * scale
        && a * c - ac * ac >= -eps * scale
        && b * c - bc * bc >= -eps * scale
        && m.determinant() >= -eps * scale * scale
}

pub(super) fn finish_body(b: &mut Body, s: &InertiaSum) -> Result<(), String> {
    if !(s.mass > 0.0) {
        return Err(format!(
            "body '{}' (links {}) has non-positive mass {}",
            b.name,
            b.links.join(", "),
            s.mass
        ));
    }
    let com = s.first / s.mass;
    let i_com =
        s.second - s.mass * (DMat3::from_diagonal(DVec3::splat(com.dot(com))) - douter(com, com));
    if !positive_definite(&i_com) {
        return Err(format!(
            "body '{}' has an inertia that is not positive definite",
            b.name
        ));
    }
    b.mass = s.mass as f32;
    b.com = com.as_vec3();
    b.inertia_com = i_com.as_mat3();
    b.spatial_inertia = ArticulatedInertia::rigid(b.mass, b.com, b.inertia_com);
    Ok(())
}
