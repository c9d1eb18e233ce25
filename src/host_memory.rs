//! Whether a run's env count fits the memory this machine has free (the
//! CPU path keeps every env in host memory), checked before anything is
//! allocated.

/// Bytes the kernel reports as available for new allocations
/// (`MemAvailable` in `/proc/meminfo`); `None` where that is not readable.
pub fn available_bytes() -> Option<u64> {
    let text = std::fs::read_to_string("/proc/meminfo").ok()?;
    let line = text.lines().find(|l| l.starts_with("MemAvailable:"))?;
    let kib: u64 = line.split_whitespace().nth(1)?.parse().ok()?;
    Some(kib * 1024)
}

/// An error naming the flag and both sizes when `envs` envs of
/// `bytes_per_env` each would not fit in `available` bytes.
pub fn check_fits(
    flag: &str,
    envs: usize,
    bytes_per_env: u64,
    available: Option<u64>,
) -> Result<(), String> {
    let need = (envs as u64).saturating_mul(bytes_per_env);
    match available {
        Some(free) if need > free => Err(format!(
            "{flag} {envs} needs at least {:.1} GB of host memory ({bytes_per_env} B per env), \
             more than the {:.1} GB this machine has available",
            need as f64 / 1e9,
            free as f64 / 1e9
        )),
        _ => Ok(()),
    }
}
