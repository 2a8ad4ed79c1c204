//! Bytes ↔ RTDE packages (protocol version 2), with no socket in sight: the client
//! ([`RtdeClient`](super::RtdeClient)) and the emulator's server are thin shells around these
//! functions, and the tests feed them byte fixtures. Every package is `u16 size` (the whole
//! package, header included, big-endian), `u8 type`, payload. [`next_frame`] finds package
//! boundaries in a byte stream; [`decode_request`] / [`decode_reply`] turn one whole package into
//! a value; [`encode_request`] / [`encode_reply`] / [`encode_data`] append one. Bad bytes are a
//! [`CodecError`], never a panic.

mod decode;
mod encode;
mod error;
mod names;
#[cfg(test)]
mod proptests;
#[cfg(test)]
mod tests;

use std::ops::Range;

pub(crate) use decode::split_text;
pub use decode::{decode_reply, decode_request};
pub use encode::{encode_data, encode_reply, encode_request};
pub use error::CodecError;
pub use names::MAX_NAME_LIST_BYTES;

use super::types::be;

/// The header: `u16 size` + `u8 type`.
pub const HEADER_LEN: usize = 3;
/// The largest package the `u16` size field can describe.
pub const MAX_PACKAGE_LEN: usize = u16::MAX as usize;

/// The package type codes (the header's third byte); a setup package's reply has the same code.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
#[repr(u8)]
pub enum PackageType {
    /// `V`: REQUEST_PROTOCOL_VERSION.
    ProtocolVersion = b'V',
    /// `v`: GET_URCONTROL_VERSION.
    UrcontrolVersion = b'v',
    /// `M`: TEXT_MESSAGE, either direction, no reply.
    Text = b'M',
    /// `O`: CONTROL_PACKAGE_SETUP_OUTPUTS.
    SetupOutputs = b'O',
    /// `I`: CONTROL_PACKAGE_SETUP_INPUTS.
    SetupInputs = b'I',
    /// `S`: CONTROL_PACKAGE_START.
    Start = b'S',
    /// `P`: CONTROL_PACKAGE_PAUSE.
    Pause = b'P',
    /// `U`: DATA_PACKAGE, either direction, no reply.
    Data = b'U',
}

impl PackageType {
    pub const fn code(self) -> u8 {
        self as u8
    }

    pub fn from_code(code: u8) -> Option<PackageType> {
        use PackageType::*;
        [
            ProtocolVersion,
            UrcontrolVersion,
            Text,
            SetupOutputs,
            SetupInputs,
            Start,
            Pause,
            Data,
        ]
        .into_iter()
        .find(|kind| kind.code() == code)
    }

    fn description(self) -> &'static str {
        match self {
            PackageType::ProtocolVersion => "protocol version",
            PackageType::UrcontrolVersion => "controller version",
            PackageType::Text => "text message",
            PackageType::SetupOutputs => "setup outputs",
            PackageType::SetupInputs => "setup inputs",
            PackageType::Start => "start",
            PackageType::Pause => "pause",
            PackageType::Data => "data",
        }
    }
}

impl std::fmt::Display for PackageType {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "`{}` ({})", char::from(self.code()), self.description())
    }
}

/// A package from the client to the controller.
#[derive(Debug, Clone, PartialEq)]
pub enum Request {
    /// Ask to speak this protocol version (this codec speaks 2).
    ProtocolVersion(u16),
    UrcontrolVersion,
    /// The one output recipe of the connection, streamed at `frequency_hz` once started.
    SetupOutputs {
        frequency_hz: f64,
        names: Vec<String>,
    },
    /// One more input recipe; the reply carries its id.
    SetupInputs {
        names: Vec<String>,
    },
    Start,
    Pause,
    /// `level`: 0 EXCEPTION, 1 ERROR, 2 WARNING, 3 INFO.
    Text {
        message: String,
        source: String,
        level: u8,
    },
    /// Input values for recipe `recipe`, packed in recipe order.
    Data {
        recipe: u8,
        payload: Vec<u8>,
    },
}

/// A package from the controller to the client.
#[derive(Debug, Clone, PartialEq)]
pub enum Reply {
    ProtocolVersion {
        accepted: bool,
    },
    UrcontrolVersion {
        major: u32,
        minor: u32,
        bugfix: u32,
        build: u32,
    },
    /// One type name per requested name, `NOT_FOUND` for unknown names.
    SetupOutputs {
        recipe: u8,
        types: Vec<String>,
    },
    /// One type name per requested name, `NOT_FOUND` or `IN_USE` for refused names.
    SetupInputs {
        recipe: u8,
        types: Vec<String>,
    },
    Start {
        accepted: bool,
    },
    Pause {
        accepted: bool,
    },
    /// `level`: 0 EXCEPTION, 1 ERROR, 2 WARNING, 3 INFO.
    Text {
        message: String,
        source: String,
        level: u8,
    },
    /// Output values of recipe `recipe`, packed in recipe order.
    Data {
        recipe: u8,
        payload: Vec<u8>,
    },
}

impl Request {
    pub fn kind(&self) -> PackageType {
        match self {
            Request::ProtocolVersion(_) => PackageType::ProtocolVersion,
            Request::UrcontrolVersion => PackageType::UrcontrolVersion,
            Request::SetupOutputs { .. } => PackageType::SetupOutputs,
            Request::SetupInputs { .. } => PackageType::SetupInputs,
            Request::Start => PackageType::Start,
            Request::Pause => PackageType::Pause,
            Request::Text { .. } => PackageType::Text,
            Request::Data { .. } => PackageType::Data,
        }
    }
}

impl Reply {
    pub fn kind(&self) -> PackageType {
        match self {
            Reply::ProtocolVersion { .. } => PackageType::ProtocolVersion,
            Reply::UrcontrolVersion { .. } => PackageType::UrcontrolVersion,
            Reply::SetupOutputs { .. } => PackageType::SetupOutputs,
            Reply::SetupInputs { .. } => PackageType::SetupInputs,
            Reply::Start { .. } => PackageType::Start,
            Reply::Pause { .. } => PackageType::Pause,
            Reply::Text { .. } => PackageType::Text,
            Reply::Data { .. } => PackageType::Data,
        }
    }
}

/// Where one whole package lies at the start of a buffer.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Frame {
    pub kind: PackageType,
    /// The payload's bytes in the buffer (after the header).
    pub payload: Range<usize>,
    /// Bytes of the whole package, header included: consume this many.
    pub total_len: usize,
}

/// Finds the package at the start of `buf`. `Ok(None)` means the package is not complete yet:
/// read more bytes. A size field below 3 or an unknown type code is an error as soon as the
/// header is in, since the stream can no longer be framed.
pub fn next_frame(buf: &[u8]) -> Result<Option<Frame>, CodecError> {
    let (Some(size), Some(&code)) = (be::<2>(buf, 0), buf.get(2)) else {
        return Ok(None);
    };
    let total_len = usize::from(u16::from_be_bytes(size));
    if total_len < HEADER_LEN {
        return Err(CodecError::SizeFieldTooSmall { size: total_len });
    }
    let Some(kind) = PackageType::from_code(code) else {
        // A web server, an SSH daemon or a dashboard port answers in text: say so, not "type 84".
        if buf[..HEADER_LEN]
            .iter()
            .all(|b| b.is_ascii_graphic() || *b == b' ')
        {
            let start: String = buf
                .iter()
                .take(24)
                .take_while(|b| b.is_ascii_graphic() || **b == b' ')
                .map(|&b| char::from(b))
                .collect();
            return Err(CodecError::Text { start });
        }
        return Err(CodecError::UnknownType { code });
    };
    if buf.len() < total_len {
        return Ok(None);
    }
    Ok(Some(Frame {
        kind,
        payload: HEADER_LEN..total_len,
        total_len,
    }))
}
