//! Which stepper runs the physics, from a request `auto|gpu|lavapipe|cpu`
//! (the CLI's `--device`): below the task layer, which takes a
//! [`Selected`].

use super::device::{gpu_device, lavapipe_device, probe};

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

impl DeviceArg {
    /// Whether [`select`] picks the WGSL stepper for this argument (`auto`
    /// does where a GPU adapter exists).
    pub fn runs_wgsl(self) -> bool {
        match self {
            DeviceArg::Cpu => false,
            DeviceArg::Auto => probe().gpu.is_some(),
            DeviceArg::Gpu | DeviceArg::Lavapipe => true,
        }
    }
}

/// Where the physics will run.
#[derive(Clone, Debug)]
pub enum Selected {
    /// The CPU stepper.
    Cpu,
    /// The WGSL stepper on this Burn device; the string names the adapter.
    Wgpu(burn::tensor::Device, String),
}

impl Selected {
    /// Short name for reports: `cpu`, `gpu (NAME)` or `lavapipe (NAME)`.
    pub fn label(&self) -> String {
        match self {
            Selected::Cpu => "cpu".into(),
            Selected::Wgpu(_, name) => name.clone(),
        }
    }
}

/// The device that will run, or an error naming what is available.
pub fn select(arg: DeviceArg) -> Result<Selected, String> {
    if arg == DeviceArg::Cpu {
        // No adapter probe: Vulkan loaders print to stderr while probing.
        return Ok(Selected::Cpu);
    }
    let adapters = probe();
    match arg {
        DeviceArg::Cpu => Ok(Selected::Cpu),
        DeviceArg::Auto => match &adapters.gpu {
            Some((_, name)) => Ok(Selected::Wgpu(gpu_device()?, format!("gpu ({name})"))),
            None => Ok(Selected::Cpu),
        },
        DeviceArg::Gpu => {
            let name = adapters
                .gpu
                .as_ref()
                .map(|(_, n)| n.clone())
                .unwrap_or_default();
            Ok(Selected::Wgpu(gpu_device()?, format!("gpu ({name})")))
        }
        DeviceArg::Lavapipe => {
            let name = adapters.lavapipe.clone().unwrap_or_default();
            Ok(Selected::Wgpu(
                lavapipe_device()?,
                format!("lavapipe ({name})"),
            ))
        }
    }
}
