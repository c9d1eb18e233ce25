//! The `pronk` command line: one module per subcommand.

pub mod device;
pub mod info;
pub mod sim;

pub use device::DeviceArg;
