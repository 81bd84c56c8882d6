//! A fixed-size, NUL-terminated message buffer: error messages are formatted into it without
//! allocating, so a failing step allocates nothing either.

use core::fmt;

/// Capacity in bytes, the terminating NUL included; longer messages are cut at a character
/// boundary.
pub const STRAPDOWN_MESSAGE_CAPACITY: usize = 512;

/// A message under construction (see the module note).
#[derive(Clone, Copy)]
pub struct Message {
    bytes: [u8; STRAPDOWN_MESSAGE_CAPACITY],
    len: usize,
}

impl Message {
    /// The empty message.
    pub const fn new() -> Self {
        Self {
            bytes: [0; STRAPDOWN_MESSAGE_CAPACITY],
            len: 0,
        }
    }

    /// Empties it.
    pub fn clear(&mut self) {
        self.len = 0;
        self.bytes[0] = 0;
    }

    /// The text so far.
    pub fn as_str(&self) -> &str {
        // Only whole UTF-8 characters are ever copied in.
        core::str::from_utf8(&self.bytes[..self.len]).unwrap_or("")
    }

    /// The text as a NUL-terminated C string (valid while `self` is neither moved nor changed).
    pub fn as_ptr(&self) -> *const core::ffi::c_char {
        self.bytes.as_ptr().cast()
    }
}

impl Default for Message {
    fn default() -> Self {
        Self::new()
    }
}

impl fmt::Write for Message {
    fn write_str(&mut self, s: &str) -> fmt::Result {
        let room = STRAPDOWN_MESSAGE_CAPACITY - 1 - self.len;
        let mut take = s.len().min(room);
        while !s.is_char_boundary(take) {
            take -= 1;
        }
        self.bytes[self.len..self.len + take].copy_from_slice(&s.as_bytes()[..take]);
        self.len += take;
        self.bytes[self.len] = 0;
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use core::fmt::Write;

    #[test]
    fn long_messages_are_cut_at_a_character_and_stay_terminated() {
        let mut message = Message::new();
        for _ in 0..600 {
            write!(message, "ω").unwrap();
        }
        assert_eq!(
            message.as_str().chars().count(),
            (STRAPDOWN_MESSAGE_CAPACITY - 1) / 2
        );
        assert_eq!(message.bytes[message.len], 0);
        message.clear();
        assert_eq!(message.as_str(), "");
    }
}
