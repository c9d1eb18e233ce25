//! Finding wgpu adapters and opening Burn devices on them, without panics.
//!
//! `gpu` = a hardware Vulkan adapter (discrete, else integrated); `lavapipe`
//! = Mesa's software Vulkan adapter (device type CPU). Each is opened once
//! per process (Burn refuses a second setup of the same selector).

use std::sync::OnceLock;

use burn::tensor::wgpu::WgpuBackend;
use burn::tensor::{Device, DeviceKind};
use wgpu::{Backends, DeviceType, Instance, InstanceDescriptor};

/// The Vulkan adapters this machine has.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct Adapters {
    /// A hardware GPU: its kind and name.
    pub gpu: Option<(DeviceKindName, String)>,
    /// The software adapter's name (lavapipe / llvmpipe).
    pub lavapipe: Option<String>,
    /// Largest storage-buffer binding (bytes) of the GPU and of lavapipe.
    pub max_binding: (Option<u64>, Option<u64>),
}

/// Which hardware adapter type was found.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum DeviceKindName {
    /// A discrete GPU.
    Discrete,
    /// An integrated GPU.
    Integrated,
}

impl Adapters {
    /// What exists, for error messages: e.g. `cpu, lavapipe (llvmpipe (LLVM 15.0.6, 256 bits))`.
    pub fn available(&self) -> String {
        let mut v = vec!["cpu".to_string()];
        if let Some((_, name)) = &self.gpu {
            v.push(format!("gpu ({name})"));
        }
        if let Some(name) = &self.lavapipe {
            v.push(format!("lavapipe ({name})"));
        }
        v.join(", ")
    }
}

/// Enumerate Vulkan adapters (empty where Vulkan has no driver).
pub fn probe() -> &'static Adapters {
    static PROBE: OnceLock<Adapters> = OnceLock::new();
    PROBE.get_or_init(|| {
        let instance = Instance::new(InstanceDescriptor {
            backends: Backends::VULKAN,
            ..InstanceDescriptor::new_without_display_handle()
        });
        let adapters = pollster::block_on(instance.enumerate_adapters(Backends::VULKAN));
        let infos: Vec<_> = adapters
            .iter()
            .map(|a| {
                (
                    a.get_info(),
                    a.limits().max_storage_buffer_binding_size as u64,
                )
            })
            .collect();
        let find = |t: DeviceType| infos.iter().find(|(i, _)| i.device_type == t);
        let name = |t: DeviceType| find(t).map(|(i, _)| i.name.clone());
        let gpu = name(DeviceType::DiscreteGpu)
            .map(|n| (DeviceKindName::Discrete, n))
            .or_else(|| name(DeviceType::IntegratedGpu).map(|n| (DeviceKindName::Integrated, n)));
        let gpu_limit = find(DeviceType::DiscreteGpu)
            .or_else(|| find(DeviceType::IntegratedGpu))
            .map(|(_, l)| *l);
        Adapters {
            gpu,
            lavapipe: name(DeviceType::Cpu),
            max_binding: (gpu_limit, find(DeviceType::Cpu).map(|(_, l)| *l)),
        }
    })
}

fn open(kind: DeviceKind) -> Result<Device, String> {
    Device::wgpu_options()
        .device_kind(kind)
        .graphics_api(WgpuBackend::Vulkan)
        .init()
        .map_err(|e| e.to_string())
}

/// The Burn device on the hardware GPU.
pub fn gpu_device() -> Result<Device, String> {
    static DEV: OnceLock<Result<Device, String>> = OnceLock::new();
    DEV.get_or_init(|| match &probe().gpu {
        Some((DeviceKindName::Discrete, _)) => open(DeviceKind::DiscreteGpu(0)),
        Some((DeviceKindName::Integrated, _)) => open(DeviceKind::IntegratedGpu(0)),
        None => Err(format!(
            "no GPU adapter found; available: {}",
            probe().available()
        )),
    })
    .clone()
}

/// The lavapipe device once opened.
static LAVAPIPE: OnceLock<Result<Device, String>> = OnceLock::new();

/// The Burn device on lavapipe.
pub fn lavapipe_device() -> Result<Device, String> {
    LAVAPIPE
        .get_or_init(|| match &probe().lavapipe {
            Some(_) => open(DeviceKind::Cpu),
            None => Err(format!(
                "no lavapipe adapter found (install mesa-vulkan-drivers); available: {}",
                probe().available()
            )),
        })
        .clone()
}

/// Whether `device` is the lavapipe device (without opening it).
pub fn is_lavapipe(device: &Device) -> bool {
    matches!(LAVAPIPE.get(), Some(Ok(d)) if d == device)
}
