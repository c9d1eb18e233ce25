//! `pronk info ROBOT`: the body tree, masses, joints and contact spheres.

use crate::model::{ContactKind, Robot, RobotModel};

/// Human-readable description of a robot.
pub fn info_text(robot: &Robot) -> String {
    let m = &robot.model;
    let mut s = String::new();
    let base = if m.fixed_base {
        "fixed base"
    } else {
        "floating base"
    };
    s += &format!("robot {} ({}), {base}\n", m.name, m.source.display());
    if let Some(d) = &robot.defaults_path {
        s += &format!("defaults {}\n", d.display());
    }
    s += &format!("bodies ({}), depth-first:\n", m.num_bodies());
    let depth = depths(m);
    for (i, b) in m.bodies.iter().enumerate() {
        let indent = "  ".repeat(depth[i] + 1);
        let joint = if i == 0 {
            String::new()
        } else {
            let j = &m.joints[i - 1];
            format!(
                "  via {} axis ({:.3} {:.3} {:.3})",
                j.name, j.axis.x, j.axis.y, j.axis.z
            )
        };
        let lumped = if b.links.len() > 1 {
            format!("  [lumped: {}]", b.links[1..].join(", "))
        } else {
            String::new()
        };
        s += &format!(
            "{indent}{i:>2} {}  {:.4} kg{joint}{lumped}\n",
            b.name, b.mass
        );
    }
    s += &format!("total mass {:.4} kg\n", m.total_mass());
    s += &format!("actuated joints ({}):\n", m.num_joints());
    for j in &m.joints {
        s += &format!(
            "  {}  limits [{:.3}, {:.3}] rad  effort {} N·m  velocity {} rad/s  damping {}\n",
            j.name, j.lower, j.upper, j.effort, j.velocity, j.damping
        );
    }
    s += &format!("contact spheres ({}):\n", m.contacts.len());
    for c in &m.contacts {
        let kind = match c.kind {
            ContactKind::Foot => "foot",
            ContactKind::Knee => "knee",
            ContactKind::Base => "base",
        };
        s += &format!(
            "  {kind:<4} {} on {} at ({:.4} {:.4} {:.4}) radius {:.4} m\n",
            c.name, m.bodies[c.body].name, c.center.x, c.center.y, c.center.z, c.radius
        );
    }
    s
}

fn depths(m: &RobotModel) -> Vec<usize> {
    let mut d = vec![0; m.num_bodies()];
    for i in 1..m.num_bodies() {
        d[i] = d[m.bodies[i].parent] + 1;
    }
    d
}

/// One JSON object describing a robot.
pub fn info_json(robot: &Robot) -> serde_json::Value {
    let m = &robot.model;
    serde_json::json!({
        "name": m.name,
        "source": m.source.display().to_string(),
        "fixed_base": m.fixed_base,
        "total_mass": m.total_mass(),
        "num_bodies": m.num_bodies(),
        "num_actuated": m.num_joints(),
        "bodies": m.bodies.iter().map(|b| b.name.clone()).collect::<Vec<_>>(),
        "body_masses": m.bodies.iter().map(|b| b.mass).collect::<Vec<_>>(),
        "body_parents": m.bodies.iter().map(|b| b.parent).collect::<Vec<_>>(),
        "joints": m.joints.iter().map(|j| serde_json::json!({
            "name": j.name,
            "axis": j.axis.to_array(),
            "lower": finite_or_null(j.lower),
            "upper": finite_or_null(j.upper),
            "effort": finite_or_null(j.effort),
            "velocity": finite_or_null(j.velocity),
            "damping": j.damping,
        })).collect::<Vec<_>>(),
        "feet": m.feet().map(|(_, c)| c.name.clone()).collect::<Vec<_>>(),
        "contacts": m.contacts.iter().map(|c| serde_json::json!({
            "name": c.name,
            "body": m.bodies[c.body].name,
            "kind": format!("{:?}", c.kind).to_lowercase(),
            "center": c.center.to_array(),
            "radius": c.radius,
        })).collect::<Vec<_>>(),
    })
}

fn finite_or_null(x: f32) -> serde_json::Value {
    if x.is_finite() {
        serde_json::json!(x)
    } else {
        serde_json::Value::Null
    }
}
