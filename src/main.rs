//! The `pronk` command (its grammar and dispatch are [`pronk::cli::app`]).

use std::process::ExitCode;

use clap::Parser;
use pronk::cli::app::{run, Cli};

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

/// Burn materialises loaded optimizer state on its default device, which
/// without `BURN_DEVICE` is a GPU runtime (wgpu: on a headless machine an
/// EGL/GL context, brought up in a thread for nothing, ~0.2 s, and once
/// seen crashing at exit). pronk passes its device everywhere else, and the
/// state moves to the parameters' device on the next step, so the default
/// is the CPU backend unless the user set one. Called first in `main`,
/// while the process has one thread.
fn cpu_default_device() {
    if std::env::var_os("BURN_DEVICE").is_none() {
        std::env::set_var("BURN_DEVICE", "flex");
    }
}

fn main() -> ExitCode {
    quiet_display_probe();
    cpu_default_device();
    match run(Cli::parse()) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::FAILURE
        }
    }
}
