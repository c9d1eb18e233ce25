//! The one meaning of `--json PATH` in every command: a file that must not
//! exist yet (checked before any work, so nothing is lost or overwritten),
//! or `-` (and `--json` alone) for standard output instead of the text form.

use std::path::Path;

/// What `--json` with no value means: standard output.
pub const STDOUT: &str = "-";

/// Whether `--json` asked for standard output.
pub fn is_stdout(path: Option<&Path>) -> bool {
    path.is_some_and(|p| p == Path::new(STDOUT))
}

/// Refuse a `--json` file that already exists or whose directory does not.
pub fn check_target(path: &Path) -> Result<(), String> {
    if path == Path::new(STDOUT) {
        return Ok(());
    }
    if path.exists() {
        return Err(format!(
            "{}: already exists; not overwriting it",
            path.display()
        ));
    }
    // Checked before the work, so that a long run's report is not lost
    // at the end to a missing directory.
    let dir = match path.parent() {
        Some(d) if !d.as_os_str().is_empty() => d,
        _ => Path::new("."),
    };
    if !dir.is_dir() {
        return Err(format!(
            "{}: the directory {} does not exist",
            path.display(),
            dir.display()
        ));
    }
    Ok(())
}

/// Write `value` as pretty JSON to `path`, or print it for `-`.
pub fn write(path: &Path, value: &impl serde::Serialize) -> Result<(), String> {
    let text = serde_json::to_string_pretty(value).expect("a report serialises");
    if path == Path::new(STDOUT) {
        println!("{text}");
        return Ok(());
    }
    check_target(path)?;
    std::fs::write(path, text).map_err(|e| format!("{}: {e}", path.display()))
}
