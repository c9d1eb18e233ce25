//! The `pronk` command.

use std::process::ExitCode;

use clap::{Parser, Subcommand};
use pronk::bench::throughput;
use pronk::cli::{compare, evaluate, info, sim, train};
use pronk::config::Config;
use pronk::model::Robot;

/// pronk: batched quadruped simulation and learning.
#[derive(Parser)]
#[command(name = "pronk", version, about)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Print a robot's body tree, masses, joints and contact spheres.
    Info {
        /// A robot name in robots/ (a1, go1, go2, mini_cheetah) or a URDF path.
        robot: String,
        /// Print one JSON object.
        #[arg(long)]
        json: bool,
    },
    /// Step many envs under random PD targets and print env-steps/s.
    Sim(sim::SimArgs),
    /// Throughput table over env counts and devices, optionally against rapier3d.
    Bench(throughput::BenchArgs),
    /// Train a policy with PPO (default: A1 velocity tracking on flat ground).
    Train(train::TrainArgs),
    /// Run a trained policy under fixed forward commands and print its tracking.
    Play(evaluate::PlayArgs),
    /// Trials of a trained policy: success rate, distance, tracking error (JSON).
    Eval(evaluate::EvalArgs),
    /// Learning curves of methods over seeds (e.g. MAPPO vs PPO): a PNG and a table.
    Compare(compare::CompareArgs),
    /// Print a run configuration with every default filled in, as TOML.
    Config {
        /// A TOML file (configs/*.toml); without one, the defaults.
        file: Option<std::path::PathBuf>,
    },
}

/// Probing Vulkan adapters loads the drivers' window-system code, which
/// prints `error: XDG_RUNTIME_DIR is invalid or not set` on a headless
/// machine without that variable; pronk opens no window, so it points the
/// variable at the temporary directory when it is unset. Called first in
/// `main`, while the process has one thread.
fn quiet_display_probe() {
    if std::env::var_os("XDG_RUNTIME_DIR").is_none() {
        std::env::set_var("XDG_RUNTIME_DIR", std::env::temp_dir());
    }
}

fn main() -> ExitCode {
    quiet_display_probe();
    let cli = Cli::parse();
    let result = match cli.command {
        Command::Info { robot, json } => Robot::load(&robot).map_err(|e| e.to_string()).map(|r| {
            if json {
                println!("{}", info::info_json(&r));
            } else {
                print!("{}", info::info_text(&r));
            }
        }),
        Command::Sim(args) => sim::run(&args).map(|r| {
            if args.json {
                println!("{}", serde_json::to_string(&r).expect("report serialises"));
            } else {
                print!("{}", sim::report_text(&r));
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
        Command::Compare(args) => {
            compare::run(&args).map(|r| print!("{}", compare::report_table(&r)))
        }
        Command::Eval(args) => evaluate::eval(&args).map(|r| {
            println!(
                "{}",
                serde_json::to_string_pretty(&r).expect("report serialises")
            )
        }),
        Command::Config { file } => file
            .map_or(Ok(Config::default()), |f| Config::load(&f))
            .map(|c| print!("{}", c.to_toml())),
        Command::Bench(args) => throughput::run(&args)
            .map(|(rows, mem)| print!("{}", throughput::table(&rows, &mem, args.task.as_deref()))),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::FAILURE
        }
    }
}
