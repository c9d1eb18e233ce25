//! URDF → [`RobotModel`]: fixed joints lumped into their parent body, bodies
//! in depth-first (topological) order, every input checked.

use std::collections::HashMap;
use std::path::{Path, PathBuf};

use glam::{DMat3, DVec3, Mat3, Vec3};

use super::inertia_lumping::{finish_body, positive_semidefinite, InertiaSum};
use super::robot_model::{Body, ContactKind, ContactSphere, Joint, RobotModel};
use crate::spatial::{ArticulatedInertia, Pose};

/// A model that could not be loaded: the file and what is wrong with it.
#[derive(Clone, Debug, PartialEq)]
pub struct ModelError {
    /// The file concerned.
    pub path: PathBuf,
    /// One line saying what is wrong.
    pub message: String,
}

impl std::fmt::Display for ModelError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}: {}", self.path.display(), self.message)
    }
}

impl std::error::Error for ModelError {}

/// Contact-sphere sizes and joint armature used where the URDF is silent.
#[derive(Clone, Debug)]
pub struct LoadOptions {
    /// Foot sphere radius (m) when the foot link has no collision sphere.
    pub foot_radius: f32,
    /// Knee sphere radius (m).
    pub knee_radius: f32,
    /// Base sphere radius (m); `None` = half the smallest side of the base's
    /// collision box, or 0.05 m without one.
    pub base_radius: Option<f32>,
    /// Armature added to every joint (kg·m²).
    pub armature: f32,
    /// Weld the base to the world.
    pub fixed_base: bool,
}

impl Default for LoadOptions {
    fn default() -> Self {
        Self {
            foot_radius: 0.02,
            knee_radius: 0.02,
            base_radius: None,
            armature: 0.0,
            fixed_base: false,
        }
    }
}

/// Load a URDF file.
pub fn load_urdf(path: &Path, opts: &LoadOptions) -> Result<RobotModel, ModelError> {
    let err = |m: String| ModelError {
        path: path.to_path_buf(),
        message: m,
    };
    let text = std::fs::read_to_string(path).map_err(|e| err(format!("cannot read file: {e}")))?;
    let urdf = urdf_rs::read_from_string(&text)
        .map_err(|e| err(format!("malformed URDF: {}", one_line(&e.to_string()))))?;
    build_model(&urdf, path, opts).map_err(err)
}

/// Load a URDF document from a string (`origin` names it in errors).
pub fn load_urdf_str(
    text: &str,
    origin: &Path,
    opts: &LoadOptions,
) -> Result<RobotModel, ModelError> {
    let err = |m: String| ModelError {
        path: origin.to_path_buf(),
        message: m,
    };
    let urdf = urdf_rs::read_from_string(text)
        .map_err(|e| err(format!("malformed URDF: {}", one_line(&e.to_string()))))?;
    build_model(&urdf, origin, opts).map_err(err)
}

fn one_line(s: &str) -> String {
    s.split_whitespace().collect::<Vec<_>>().join(" ")
}

/// Pose of a URDF link relative to the frame of the body that holds it.
#[derive(Clone, Copy)]
struct LinkPlace {
    body: usize,
    rot: DMat3,
    trans: DVec3,
}

impl LinkPlace {
    fn then(&self, o: &urdf_rs::Pose) -> (DMat3, DVec3) {
        let r = rpy_to_dmat(o.rpy.0);
        (
            self.rot * r,
            self.rot * DVec3::from_array(o.xyz.0) + self.trans,
        )
    }
}

fn rpy_to_dmat(rpy: [f64; 3]) -> DMat3 {
    DMat3::from_rotation_z(rpy[2]) * DMat3::from_rotation_y(rpy[1]) * DMat3::from_rotation_x(rpy[0])
}

fn build_model(
    urdf: &urdf_rs::Robot,
    path: &Path,
    opts: &LoadOptions,
) -> Result<RobotModel, String> {
    check_numbers(urdf)?;
    let link_index = index_links(urdf)?;
    let (children, root) = link_tree(urdf, &link_index)?;

    let n_links = urdf.links.len();
    let mut place: Vec<Option<LinkPlace>> = vec![None; n_links];
    let mut sums: Vec<InertiaSum> = Vec::new();
    let mut bodies: Vec<Body> = Vec::new();
    let mut joints: Vec<Joint> = Vec::new();

    // Depth-first walk from the root; the stack holds (link, joint into it).
    place[root] = Some(LinkPlace {
        body: 0,
        rot: DMat3::IDENTITY,
        trans: DVec3::ZERO,
    });
    bodies.push(empty_body(&urdf.links[root].name, 0));
    sums.push(InertiaSum::default());
    let mut order = vec![root];
    let mut stack: Vec<usize> = children[root].iter().rev().copied().collect();
    while let Some(ji) = stack.pop() {
        let j = &urdf.joints[ji];
        let parent_link = link_index[j.parent.link.as_str()];
        let child_link = link_index[j.child.link.as_str()];
        let pp = place[parent_link].expect("parent placed before child");
        let (rot, trans) = pp.then(&j.origin);
        match j.joint_type {
            urdf_rs::JointType::Fixed => {
                place[child_link] = Some(LinkPlace {
                    body: pp.body,
                    rot,
                    trans,
                });
                bodies[pp.body].links.push(j.child.link.clone());
            }
            urdf_rs::JointType::Revolute | urdf_rs::JointType::Continuous => {
                let b = bodies.len();
                joints.push(make_joint(j, rot, trans, opts.armature)?);
                bodies.push(empty_body(&j.child.link, pp.body));
                sums.push(InertiaSum::default());
                place[child_link] = Some(LinkPlace {
                    body: b,
                    rot: DMat3::IDENTITY,
                    trans: DVec3::ZERO,
                });
            }
            ref other => {
                return Err(format!(
                    "joint '{}' has unsupported type {} (only revolute, continuous and fixed)",
                    j.name,
                    format!("{other:?}").to_lowercase()
                ));
            }
        }
        order.push(child_link);
        stack.extend(children[child_link].iter().rev().copied());
    }

    for &li in &order {
        let link = &urdf.links[li];
        let p = place[li].expect("every reachable link is placed");
        add_link_inertia(link, &p, &mut sums[p.body])?;
    }
    for (b, s) in bodies.iter_mut().zip(&sums) {
        finish_body(b, s)?;
    }
    let contacts = find_contacts(urdf, &order, &place, &bodies, opts)?;
    Ok(RobotModel {
        name: urdf.name.clone(),
        source: path.to_path_buf(),
        fixed_base: opts.fixed_base,
        bodies,
        joints,
        contacts,
    })
}

fn index_links(urdf: &urdf_rs::Robot) -> Result<HashMap<&str, usize>, String> {
    if urdf.links.is_empty() {
        return Err("the robot has no links".into());
    }
    let mut idx = HashMap::new();
    for (i, l) in urdf.links.iter().enumerate() {
        if idx.insert(l.name.as_str(), i).is_some() {
            return Err(format!("link '{}' is defined twice", l.name));
        }
    }
    Ok(idx)
}

/// Children joints per link and the single root link.
fn link_tree(
    urdf: &urdf_rs::Robot,
    idx: &HashMap<&str, usize>,
) -> Result<(Vec<Vec<usize>>, usize), String> {
    let n = urdf.links.len();
    let mut children = vec![Vec::new(); n];
    let mut parent_joint: Vec<Option<usize>> = vec![None; n];
    for (ji, j) in urdf.joints.iter().enumerate() {
        let p = *idx.get(j.parent.link.as_str()).ok_or_else(|| {
            format!(
                "joint '{}' names missing parent link '{}'",
                j.name, j.parent.link
            )
        })?;
        let c = *idx.get(j.child.link.as_str()).ok_or_else(|| {
            format!(
                "joint '{}' names missing child link '{}'",
                j.name, j.child.link
            )
        })?;
        if let Some(prev) = parent_joint[c] {
            return Err(format!(
                "link '{}' has two parents (joints '{}' and '{}')",
                j.child.link, urdf.joints[prev].name, j.name
            ));
        }
        parent_joint[c] = Some(ji);
        children[p].push(ji);
    }
    let roots: Vec<usize> = (0..n).filter(|&i| parent_joint[i].is_none()).collect();
    let root = match roots.as_slice() {
        [r] => *r,
        [] => {
            return Err("no single root: every link has a parent (the joints form a cycle)".into())
        }
        many => {
            let names: Vec<&str> = many.iter().map(|&i| urdf.links[i].name.as_str()).collect();
            return Err(format!(
                "no single root: links {} have no parent",
                names.join(", ")
            ));
        }
    };
    // Reachability: links not reached from the root lie on a cycle.
    let mut seen = vec![false; n];
    let mut stack = vec![root];
    while let Some(l) = stack.pop() {
        seen[l] = true;
        for &ji in &children[l] {
            stack.push(idx[urdf.joints[ji].child.link.as_str()]);
        }
    }
    let cyclic: Vec<&str> = (0..n)
        .filter(|&i| !seen[i])
        .map(|i| urdf.links[i].name.as_str())
        .collect();
    if !cyclic.is_empty() {
        return Err(format!(
            "the joints form a cycle through links {}",
            cyclic.join(", ")
        ));
    }
    Ok((children, root))
}

fn empty_body(name: &str, parent: usize) -> Body {
    Body {
        name: name.to_string(),
        parent,
        mass: 0.0,
        com: Vec3::ZERO,
        inertia_com: Mat3::ZERO,
        spatial_inertia: ArticulatedInertia::ZERO,
        links: vec![name.to_string()],
    }
}

/// Every number the model reads means something physically: origins and
/// inertias finite, limits not NaN, effort and velocity limits >= 0,
/// collision spheres of positive radius (masses, damping and the inertias'
/// definiteness are checked where they are used).
fn check_numbers(urdf: &urdf_rs::Robot) -> Result<(), String> {
    let finite = |v: &[f64]| v.iter().all(|x| x.is_finite());
    let pose_ok = |o: &urdf_rs::Pose| finite(&o.xyz.0) && finite(&o.rpy.0);
    for j in &urdf.joints {
        if !pose_ok(&j.origin) {
            return Err(format!(
                "joint '{}' has a non-finite origin (xyz {:?}, rpy {:?})",
                j.name, j.origin.xyz.0, j.origin.rpy.0
            ));
        }
        let l = &j.limit;
        if l.lower.is_nan() || l.upper.is_nan() {
            return Err(format!(
                "joint '{}' has a limit that is not a number (lower {}, upper {})",
                j.name, l.lower, l.upper
            ));
        }
        for (what, v) in [("effort", l.effort), ("velocity", l.velocity)] {
            if !(v >= 0.0) {
                return Err(format!(
                    "joint '{}' has {what} limit {v}: it must be >= 0 (0 or absent: none)",
                    j.name
                ));
            }
        }
    }
    for link in &urdf.links {
        let ine = &link.inertial;
        let i = &ine.inertia;
        if !pose_ok(&ine.origin) || !finite(&[i.ixx, i.iyy, i.izz, i.ixy, i.ixz, i.iyz]) {
            return Err(format!(
                "link '{}' has a non-finite inertial origin or inertia",
                link.name
            ));
        }
        for c in &link.collision {
            if !pose_ok(&c.origin) {
                return Err(format!(
                    "link '{}' has a collision with a non-finite origin",
                    link.name
                ));
            }
            if let urdf_rs::Geometry::Sphere { radius } = c.geometry {
                if !(radius.is_finite() && radius > 0.0) {
                    return Err(format!(
                        "link '{}' has a collision sphere of radius {radius}: it must be positive",
                        link.name
                    ));
                }
            }
        }
    }
    Ok(())
}

fn finite_limit(x: f64) -> f32 {
    if x.is_finite() && x > 0.0 {
        x as f32
    } else {
        f32::INFINITY
    }
}

fn make_joint(
    j: &urdf_rs::Joint,
    rot: DMat3,
    trans: DVec3,
    armature: f32,
) -> Result<Joint, String> {
    let axis = DVec3::from_array(j.axis.xyz.0);
    if !(axis.length() > 1e-9) || !axis.is_finite() {
        return Err(format!("joint '{}' has a zero or invalid axis", j.name));
    }
    let continuous = j.joint_type == urdf_rs::JointType::Continuous;
    // Older URDFs omit lower/upper (both read as 0): no position limit.
    let unlimited = j.limit.lower == 0.0 && j.limit.upper == 0.0;
    let (lower, upper) =
        if continuous || unlimited || !(j.limit.lower.is_finite() && j.limit.upper.is_finite()) {
            (f32::NEG_INFINITY, f32::INFINITY)
        } else {
            (j.limit.lower as f32, j.limit.upper as f32)
        };
    if lower > upper {
        return Err(format!(
            "joint '{}' has lower limit {} above upper limit {}",
            j.name, lower, upper
        ));
    }
    let damping = j.dynamics.as_ref().map_or(0.0, |d| d.damping);
    if !(damping >= 0.0) {
        return Err(format!(
            "joint '{}' has damping {} (must be >= 0)",
            j.name, damping
        ));
    }
    Ok(Joint {
        name: j.name.clone(),
        placement: Pose::new(rot.as_mat3(), trans.as_vec3()),
        axis: axis.normalize().as_vec3().into(),
        lower,
        upper,
        effort: finite_limit(j.limit.effort),
        velocity: finite_limit(j.limit.velocity),
        damping: damping as f32,
        armature,
    })
}

fn add_link_inertia(
    link: &urdf_rs::Link,
    p: &LinkPlace,
    sum: &mut InertiaSum,
) -> Result<(), String> {
    let ine = &link.inertial;
    let m = ine.mass.value;
    if !m.is_finite() || m < 0.0 {
        return Err(format!("link '{}' has non-positive mass {}", link.name, m));
    }
    let i = &ine.inertia;
    let local = DMat3::from_cols(
        DVec3::new(i.ixx, i.ixy, i.ixz),
        DVec3::new(i.ixy, i.iyy, i.iyz),
        DVec3::new(i.ixz, i.iyz, i.izz),
    );
    // Real-world URDFs carry singular inertias on tiny links (e.g. ANYmal C's
    // `hatch`): a link must be positive semi-definite, the lumped body definite.
    if !positive_semidefinite(&local) {
        return Err(format!(
            "link '{}' has an inertia that is not positive definite (ixx={} iyy={} izz={} ixy={} ixz={} iyz={})",
            link.name, i.ixx, i.iyy, i.izz, i.ixy, i.ixz, i.iyz
        ));
    }
    let (rot, com) = p.then(&ine.origin);
    sum.add(m, com, rot * local * rot.transpose());
    Ok(())
}

fn sphere_of(link: &urdf_rs::Link) -> Option<(&urdf_rs::Pose, f64)> {
    link.collision.iter().find_map(|c| match c.geometry {
        urdf_rs::Geometry::Sphere { radius } => Some((&c.origin, radius)),
        _ => None,
    })
}

fn box_of(link: &urdf_rs::Link) -> Option<[f64; 3]> {
    link.collision.iter().find_map(|c| match &c.geometry {
        urdf_rs::Geometry::Box { size } => Some(size.0),
        _ => None,
    })
}

/// Feet (links named `*foot*`, else leaf links with a collision sphere),
/// a knee sphere at the origin of each foot's body, and one base sphere.
fn find_contacts(
    urdf: &urdf_rs::Robot,
    order: &[usize],
    place: &[Option<LinkPlace>],
    bodies: &[Body],
    opts: &LoadOptions,
) -> Result<Vec<ContactSphere>, String> {
    let mut feet = Vec::new();
    let mut add_foot = |li: usize, default_radius: Option<f32>| {
        let link = &urdf.links[li];
        let p = place[li].expect("placed");
        let (center, radius) = match sphere_of(link) {
            Some((o, r)) => (p.then(o).1.as_vec3(), r as f32),
            None => (
                p.trans.as_vec3(),
                default_radius.unwrap_or(opts.foot_radius),
            ),
        };
        feet.push(ContactSphere {
            name: link.name.clone(),
            body: p.body,
            center,
            radius,
            kind: ContactKind::Foot,
        });
    };
    let named: Vec<usize> = order
        .iter()
        .copied()
        .filter(|&li| urdf.links[li].name.to_lowercase().contains("foot"))
        .collect();
    if !named.is_empty() {
        for li in named {
            add_foot(li, None);
        }
    } else {
        let has_child_body: Vec<bool> = {
            let mut v = vec![false; bodies.len()];
            for b in bodies.iter().skip(1) {
                v[b.parent] = true;
            }
            v
        };
        for &li in order {
            let p = place[li].expect("placed");
            if p.body != 0 && !has_child_body[p.body] && sphere_of(&urdf.links[li]).is_some() {
                add_foot(li, None);
            }
        }
    }
    if feet.is_empty() {
        return Err(
            "no feet found: no link named '*foot*' and no leaf link with a collision sphere".into(),
        );
    }
    let mut contacts = feet.clone();
    for f in &feet {
        if f.body != 0 {
            contacts.push(ContactSphere {
                name: bodies[f.body].name.clone(),
                body: f.body,
                center: Vec3::ZERO,
                radius: opts.knee_radius,
                kind: ContactKind::Knee,
            });
        }
    }
    let base_link = &urdf.links[order[0]];
    let base_radius = opts.base_radius.unwrap_or_else(|| {
        box_of(base_link).map_or(0.05, |s| {
            (s.iter().cloned().fold(f64::INFINITY, f64::min) * 0.5) as f32
        })
    });
    contacts.push(ContactSphere {
        name: base_link.name.clone(),
        body: 0,
        center: bodies[0].com,
        radius: base_radius,
        kind: ContactKind::Base,
    });
    Ok(contacts)
}
