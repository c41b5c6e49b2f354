// SPDX-License-Identifier: MIT OR Apache-2.0
//! Semihosting output without `core::fmt`: a fixed line buffer with hand-made decimal and hex
//! conversion. `core::fmt` (even for integers) costs several KB of flash, and its float
//! formatter about 16 KB more (docs/footprint.md); this costs a few hundred bytes.
//! A line longer than the buffer is cut, never a panic.

use cortex_m_semihosting::hio;

/// One output line of at most 160 bytes.
pub struct Line {
    buf: [u8; 160],
    len: usize,
}

impl Line {
    /// An empty line.
    pub const fn new() -> Line {
        Line {
            buf: [0; 160],
            len: 0,
        }
    }

    fn byte(&mut self, b: u8) {
        if let Some(slot) = self.buf.get_mut(self.len) {
            *slot = b;
            self.len += 1;
        }
    }

    /// Appends text.
    pub fn s(&mut self, s: &str) -> &mut Line {
        for &b in s.as_bytes() {
            self.byte(b);
        }
        self
    }

    /// Appends an unsigned decimal.
    pub fn u(&mut self, v: u64) -> &mut Line {
        let mut d = [0u8; 20];
        let (mut n, mut v) = (0, v);
        loop {
            d[n % 20] = b'0' + (v % 10) as u8;
            n += 1;
            v /= 10;
            if v == 0 || n == 20 {
                break;
            }
        }
        for k in (0..n).rev() {
            self.byte(d[k % 20]);
        }
        self
    }

    /// Appends a signed decimal.
    pub fn i(&mut self, v: i64) -> &mut Line {
        if v < 0 {
            self.byte(b'-');
        }
        self.u(v.unsigned_abs())
    }

    /// Appends `0x` and 16 lower-case hex digits.
    pub fn hex(&mut self, v: u64) -> &mut Line {
        self.s("0x");
        for k in 0..16 {
            let nib = ((v >> (60 - 4 * k)) & 0xf) as u8;
            self.byte(if nib < 10 {
                b'0' + nib
            } else {
                b'a' + nib - 10
            });
        }
        self
    }

    /// Appends ` key=` and a signed decimal.
    pub fn kv(&mut self, key: &str, v: i64) -> &mut Line {
        self.s(" ").s(key).s("=").i(v)
    }

    /// Appends ` key=` and `v` in parts per million, truncated towards zero (saturating).
    pub fn ppm(&mut self, key: &str, v: f64) -> &mut Line {
        self.kv(key, (v * 1e6) as i64)
    }

    /// Writes the line and a newline to the host's stdout; `None` if semihosting failed.
    pub fn print(&mut self) -> Option<()> {
        self.byte(b'\n');
        let r = hio::hstdout().ok()?.write_all(&self.buf[..self.len]).ok();
        self.len = 0;
        r
    }
}
