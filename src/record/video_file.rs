//! Where rendered frames go, chosen by the path given to `--video`:
//! `FILE.gif` an animated GIF (no dependency), `FILE.mp4` / `.webm` /
//! `.mkv` a video encoded by `ffmpeg` (which must be on `PATH`), and a
//! path without an extension a new directory of PNG frames
//! `frame_00000.png`, ….

use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};
use std::process::{Child, ChildStdin, Command, Stdio};

use super::gif_encoder::GifEncoder;
use super::png_encoder::encode_png;
use super::scene_render::Frame;

/// A video being written.
pub enum VideoFile {
    /// An animated GIF.
    Gif(GifEncoder<BufWriter<File>>, PathBuf),
    /// PNG frames in a directory: the directory and frames so far.
    Frames(PathBuf, usize),
    /// Raw RGB frames piped into ffmpeg.
    Ffmpeg(Child, ChildStdin, PathBuf, usize),
}

/// The extensions handed to ffmpeg.
const FFMPEG: [&str; 3] = ["mp4", "webm", "mkv"];

impl VideoFile {
    /// Start a video of `width` × `height` frames at `fps` frames per
    /// second at `path`, which must not exist.
    pub fn create(path: &Path, width: u32, height: u32, fps: u32) -> Result<Self, String> {
        crate::json_file::check_target(path)?;
        let shown = path.display();
        let ext = path.extension().map(|e| e.to_string_lossy().to_lowercase());
        match ext.as_deref() {
            Some("gif") => {
                let file =
                    File::create(path).map_err(|e| format!("{shown}: cannot create: {e}"))?;
                let delay = (100.0 / fps as f64).round().max(1.0) as u16;
                let gif = GifEncoder::new(BufWriter::new(file), width, height, delay)
                    .map_err(|e| format!("{shown}: {e}"))?;
                Ok(VideoFile::Gif(gif, path.to_path_buf()))
            }
            Some(e) if FFMPEG.contains(&e) => Self::ffmpeg(path, width, height, fps),
            None => {
                std::fs::create_dir(path).map_err(|e| format!("{shown}: cannot create: {e}"))?;
                Ok(VideoFile::Frames(path.to_path_buf(), 0))
            }
            Some(e) => Err(format!(
                "{shown}: `.{e}` is not a video pronk writes: give FILE.gif, FILE.mp4 \
                 (.webm, .mkv; encoded by ffmpeg) or a new directory for PNG frames"
            )),
        }
    }

    fn ffmpeg(path: &Path, width: u32, height: u32, fps: u32) -> Result<Self, String> {
        let mut child = Command::new("ffmpeg")
            .args(["-loglevel", "error", "-f", "rawvideo", "-pix_fmt", "rgb24"])
            .args(["-s", &format!("{width}x{height}"), "-r", &fps.to_string()])
            .args(["-i", "-", "-pix_fmt", "yuv420p", "-n"])
            .arg(path)
            .stdin(Stdio::piped())
            .stdout(Stdio::null())
            .spawn()
            .map_err(|e| {
                format!(
                    "{}: cannot run ffmpeg ({e}): install it (apt-get install ffmpeg), or give \
                     FILE.gif or a new directory for PNG frames",
                    path.display()
                )
            })?;
        let stdin = child.stdin.take().expect("stdin was piped");
        Ok(VideoFile::Ffmpeg(child, stdin, path.to_path_buf(), 0))
    }

    /// Append one frame.
    pub fn push(&mut self, frame: &Frame) -> Result<(), String> {
        match self {
            VideoFile::Gif(gif, path) => gif
                .push(&frame.rgb)
                .map_err(|e| format!("{}: {e}", path.display())),
            VideoFile::Frames(dir, n) => {
                let p = dir.join(format!("frame_{:05}.png", *n));
                let png = encode_png(&frame.rgb, frame.width as usize, frame.height as usize);
                std::fs::write(&p, png).map_err(|e| format!("{}: {e}", p.display()))?;
                *n += 1;
                Ok(())
            }
            VideoFile::Ffmpeg(_, stdin, path, n) => {
                stdin.write_all(&frame.rgb).map_err(|e| {
                    format!("{}: ffmpeg stopped taking frames: {e}", path.display())
                })?;
                *n += 1;
                Ok(())
            }
        }
    }

    /// Close the video; returns the number of frames written.
    pub fn finish(self) -> Result<usize, String> {
        match self {
            VideoFile::Gif(gif, path) => gif
                .finish()
                .map(|(_, n)| n)
                .map_err(|e| format!("{}: {e}", path.display())),
            VideoFile::Frames(_, n) => Ok(n),
            VideoFile::Ffmpeg(mut child, stdin, path, n) => {
                drop(stdin);
                let status = child.wait().map_err(|e| e.to_string())?;
                if status.success() {
                    Ok(n)
                } else {
                    Err(format!("{}: ffmpeg failed ({status})", path.display()))
                }
            }
        }
    }
}
