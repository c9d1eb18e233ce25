//! Robot models: URDF loading, fixed-joint lumping, contact spheres and
//! per-robot defaults.

mod inertia_lumping;
pub mod robot;
pub mod robot_defaults;
pub mod robot_model;
pub mod urdf_loader;

pub use robot::{shipped_robots, Robot};
pub use robot_defaults::RobotDefaults;
pub use robot_model::{Body, ContactKind, ContactSphere, Joint, Leg, RobotModel};
pub use urdf_loader::{load_urdf, load_urdf_str, LoadOptions, ModelError};
