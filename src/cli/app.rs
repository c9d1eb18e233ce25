//! The `pronk` command line as a library: the argument grammar ([`Cli`])
//! and the dispatch to each subcommand ([`run`]), so that tests parse and
//! run argument vectors in-process.

use std::path::Path;

use clap::{Parser, Subcommand};

use super::{
    command_grid, compare, compare_command_area, evaluate, export, info, sim, soak, train,
};
use crate::bench::throughput;
use crate::config::Config;
use crate::json_file;
use crate::model::Robot;

/// pronk: batched quadruped simulation and learning.
#[derive(Parser)]
#[command(name = "pronk", version, about)]
pub struct Cli {
    /// The subcommand.
    #[command(subcommand)]
    pub command: Command,
}

/// The subcommands.
#[derive(Subcommand)]
pub enum Command {
    /// Print a robot's body tree, masses, joints and contact spheres.
    Info {
        /// A robot name in robots/ (a1, go1, go2, mini_cheetah) or a URDF path.
        #[arg(required_unless_present = "robot_flag", conflicts_with = "robot_flag")]
        robot: Option<String>,
        /// The same, spelled as in `sim`, `bench` and `train`.
        #[arg(long = "robot", id = "robot_flag", value_name = "ROBOT")]
        robot_flag: Option<String>,
        /// Write one JSON object to this file (refuses to overwrite), or
        /// print it instead of the text with `-` (or `--json` alone).
        #[arg(long, num_args = 0..=1, default_missing_value = json_file::STDOUT)]
        json: Option<std::path::PathBuf>,
    },
    /// Step many envs under random PD targets and print env-steps/s.
    Sim(sim::SimArgs),
    /// Fault containment under load: random targets, pushes, rough terrain,
    /// randomised dynamics and injected faults, each env checked against a
    /// fault-free twin; exits 1 if any fault was not contained.
    Soak(soak::SoakArgs),
    /// Throughput table over env counts and devices, optionally against rapier3d.
    Bench(throughput::BenchArgs),
    /// Train a policy with PPO (default: A1 velocity tracking on flat ground).
    Train(train::TrainArgs),
    /// Run a trained policy under fixed forward commands and print its tracking.
    Play(evaluate::PlayArgs),
    /// Trials of a trained policy: success rate, distance, tracking error (JSON).
    Eval(evaluate::EvalArgs),
    /// Learning curves of methods over seeds (e.g. MAPPO vs PPO), or their
    /// command areas (`--command-area`): an SVG or PNG and a table.
    Compare(compare::CompareArgs),
    /// Export a trained PPO actor (MLP, or GRU/LSTM then MLP) as ONNX, with a JSON of what
    /// deployment needs beside it.
    Export(export::ExportArgs),
    /// Print a run configuration with every default filled in, as TOML.
    Config {
        /// A TOML file (configs/*.toml); without one, the defaults.
        file: Option<std::path::PathBuf>,
    },
}

/// Run one parsed command line; errors are one line, for `error: …`.
pub fn run(cli: Cli) -> Result<(), String> {
    match cli.command {
        Command::Info {
            robot,
            robot_flag,
            json,
        } => json
            .as_deref()
            .map_or(Ok(()), json_file::check_target)
            .and_then(|()| {
                let spec = robot.or(robot_flag).expect("clap requires one");
                Robot::load(&spec).map_err(|e| e.to_string())
            })
            .and_then(|r| {
                if let Some(p) = &json {
                    json_file::write(p, &info::info_json(&r))?;
                }
                if !json_file::is_stdout(json.as_deref()) {
                    print!("{}", info::info_text(&r));
                }
                Ok(())
            }),
        Command::Sim(args) => args
            .json
            .as_deref()
            .map_or(Ok(()), json_file::check_target)
            .and_then(|()| sim::run(&args))
            .and_then(|r| {
                if let Some(p) = &args.json {
                    json_file::write(p, &r)?;
                }
                if !json_file::is_stdout(args.json.as_deref()) {
                    print!("{}", sim::report_text(&r));
                }
                Ok(())
            }),
        Command::Soak(args) => args
            .json
            .as_deref()
            .map_or(Ok(()), json_file::check_target)
            .and_then(|()| soak::run(&args))
            .and_then(|r| {
                if let Some(p) = &args.json {
                    json_file::write(p, &r)?;
                }
                if !json_file::is_stdout(args.json.as_deref()) {
                    print!("{}", soak::report_text(&r));
                }
                match r.uncontained {
                    0 => Ok(()),
                    k => Err(format!("{k} faults were not contained (see the report)")),
                }
            }),
        Command::Train(args) => train::run(&args).map(|r| {
            println!(
                "trained {} iterations in {:.1} s; newest checkpoint {}",
                r.iterations,
                r.seconds,
                r.checkpoint.display()
            )
        }),
        Command::Play(args) => evaluate::play(&args).map(|s| print!("{s}")),
        Command::Export(args) => export::run(&args).map(|r| {
            println!(
                "exported {} ({} observations -> {} actions) to {} and {}",
                r.checkpoint.display(),
                r.num_obs,
                r.num_actions,
                r.onnx.display(),
                r.json.display()
            )
        }),
        Command::Compare(args) if args.command_area => compare_command_area::run(&args).map(|r| {
            if !json_file::is_stdout(args.json.as_deref()) {
                print!("{}", compare_command_area::area_table(&r))
            }
        }),
        Command::Compare(args) => compare::run(&args).map(|r| {
            if !json_file::is_stdout(args.json.as_deref()) {
                print!("{}", compare::report_table(&r))
            }
        }),
        Command::Eval(args) if args.command_grid => command_grid::run(&args)
            .and_then(|r| json_file::write(Path::new(json_file::STDOUT), &r)),
        Command::Eval(args) => evaluate::eval(&args).and_then(|r| {
            // The report is the text form: printed once, `--json -` or not.
            json_file::write(Path::new(json_file::STDOUT), &r)
        }),
        Command::Config { file } => file
            .map_or(Ok(Config::default()), |f| Config::load(&f))
            .map(|c| print!("{}", c.to_toml())),
        Command::Bench(args) => throughput::run(&args).map(|(rows, mem)| {
            if !json_file::is_stdout(args.json.as_deref()) {
                print!("{}", throughput::table(&rows, &mem, args.task.as_deref()))
            }
        }),
    }
}
