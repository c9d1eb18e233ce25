//! `--device auto|gpu|lavapipe|cpu`: which stepper runs the physics.

/// A requested compute device.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum DeviceArg {
    /// A real GPU if one exists, else the CPU.
    Auto,
    /// The WGSL stepper on a hardware GPU adapter.
    Gpu,
    /// The WGSL stepper on Mesa's software Vulkan adapter.
    Lavapipe,
    /// The Rust reference stepper, multi-threaded.
    Cpu,
}

/// The device that will run, or an error naming what is available.
pub fn select(arg: DeviceArg) -> Result<DeviceArg, String> {
    match arg {
        DeviceArg::Auto | DeviceArg::Cpu => Ok(DeviceArg::Cpu),
        DeviceArg::Gpu | DeviceArg::Lavapipe => Err(format!(
            "device '{}' is not available: this build has only the CPU stepper (the WGSL stepper is not written yet); available: cpu, auto",
            if arg == DeviceArg::Gpu { "gpu" } else { "lavapipe" }
        )),
    }
}
