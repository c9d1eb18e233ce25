//! Robot defaults (`robots/<name>.toml`): every shipped robot has a complete,
//! valid file; unknown keys, out-of-range values and unknown joint names are
//! rejected with an error naming the file and the key.

mod common;

use common::*;
use pronk::model::{Robot, RobotDefaults};

#[test]
fn shipped_defaults_are_complete() {
    for name in SHIPPED {
        let r = shipped(name);
        assert!(
            r.defaults_path.is_some(),
            "{name}: robots/{name}.toml is found"
        );
        assert_eq!(
            r.defaults.stand.joint_angles.len(),
            12,
            "{name}: all 12 standing angles"
        );
        for (j, a) in r.model.joints.iter().zip(r.standing_joint_angles()) {
            assert!(
                a >= j.lower && a <= j.upper,
                "{name}: {} stands at {a} outside its limits",
                j.name
            );
        }
        assert!(
            r.defaults.pd.kp > 0.0 && r.defaults.pd.kd > 0.0,
            "{name}: PD gains"
        );
    }
}

#[test]
fn unknown_key_and_bad_values_are_rejected_with_the_key() {
    let e = RobotDefaults::parse("urdf = \"a1.urdf\"\n[pd]\nkp = 20.0\nkpp = 3.0\n").unwrap_err();
    assert!(e.contains("kpp"), "{e}");
    let e = RobotDefaults::parse("[contact]\nfoot_radius = -0.02\n").unwrap_err();
    assert!(e.contains("contact.foot_radius"), "{e}");
    let e = RobotDefaults::parse("[pd]\nkd = nan\n").unwrap_err();
    assert!(e.contains("pd.kd"), "{e}");
    assert!(!e.contains('\n'));
}

#[test]
fn unknown_joint_in_standing_pose_names_file_and_key() {
    let dir = std::env::temp_dir().join(format!("pronk_defaults_{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let urdf = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("robots/a1.urdf");
    std::fs::copy(&urdf, dir.join("bot.urdf")).unwrap();
    std::fs::write(
        dir.join("bot.toml"),
        "urdf = \"bot.urdf\"\n[stand.joint_angles]\nFL_knee = 0.3\n",
    )
    .unwrap();
    let e = Robot::load(dir.join("bot.urdf").to_str().unwrap())
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("bot.toml") && e.contains("stand.joint_angles.FL_knee"),
        "{e}"
    );
    // The same file loaded through the TOML path.
    let e2 = Robot::load(dir.join("bot.toml").to_str().unwrap())
        .unwrap_err()
        .to_string();
    assert!(e2.contains("FL_knee"), "{e2}");
    std::fs::remove_dir_all(&dir).ok();
}
