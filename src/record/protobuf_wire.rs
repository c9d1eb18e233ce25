//! Protobuf's wire format, written by hand (Burn has no ONNX writer and
//! pronk takes no protobuf dependency): varints, length-delimited fields
//! and fixed-width numbers, the kinds that ONNX models and Foxglove's
//! messages use. See protobuf's "Encoding" guide for the format.

/// Protobuf wire types.
const VARINT: u32 = 0;
const FIXED64: u32 = 1;
const LEN: u32 = 2;
const FIXED32: u32 = 5;

/// One protobuf message being written: its encoded bytes so far.
#[derive(Default, Clone, Debug)]
pub struct Message(pub Vec<u8>);

impl Message {
    fn varint(&mut self, mut v: u64) {
        loop {
            let byte = (v & 0x7f) as u8;
            v >>= 7;
            if v == 0 {
                self.0.push(byte);
                return;
            }
            self.0.push(byte | 0x80);
        }
    }
    fn key(&mut self, field: u32, wire: u32) {
        self.varint(((field << 3) | wire) as u64);
    }
    /// An `int32`/`int64`/`uint32`/enum/`bool` field (a negative value as
    /// protobuf writes it: ten bytes, two's complement).
    pub fn int(&mut self, field: u32, v: i64) -> &mut Self {
        self.key(field, VARINT);
        self.varint(v as u64);
        self
    }
    /// A `bool` field.
    pub fn bool(&mut self, field: u32, v: bool) -> &mut Self {
        self.int(field, v as i64)
    }
    /// A `bytes` field.
    pub fn bytes(&mut self, field: u32, b: &[u8]) -> &mut Self {
        self.key(field, LEN);
        self.varint(b.len() as u64);
        self.0.extend_from_slice(b);
        self
    }
    /// A `string` field.
    pub fn string(&mut self, field: u32, s: &str) -> &mut Self {
        self.bytes(field, s.as_bytes())
    }
    /// An embedded message field (one entry of a repeated one).
    pub fn message(&mut self, field: u32, m: Message) -> &mut Self {
        self.bytes(field, &m.0)
    }
    /// A `float` field.
    pub fn float(&mut self, field: u32, v: f32) -> &mut Self {
        self.key(field, FIXED32);
        self.0.extend_from_slice(&v.to_le_bytes());
        self
    }
    /// A `fixed32` field.
    pub fn fixed32(&mut self, field: u32, v: u32) -> &mut Self {
        self.key(field, FIXED32);
        self.0.extend_from_slice(&v.to_le_bytes());
        self
    }
    /// A `double` field.
    pub fn double(&mut self, field: u32, v: f64) -> &mut Self {
        self.key(field, FIXED64);
        self.0.extend_from_slice(&v.to_le_bytes());
        self
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Bytes from protobuf's encoding guide: field 1 = 150 is `08 96 01`;
    /// field 2 = "testing" is `12 07 74 65 73 74 69 6e 67`.
    #[test]
    fn matches_the_encoding_guide() {
        let mut m = Message::default();
        m.int(1, 150).string(2, "testing");
        assert_eq!(
            m.0,
            [0x08, 0x96, 0x01, 0x12, 0x07, 0x74, 0x65, 0x73, 0x74, 0x69, 0x6e, 0x67]
        );
        let mut d = Message::default();
        d.double(3, 1.0).bool(4, true);
        assert_eq!(d.0, [0x19, 0, 0, 0, 0, 0, 0, 0xf0, 0x3f, 0x20, 0x01]);
    }
}
