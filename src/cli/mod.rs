//! The `pronk` command line: one module per subcommand.

pub mod app;
pub mod command_grid;
pub mod compare;
pub mod compare_command_area;
pub mod evaluate;
pub mod export;
pub mod info;
pub mod sim;
pub mod soak;
pub mod train;

pub use crate::gpu::DeviceArg;
