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

/// An `f64` field that survives a JSON round trip bit for bit
/// (`#[serde(with = "crate::json_file::exact_f64")]`): serde_json's
/// default number parser may be one ulp off, so the value is written as
/// the shortest decimal string that reads back to it and parsed by Rust's
/// correctly rounded parser; a plain JSON number (older files) is read too.
pub mod exact_f64 {
    use serde::{de, Deserializer, Serializer};

    /// `v` as its shortest round-trip decimal string.
    pub fn serialize<S: Serializer>(v: &f64, s: S) -> Result<S::Ok, S::Error> {
        s.serialize_str(&format!("{v:?}"))
    }

    /// A string (as written above) or a number.
    pub fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<f64, D::Error> {
        struct Exact;
        impl de::Visitor<'_> for Exact {
            type Value = f64;
            fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
                f.write_str("a number or a decimal string")
            }
            fn visit_str<E: de::Error>(self, v: &str) -> Result<f64, E> {
                v.parse()
                    .map_err(|_| E::custom(format!("`{v}` is not a number")))
            }
            fn visit_f64<E: de::Error>(self, v: f64) -> Result<f64, E> {
                Ok(v)
            }
            fn visit_i64<E: de::Error>(self, v: i64) -> Result<f64, E> {
                Ok(v as f64)
            }
            fn visit_u64<E: de::Error>(self, v: u64) -> Result<f64, E> {
                Ok(v as f64)
            }
        }
        d.deserialize_any(Exact)
    }
}
