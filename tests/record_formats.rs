//! The hand-written output formats read back: TensorBoard event records
//! (lengths, masked CRC-32C, the Event/Summary protocol buffers) and the
//! PNG learning curve (chunk CRCs, header, the stored zlib stream).

use pronk::record::bitmap_font::{draw_text, glyph, text_width};
use pronk::record::command_grid_png::{write_command_grid_png, FALLEN};
use pronk::record::command_grid_svg::error_colour;
use pronk::record::learning_curve_png::{write_band_plot, write_learning_curve, Band, COLOURS};
use pronk::record::png_encoder::{crc32, encode_png};
use pronk::record::tensorboard::{crc32c, masked_crc, EventWriter};
use pronk::record::{HeatCell, PlotText};

#[test]
fn checksums_match_their_standard_check_values() {
    assert_eq!(crc32c(b"123456789"), 0xE306_9283);
    assert_eq!(crc32(b"123456789"), 0xCBF4_3926);
}

fn varint(b: &[u8], at: &mut usize) -> u64 {
    let (mut v, mut s) = (0u64, 0);
    loop {
        let x = b[*at];
        *at += 1;
        v |= ((x & 0x7F) as u64) << s;
        s += 7;
        if x < 0x80 {
            return v;
        }
    }
}

/// (tag, value) pairs of a serialized Summary.
fn summary_values(b: &[u8]) -> Vec<(String, f32)> {
    let mut out = Vec::new();
    let mut at = 0;
    while at < b.len() {
        assert_eq!(b[at], 0x0A, "Summary.value");
        at += 1;
        let len = varint(b, &mut at) as usize;
        let v = &b[at..at + len];
        at += len;
        assert_eq!(v[0], 0x0A, "Value.tag");
        let mut p = 1;
        let tl = varint(v, &mut p) as usize;
        let tag = String::from_utf8(v[p..p + tl].to_vec()).unwrap();
        p += tl;
        assert_eq!(v[p], 0x15, "Value.simple_value");
        let x = f32::from_le_bytes(v[p + 1..p + 5].try_into().unwrap());
        out.push((tag, x));
    }
    out
}

#[test]
fn event_files_read_back() {
    let dir = std::env::temp_dir().join(format!("pronk_tb_{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let mut w = EventWriter::create(&dir).unwrap();
    w.scalars(
        7,
        &[("Train/mean_reward".into(), 1.5), ("Loss/kl".into(), -0.25)],
    )
    .unwrap();
    let b = std::fs::read(&w.path).unwrap();
    let mut at = 0;
    let mut events = Vec::new();
    while at < b.len() {
        let len_bytes = &b[at..at + 8];
        let len = u64::from_le_bytes(len_bytes.try_into().unwrap()) as usize;
        assert_eq!(
            u32::from_le_bytes(b[at + 8..at + 12].try_into().unwrap()),
            masked_crc(len_bytes)
        );
        let data = &b[at + 12..at + 12 + len];
        let crc = u32::from_le_bytes(b[at + 12 + len..at + 16 + len].try_into().unwrap());
        assert_eq!(crc, masked_crc(data));
        events.push(data.to_vec());
        at += 16 + len;
    }
    assert_eq!(events.len(), 2);
    assert!(
        events[0].windows(13).any(|w| w == b"brain.Event:2"),
        "file version first"
    );
    let e = &events[1];
    assert_eq!(e[0], 0x09, "wall_time");
    let mut p = 9;
    assert_eq!(e[p], 0x10, "step");
    p += 1;
    assert_eq!(varint(e, &mut p), 7);
    assert_eq!(e[p], 0x2A, "summary");
    p += 1;
    let len = varint(e, &mut p) as usize;
    let vals = summary_values(&e[p..p + len]);
    assert_eq!(
        vals,
        vec![("Train/mean_reward".into(), 1.5), ("Loss/kl".into(), -0.25)]
    );
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn png_chunks_and_pixels_read_back() {
    let px: Vec<u8> = (0..2 * 3 * 3).map(|i| (i * 13) as u8).collect();
    let png = encode_png(&px, 3, 2);
    assert_eq!(&png[..8], &[0x89, b'P', b'N', b'G', 0x0D, 0x0A, 0x1A, 0x0A]);
    let mut at = 8;
    let mut idat = Vec::new();
    let mut kinds = Vec::new();
    while at < png.len() {
        let len = u32::from_be_bytes(png[at..at + 4].try_into().unwrap()) as usize;
        let body = &png[at + 4..at + 8 + len];
        let crc = u32::from_be_bytes(png[at + 8 + len..at + 12 + len].try_into().unwrap());
        assert_eq!(crc, crc32(body), "chunk CRC");
        kinds.push(String::from_utf8(body[..4].to_vec()).unwrap());
        if &body[..4] == b"IHDR" {
            assert_eq!(&body[4..12], &[0, 0, 0, 3, 0, 0, 0, 2], "3 × 2");
            assert_eq!(&body[12..14], &[8, 2], "8-bit RGB");
        }
        if &body[..4] == b"IDAT" {
            idat.extend_from_slice(&body[4..]);
        }
        at += 12 + len;
    }
    assert_eq!(kinds, ["IHDR", "IDAT", "IEND"]);
    // Each row: filter byte 0, then its pixels.
    let raw = inflate_zlib(&idat);
    assert_eq!(raw.len(), 2 * (1 + 9));
    assert_eq!((raw[0], &raw[1..10]), (0, &px[..9]));
    assert_eq!((raw[10], &raw[11..20]), (0, &px[9..]));
}

/// Bits of a deflate stream, least significant first (RFC 1951 §3.1.1).
struct Bits<'a> {
    data: &'a [u8],
    at: usize,
}

impl Bits<'_> {
    fn bit(&mut self) -> u32 {
        let b = (self.data[self.at / 8] >> (self.at % 8)) & 1;
        self.at += 1;
        b as u32
    }
    fn bits(&mut self, n: u32) -> u32 {
        (0..n).map(|k| self.bit() << k).sum()
    }
    /// A Huffman code read most significant bit first.
    fn code(&mut self, n: u32) -> u32 {
        (0..n).fold(0, |c, _| (c << 1) | self.bit())
    }
}

/// A decoder written from RFC 1950/1951 for the tests, independent of
/// pronk's encoder: stored and fixed-Huffman blocks, Adler-32 checked.
fn inflate_zlib(z: &[u8]) -> Vec<u8> {
    assert_eq!(z[0] & 0x0F, 8, "deflate");
    assert_eq!(((z[0] as u16) << 8 | z[1] as u16) % 31, 0, "header check");
    const LEN: [(u32, u32); 29] = [
        (3, 0),
        (4, 0),
        (5, 0),
        (6, 0),
        (7, 0),
        (8, 0),
        (9, 0),
        (10, 0),
        (11, 1),
        (13, 1),
        (15, 1),
        (17, 1),
        (19, 2),
        (23, 2),
        (27, 2),
        (31, 2),
        (35, 3),
        (43, 3),
        (51, 3),
        (59, 3),
        (67, 4),
        (83, 4),
        (99, 4),
        (115, 4),
        (131, 5),
        (163, 5),
        (195, 5),
        (227, 5),
        (258, 0),
    ];
    let mut r = Bits {
        data: &z[2..z.len() - 4],
        at: 0,
    };
    let mut out: Vec<u8> = Vec::new();
    loop {
        let last = r.bit();
        match r.bits(2) {
            0 => {
                r.at = r.at.div_ceil(8) * 8;
                let len = r.bits(16) as usize;
                assert_eq!(r.bits(16) as usize, !len & 0xFFFF, "NLEN");
                let start = r.at / 8;
                out.extend_from_slice(&r.data[start..start + len]);
                r.at += 8 * len;
            }
            1 => loop {
                // Fixed code: 7-bit 256–279, 8-bit 0–143 and 280–287, 9-bit 144–255.
                let mut c = r.code(7);
                let sym = if c <= 0x17 {
                    c + 256
                } else {
                    c = (c << 1) | r.bit();
                    if (0x30..=0xBF).contains(&c) {
                        c - 0x30
                    } else if (0xC0..=0xC7).contains(&c) {
                        c - 0xC0 + 280
                    } else {
                        ((c << 1) | r.bit()) - 0x190 + 144
                    }
                };
                match sym {
                    0..=255 => out.push(sym as u8),
                    256 => break,
                    _ => {
                        let (base, extra) = LEN[(sym - 257) as usize];
                        let len = (base + r.bits(extra)) as usize;
                        let d = r.code(5);
                        let (dbase, dextra) = if d < 4 {
                            (d + 1, 0)
                        } else {
                            let e = (d - 2) / 2;
                            ((2 + (d & 1)) << e | 1, e)
                        };
                        let dist = (dbase + r.bits(dextra)) as usize;
                        for _ in 0..len {
                            out.push(out[out.len() - dist]);
                        }
                    }
                }
            },
            t => panic!("block type {t} (dynamic Huffman) is not written by pronk"),
        }
        if last == 1 {
            break;
        }
    }
    let tail = &z[z.len() - 4..];
    assert_eq!(
        u32::from_be_bytes(tail.try_into().unwrap()),
        pronk::record::deflate::adler32(&out),
        "Adler-32"
    );
    out
}

#[test]
fn deflate_round_trips_and_compresses_repeats() {
    use pronk::record::deflate::{adler32, zlib_compress};
    // Adler-32 of "Wikipedia" (RFC 1950's algorithm; the article's example).
    assert_eq!(adler32(b"Wikipedia"), 0x11E6_0398);
    let mut rng = pronk::rng::Rng::new(7);
    let noise: Vec<u8> = (0..70_000).map(|_| (rng.uniform() * 256.0) as u8).collect();
    let white = vec![255u8; 200_000];
    let mut mixed: Vec<u8> = (0..40_000).map(|i| (i % 251) as u8).collect();
    mixed.extend_from_slice(&noise[..5000]);
    mixed.extend(std::iter::repeat_n(7u8, 1000));
    for (name, data) in [("noise", &noise), ("white", &white), ("mixed", &mixed)] {
        assert_eq!(&inflate_zlib(&zlib_compress(data)), data, "{name}");
    }
    assert!(
        zlib_compress(&white).len() * 100 < white.len(),
        "runs compress"
    );
    assert!(zlib_compress(&[]).len() < 12);
    assert_eq!(inflate_zlib(&zlib_compress(&[])), Vec::<u8>::new());
}

/// The RGB pixels of a PNG written by `encode_png` (one IDAT, rows
/// unfiltered), and its width and height.
fn decode_png(bytes: &[u8]) -> (Vec<u8>, usize, usize) {
    let w = u32::from_be_bytes(bytes[16..20].try_into().unwrap()) as usize;
    let h = u32::from_be_bytes(bytes[20..24].try_into().unwrap()) as usize;
    let idat_len = u32::from_be_bytes(bytes[33..37].try_into().unwrap()) as usize;
    let raw = inflate_zlib(&bytes[41..41 + idat_len]);
    assert_eq!(raw.len(), h * (1 + 3 * w));
    let rgb = raw
        .chunks(1 + 3 * w)
        .flat_map(|row| row[1..].to_vec())
        .collect();
    (rgb, w, h)
}

/// Pixels of colour `c` in columns `x0..x1` of an RGB image `w` wide.
fn count(rgb: &[u8], w: usize, (x0, x1): (usize, usize), c: [u8; 3]) -> usize {
    rgb.chunks(3)
        .enumerate()
        .filter(|(i, p)| (x0..x1).contains(&(i % w)) && **p == c)
        .count()
}

#[test]
fn glyphs_draw_their_rows_at_scale() {
    // '7' is "### ..# .#. .#. .#.": 3 + 1 + 1 + 1 + 1 lit font pixels.
    let g = glyph('7');
    assert_eq!(g, [0b111, 0b001, 0b010, 0b010, 0b010]);
    assert_eq!(glyph('a'), glyph('A'));
    assert_eq!(glyph('~'), glyph('?'));
    let mut lit = Vec::new();
    draw_text("7", 10, 20, 2, false, |x, y| lit.push((x, y)));
    assert_eq!(lit.len(), 7 * 4);
    let (xs, ys): (Vec<i64>, Vec<i64>) = lit.iter().copied().unzip();
    assert_eq!(
        (*xs.iter().min().unwrap(), *xs.iter().max().unwrap()),
        (10, 15)
    );
    assert_eq!(
        (*ys.iter().min().unwrap(), *ys.iter().max().unwrap()),
        (20, 29)
    );
    // Two glyphs: 3 + 1 + 3 font pixels wide.
    assert_eq!(text_width("77", 2), 14);
    let mut up = Vec::new();
    draw_text("7", 0, 100, 1, true, |x, y| up.push((x, y)));
    // Rotated a quarter turn: the top row (three lit) becomes the left column.
    assert_eq!(up.iter().filter(|p| p.0 == 0).count(), 3);
    assert!(up.iter().all(|p| (98..=100).contains(&p.1)));
}

#[test]
fn learning_curves_report_their_ranges_and_letter_both_axes() {
    let p = std::env::temp_dir().join(format!("pronk_curve_{}.png", std::process::id()));
    let a: Vec<(f64, f64)> = (0..50).map(|i| (i as f64, (i as f64).sqrt())).collect();
    let b: Vec<(f64, f64)> = (0..50).map(|i| (i as f64, 100.0 - i as f64)).collect();
    let r = write_learning_curve(&p, "run", "iteration", ("sqrt", &a), ("line", &b)).unwrap();
    assert_eq!(r[0], (0.0, 49f64.sqrt()));
    assert_eq!(r[1], (51.0, 100.0));
    let (rgb, w, h) = decode_png(&std::fs::read(&p).unwrap());
    assert_eq!((w, h), (776, 480));
    // Left margin: blue tick labels and axis label; right margin: red ones.
    assert!(count(&rgb, w, (0, 80), COLOURS[0]) > 200);
    assert_eq!(count(&rgb, w, (0, 80), COLOURS[1]), 0);
    assert!(count(&rgb, w, (w - 80, w), COLOURS[1]) > 200);
    assert_eq!(count(&rgb, w, (w - 80, w), COLOURS[0]), 0);
    // Both curves inside the plot area.
    assert!(count(&rgb, w, (88, 688), COLOURS[0]) > 600);
    assert!(count(&rgb, w, (88, 688), COLOURS[1]) > 600);
    let _ = std::fs::remove_file(&p);
}

#[test]
fn band_plots_have_labelled_axes_and_a_legend_entry_per_band() {
    let p = std::env::temp_dir().join(format!("pronk_bands_{}.png", std::process::id()));
    let x: Vec<f64> = (0..20).map(|i| i as f64 * 1e5).collect();
    let band = |k: f64| Band {
        x: x.clone(),
        mean: x.iter().map(|v| k * v / 1e5).collect(),
        lo: x.iter().map(|v| k * v / 1e5 - 1.0).collect(),
        hi: x.iter().map(|v| k * v / 1e5 + 1.0).collect(),
    };
    let labels = [
        "a (3 seeds)".to_string(),
        "bbbbbbbbbbbbbbbbbbbbbbbbb".to_string(),
    ];
    let text = PlotText {
        title: "t",
        x_label: "env steps",
        y_label: "mean return",
        labels: &labels,
    };
    let (xr, yr) = write_band_plot(&p, &[band(1.0), band(2.0)], &text).unwrap();
    assert_eq!(xr, (0.0, 1.9e6));
    assert_eq!(yr, (-1.0, 39.0));
    let (rgb, w, _) = decode_png(&std::fs::read(&p).unwrap());
    // The margin grows to hold the longest label (25 glyphs, 8 px each).
    assert!(w >= 88 + 600 + 16 + 30 + 25 * 8 - 2);
    let legend = (688, w);
    assert!(count(&rgb, w, legend, COLOURS[0]) >= 66);
    assert!(count(&rgb, w, legend, COLOURS[1]) >= 66);
    // Tick labels in black left of the plot area.
    assert!(count(&rgb, w, (0, 88), [0, 0, 0]) > 300);
    let _ = std::fs::remove_file(&p);
}

#[test]
fn heatmap_png_colours_each_cell_by_its_error() {
    let p = std::env::temp_dir().join(format!("pronk_heat_{}.png", std::process::id()));
    // 3 v_x columns × 2 ω_z rows, given out of order; one cell fell.
    let cell = |vx, wz, error| HeatCell {
        vx,
        wz,
        error,
        note: String::new(),
    };
    let cells = [
        cell(1.0, 0.5, Some(0.9)),
        cell(0.0, -0.5, Some(0.0)),
        cell(0.5, -0.5, Some(0.25)),
        cell(1.0, -0.5, None),
        cell(0.0, 0.5, Some(0.5)),
        cell(0.5, 0.5, Some(2.0)),
    ];
    write_command_grid_png(&p, &cells, 0.5, "grid").unwrap();
    let (rgb, w, h) = decode_png(&std::fs::read(&p).unwrap());
    assert!(h >= 56 + 2 * 48 + 64);
    let at = |x: usize, y: usize| -> [u8; 3] {
        let i = 3 * (y * w + x);
        [rgb[i], rgb[i + 1], rgb[i + 2]]
    };
    // Cell (col, row) spans x 96 + 48 col, y 56 + 48 (1 − row), row 0 the
    // lowest ω_z; sample near a corner, off the fallen cell's cross.
    let px = |col: usize, row: usize| at(96 + 48 * col + 10, 56 + 48 * (1 - row) + 4);
    assert_eq!(px(0, 0), error_colour(0.0));
    assert_eq!(px(1, 0), error_colour(0.25));
    assert_eq!(px(2, 0), FALLEN);
    assert_eq!(px(0, 1), error_colour(0.5));
    assert_eq!(
        px(1, 1),
        error_colour(1.0),
        "errors past the bar's end clamp"
    );
    assert_eq!(px(2, 1), error_colour(0.9));
    // The fallen cell's cross: its centre is white.
    assert_eq!(at(96 + 48 * 2 + 24, 56 + 48 + 24), [255, 255, 255]);
    // Tick labels and axis titles in black in the left margin.
    assert!(count(&rgb, w, (0, 96), [0, 0, 0]) > 200);
    let _ = std::fs::remove_file(&p);
}
