//! PNG encoding with no compression library: RGB, 8 bits per channel, one
//! IDAT of [`zlib_compress`]'s stream (rows unfiltered).

use super::deflate::zlib_compress;

/// CRC-32 (IEEE), as PNG chunks use it.
pub fn crc32(data: &[u8]) -> u32 {
    let mut c = !0u32;
    for b in data {
        c ^= *b as u32;
        for _ in 0..8 {
            c = if c & 1 != 0 {
                0xEDB8_8320 ^ (c >> 1)
            } else {
                c >> 1
            };
        }
    }
    !c
}

fn chunk(kind: &[u8; 4], data: &[u8], out: &mut Vec<u8>) {
    out.extend((data.len() as u32).to_be_bytes());
    let mut body = kind.to_vec();
    body.extend_from_slice(data);
    out.extend_from_slice(&body);
    out.extend(crc32(&body).to_be_bytes());
}

/// Encode an RGB image `[H][W][3]` as PNG bytes.
pub fn encode_png(pixels: &[u8], width: usize, height: usize) -> Vec<u8> {
    let mut out = vec![0x89, b'P', b'N', b'G', 0x0D, 0x0A, 0x1A, 0x0A];
    let mut ihdr = (width as u32).to_be_bytes().to_vec();
    ihdr.extend((height as u32).to_be_bytes());
    ihdr.extend([8, 2, 0, 0, 0]);
    chunk(b"IHDR", &ihdr, &mut out);
    let mut raw = Vec::with_capacity(height * (1 + 3 * width));
    for row in pixels.chunks(3 * width) {
        raw.push(0);
        raw.extend_from_slice(row);
    }
    chunk(b"IDAT", &zlib_compress(&raw), &mut out);
    chunk(b"IEND", &[], &mut out);
    out
}
