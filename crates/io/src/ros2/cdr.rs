//! A little-endian CDR (OMG CDR, XCDR1 plain) writer: what ROS 2's `rmw` puts on the wire and
//! rosbag2 stores, for the few fixed message layouts of [`super::msgs`].
//!
//! Written here rather than taken from a crate (docs/ros2.md, "CDR"): the messages are six fixed
//! layouts of `int32`, `uint32`, `float64`, strings and sequences, so the whole encoder is the
//! alignment rule and three primitives; it writes into one reused buffer (no allocation per
//! message, which a serde encoder of owned message structs would need); and its correctness is
//! checked by independent decoders (rosbags and mcap-ros2-support in the Python tests, the
//! ROS 2 definitions of each type), not by a second copy of itself.
//!
//! The layout: a 4-byte encapsulation header `00 01 00 00` (CDR_LE), then the fields in order,
//! each primitive aligned to its own size counted from the end of the header; a string is a
//! `uint32` length counting its NUL, its bytes and the NUL; a sequence a `uint32` count and its
//! elements; a fixed array its elements alone.

/// One message being encoded.
pub struct Cdr<'a> {
    buf: &'a mut Vec<u8>,
}

/// The encapsulation header of little-endian plain CDR.
pub const CDR_LE: [u8; 4] = [0x00, 0x01, 0x00, 0x00];

impl<'a> Cdr<'a> {
    /// Start a message in `buf` (cleared): the encapsulation header.
    pub fn new(buf: &'a mut Vec<u8>) -> Self {
        buf.clear();
        buf.extend_from_slice(&CDR_LE);
        Self { buf }
    }

    fn align(&mut self, n: usize) {
        let pos = self.buf.len() - CDR_LE.len();
        let pad = (n - pos % n) % n;
        self.buf.resize(self.buf.len() + pad, 0);
    }

    /// `int32`.
    pub fn i32(&mut self, v: i32) -> &mut Self {
        self.align(4);
        self.buf.extend_from_slice(&v.to_le_bytes());
        self
    }

    /// `uint32` (also a sequence's length).
    pub fn u32(&mut self, v: u32) -> &mut Self {
        self.align(4);
        self.buf.extend_from_slice(&v.to_le_bytes());
        self
    }

    /// `float64`.
    pub fn f64(&mut self, v: f64) -> &mut Self {
        self.align(8);
        self.buf.extend_from_slice(&v.to_le_bytes());
        self
    }

    /// `float64[N]` (a fixed array: no length) or the elements of a `float64[]`.
    pub fn f64s(&mut self, vs: &[f64]) -> &mut Self {
        for &v in vs {
            self.f64(v);
        }
        self
    }

    /// `float64[]`: the count, then the elements.
    pub fn f64_seq(&mut self, vs: impl ExactSizeIterator<Item = f64>) -> &mut Self {
        self.u32(vs.len() as u32);
        for v in vs {
            self.f64(v);
        }
        self
    }

    /// `string`: length with the NUL, bytes, NUL.
    pub fn string(&mut self, s: &str) -> &mut Self {
        self.u32(s.len() as u32 + 1);
        self.buf.extend_from_slice(s.as_bytes());
        self.buf.push(0);
        self
    }

    /// `string[]`.
    pub fn string_seq<'s>(&mut self, ss: impl ExactSizeIterator<Item = &'s str>) -> &mut Self {
        self.u32(ss.len() as u32);
        for s in ss {
            self.string(s);
        }
        self
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The alignment counts from the end of the header: a string of 2 bytes (4 + 3 = 7 bytes)
    /// then a float64 needs 1 byte of padding (offset 8), not 5.
    #[test]
    fn alignment_counts_from_the_end_of_the_encapsulation_header() {
        let mut buf = Vec::new();
        Cdr::new(&mut buf).string("ab").f64(1.0).i32(-2);
        let mut want = CDR_LE.to_vec();
        want.extend_from_slice(&3u32.to_le_bytes());
        want.extend_from_slice(b"ab\0");
        want.push(0); // padding to 8
        want.extend_from_slice(&1.0f64.to_le_bytes());
        want.extend_from_slice(&(-2i32).to_le_bytes());
        assert_eq!(buf, want);
        // a fresh message starts over (the buffer is reused)
        Cdr::new(&mut buf).u32(7);
        assert_eq!(buf, [0, 1, 0, 0, 7, 0, 0, 0]);
    }
}
