//! What can be wrong with RTDE bytes. Each variant names the package type where one is known, so
//! a client error reads "setting up outputs: `O` (setup outputs) payload is 3 bytes, expected at
//! least 8".

use super::PackageType;

#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum CodecError {
    #[error("a package is at least {needed} bytes, got {got}")]
    TooShort { needed: usize, got: usize },
    #[error("the size field says {size} bytes, less than the 3-byte header")]
    SizeFieldTooSmall { size: usize },
    #[error("unknown package type code {code} ({})", describe_code(*code))]
    UnknownType { code: u8 },
    #[error(
        "the peer answered in text (`{start}`), not RTDE: is this a UR controller's RTDE port \
         (30004), or `shovel emulate`?"
    )]
    Text { start: String },
    #[error("the size field says {size} bytes, but the package is {actual} bytes")]
    SizeMismatch { size: usize, actual: usize },
    #[error("{kind} payload is {got} bytes, expected {expected}")]
    PayloadLength {
        kind: PackageType,
        expected: &'static str,
        got: usize,
    },
    #[error("the name list contains a byte that is not ASCII (0x{byte:02x})")]
    NotAscii { byte: u8 },
    #[error("the name list is {len} bytes; the controller accepts at most 2048")]
    NameListTooLong { len: usize },
    #[error("`{name}` cannot be sent as a variable name (empty, a comma, or not ASCII)")]
    InvalidName { name: String },
    #[error("the text message {what} is {len} bytes; at most 255 fit")]
    TextTooLong { what: &'static str, len: usize },
    #[error("{kind} package would be {len} bytes; at most 65535 fit")]
    PackageTooLarge { kind: PackageType, len: usize },
}

fn describe_code(code: u8) -> String {
    if code.is_ascii_graphic() {
        format!("`{}`", char::from(code))
    } else {
        format!("0x{code:02x}")
    }
}
