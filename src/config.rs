//! The typed run configuration (`configs/*.toml`): the task's settings
//! ([`EnvConfig`], defined in the task layer beside the code it configures),
//! PPO's and the run length's, composed. Every table has defaults
//! (legged_gym's A1 setup) and rejects unknown keys; [`Config::load`] names
//! the file and key of anything wrong. `pronk config FILE` prints the
//! resolved file.

use std::path::Path;

use serde::{Deserialize, Serialize};

use crate::learn::{PpoConfig, RunnerConfig, SacConfig};
use crate::physics::SimParams;
use crate::task::command_curriculum::CommandCurriculumConfig;
use crate::task::env_config::{ControlConfig, EnvConfig, RewardConfig};
use crate::task::reference_gait::ReferenceConfig;
use crate::task::terrain_levels::TerrainLevelsConfig;
use crate::task::{
    CommandRanges, GaitConfig, InitNoise, ObsConfig, Randomization, TerminationLimits,
};
use crate::terrain::TerrainPreset;

/// A whole run's configuration: the task's and the learner's. In a file the
/// task's keys sit at the top level beside `[ppo]` and `[runner]`
/// ([`ConfigFile`] is that shape).
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(from = "ConfigFile", into = "ConfigFile")]
pub struct Config {
    /// What the envs are built from.
    pub env: EnvConfig,
    /// PPO hyper-parameters and network sizes.
    pub ppo: PpoConfig,
    /// SAC's hyper-parameters (with `ppo.algorithm = "sac"`).
    pub sac: SacConfig,
    /// Run length and checkpoints.
    pub runner: RunnerConfig,
}

/// A config file's shape: [`EnvConfig`]'s keys, `ppo` and `runner` side by
/// side (so a file's errors keep their line and the valid keys' list).
#[derive(Clone, Debug, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
struct ConfigFile {
    robot: String,
    num_envs: usize,
    seed: u64,
    terrain: TerrainPreset,
    terrain_curriculum: TerrainLevelsConfig,
    sim: SimParams,
    control: ControlConfig,
    init: InitNoise,
    commands: CommandRanges,
    command_curriculum: CommandCurriculumConfig,
    gait: GaitConfig,
    reference: ReferenceConfig,
    observations: ObsConfig,
    rewards: RewardConfig,
    terminations: TerminationLimits,
    randomization: Randomization,
    ppo: PpoConfig,
    sac: SacConfig,
    runner: RunnerConfig,
}

impl Default for ConfigFile {
    fn default() -> Self {
        Config::default().into()
    }
}

impl From<ConfigFile> for Config {
    fn from(f: ConfigFile) -> Self {
        let env = EnvConfig {
            robot: f.robot,
            num_envs: f.num_envs,
            seed: f.seed,
            terrain: f.terrain,
            terrain_curriculum: f.terrain_curriculum,
            sim: f.sim,
            control: f.control,
            init: f.init,
            commands: f.commands,
            command_curriculum: f.command_curriculum,
            gait: f.gait,
            reference: f.reference,
            observations: f.observations,
            rewards: f.rewards,
            terminations: f.terminations,
            randomization: f.randomization,
        };
        Config {
            env,
            ppo: f.ppo,
            sac: f.sac,
            runner: f.runner,
        }
    }
}

impl From<Config> for ConfigFile {
    fn from(c: Config) -> Self {
        let e = c.env;
        ConfigFile {
            robot: e.robot,
            num_envs: e.num_envs,
            seed: e.seed,
            terrain: e.terrain,
            terrain_curriculum: e.terrain_curriculum,
            sim: e.sim,
            control: e.control,
            init: e.init,
            commands: e.commands,
            command_curriculum: e.command_curriculum,
            gait: e.gait,
            reference: e.reference,
            observations: e.observations,
            rewards: e.rewards,
            terminations: e.terminations,
            randomization: e.randomization,
            ppo: c.ppo,
            sac: c.sac,
            runner: c.runner,
        }
    }
}

/// The presets compiled into the binary, by file stem of `configs/`.
const PRESETS: [(&str, &str); 3] = [
    ("a1_flat", include_str!("../configs/a1_flat.toml")),
    ("a1_flat_cpu", include_str!("../configs/a1_flat_cpu.toml")),
    ("a1_rough", include_str!("../configs/a1_rough.toml")),
];

impl Config {
    /// A preset shipped in `configs/` by name (`a1_flat`, `a1_flat_cpu`, …).
    pub fn preset(name: &str) -> Result<Config, String> {
        let (_, text) = PRESETS
            .iter()
            .find(|(n, _)| *n == name)
            .ok_or_else(|| format!("no preset `{name}`"))?;
        let cfg: Config = toml::from_str(text).map_err(|e| format!("configs/{name}.toml: {e}"))?;
        cfg.validate()
            .map_err(|e| format!("configs/{name}.toml: {e}"))?;
        Ok(cfg)
    }

    /// Read and check a TOML file; errors name the file and the key.
    pub fn load(path: &Path) -> Result<Config, String> {
        let text = std::fs::read_to_string(path)
            .map_err(|e| format!("{}: cannot read: {e}", path.display()))?;
        let cfg: Config = toml::from_str(&text)
            .map_err(|e| format!("{}: {}", path.display(), one_line(&e.to_string())))?;
        cfg.validate()
            .map_err(|e| format!("{}: {e}", path.display()))?;
        Ok(cfg)
    }

    /// A config file, or a preset's name (`a1_flat`) where no such file
    /// exists.
    pub fn load_or_preset(spec: &Path) -> Result<Config, String> {
        if spec.exists() {
            return Config::load(spec);
        }
        match spec.to_str() {
            Some(name) if PRESETS.iter().any(|(n, _)| *n == name) => Config::preset(name),
            _ => {
                let names: Vec<&str> = PRESETS.iter().map(|(n, _)| *n).collect();
                Err(format!(
                    "{}: no such file, and no preset of that name (presets: {})",
                    spec.display(),
                    names.join(", ")
                ))
            }
        }
    }

    /// The config with `key.path=value` overrides applied in order (the
    /// command line's `--set`), checked as a TOML file is: an unknown key,
    /// a value of the wrong type or out of range is refused, naming the
    /// override. The value is read as TOML (`0.5`, `true`, `[1, 2]`,
    /// `"go2"`), and as a string where it is not TOML (`robot=go2`).
    pub fn with_overrides(&self, sets: &[String]) -> Result<Config, String> {
        if sets.is_empty() {
            return Ok(self.clone());
        }
        let mut root = toml::Table::try_from(self).expect("a config serialises");
        for set in sets {
            let (path, value) = parse_override(set)?;
            let keys: Vec<&str> = path.split('.').collect();
            let (last, tables) = keys.split_last().expect("split yields one key");
            let mut t = &mut root;
            for k in tables {
                let entry = t
                    .entry(k.to_string())
                    .or_insert_with(|| toml::Value::Table(toml::Table::new()));
                t = entry.as_table_mut().ok_or_else(|| {
                    format!("--set {set}: key `{k}` holds a value, not a table of keys")
                })?;
            }
            t.insert(last.to_string(), value);
        }
        let cfg: Config = toml::Value::Table(root)
            .try_into()
            .map_err(|e: toml::de::Error| {
                format!(
                    "--set {}: {}",
                    sets.join(" --set "),
                    one_line(&e.to_string())
                )
            })?;
        cfg.validate()
            .map_err(|e| format!("--set {}: {e}", sets.join(" --set ")))?;
        Ok(cfg)
    }

    /// The configuration as TOML.
    pub fn to_toml(&self) -> String {
        toml::to_string(self).expect("a config serialises")
    }

    /// Check values serde cannot: the task's (see [`EnvConfig::validate`]),
    /// the learner's, and what the learner needs of the task.
    pub fn validate(&self) -> Result<(), String> {
        self.env.validate()?;
        if self.runner.max_iterations == 0 || self.runner.save_interval == 0 {
            return Err(
                "keys `runner.max_iterations` and `runner.save_interval` must be at least 1".into(),
            );
        }
        self.ppo.validate()?;
        self.sac.validate()?;
        let sac = self.ppo.algorithm == crate::learn::Algorithm::Sac;
        if sac
            && (self.ppo.rnn_type != crate::learn::RnnType::None
                || self.ppo.empirical_normalization)
        {
            return Err(
                "keys `ppo.rnn_type` and `ppo.empirical_normalization` are PPO's: SAC (`ppo.algorithm = \"sac\"`) \
                 has an MLP actor on raw observations; set them to \"none\" and false"
                    .into(),
            );
        }
        let searched =
            self.env.reference.search != crate::learn::reference_search::SearchMethod::None;
        if searched && self.ppo.algorithm != crate::learn::Algorithm::Sac {
            return Err(
                "key `reference.search` runs with SAC only: it needs `ppo.algorithm = \"sac\"`"
                    .into(),
            );
        }
        let preset = self.env.observations.preset;
        if self.ppo.algorithm == crate::learn::Algorithm::Mappo && preset.agent_id().is_none() {
            return Err(format!(
                "key `ppo.algorithm = \"mappo\"` needs `observations.preset = \"masq\"` or \
                 \"masq_one_hot\"` (one observation per leg), got {preset:?}"
            ));
        }
        Ok(())
    }

    /// Policy step (s): physics step × substeps.
    pub fn policy_dt(&self) -> f32 {
        self.env.policy_dt()
    }
}

/// toml's multi-line error (with a source excerpt) as one line.
/// `key.path=value` as a key path and a TOML value.
fn parse_override(set: &str) -> Result<(&str, toml::Value), String> {
    let (path, text) = set
        .split_once('=')
        .ok_or_else(|| format!("--set {set}: expected key.path=value"))?;
    let path = path.trim();
    let valid = |k: &str| !k.is_empty() && k.chars().all(|c| c.is_ascii_alphanumeric() || c == '_');
    if !path.split('.').all(valid) {
        return Err(format!(
            "--set {set}: `{path}` is not a key path (keys joined by `.`)"
        ));
    }
    let value = match toml::from_str::<toml::Table>(&format!("v = {text}")) {
        Ok(mut t) => t.remove("v").expect("parsed one key"),
        Err(_) => toml::Value::String(text.trim().to_string()),
    };
    Ok((path, value))
}

fn one_line(e: &str) -> String {
    e.lines()
        .map(str::trim)
        .filter(|l| {
            !l.is_empty() && !l.starts_with('|') && !l.chars().all(|c| c == '^' || c == ' ')
        })
        .collect::<Vec<_>>()
        .join(" ")
}
