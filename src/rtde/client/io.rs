//! The client's byte plumbing: one read buffer compacted in place, one write buffer, and the
//! mapping of socket errors to timeouts and closed connections.

use std::io::{ErrorKind, Read, Write};
use std::ops::Range;
use std::time::Instant;

use super::{RtdeClient, TextMessage};
use crate::rtde::RtdeError;
use crate::rtde::codec::{self, split_text};

impl RtdeClient {
    pub(super) fn peek_frame(&self, doing: &'static str) -> Result<Option<codec::Frame>, RtdeError> {
        let pending = self.read_buf.get(self.consumed..self.filled).unwrap_or_default();
        codec::next_frame(pending).map_err(|source| RtdeError::Codec { doing, source })
    }

    /// Moves the unhandled bytes to the front of the read buffer.
    pub(super) fn compact(&mut self) {
        self.read_buf.copy_within(self.consumed..self.filled, 0);
        self.filled -= self.consumed;
        self.consumed = 0;
    }

    /// One read into the free end of the buffer; a read that waits the whole timeout, or
    /// trickling bytes that together take longer than it, is a timeout.
    pub(super) fn fill(&mut self, doing: &'static str, started: Instant) -> Result<(), RtdeError> {
        if self.filled == self.read_buf.len() {
            self.compact();
        }
        loop {
            let free = self.read_buf.get_mut(self.filled..).unwrap_or_default();
            match self.stream.read(free) {
                Ok(0) => return Err(RtdeError::Closed { doing }),
                Ok(n) => {
                    self.filled += n;
                    let waited = started.elapsed();
                    return if waited >= self.timeout {
                        Err(RtdeError::Timeout { doing, waited })
                    } else {
                        Ok(())
                    };
                }
                Err(e) if e.kind() == ErrorKind::Interrupted => continue,
                Err(source) => return Err(io_error(doing, source, started)),
            }
        }
    }

    pub(super) fn flush(&mut self, doing: &'static str) -> Result<(), RtdeError> {
        let started = Instant::now();
        self.stream
            .write_all(&self.write_buf)
            .map_err(|source| io_error(doing, source, started))
    }

    /// Copies a text message into the kept one, reusing its strings.
    pub(super) fn keep_text(&mut self, payload: Range<usize>, doing: &'static str) -> Result<(), RtdeError> {
        let bytes = self.read_buf.get(payload).unwrap_or_default();
        let parts = split_text(bytes).map_err(|source| RtdeError::Codec { doing, source })?;
        let text = self.last_text.get_or_insert_with(TextMessage::default);
        text.message.clear();
        text.message.push_str(&String::from_utf8_lossy(parts.message));
        text.source.clear();
        text.source.push_str(&String::from_utf8_lossy(parts.source));
        text.level = parts.level;
        Ok(())
    }
}

fn io_error(doing: &'static str, source: std::io::Error, started: Instant) -> RtdeError {
    match source.kind() {
        ErrorKind::WouldBlock | ErrorKind::TimedOut => RtdeError::Timeout {
            doing,
            waited: started.elapsed(),
        },
        ErrorKind::UnexpectedEof
        | ErrorKind::ConnectionReset
        | ErrorKind::ConnectionAborted
        | ErrorKind::BrokenPipe => RtdeError::Closed { doing },
        _ => RtdeError::Io { doing, source },
    }
}
