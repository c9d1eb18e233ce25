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

/// x86_64 builds target x86-64-v3 (`.cargo/config.toml`); on a CPU
/// without AVX2 and FMA the program would die of an illegal instruction at
/// its first SIMD loop, so it says what to do instead. Called first in
/// `main`.
fn cpu_runs_this_build() -> Result<(), String> {
    #[cfg(all(target_arch = "x86_64", target_feature = "avx2"))]
    if !(std::arch::is_x86_feature_detected!("avx2") && std::arch::is_x86_feature_detected!("fma"))
    {
        return Err(
            "this pronk was built for x86-64-v3 (AVX2 and FMA), which this CPU lacks; \
                    rebuild it for the x86-64 baseline: RUSTFLAGS=\"-C target-cpu=x86-64\" \
                    cargo build --release"
                .into(),
        );
    }
    Ok(())
}

fn main() -> ExitCode {
    if let Err(e) = cpu_runs_this_build() {
        eprintln!("error: {e}");
        return ExitCode::FAILURE;
    }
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
