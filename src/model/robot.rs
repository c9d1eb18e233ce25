//! A loadable robot: a [`RobotModel`] with its defaults, found by name in
//! `robots/` or by path.

use std::path::{Path, PathBuf};

use super::robot_defaults::RobotDefaults;
use super::robot_model::RobotModel;
use super::urdf_loader::{load_urdf, LoadOptions, ModelError};

/// A robot model with its defaults (from `<stem>.toml` beside the URDF, or
/// built-in defaults where there is none).
#[derive(Clone, Debug)]
pub struct Robot {
    /// The model.
    pub model: RobotModel,
    /// Standing pose, gains, contact sizes.
    pub defaults: RobotDefaults,
    /// The TOML the defaults came from, if any.
    pub defaults_path: Option<PathBuf>,
}

/// Folders searched for robot names: `./robots`, then the crate's `robots/`.
pub fn robot_dirs() -> Vec<PathBuf> {
    vec![
        PathBuf::from("robots"),
        Path::new(env!("CARGO_MANIFEST_DIR")).join("robots"),
    ]
}

/// Names of the robots shipped in `robots/`.
pub fn shipped_robots() -> Vec<String> {
    let mut names: Vec<String> = robot_dirs()
        .iter()
        .filter_map(|d| std::fs::read_dir(d).ok())
        .flatten()
        .filter_map(|e| e.ok())
        .filter_map(|e| {
            let p = e.path();
            if p.extension()? == "urdf" {
                Some(p.file_stem()?.to_string_lossy().into_owned())
            } else {
                None
            }
        })
        .collect();
    names.sort();
    names.dedup();
    names
}

impl Robot {
    /// Load `spec`: a path to a `.urdf` (or a `.toml` naming one), or the
    /// name of a robot in `robots/` (`a1`, `go1`, `go2`, `mini_cheetah`).
    pub fn load(spec: &str) -> Result<Robot, ModelError> {
        Self::load_with(spec, false)
    }

    /// As [`Self::load`], with the base welded to the world when `fixed_base`.
    pub fn load_with(spec: &str, fixed_base: bool) -> Result<Robot, ModelError> {
        let (urdf, toml_path) = resolve(spec)?;
        let (defaults, defaults_path) = match toml_path {
            Some(t) => (read_defaults(&t)?, Some(t)),
            None => (RobotDefaults::default(), None),
        };
        let opts = LoadOptions {
            foot_radius: defaults.contact.foot_radius,
            knee_radius: defaults.contact.knee_radius,
            base_radius: defaults.contact.base_radius,
            armature: defaults.pd.armature,
            fixed_base,
        };
        let model = load_urdf(&urdf, &opts)?;
        if let Some(t) = &defaults_path {
            for name in defaults.stand.joint_angles.keys() {
                if model.joint_index(name).is_none() {
                    return Err(ModelError {
                        path: t.clone(),
                        message: format!(
                            "key `stand.joint_angles.{name}`: no revolute joint of that name in {}",
                            urdf.display()
                        ),
                    });
                }
            }
        }
        Ok(Robot {
            model,
            defaults,
            defaults_path,
        })
    }

    /// Standing joint angles (rad), `[num_joints]`.
    pub fn standing_joint_angles(&self) -> Vec<f32> {
        self.model
            .joints
            .iter()
            .map(|j| {
                self.defaults
                    .stand
                    .joint_angles
                    .get(&j.name)
                    .copied()
                    .unwrap_or(0.0)
            })
            .collect()
    }
}

/// Read and check a defaults TOML; errors name the file.
fn read_defaults(path: &Path) -> Result<RobotDefaults, ModelError> {
    let err = |message: String| ModelError {
        path: path.to_path_buf(),
        message,
    };
    let text = std::fs::read_to_string(path).map_err(|e| err(format!("cannot read file: {e}")))?;
    RobotDefaults::parse(&text).map_err(err)
}

/// URDF path and defaults TOML (if any) for a robot spec.
fn resolve(spec: &str) -> Result<(PathBuf, Option<PathBuf>), ModelError> {
    let p = Path::new(spec);
    let is_path =
        spec.contains('/') || spec.ends_with(".urdf") || spec.ends_with(".toml") || p.exists();
    if is_path {
        if !p.is_file() {
            return Err(ModelError {
                path: p.to_path_buf(),
                message: "file not found".into(),
            });
        }
        if p.extension().is_some_and(|e| e == "toml") {
            let d = read_defaults(p)?;
            if d.urdf.is_empty() {
                return Err(ModelError {
                    path: p.to_path_buf(),
                    message: "key `urdf` is missing".into(),
                });
            }
            let urdf = p.parent().unwrap_or(Path::new(".")).join(&d.urdf);
            if !urdf.is_file() {
                return Err(ModelError {
                    path: p.to_path_buf(),
                    message: format!("key `urdf`: file {} not found", urdf.display()),
                });
            }
            return Ok((urdf, Some(p.to_path_buf())));
        }
        let toml = p.with_extension("toml");
        return Ok((p.to_path_buf(), toml.is_file().then_some(toml)));
    }
    for d in robot_dirs() {
        let urdf = d.join(format!("{spec}.urdf"));
        if urdf.is_file() {
            let toml = urdf.with_extension("toml");
            return Ok((urdf, toml.is_file().then_some(toml)));
        }
    }
    let shipped = shipped_robots();
    let message = if shipped.is_empty() {
        let dirs: Vec<String> = robot_dirs()
            .iter()
            .map(|d| d.display().to_string())
            .collect();
        format!(
            "no such file, and no robot directory with URDFs was found (looked in {}, the \
             first relative to the current directory): run from the repository root or \
             name a URDF or robot TOML by its path",
            dirs.join(" and ")
        )
    } else {
        format!(
            "no such file and no robot of that name in robots/ (shipped: {})",
            shipped.join(", ")
        )
    };
    Err(ModelError {
        path: PathBuf::from(spec),
        message,
    })
}
