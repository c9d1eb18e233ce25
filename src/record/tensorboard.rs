//! TensorBoard event files (`events.out.tfevents.*`): length-prefixed
//! records with masked CRC-32C checksums, each an `Event` protocol buffer
//! carrying scalar summaries, encoded by hand.

use std::fs::File;
use std::io::Write;
use std::path::{Path, PathBuf};

/// CRC-32C (Castagnoli), over a 256-entry table.
pub fn crc32c(data: &[u8]) -> u32 {
    static TABLE: std::sync::OnceLock<[u32; 256]> = std::sync::OnceLock::new();
    let t = TABLE.get_or_init(|| {
        let mut t = [0u32; 256];
        for (i, e) in t.iter_mut().enumerate() {
            let mut c = i as u32;
            for _ in 0..8 {
                c = if c & 1 != 0 {
                    0x82F6_3B78 ^ (c >> 1)
                } else {
                    c >> 1
                };
            }
            *e = c;
        }
        t
    });
    !data.iter().fold(!0u32, |c, b| {
        t[((c ^ *b as u32) & 0xFF) as usize] ^ (c >> 8)
    })
}

/// TFRecord's masked checksum.
pub fn masked_crc(data: &[u8]) -> u32 {
    let c = crc32c(data);
    (c.rotate_right(15)).wrapping_add(0xA282_EAD8)
}

fn varint(mut v: u64, out: &mut Vec<u8>) {
    while v >= 0x80 {
        out.push((v as u8) | 0x80);
        v >>= 7;
    }
    out.push(v as u8);
}

fn bytes_field(field: u32, data: &[u8], out: &mut Vec<u8>) {
    varint(((field << 3) | 2) as u64, out);
    varint(data.len() as u64, out);
    out.extend_from_slice(data);
}

/// An `Event` with `wall_time`, `step` and either a file version or a
/// summary of (tag, value) scalars.
fn event(wall_time: f64, step: i64, version: Option<&str>, scalars: &[(String, f32)]) -> Vec<u8> {
    let mut e = vec![0x09];
    e.extend(wall_time.to_le_bytes());
    e.push(0x10);
    varint(step as u64, &mut e);
    if let Some(v) = version {
        bytes_field(3, v.as_bytes(), &mut e);
    }
    if !scalars.is_empty() {
        let mut summary = Vec::new();
        for (tag, v) in scalars {
            let mut value = Vec::new();
            bytes_field(1, tag.as_bytes(), &mut value);
            value.push(0x15);
            value.extend(v.to_le_bytes());
            bytes_field(1, &value, &mut summary);
        }
        bytes_field(5, &summary, &mut e);
    }
    e
}

/// Appends scalar summaries to one event file.
pub struct EventWriter {
    file: File,
    /// The event file.
    pub path: PathBuf,
}

fn now() -> f64 {
    std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .map_or(0.0, |d| d.as_secs_f64())
}

impl EventWriter {
    /// A new event file in `dir` (created if needed).
    pub fn create(dir: &Path) -> Result<Self, String> {
        std::fs::create_dir_all(dir).map_err(|e| format!("{}: {e}", dir.display()))?;
        let t = now();
        let path = dir.join(format!("events.out.tfevents.{}.pronk", t as u64));
        let file = File::create(&path).map_err(|e| format!("{}: {e}", path.display()))?;
        let mut w = Self { file, path };
        w.record(&event(t, 0, Some("brain.Event:2"), &[]))?;
        Ok(w)
    }

    fn record(&mut self, data: &[u8]) -> Result<(), String> {
        let len = (data.len() as u64).to_le_bytes();
        let mut r = len.to_vec();
        r.extend(masked_crc(&len).to_le_bytes());
        r.extend_from_slice(data);
        r.extend(masked_crc(data).to_le_bytes());
        self.file
            .write_all(&r)
            .and_then(|_| self.file.flush())
            .map_err(|e| format!("{}: {e}", self.path.display()))
    }

    /// Write scalars `(tag, value)` at `step`.
    pub fn scalars(&mut self, step: i64, scalars: &[(String, f32)]) -> Result<(), String> {
        self.record(&event(now(), step, None, scalars))
    }
}
