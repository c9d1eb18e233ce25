//! The `pronk` command line: one module per subcommand.

pub mod compare;
pub mod device;
pub mod evaluate;
pub mod info;
pub mod sim;
pub mod train;

pub use device::DeviceArg;
