//! The immutable description of one robot: bodies in topological order,
//! revolute joints, inertias, limits and contact spheres.

use std::ops::Range;
use std::path::PathBuf;

use glam::{Mat3, Vec3, Vec3A};

use crate::spatial::{ArticulatedInertia, Pose};

/// One rigid body of the reduced-coordinate tree (URDF links joined by fixed
/// joints are lumped into one body).
#[derive(Clone, Debug)]
pub struct Body {
    /// Name of the URDF link that defines the body frame.
    pub name: String,
    /// Parent body index (`parent < self`); unused (0) for the base.
    pub parent: usize,
    /// Mass (kg).
    pub mass: f32,
    /// Centre of mass in the body frame (m).
    pub com: Vec3,
    /// Rotational inertia about the centre of mass, body frame (kg·m²).
    pub inertia_com: Mat3,
    /// Spatial inertia about the body origin, body frame.
    pub spatial_inertia: ArticulatedInertia,
    /// The URDF links lumped into this body (the first defines the frame).
    pub links: Vec<String>,
}

/// The revolute joint that moves body `index + 1` relative to its parent.
#[derive(Clone, Debug)]
pub struct Joint {
    /// URDF joint name.
    pub name: String,
    /// Pose of the joint frame (the child body frame at `q = 0`) in the
    /// parent body frame.
    pub placement: Pose,
    /// Unit rotation axis in the child body frame.
    pub axis: Vec3A,
    /// Position limits (rad); infinite for continuous joints.
    pub lower: f32,
    /// Upper position limit (rad).
    pub upper: f32,
    /// Effort limit (N·m); infinite where the URDF gives none.
    pub effort: f32,
    /// Velocity limit (rad/s); infinite where the URDF gives none.
    pub velocity: f32,
    /// Viscous damping (N·m·s/rad).
    pub damping: f32,
    /// Reflected rotor inertia added to the joint's diagonal (kg·m²).
    pub armature: f32,
}

/// What a contact sphere stands for.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ContactKind {
    /// A foot: the intended ground contact.
    Foot,
    /// A knee (the origin of the body holding a foot).
    Knee,
    /// The base (trunk).
    Base,
}

/// A sphere fixed to a body that collides with the terrain.
#[derive(Clone, Debug)]
pub struct ContactSphere {
    /// Name of the URDF link it comes from.
    pub name: String,
    /// Body it is attached to.
    pub body: usize,
    /// Centre in the body frame (m).
    pub center: Vec3,
    /// Radius (m).
    pub radius: f32,
    /// Foot, knee or base.
    pub kind: ContactKind,
}

/// One leg: the chain of three joints from the base to a foot.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Leg {
    /// Joint indices from the hip down (`joints[0]` moves a child of the
    /// base, each next one a child of the body the previous one moves).
    pub joints: [usize; 3],
    /// The foot point (the foot sphere's centre) in the body moved by
    /// `joints[2]` (m).
    pub foot: Vec3,
}

/// An immutable robot: a floating (or fixed) base and a tree of revolute
/// joints. Body `i > 0` is moved by joint `i − 1`; bodies are in topological
/// order (`bodies[i].parent < i`), so one forward loop visits parents first.
#[derive(Clone, Debug)]
pub struct RobotModel {
    /// Robot name from the URDF.
    pub name: String,
    /// File it was loaded from.
    pub source: PathBuf,
    /// When true the base is welded to the world at its initial pose.
    pub fixed_base: bool,
    /// Bodies, base first.
    pub bodies: Vec<Body>,
    /// Joints, `joints[i]` moves `bodies[i + 1]`.
    pub joints: Vec<Joint>,
    /// Contact spheres: feet first (in leg order), then knees, then base.
    pub contacts: Vec<ContactSphere>,
}

impl RobotModel {
    /// Number of bodies (base included).
    pub fn num_bodies(&self) -> usize {
        self.bodies.len()
    }

    /// Number of actuated (revolute) joints.
    pub fn num_joints(&self) -> usize {
        self.joints.len()
    }

    /// Number of generalized velocities: 6 for the base (0 when fixed) plus
    /// one per joint.
    pub fn num_dofs(&self) -> usize {
        self.base_dofs() + self.joints.len()
    }

    /// 6 for a floating base, 0 for a fixed one.
    pub fn base_dofs(&self) -> usize {
        if self.fixed_base {
            0
        } else {
            6
        }
    }

    /// Total mass (kg).
    pub fn total_mass(&self) -> f32 {
        self.bodies.iter().map(|b| b.mass).sum()
    }

    /// Indices into [`Self::contacts`] of the feet.
    pub fn feet(&self) -> impl Iterator<Item = (usize, &ContactSphere)> {
        self.contacts
            .iter()
            .enumerate()
            .filter(|(_, c)| c.kind == ContactKind::Foot)
    }

    /// The legs, in foot order: each foot's chain of joints up to the base.
    /// An error unless every foot hangs off the base through exactly three
    /// joints and the legs use every joint once (Cartesian foot control
    /// needs a `3 × 3` Jacobian per leg and a target slot per joint).
    pub fn legs(&self) -> Result<Vec<Leg>, String> {
        let mut legs = Vec::new();
        let mut used = vec![false; self.num_joints()];
        for (_, foot) in self.feet() {
            let mut chain = Vec::new();
            let mut b = foot.body;
            while b != 0 {
                chain.push(b - 1);
                b = self.bodies[b].parent;
            }
            chain.reverse();
            let joints: [usize; 3] = chain.as_slice().try_into().map_err(|_| {
                format!(
                    "robot `{}`: foot `{}` hangs off the base through {} joints, not 3",
                    self.name,
                    foot.name,
                    chain.len()
                )
            })?;
            for j in joints {
                used[j] = true;
            }
            legs.push(Leg {
                joints,
                foot: foot.center,
            });
        }
        if let Some(j) = used.iter().position(|u| !u) {
            return Err(format!(
                "robot `{}`: joint `{}` is in no leg",
                self.name, self.joints[j].name
            ));
        }
        Ok(legs)
    }

    /// Index of a joint by URDF name.
    pub fn joint_index(&self, name: &str) -> Option<usize> {
        self.joints.iter().position(|j| j.name == name)
    }

    /// Each body's branch: the subtree of the base's child on its path to
    /// the root, as the index range `root..last + 1` (bodies come after
    /// their parents, so a pass over the range meets every body of the
    /// branch after its parent; the range may also hold bodies of another
    /// branch if the order interleaves them). Two bodies share a branch
    /// when their ranges start at the same root. The base's range is `0..0`.
    /// `[num_bodies]`.
    pub fn branches(&self) -> Vec<Range<usize>> {
        let root = |mut i: usize| {
            while i != 0 && self.bodies[i].parent != 0 {
                i = self.bodies[i].parent;
            }
            i
        };
        let roots: Vec<usize> = (0..self.bodies.len()).map(root).collect();
        roots
            .iter()
            .map(|&r| {
                let last = roots.iter().rposition(|&o| o == r).unwrap_or(r);
                if r == 0 {
                    0..0
                } else {
                    r..last + 1
                }
            })
            .collect()
    }

    /// Children of each body.
    pub fn children(&self) -> Vec<Vec<usize>> {
        let mut ch = vec![Vec::new(); self.bodies.len()];
        for i in 1..self.bodies.len() {
            ch[self.bodies[i].parent].push(i);
        }
        ch
    }
}
