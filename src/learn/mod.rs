//! Learners over Burn on the simulation's device: rsl_rl-style PPO with
//! separate actor and critic MLPs, rollout storage, GAE, checkpoints and
//! the training loop; Margolis et al.'s teacher–student policy; SAC with a
//! replay buffer on the device.

pub mod activation_kernel;
pub mod actor_critic;
pub mod checkpoint;
pub mod environment;
pub mod finite_check;
pub mod gae;
pub mod gaussian;
pub mod grad_clip;
pub mod gru_gradient;
pub mod gru_kernel;
pub mod layer_norm_gradient;
pub mod memory;
pub mod mlp;
pub mod network_gradient;
pub mod normalizer;
pub mod param_grads;
pub mod ppo;
pub mod ppo_config;
pub mod ppo_gradient;
pub mod reference_evaluation;
pub mod reference_search;
pub mod replay_buffer;
pub mod rollout_storage;
pub mod runner;
pub mod sac;
pub mod sac_config;
pub mod sac_runner;
pub mod teacher_student;
pub mod value_norm;

pub use actor_critic::{check_agent_split, ActorCritic, Hidden, MemoryShape};
pub use environment::Environment;
pub use finite_check::non_finite_tensors;
pub use gae::gae;
pub use memory::{Memory, RnnType};
pub use normalizer::{Normalizer, NormalizerState};
pub use ppo::{Ppo, UpdateStats};
pub use ppo_config::{Algorithm, PpoConfig, Schedule};
pub use replay_buffer::{ReplayBuffer, Transitions};
pub use rollout_storage::{Batch, RolloutStorage, Transition};
pub use runner::{IterationStats, RunnerConfig, Trainer};
pub use sac::{Sac, SacActor, SacStats};
pub use sac_config::SacConfig;
pub use sac_runner::SacTrainer;
pub use teacher_student::{LatentInput, PolicyKind};
pub use value_norm::ValueNorm;
