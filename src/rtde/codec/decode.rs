//! One whole package → [`Request`] or [`Reply`]: the payload layout of each type, checked to the
//! byte.

use super::names;
use super::{CodecError, HEADER_LEN, PackageType, Reply, Request, next_frame};
use crate::rtde::types::{be, doubles};

/// Frames exactly one package: `package` must be the whole package and nothing more.
fn whole(package: &[u8]) -> Result<(PackageType, &[u8]), CodecError> {
    match next_frame(package)? {
        Some(frame) if frame.total_len == package.len() => {
            Ok((frame.kind, package.get(frame.payload).unwrap_or_default()))
        }
        Some(frame) => Err(CodecError::SizeMismatch {
            size: frame.total_len,
            actual: package.len(),
        }),
        None if package.len() < HEADER_LEN => Err(CodecError::TooShort {
            needed: HEADER_LEN,
            got: package.len(),
        }),
        None => Err(CodecError::SizeMismatch {
            size: be::<2>(package, 0).map_or(0, |s| usize::from(u16::from_be_bytes(s))),
            actual: package.len(),
        }),
    }
}

/// Decodes one whole client → controller package (header included).
pub fn decode_request(package: &[u8]) -> Result<Request, CodecError> {
    let (kind, payload) = whole(package)?;
    let wrong = |expected| CodecError::PayloadLength {
        kind,
        expected,
        got: payload.len(),
    };
    Ok(match kind {
        PackageType::ProtocolVersion => {
            let version = be::<2>(payload, 0)
                .filter(|_| payload.len() == 2)
                .ok_or(wrong("2"))?;
            Request::ProtocolVersion(u16::from_be_bytes(version))
        }
        PackageType::UrcontrolVersion => empty(payload)
            .ok_or(wrong("0"))
            .map(|_| Request::UrcontrolVersion)?,
        PackageType::SetupOutputs => {
            let [frequency_hz] = doubles::<1>(payload).ok_or(wrong("at least 8"))?;
            let names = names::decode(payload.get(8..).unwrap_or_default(), true)?;
            Request::SetupOutputs { frequency_hz, names }
        }
        PackageType::SetupInputs => Request::SetupInputs {
            names: names::decode(payload, true)?,
        },
        PackageType::Start => empty(payload).ok_or(wrong("0")).map(|_| Request::Start)?,
        PackageType::Pause => empty(payload).ok_or(wrong("0")).map(|_| Request::Pause)?,
        PackageType::Text => {
            let text = split_text(payload)?;
            Request::Text {
                message: text.message(),
                source: text.source(),
                level: text.level,
            }
        }
        PackageType::Data => {
            let (&recipe, rest) = payload.split_first().ok_or(wrong("at least 1"))?;
            Request::Data {
                recipe,
                payload: rest.to_vec(),
            }
        }
    })
}

/// Decodes one whole controller → client package (header included).
pub fn decode_reply(package: &[u8]) -> Result<Reply, CodecError> {
    let (kind, payload) = whole(package)?;
    let wrong = |expected| CodecError::PayloadLength {
        kind,
        expected,
        got: payload.len(),
    };
    let flag = || {
        payload
            .first()
            .filter(|_| payload.len() == 1)
            .map(|&b| b != 0)
            .ok_or(wrong("1"))
    };
    Ok(match kind {
        PackageType::ProtocolVersion => Reply::ProtocolVersion { accepted: flag()? },
        PackageType::UrcontrolVersion => {
            let word = |k: usize| be::<4>(payload, 4 * k).map(u32::from_be_bytes);
            match (word(0), word(1), word(2), word(3), payload.len()) {
                (Some(major), Some(minor), Some(bugfix), Some(build), 16) => Reply::UrcontrolVersion {
                    major,
                    minor,
                    bugfix,
                    build,
                },
                _ => return Err(wrong("16")),
            }
        }
        PackageType::SetupOutputs | PackageType::SetupInputs => {
            let (&recipe, rest) = payload.split_first().ok_or(wrong("at least 1"))?;
            let types = names::decode(rest, false)?;
            if kind == PackageType::SetupOutputs {
                Reply::SetupOutputs { recipe, types }
            } else {
                Reply::SetupInputs { recipe, types }
            }
        }
        PackageType::Start => Reply::Start { accepted: flag()? },
        PackageType::Pause => Reply::Pause { accepted: flag()? },
        PackageType::Text => {
            let text = split_text(payload)?;
            Reply::Text {
                message: text.message(),
                source: text.source(),
                level: text.level,
            }
        }
        PackageType::Data => {
            let (&recipe, rest) = payload.split_first().ok_or(wrong("at least 1"))?;
            Reply::Data {
                recipe,
                payload: rest.to_vec(),
            }
        }
    })
}

fn empty(payload: &[u8]) -> Option<()> {
    payload.is_empty().then_some(())
}

/// A text message's parts, borrowed from the payload (v2: `u8` length + message, `u8` length +
/// source, `u8` level). Not UTF-8-checked: controllers send ASCII, and a stray byte in a
/// diagnostic must not break the connection, so the text is decoded lossily.
#[derive(Debug, Clone, Copy)]
pub(crate) struct TextParts<'a> {
    pub message: &'a [u8],
    pub source: &'a [u8],
    pub level: u8,
}

impl TextParts<'_> {
    pub(crate) fn message(&self) -> String {
        String::from_utf8_lossy(self.message).into_owned()
    }
    pub(crate) fn source(&self) -> String {
        String::from_utf8_lossy(self.source).into_owned()
    }
}

pub(crate) fn split_text(payload: &[u8]) -> Result<TextParts<'_>, CodecError> {
    let short = || CodecError::PayloadLength {
        kind: PackageType::Text,
        expected: "the lengths its fields declare",
        got: payload.len(),
    };
    let (&message_len, rest) = payload.split_first().ok_or_else(short)?;
    let (message, rest) = rest
        .split_at_checked(usize::from(message_len))
        .ok_or_else(short)?;
    let (&source_len, rest) = rest.split_first().ok_or_else(short)?;
    let (source, rest) = rest.split_at_checked(usize::from(source_len)).ok_or_else(short)?;
    match rest {
        [level] => Ok(TextParts {
            message,
            source,
            level: *level,
        }),
        _ => Err(short()),
    }
}
