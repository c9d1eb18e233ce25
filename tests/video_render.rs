//! Videos: the GIF encoder's LZW stream decodes (by GIF's rules, written
//! out here) to the frames given and its palette is near every colour; the
//! off-screen renderer draws a sphere where the camera projects it (on
//! lavapipe); `pronk play --video` writes one frame per 1/fps of
//! simulation time with the robot's base at the centre of its tile, where
//! the following camera puts it, and refuses what it cannot write; an MP4
//! through ffmpeg reads back (ffprobe, decoded frames) as the same video.

mod common;

use common::pronk;
use glam::Vec3;
use pronk::record::gif_encoder::{index, lzw, palette};
use pronk::record::scene_mesh::{self, Camera, SPHERE_RGB};
use pronk::record::SceneRenderer;
use pronk::rng::Rng;
use pronk::terrain::Heightfield;

use std::path::PathBuf;

fn scratch(name: &str) -> PathBuf {
    let p = std::env::temp_dir().join(format!("pronk_video_{}_{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&p);
    let _ = std::fs::remove_file(&p);
    p
}

/// GIF's LZW decoding with an 8-bit minimum code size: codes are read
/// LSB first, the table grows by one entry per code after the first, and
/// codes widen when the table reaches 2^width entries (up to 12 bits).
fn unlzw(bytes: &[u8]) -> Vec<u8> {
    let (clear, end) = (256usize, 257usize);
    let fresh = || {
        (0..256)
            .map(|i| vec![i as u8])
            .chain([vec![], vec![]])
            .collect::<Vec<_>>()
    };
    let mut table: Vec<Vec<u8>> = fresh();
    let (mut width, mut pos) = (9u32, 0usize);
    let mut prev: Option<usize> = None;
    let mut out = Vec::new();
    loop {
        let mut code = 0usize;
        for b in 0..width as usize {
            let bit = pos + b;
            code |= ((bytes[bit / 8] >> (bit % 8)) as usize & 1) << b;
        }
        pos += width as usize;
        if code == clear {
            table = fresh();
            width = 9;
            prev = None;
            continue;
        }
        if code == end {
            return out;
        }
        let entry = match prev {
            None => table[code].clone(),
            Some(p) => {
                let entry = if code < table.len() {
                    table[code].clone()
                } else {
                    assert_eq!(code, table.len(), "a code past the table");
                    let mut e = table[p].clone();
                    e.push(table[p][0]);
                    e
                };
                if table.len() < 4096 {
                    let mut new = table[p].clone();
                    new.push(entry[0]);
                    table.push(new);
                    if table.len() == 1 << width && width < 12 {
                        width += 1;
                    }
                }
                entry
            }
        };
        out.extend_from_slice(&entry);
        prev = Some(code);
    }
}

/// A GIF's frames as palette indices (global palette, full-size frames).
fn gif_frames(bytes: &[u8]) -> (u32, u32, Vec<Vec<u8>>) {
    assert_eq!(&bytes[..6], b"GIF89a");
    let w = u16::from_le_bytes([bytes[6], bytes[7]]) as u32;
    let h = u16::from_le_bytes([bytes[8], bytes[9]]) as u32;
    let mut i = 13 + 768;
    let mut frames = Vec::new();
    loop {
        match bytes[i] {
            0x21 => {
                i += 2;
                while bytes[i] != 0 {
                    i += 1 + bytes[i] as usize;
                }
                i += 1;
            }
            0x2C => {
                i += 10;
                assert_eq!(bytes[i], 8, "minimum code size");
                i += 1;
                let mut data = Vec::new();
                while bytes[i] != 0 {
                    let n = bytes[i] as usize;
                    data.extend_from_slice(&bytes[i + 1..i + 1 + n]);
                    i += 1 + n;
                }
                i += 1;
                frames.push(unlzw(&data));
            }
            0x3B => return (w, h, frames),
            b => panic!("unexpected GIF block {b:#x} at {i}"),
        }
    }
}

#[test]
fn lzw_streams_decode_to_what_was_encoded() {
    let mut rng = Rng::new(5);
    let cases: Vec<Vec<u8>> = vec![
        vec![],
        vec![7],
        vec![0; 100_000],
        (0..50_000).map(|_| (rng.next_u64() % 256) as u8).collect(),
        (0..200_000).map(|_| (rng.next_u64() % 3) as u8).collect(),
        (0..120_000u32).map(|i| ((i / 37) % 11) as u8).collect(),
    ];
    for c in &cases {
        assert_eq!(&unlzw(&lzw(c)), c, "a stream of {} indices", c.len());
    }
    // Every length around the table's growth points.
    for n in 250..600 {
        let c: Vec<u8> = (0..n).map(|_| (rng.next_u64() % 256) as u8).collect();
        assert_eq!(unlzw(&lzw(&c)), c, "length {n}");
    }
}

#[test]
fn the_palette_is_near_every_colour_and_exact_on_greys() {
    let p = palette();
    assert_eq!(p.len(), 256);
    let mut rng = Rng::new(9);
    for _ in 0..20_000 {
        let c: Vec<u8> = (0..3).map(|_| (rng.next_u64() % 256) as u8).collect();
        let e = p[index(&c) as usize];
        for k in 0..3 {
            // Half a cube step (25.5), or a grey's spread of 12 plus its step.
            assert!((e[k] as i32 - c[k] as i32).abs() <= 26, "{c:?} → {e:?}");
        }
    }
    for v in 0..=255u8 {
        let e = p[index(&[v, v, v]) as usize];
        assert!(e[0] == e[1] && e[1] == e[2], "grey {v} → {e:?}");
        assert!((e[0] as i32 - v as i32).abs() <= 3, "grey {v} → {e:?}");
    }
}

/// A renderer, or `None` with a notice where no Vulkan adapter exists
/// (with `PRONK_REQUIRE_GPU=1` that fails the test).
fn renderer(tiles: usize) -> Option<SceneRenderer> {
    let terrain = scene_mesh::terrain(&Heightfield::flat());
    match SceneRenderer::new([320, 240], tiles, &terrain) {
        Ok(r) => Some(r),
        Err(e) if std::env::var("PRONK_REQUIRE_GPU").as_deref() == Ok("1") => {
            panic!("PRONK_REQUIRE_GPU=1 but video cannot render: {e}")
        }
        Err(e) => {
            println!("NOTICE: skipping the render check: {e}");
            None
        }
    }
}

/// Whether an RGB pixel is the sphere's orange (shaded).
fn orange(px: &[u8]) -> bool {
    px[0] as i32 > px[1] as i32 + 30 && px[0] as i32 > px[2] as i32 + 60
}

/// Whether an RGB pixel is the links' blue (shaded).
fn blue(px: &[u8]) -> bool {
    px[2] as i32 > px[0] as i32 + 50 && px[2] as i32 > px[1] as i32 + 30
}

#[test]
fn a_sphere_is_drawn_where_the_camera_projects_it() {
    let Some(r) = renderer(2) else { return };
    assert_eq!(r.size(), [640, 240]);
    let camera = Camera {
        eye: Vec3::new(-2.0, -1.5, 1.2),
        target: Vec3::new(0.0, 0.0, 0.3),
        fov_y: 50f32.to_radians(),
        aspect: 320.0 / 240.0,
    };
    for centre in [Vec3::new(0.0, 0.0, 0.3), Vec3::new(0.4, -0.3, 0.5)] {
        let radius = 0.1;
        let mut mesh = Vec::new();
        scene_mesh::sphere(&mut mesh, centre, radius, SPHERE_RGB);
        // Tile 0 sees only the terrain, tile 1 the sphere.
        let frame = r.render(&[(camera, Vec::new()), (camera, mesh)]).unwrap();
        let (mut n0, mut n1, mut sx, mut sy) = (0, 0, 0.0, 0.0);
        for y in 0..240usize {
            for x in 0..640usize {
                let i = 3 * (y * 640 + x);
                if orange(&frame.rgb[i..i + 3]) {
                    if x < 320 {
                        n0 += 1;
                    } else {
                        n1 += 1;
                        sx += (x - 320) as f64 + 0.5;
                        sy += y as f64 + 0.5;
                    }
                }
            }
        }
        assert_eq!(n0, 0, "the sphere only in its own tile");
        let [px, py] = camera.project(centre, 320.0, 240.0).unwrap();
        let (cx, cy) = (sx / n1 as f64, sy / n1 as f64);
        // The projected disc's radius, from the distance to the eye (a
        // sphere's outline is a near-circle this close to the view axis).
        let d = (centre - camera.eye).length();
        let focal = 120.0 / (camera.fov_y / 2.0).tan();
        let disc = focal * radius / (d * d - radius * radius).sqrt();
        let area = std::f32::consts::PI * disc * disc;
        assert!(
            (cx - px as f64).abs() < 1.0 && (cy - py as f64).abs() < 1.0,
            "centroid ({cx:.1}, {cy:.1}) vs projection ({px:.1}, {py:.1})"
        );
        assert!(
            ((n1 as f32) / area - 1.0).abs() < 0.15,
            "{n1} pixels vs a projected disc of {area:.0}"
        );
    }
}

/// A one-iteration run to play (a tiny A1 policy).
fn tiny_run() -> PathBuf {
    let cfg = scratch("tiny.toml");
    std::fs::write(
        &cfg,
        "robot = \"a1\"\nnum_envs = 8\nseed = 1\n[ppo]\nnum_steps_per_env = 4\n\
         actor_hidden_dims = [16]\ncritic_hidden_dims = [16]\n[runner]\nmax_iterations = 1\n",
    )
    .unwrap();
    let run = scratch("tiny_run");
    let (code, _, err) = pronk(&[
        "train",
        "--device",
        "cpu",
        "--quiet",
        "--config",
        cfg.to_str().unwrap(),
        "--run-dir",
        run.to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{err}");
    run
}

#[test]
fn play_video_shows_each_robot_at_the_centre_of_its_tile() {
    if renderer(1).is_none() {
        return;
    }
    let run = tiny_run();
    let r = run.to_str().unwrap();
    let gif = scratch("play.gif");
    let play = [
        "play",
        "--run",
        r,
        "--device",
        "cpu",
        "--seconds",
        "1",
        "--speeds",
        "0,0.5",
    ];
    let (code, _, err) = pronk(&[&play[..], &["--video", gif.to_str().unwrap()]].concat());
    assert_eq!(code, 0, "{err}");
    assert!(err.contains("video: 25 frames of 2 envs"), "{err}");
    let (w, h, frames) = gif_frames(&std::fs::read(&gif).unwrap());
    assert_eq!((w, h), (640, 240), "two tiles side by side");
    assert_eq!(frames.len(), 25, "1 s at 25 frames per second");
    let p = palette();
    for (k, f) in frames.iter().enumerate() {
        assert_eq!(f.len(), (w * h) as usize);
        for tile in 0..2 {
            // The camera looks at the base, which sits inside the body box:
            // the pixels around the tile's centre are the body's blue.
            let (cx, cy) = (tile as i32 * 320 + 160, 120i32);
            let hits = (-2i32..=2)
                .flat_map(|dy| (-2..=2).map(move |dx| (dx, dy)))
                .filter(|(dx, dy)| {
                    let i = ((cy + dy) as u32 * w + (cx + dx) as u32) as usize;
                    blue(&p[f[i] as usize])
                })
                .count();
            assert!(
                hits >= 20,
                "frame {k}, tile {tile}: {hits} of 25 centre pixels blue"
            );
            let robot = (0..240)
                .flat_map(|y| (0..320).map(move |x| (x, y)))
                .filter(|(x, y)| {
                    let c = p[f[(y * w + tile * 320 + x) as usize] as usize];
                    orange(&c) || blue(&c)
                })
                .count();
            assert!(robot > 1000, "frame {k}, tile {tile}: {robot} robot pixels");
        }
    }
    // PNG frames in a new directory; refusals write nothing.
    let dir = scratch("frames");
    let (code, _, err) = pronk(
        &[
            &play[..],
            &["--video", dir.to_str().unwrap(), "--record-envs", "1"],
        ]
        .concat(),
    );
    assert_eq!(code, 0, "{err}");
    assert_eq!(std::fs::read_dir(&dir).unwrap().count(), 25);
    let png = std::fs::read(dir.join("frame_00024.png")).unwrap();
    assert_eq!(&png[1..4], b"PNG");
    assert_eq!(u32::from_be_bytes(png[16..20].try_into().unwrap()), 320);
    let avi = scratch("play.avi");
    for (args, says) in [
        (
            vec!["--video", avi.to_str().unwrap()],
            "not a video pronk writes",
        ),
        (vec!["--video", gif.to_str().unwrap()], "already exists"),
        (vec!["--record-envs", "1"], "--record-envs chooses"),
        (
            vec!["--video", avi.to_str().unwrap(), "--record-envs", "5"],
            "there is no env 5",
        ),
    ] {
        let (code, _, err) = pronk(&[&play[..], &args].concat());
        assert_eq!(code, 1, "{args:?}: {err}");
        assert!(err.contains(says), "{args:?}: {err}");
    }
    assert!(!avi.exists(), "nothing written for a refused video");
}

/// Whether `ffmpeg` and `ffprobe` run here; with `PRONK_REQUIRE_FFMPEG=1`
/// (CI installs Debian's ffmpeg) a missing one fails instead of skipping.
fn has_ffmpeg() -> bool {
    let runs = |p: &str| {
        std::process::Command::new(p)
            .arg("-version")
            .output()
            .is_ok_and(|o| o.status.success())
    };
    let found = runs("ffmpeg") && runs("ffprobe");
    if !found && std::env::var("PRONK_REQUIRE_FFMPEG").as_deref() == Ok("1") {
        panic!("PRONK_REQUIRE_FFMPEG=1 but ffmpeg/ffprobe do not run");
    }
    if !found {
        println!("NOTICE: skipping the MP4 check: no ffmpeg on PATH");
    }
    found
}

/// `pronk play --video FILE.mp4` pipes its frames through ffmpeg: ffprobe
/// reads an H.264 stream of 25 frames of 640 × 240 for 1 s of two envs,
/// and decoded back every frame has the body's blue at each tile's centre
/// (at least 15 of the 25 centre pixels: the encoding is lossy); an
/// existing file is not overwritten.
#[test]
fn play_video_writes_an_mp4_through_ffmpeg() {
    if renderer(1).is_none() || !has_ffmpeg() {
        return;
    }
    let run = tiny_run();
    let mp4 = scratch("play.mp4");
    let play = [
        "play",
        "--run",
        run.to_str().unwrap(),
        "--device",
        "cpu",
        "--seconds",
        "1",
        "--speeds",
        "0,0.5",
        "--video",
        mp4.to_str().unwrap(),
    ];
    let (code, _, err) = pronk(&play);
    assert_eq!(code, 0, "{err}");
    assert!(err.contains("video: 25 frames of 2 envs"), "{err}");
    let probe = std::process::Command::new("ffprobe")
        .args(["-v", "error", "-count_frames", "-select_streams", "v:0"])
        .args([
            "-show_entries",
            "stream=codec_name,width,height,nb_read_frames",
        ])
        .args(["-of", "csv=p=0"])
        .arg(&mp4)
        .output()
        .unwrap();
    let info = String::from_utf8_lossy(&probe.stdout).trim().to_string();
    assert_eq!(info, "h264,640,240,25", "ffprobe: {info}");
    let decoded = std::process::Command::new("ffmpeg")
        .args(["-v", "error", "-i"])
        .arg(&mp4)
        .args(["-f", "rawvideo", "-pix_fmt", "rgb24", "-"])
        .output()
        .unwrap();
    let (w, h) = (640usize, 240usize);
    assert_eq!(decoded.stdout.len(), 25 * w * h * 3, "25 RGB frames");
    for (k, f) in decoded.stdout.chunks(w * h * 3).enumerate() {
        for tile in 0..2 {
            let (cx, cy) = (tile * 320 + 160, 120);
            let hits = (cy - 2..=cy + 2)
                .flat_map(|y| (cx - 2..=cx + 2).map(move |x| (x, y)))
                .filter(|(x, y)| blue(&f[(y * w + x) * 3..(y * w + x) * 3 + 3]))
                .count();
            assert!(hits >= 15, "frame {k}, tile {tile}: {hits} of 25 blue");
        }
    }
    let before = std::fs::read(&mp4).unwrap();
    let (code, _, err) = pronk(&play);
    assert_eq!(code, 1, "{err}");
    assert!(err.contains("already exists"), "{err}");
    assert_eq!(std::fs::read(&mp4).unwrap(), before, "not overwritten");
}
