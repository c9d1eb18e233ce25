//! The WGSL side of the physics: buffer layouts shared with the shaders, the
//! shader sources, device selection (which stepper runs) and the batched
//! WGSL stepper.

pub mod device;
pub mod layout;
pub mod row_groups;
pub mod selection;
pub mod shader_source;
pub mod stepper;

pub use device::{gpu_device, lavapipe_device, probe};
pub use layout::GpuLayout;
pub use selection::{select, DeviceArg, Selected};
pub use stepper::{GpuState, GpuStepper};
