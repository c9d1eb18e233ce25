//! Robots and random states for the physics' unit tests.

use glam::{Quat, Vec3};

use crate::model::{shipped_robots, Robot};
use crate::physics::RobotState;
use crate::rng::Rng;
use crate::spatial::Motion;

/// Every shipped robot, and ANYmal C where `../shared/robots` exists.
pub fn robots() -> Vec<Robot> {
    let mut v: Vec<Robot> = shipped_robots()
        .iter()
        .map(|n| Robot::load(n).unwrap())
        .collect();
    let anymal = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../shared/robots/legged_gym_anymal_c/anymal_c.urdf"
    );
    if std::path::Path::new(anymal).exists() {
        v.push(Robot::load(anymal).unwrap());
    }
    v
}

/// A random state: any orientation, joints within ±1 rad, rates ±2.
pub fn random_state(robot: &Robot, rng: &mut Rng) -> RobotState {
    let mut state = robot.standing_state(0.1);
    let axis = Vec3::new(
        rng.range(-1.0, 1.0),
        rng.range(-1.0, 1.0),
        rng.range(-1.0, 1.0),
    );
    state.base_quat = Quat::from_axis_angle(axis.normalize_or(Vec3::Z), rng.range(-3.0, 3.0));
    state.base_vel = Motion::new(
        Vec3::new(
            rng.range(-2.0, 2.0),
            rng.range(-2.0, 2.0),
            rng.range(-2.0, 2.0),
        ),
        Vec3::new(
            rng.range(-2.0, 2.0),
            rng.range(-2.0, 2.0),
            rng.range(-2.0, 2.0),
        ),
    );
    state.q.iter_mut().for_each(|q| *q = rng.range(-1.0, 1.0));
    state.qd.iter_mut().for_each(|q| *q = rng.range(-2.0, 2.0));
    state
}
