//! The CPU reference physics: Featherstone's algorithms, actuators,
//! contacts, integration and the batched stepper, over the spatial algebra
//! of [`crate::spatial`].

pub mod aba;
pub mod actuator;
pub mod batch_state;
pub mod contact;
pub mod contact_params;
pub mod crba;
pub mod integrate;
pub mod kinematics;
pub mod rnea;
pub mod robot_state;
pub mod stepper;
#[cfg(test)]
mod test_robots;

pub use aba::{aba, AbaWorkspace};
pub use actuator::{Actuators, CartesianPd, MotorModel};
pub use batch_state::BatchState;
pub use contact::{ContactLanes, ContactSolver, LANES};
pub use contact_params::ContactParams;
pub use crba::crba;
pub use kinematics::Kinematics;
pub use rnea::rnea;
pub use robot_state::RobotState;
pub use stepper::{CpuStepper, EnvParams, PhysicsEngine, SimParams, StepReport};
