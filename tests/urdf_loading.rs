//! URDF loading: the real-world files load with the published masses and
//! joint counts; fixed joints lump mass, centre of mass and inertia exactly;
//! every kind of bad input gives a one-line error naming the file.

mod common;

use std::path::PathBuf;

use common::*;
use pronk::model::{load_urdf, load_urdf_str, ContactKind, LoadOptions, Robot};

fn link(name: &str, mass: f64) -> String {
    format!(
        r#"<link name="{name}"><inertial><origin xyz="0 0 0" rpy="0 0 0"/><mass value="{mass}"/>
           <inertia ixx="0.01" iyy="0.01" izz="0.01" ixy="0" ixz="0" iyz="0"/></inertial></link>"#
    )
}

fn joint(name: &str, kind: &str, parent: &str, child: &str) -> String {
    format!(
        r#"<joint name="{name}" type="{kind}"><origin xyz="0 0 -0.1" rpy="0 0 0"/><parent link="{parent}"/>
           <child link="{child}"/><axis xyz="0 1 0"/><limit lower="-1" upper="1" effort="10" velocity="10"/></joint>"#
    )
}

fn robot(parts: &[String]) -> String {
    format!("<robot name=\"t\">{}</robot>", parts.join("\n"))
}

/// A valid base → thigh → foot chain.
fn valid() -> Vec<String> {
    vec![
        link("base", 1.0),
        link("thigh", 0.5),
        link("foot", 0.1),
        joint("hip", "revolute", "base", "thigh"),
        joint("ankle", "fixed", "thigh", "foot"),
    ]
}

fn load_err(text: &str) -> String {
    let origin = PathBuf::from("/tmp/bad_robot.urdf");
    let e = load_urdf_str(text, &origin, &LoadOptions::default()).expect_err("must fail");
    let msg = e.to_string();
    assert!(
        msg.starts_with("/tmp/bad_robot.urdf: "),
        "error must name the file: {msg}"
    );
    assert!(!msg.contains('\n'), "error must be one line: {msg}");
    msg
}

#[test]
fn valid_chain_loads_and_lumps_the_foot() {
    let m = load_urdf_str(
        &robot(&valid()),
        &PathBuf::from("t.urdf"),
        &LoadOptions::default(),
    )
    .unwrap();
    assert_eq!(m.num_bodies(), 2);
    assert_eq!(m.num_joints(), 1);
    assert!((m.total_mass() - 1.6).abs() < 1e-6);
    // Thigh body: 0.5 kg at 0 and 0.1 kg at z = −0.1 → com z = −0.01/0.6.
    let thigh = &m.bodies[1];
    assert!((thigh.com.z + 0.1 * 0.1 / 0.6).abs() < 1e-6);
    // Parallel axis: Ixx = 0.01 + 0.01 + 0.5·d1² + 0.1·d2² about the com.
    let d1 = 0.1 * 0.1 / 0.6;
    let d2 = 0.1 - d1;
    let ixx = 0.02 + 0.5 * d1 * d1 + 0.1 * d2 * d2;
    assert!((thigh.inertia_com.x_axis.x - ixx as f32).abs() < 1e-6);
    assert!((thigh.inertia_com.z_axis.z - 0.02).abs() < 1e-6);
    let feet: Vec<_> = m.feet().collect();
    assert_eq!(feet.len(), 1);
    assert!((feet[0].1.center.z + 0.1).abs() < 1e-6);
}

#[test]
fn bad_inputs_give_clear_errors() {
    let mut two_roots = valid();
    two_roots.push(link("orphan", 1.0));
    assert!(load_err(&robot(&two_roots)).contains("no single root"));

    let mut two_parents = valid();
    two_parents.push(joint("again", "revolute", "base", "foot"));
    assert!(load_err(&robot(&two_parents)).contains("has two parents"));

    let cycle = robot(&[
        link("a", 1.0),
        link("b", 1.0),
        joint("ab", "revolute", "a", "b"),
        joint("ba", "revolute", "b", "a"),
    ]);
    assert!(load_err(&cycle).contains("cycle"));

    let mut loop_off_root = valid();
    loop_off_root.extend([
        link("c", 1.0),
        link("d", 1.0),
        joint("cd", "revolute", "c", "d"),
        joint("dc", "revolute", "d", "c"),
    ]);
    assert!(load_err(&robot(&loop_off_root)).contains("cycle"));

    let mut missing = valid();
    missing.push(joint("ghost", "revolute", "base", "nowhere"));
    assert!(load_err(&robot(&missing)).contains("missing child link 'nowhere'"));

    let mut prismatic = valid();
    prismatic[3] = joint("hip", "prismatic", "base", "thigh");
    assert!(load_err(&robot(&prismatic)).contains("unsupported type prismatic"));

    let mut negative = valid();
    negative[1] = link("thigh", -0.5);
    assert!(load_err(&robot(&negative)).contains("non-positive mass"));

    let mut massless = valid();
    massless[1] = "<link name=\"thigh\"/>".into();
    massless[2] = "<link name=\"foot\"/>".into();
    assert!(load_err(&robot(&massless)).contains("body 'thigh'"));

    let mut not_pd = valid();
    not_pd[1] = r#"<link name="thigh"><inertial><mass value="1"/><inertia ixx="0.01" iyy="0.01" izz="-0.01" ixy="0" ixz="0" iyz="0"/></inertial></link>"#.into();
    assert!(load_err(&robot(&not_pd)).contains("not positive definite"));

    let mut no_feet = valid();
    no_feet[2] = link("toe", 0.1);
    no_feet[4] = joint("ankle", "fixed", "thigh", "toe");
    assert!(load_err(&robot(&no_feet)).contains("no feet found"));

    assert!(load_err("<robot name=\"t\"><link name=\"a\"></robot>").contains("malformed URDF"));
}

/// Numbers that parse but mean nothing physically are refused with the
/// element named, not read as "no limit" or used as they are.
#[test]
fn non_physical_numbers_are_refused() {
    let hip = |origin: &str, limit: &str, extra: &str| {
        format!(
            r#"<joint name="hip" type="revolute"><origin {origin}/><parent link="base"/>
               <child link="thigh"/><axis xyz="0 1 0"/><limit {limit}/>{extra}</joint>"#
        )
    };
    let good_origin = r#"xyz="0 0 -0.1" rpy="0 0 0""#;
    let good_limit = r#"lower="-1" upper="1" effort="10" velocity="10""#;
    let cases = [
        (
            hip(r#"xyz="0 nan -0.1" rpy="0 0 0""#, good_limit, ""),
            "joint 'hip' has a non-finite origin",
        ),
        (
            hip(
                good_origin,
                r#"lower="nan" upper="1" effort="10" velocity="10""#,
                "",
            ),
            "joint 'hip' has a limit that is not a number",
        ),
        (
            hip(
                good_origin,
                r#"lower="-1" upper="1" effort="-5" velocity="10""#,
                "",
            ),
            "joint 'hip' has effort limit -5",
        ),
        (
            hip(
                good_origin,
                r#"lower="-1" upper="1" effort="10" velocity="nan""#,
                "",
            ),
            "joint 'hip' has velocity limit NaN",
        ),
        (
            hip(good_origin, good_limit, r#"<dynamics damping="nan"/>"#),
            "joint 'hip' has damping NaN",
        ),
    ];
    for (j, want) in cases {
        let mut parts = valid();
        parts[3] = j;
        let e = load_err(&robot(&parts));
        assert!(e.contains(want), "want `{want}`: {e}");
    }
    let mut sphere = valid();
    sphere[2] = r#"<link name="foot"><inertial><mass value="0.1"/><inertia ixx="0.01" iyy="0.01" izz="0.01" ixy="0" ixz="0" iyz="0"/></inertial>
        <collision><geometry><sphere radius="-0.02"/></geometry></collision></link>"#
        .into();
    let e = load_err(&robot(&sphere));
    assert!(
        e.contains("link 'foot' has a collision sphere of radius -0.02"),
        "{e}"
    );
    let mut inertia = valid();
    inertia[1] = r#"<link name="thigh"><inertial><mass value="1"/><inertia ixx="nan" iyy="0.01" izz="0.01" ixy="0" ixz="0" iyz="0"/></inertial></link>"#.into();
    let e = load_err(&robot(&inertia));
    assert!(e.contains("link 'thigh' has a non-finite inertial"), "{e}");
}

#[test]
fn missing_file_names_the_path() {
    let e = load_urdf(
        &PathBuf::from("/nonexistent/robot.urdf"),
        &LoadOptions::default(),
    )
    .unwrap_err();
    assert!(
        e.to_string()
            .starts_with("/nonexistent/robot.urdf: cannot read file"),
        "{e}"
    );
    let e = Robot::load("/nonexistent/robot.urdf").unwrap_err();
    assert!(e.to_string().contains("/nonexistent/robot.urdf"), "{e}");
    let e = Robot::load("no_such_robot").unwrap_err();
    assert!(
        e.to_string().contains("a1"),
        "the error lists the shipped robots: {e}"
    );
}

#[test]
fn real_world_urdfs_have_published_masses_and_joint_counts() {
    let Some(a1) = shared_robot("legged_gym_a1/a1.urdf") else {
        return;
    };
    assert!(
        (a1.model.total_mass() - 12.454).abs() < 1e-3,
        "A1 mass {}",
        a1.model.total_mass()
    );
    assert_eq!(a1.model.num_joints(), 12);
    assert_eq!(a1.model.feet().count(), 4);
    let anymal = shared_robot("legged_gym_anymal_c/anymal_c.urdf").unwrap();
    assert!(
        (anymal.model.total_mass() - 52.135).abs() < 1e-3,
        "ANYmal C mass {}",
        anymal.model.total_mass()
    );
    assert_eq!(anymal.model.num_joints(), 12);
    assert_eq!(anymal.model.num_bodies(), 13);
    let feet: Vec<String> = anymal.model.feet().map(|(_, c)| c.name.clone()).collect();
    assert_eq!(feet, ["LF_FOOT", "RF_FOOT", "LH_FOOT", "RH_FOOT"]);
    // The 64 fixed joints are lumped: every URDF link sits in some body.
    let lumped: usize = anymal.model.bodies.iter().map(|b| b.links.len()).sum();
    assert_eq!(lumped, 12 + 64 + 1);
}

#[test]
fn shipped_robots_load_with_four_feet_knees_and_base() {
    for name in SHIPPED {
        let r = shipped(name);
        let m = &r.model;
        assert_eq!(m.num_joints(), 12, "{name}");
        assert_eq!(m.num_bodies(), 13, "{name}");
        assert_eq!(m.feet().count(), 4, "{name}");
        assert_eq!(
            m.contacts
                .iter()
                .filter(|c| c.kind == ContactKind::Knee)
                .count(),
            4,
            "{name}"
        );
        assert_eq!(
            m.contacts
                .iter()
                .filter(|c| c.kind == ContactKind::Base)
                .count(),
            1,
            "{name}"
        );
        for (i, b) in m.bodies.iter().enumerate().skip(1) {
            assert!(b.parent < i, "{name}: topological order");
        }
        let mass = m.total_mass();
        assert!(
            (8.0..16.0).contains(&mass),
            "{name}: implausible mass {mass}"
        );
        assert_eq!(
            r.standing_joint_angles()
                .iter()
                .filter(|a| **a != 0.0)
                .count()
                >= 8,
            true,
            "{name}: standing pose set"
        );
    }
}
