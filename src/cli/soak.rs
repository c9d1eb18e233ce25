//! `pronk soak`: fault containment under load (the run is
//! [`crate::bench::soak`]'s).

pub use crate::bench::soak::{report_text, SoakReport};
use crate::bench::soak::{run as soak_run, SoakRun};
use crate::gpu::DeviceArg;
use crate::terrain::TerrainPreset;

/// Arguments of `pronk soak`.
#[derive(Clone, Debug, clap::Args)]
pub struct SoakArgs {
    /// Robot name in robots/ or a URDF path.
    #[arg(long, default_value = "a1")]
    pub robot: String,
    /// Parallel envs (a twin batch runs as many again).
    #[arg(long, default_value_t = 1024)]
    pub envs: usize,
    /// Env steps to run (rounded up to whole check intervals).
    #[arg(long, default_value_t = 1_000_000)]
    pub steps: u64,
    /// Where the physics runs.
    #[arg(long, value_enum, default_value = "cpu")]
    pub device: DeviceArg,
    /// Seed of targets, terrain, dynamics, pushes and faults.
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
    /// Ground under the envs (default: legged_gym's grid of every tile kind).
    #[arg(long, value_enum, default_value = "grid")]
    pub terrain: TerrainPreset,
    /// Policy steps between checks against the twin batch.
    #[arg(long, default_value_t = 10)]
    pub check_every: usize,
    /// Faults injected per check interval, into random envs.
    #[arg(long, default_value_t = 4)]
    pub faults: usize,
    /// Write the report as JSON to this file (refuses to overwrite), or
    /// print it instead of the text with `-` (or `--json` alone).
    #[arg(long, num_args = 0..=1, default_missing_value = crate::json_file::STDOUT)]
    pub json: Option<std::path::PathBuf>,
}

/// Run the soak.
pub fn run(args: &SoakArgs) -> Result<SoakReport, String> {
    soak_run(&SoakRun {
        robot: args.robot.clone(),
        envs: args.envs,
        env_steps: args.steps,
        device: args.device,
        seed: args.seed,
        terrain: args.terrain,
        check_every: args.check_every,
        faults_per_check: args.faults,
    })
}
