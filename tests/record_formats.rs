//! The hand-written output formats read back: TensorBoard event records
//! (lengths, masked CRC-32C, the Event/Summary protocol buffers) and the
//! PNG learning curve (chunk CRCs, header, the stored zlib stream).

use pronk::record::learning_curve_png::{crc32, encode_png, write_learning_curve};
use pronk::record::tensorboard::{crc32c, masked_crc, EventWriter};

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
    // One final stored block: header, LEN, NLEN, then filter byte 0 + row.
    let len = u16::from_le_bytes([idat[3], idat[4]]) as usize;
    assert_eq!(idat[2], 1, "final stored block");
    assert_eq!(len, 2 * (1 + 9));
    let raw = &idat[7..7 + len];
    assert_eq!(&raw[1..10], &px[..9]);
    assert_eq!(&raw[11..20], &px[9..]);
}

#[test]
fn learning_curves_report_their_ranges() {
    let p = std::env::temp_dir().join(format!("pronk_curve_{}.png", std::process::id()));
    let a: Vec<(f64, f64)> = (0..50).map(|i| (i as f64, (i as f64).sqrt())).collect();
    let b: Vec<(f64, f64)> = (0..50).map(|i| (i as f64, 100.0 - i as f64)).collect();
    let r = write_learning_curve(&p, &[a, b]).unwrap();
    assert_eq!(r[0], (0.0, 49f64.sqrt()));
    assert_eq!(r[1], (51.0, 100.0));
    assert!(std::fs::metadata(&p).unwrap().len() > 800 * 480 * 3);
    let _ = std::fs::remove_file(&p);
}
