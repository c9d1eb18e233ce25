//! What a video frame draws, as lit triangles in the world frame (z up):
//! a robot from its contact spheres, a segment per link and a box for the
//! base (the URDFs have no visual meshes), the terrain's heightfield, and
//! the camera that follows a robot.

use glam::{Mat4, Vec3};

use crate::model::RobotModel;
use crate::physics::kinematics::Kinematics;
use crate::terrain::Heightfield;

/// One vertex: world position (m), unit normal, RGBA colour (alpha > 0.5
/// marks ground, drawn with a checker).
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, bytemuck::Pod, bytemuck::Zeroable)]
pub struct Vertex {
    /// World position (m).
    pub position: [f32; 3],
    /// Unit normal (world).
    pub normal: [f32; 3],
    /// RGB in 0–1; alpha 1 = ground.
    pub colour: [f32; 4],
}

/// Contact spheres' colour (orange).
pub const SPHERE_RGB: [f32; 3] = [0.95, 0.45, 0.05];
/// Links' and base's colour (blue).
pub const LINK_RGB: [f32; 3] = [0.15, 0.35, 0.9];
/// The ground's colour (grey, checkered).
pub const GROUND_RGB: [f32; 3] = [0.62, 0.62, 0.6];

/// Largest number of heightfield samples per side drawn.
const TERRAIN_SAMPLES: usize = 256;
/// Half-width of the flat skirt drawn around the heightfield (m).
const SKIRT: f32 = 200.0;
/// Radius of the link segments (m).
const LINK_RADIUS: f32 = 0.015;

fn push_triangle(out: &mut Vec<Vertex>, p: [Vec3; 3], n: [Vec3; 3], rgb: [f32; 3], ground: bool) {
    let colour = [rgb[0], rgb[1], rgb[2], if ground { 1.0 } else { 0.0 }];
    for k in 0..3 {
        out.push(Vertex {
            position: p[k].into(),
            normal: n[k].into(),
            colour,
        });
    }
}

/// A UV sphere (8 stacks × 12 slices).
pub fn sphere(out: &mut Vec<Vertex>, centre: Vec3, radius: f32, rgb: [f32; 3]) {
    let (stacks, slices) = (8, 12);
    let dir = |i: usize, j: usize| {
        let th = std::f32::consts::PI * i as f32 / stacks as f32;
        let ph = std::f32::consts::TAU * j as f32 / slices as f32;
        Vec3::new(th.sin() * ph.cos(), th.sin() * ph.sin(), th.cos())
    };
    for i in 0..stacks {
        for j in 0..slices {
            let d = [dir(i, j), dir(i + 1, j), dir(i + 1, j + 1), dir(i, j + 1)];
            let p = d.map(|d| centre + radius * d);
            push_triangle(out, [p[0], p[1], p[2]], [d[0], d[1], d[2]], rgb, false);
            push_triangle(out, [p[0], p[2], p[3]], [d[0], d[2], d[3]], rgb, false);
        }
    }
}

/// An open cylinder of `radius` from `a` to `b` (10 sides).
pub fn cylinder(out: &mut Vec<Vertex>, a: Vec3, b: Vec3, radius: f32, rgb: [f32; 3]) {
    let axis = b - a;
    if axis.length() < 1e-6 {
        return;
    }
    let (u, v) = axis.normalize().any_orthonormal_pair();
    let sides = 10;
    let ring = |j: usize| {
        let t = std::f32::consts::TAU * j as f32 / sides as f32;
        u * t.cos() + v * t.sin()
    };
    for j in 0..sides {
        let (n0, n1) = (ring(j), ring(j + 1));
        let (p0, p1, q0, q1) = (
            a + radius * n0,
            a + radius * n1,
            b + radius * n0,
            b + radius * n1,
        );
        push_triangle(out, [p0, p1, q1], [n0, n1, n1], rgb, false);
        push_triangle(out, [p0, q1, q0], [n0, n1, n0], rgb, false);
    }
}

/// A box given by its centre, three half-axes (world, mutually
/// orthogonal).
pub fn oriented_box(out: &mut Vec<Vertex>, centre: Vec3, half: [Vec3; 3], rgb: [f32; 3]) {
    for k in 0..3 {
        let (n, u, v) = (half[k], half[(k + 1) % 3], half[(k + 2) % 3]);
        for s in [1.0f32, -1.0] {
            let c = centre + s * n;
            let nn = (s * n).normalize_or_zero();
            let p = [c - u - v, c + u - v, c + u + v, c - u + v];
            let (t0, t1) = if s > 0.0 {
                ([p[0], p[1], p[2]], [p[0], p[2], p[3]])
            } else {
                ([p[0], p[2], p[1]], [p[0], p[3], p[2]])
            };
            push_triangle(out, t0, [nn; 3], rgb, false);
            push_triangle(out, t1, [nn; 3], rgb, false);
        }
    }
}

/// The robot in the pose `kin` holds (updated for `model`): its contact
/// spheres, a cylinder from each body's parent origin to its origin and
/// from a body's origin to its contact spheres, and
/// the base as a box spanning its children's origins.
pub fn robot(out: &mut Vec<Vertex>, model: &RobotModel, kin: &Kinematics) {
    for c in &model.contacts {
        let centre = kin.point_world(c.body, c.center);
        sphere(out, centre, c.radius, SPHERE_RGB);
        if c.body != 0 {
            // The link's last segment, to its foot or knee sphere.
            let origin: Vec3 = kin.pose_world[c.body].trans.into();
            cylinder(out, origin, centre, LINK_RADIUS, LINK_RGB);
        }
    }
    for b in 1..model.num_bodies() {
        let a: Vec3 = kin.pose_world[model.bodies[b].parent].trans.into();
        let c: Vec3 = kin.pose_world[b].trans.into();
        cylinder(out, a, c, LINK_RADIUS, LINK_RGB);
        sphere(out, c, 1.4 * LINK_RADIUS, LINK_RGB);
    }
    let (lo, hi) = (1..model.num_bodies())
        .filter(|&b| model.bodies[b].parent == 0)
        .map(|b| Vec3::from(kin.pose_up[b].trans))
        .fold((Vec3::splat(-0.05), Vec3::splat(0.05)), |(lo, hi), p| {
            (lo.min(p), hi.max(p))
        });
    let (lo, hi) = (lo - Vec3::splat(0.02), hi + Vec3::splat(0.02));
    let base = &kin.pose_world[0];
    let centre = Vec3::from(base.trans) + base.rot.mul_vec3(0.5 * (lo + hi));
    let half = 0.5 * (hi - lo);
    let axes = [Vec3::X, Vec3::Y, Vec3::Z].map(|e| base.rot.mul_vec3(e));
    oriented_box(
        out,
        centre,
        [axes[0] * half.x, axes[1] * half.y, axes[2] * half.z],
        LINK_RGB,
    );
}

/// The heightfield as triangles (at most [`TERRAIN_SAMPLES`] samples per
/// side) with a flat skirt at the mean edge height around it, where the
/// physics holds the edge heights.
pub fn terrain(t: &Heightfield) -> Vec<Vertex> {
    let step = |n: usize| n.div_ceil(TERRAIN_SAMPLES).max(1);
    let xs: Vec<usize> = (0..t.nx).step_by(step(t.nx)).chain([t.nx - 1]).collect();
    let ys: Vec<usize> = (0..t.ny).step_by(step(t.ny)).chain([t.ny - 1]).collect();
    let at = |ix: usize, iy: usize| {
        let (x, y) = (
            t.origin[0] + ix as f32 * t.spacing,
            t.origin[1] + iy as f32 * t.spacing,
        );
        let (h, n) = t.height_and_normal(x, y);
        (Vec3::new(x, y, h), n)
    };
    let mut out = Vec::new();
    for w in ys.windows(2).filter(|w| w[0] != w[1]) {
        for v in xs.windows(2).filter(|v| v[0] != v[1]) {
            let q = [
                at(v[0], w[0]),
                at(v[1], w[0]),
                at(v[1], w[1]),
                at(v[0], w[1]),
            ];
            for tri in [[0, 1, 2], [0, 2, 3]] {
                let p = tri.map(|k| q[k].0);
                let n = tri.map(|k| q[k].1);
                push_triangle(&mut out, p, n, GROUND_RGB, true);
            }
        }
    }
    let edge: Vec<f32> = (0..t.nx)
        .flat_map(|i| [t.heights[i], t.heights[(t.ny - 1) * t.nx + i]])
        .chain((0..t.ny).flat_map(|j| [t.heights[j * t.nx], t.heights[j * t.nx + t.nx - 1]]))
        .collect();
    let z = edge.iter().sum::<f32>() / edge.len() as f32 - 1e-3;
    let p = [
        Vec3::new(-SKIRT, -SKIRT, z),
        Vec3::new(SKIRT, -SKIRT, z),
        Vec3::new(SKIRT, SKIRT, z),
        Vec3::new(-SKIRT, SKIRT, z),
    ];
    push_triangle(&mut out, [p[0], p[1], p[2]], [Vec3::Z; 3], GROUND_RGB, true);
    push_triangle(&mut out, [p[0], p[2], p[3]], [Vec3::Z; 3], GROUND_RGB, true);
    out
}

/// A perspective camera looking at a point.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Camera {
    /// Eye position (world, m).
    pub eye: Vec3,
    /// Point looked at (world, m).
    pub target: Vec3,
    /// Vertical field of view (rad).
    pub fov_y: f32,
    /// Image width / height.
    pub aspect: f32,
}

impl Camera {
    /// The camera that follows a robot at `base` from behind and to its
    /// right, `distance` away, 20° above the horizon ahead of it.
    pub fn following(base: Vec3, distance: f32, aspect: f32) -> Self {
        let dir = Vec3::new(-0.55, -0.75, 0.37).normalize();
        Self {
            eye: base + distance * dir,
            target: base,
            fov_y: 50f32.to_radians(),
            aspect,
        }
    }

    /// Clip coordinates from world coordinates (wgpu's depth range 0–1).
    pub fn view_proj(&self) -> Mat4 {
        let far = 4.0 * SKIRT;
        Mat4::perspective_rh(self.fov_y, self.aspect, 0.02, far)
            * Mat4::look_at_rh(self.eye, self.target, Vec3::Z)
    }

    /// Where world point `p` lands in a `width` × `height` image (pixels,
    /// x right, y down), or `None` behind the camera.
    pub fn project(&self, p: Vec3, width: f32, height: f32) -> Option<[f32; 2]> {
        let c = self.view_proj() * p.extend(1.0);
        (c.w > 0.0).then(|| {
            let (x, y) = (c.x / c.w, c.y / c.w);
            [(x + 1.0) * 0.5 * width, (1.0 - y) * 0.5 * height]
        })
    }
}
