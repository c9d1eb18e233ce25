//! The locomotion task layer over Burn tensors (runs on the simulation's
//! device): either stepper behind one tensor interface, a view of the
//! physics state, velocity commands and their curricula, the gait director,
//! legged_gym's observation, reward terms, episode ends, resets, domain
//! randomisation, and the [`VecEnv`] that strings them together.

pub mod action_space;
pub mod command_curriculum;
pub mod commands;
pub mod env_config;
pub mod foot_trajectory;
pub mod gait;
pub mod gait_curriculum;
pub mod gait_schedule;
pub mod height_scan;
pub mod hopf_cpg;
pub mod masq_observations;
pub mod observation_config;
pub mod observations;
pub mod randomization;
pub mod rbf_network;
pub mod reference_gait;
pub mod resets;
pub mod rewards;
pub mod robot_overrides;
pub mod simulator;
pub mod state_view;
pub mod terminations;
pub mod terrain_levels;
pub mod vec_env;

pub use action_space::{ActionSpace, CartesianConfig};
pub use command_curriculum::{CommandCurriculum, CurriculumRule};
pub use commands::{CommandRanges, Commands};
pub use env_config::{ControlConfig, EnvConfig, RewardConfig};
pub use gait::{gait_director, Gait};
pub use gait_schedule::{GaitConfig, GaitState};
pub use height_scan::{HeightScan, HeightScanConfig};
pub use observation_config::{AgentId, ObsConfig, ObsNoise, ObsPreset, PolicyLayout};
pub use observations::{legged_gym_obs, ObsScales};
pub use randomization::Randomization;
pub use reference_gait::{ReferenceConfig, ReferenceGait};
pub use resets::InitNoise;
pub use rewards::{RewardInputs, RewardSet, RewardTerm};
pub use simulator::Simulator;
pub use state_view::StateView;
pub use terminations::{episode_ends, TerminationLimits};
pub use vec_env::{EpisodeLog, StepResult, VecEnv};
