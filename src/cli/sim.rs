//! `pronk sim`: step many envs under random PD targets and report throughput
//! (the measurement is [`crate::bench::physics_rate`]'s).

use crate::bench::physics_rate::{measure, PhysicsRun};
pub use crate::bench::physics_rate::{report_text, SimReport};
use crate::gpu::layout::KernelVariant;
use crate::gpu::stepper::MAX_WORKGROUP;
use crate::gpu::DeviceArg;
use crate::terrain::TerrainPreset;

/// Arguments of `pronk sim`.
#[derive(Clone, Debug, clap::Args)]
pub struct SimArgs {
    /// Robot name in robots/ or a URDF path.
    #[arg(long, default_value = "a1")]
    pub robot: String,
    /// Number of parallel envs.
    #[arg(long, default_value_t = 4096)]
    pub envs: usize,
    /// Simulated seconds per env.
    #[arg(long, default_value_t = 2.0)]
    pub seconds: f32,
    /// Where the physics runs.
    #[arg(long, value_enum, default_value = "auto")]
    pub device: DeviceArg,
    /// Seed of the random targets.
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
    /// Half-width of the uniform random joint targets around the standing pose (rad).
    #[arg(long, default_value_t = 0.25)]
    pub target_noise: f32,
    /// Ground under the envs.
    #[arg(long, value_enum, default_value = "flat")]
    pub terrain: TerrainPreset,
    /// Envs (invocations) per workgroup of the WGSL stepper, 1 to 256
    /// (default 64); only for a WGSL device (gpu, lavapipe).
    #[arg(long, value_parser = clap::value_parser!(u32).range(1..=MAX_WORKGROUP as i64))]
    pub workgroup_size: Option<u32>,
    /// How the WGSL stepper's kernel reads the robot model (default
    /// specialised); only for a WGSL device (gpu, lavapipe).
    #[arg(long, value_enum)]
    pub kernel: Option<KernelVariant>,
    /// Write the report as JSON to this file (refuses to overwrite), or
    /// print it instead of the text with `-` (or `--json` alone).
    #[arg(long, num_args = 0..=1, default_missing_value = crate::json_file::STDOUT)]
    pub json: Option<std::path::PathBuf>,
}

/// Run the benchmark.
pub fn run(args: &SimArgs) -> Result<SimReport, String> {
    measure(&PhysicsRun {
        robot: args.robot.clone(),
        envs: args.envs,
        seconds: args.seconds,
        device: args.device,
        seed: args.seed,
        target_noise: args.target_noise,
        terrain: args.terrain,
        workgroup_size: args.workgroup_size,
        kernel: args.kernel,
        sweeps: None,
        contacts: true,
    })
}
