//! [`Request`] or [`Reply`] → bytes appended to a buffer. Encoding refuses what the other side
//! could not decode back (names with commas, text over 255 bytes, packages over 65535 bytes)
//! and then leaves the buffer as it was.

use super::names;
use super::{CodecError, PackageType, Reply, Request};

/// Appends one client → controller package to `out`. On error `out` is left as it was.
pub fn encode_request(request: &Request, out: &mut Vec<u8>) -> Result<(), CodecError> {
    let kind = request.kind();
    package(kind, out, |out| match request {
        Request::ProtocolVersion(version) => {
            out.extend_from_slice(&version.to_be_bytes());
            Ok(())
        }
        Request::UrcontrolVersion | Request::Start | Request::Pause => Ok(()),
        Request::SetupOutputs { frequency_hz, names } => {
            out.extend_from_slice(&frequency_hz.to_be_bytes());
            names::encode(names, true, out)
        }
        Request::SetupInputs { names } => names::encode(names, true, out),
        Request::Text {
            message,
            source,
            level,
        } => text(message, source, *level, out),
        Request::Data { recipe, payload } => {
            out.push(*recipe);
            out.extend_from_slice(payload);
            Ok(())
        }
    })
}

/// Appends one controller → client package to `out`. On error `out` is left as it was.
pub fn encode_reply(reply: &Reply, out: &mut Vec<u8>) -> Result<(), CodecError> {
    let kind = reply.kind();
    package(kind, out, |out| match reply {
        Reply::ProtocolVersion { accepted } | Reply::Start { accepted } | Reply::Pause { accepted } => {
            out.push(u8::from(*accepted));
            Ok(())
        }
        Reply::UrcontrolVersion {
            major,
            minor,
            bugfix,
            build,
        } => {
            for word in [major, minor, bugfix, build] {
                out.extend_from_slice(&word.to_be_bytes());
            }
            Ok(())
        }
        Reply::SetupOutputs { recipe, types } | Reply::SetupInputs { recipe, types } => {
            out.push(*recipe);
            names::encode(types, false, out)
        }
        Reply::Text {
            message,
            source,
            level,
        } => text(message, source, *level, out),
        Reply::Data { recipe, payload } => {
            out.push(*recipe);
            out.extend_from_slice(payload);
            Ok(())
        }
    })
}

/// Appends a data package (`U`, either direction) without building a [`Request`] or [`Reply`]:
/// the allocation-free form for the 500 Hz path.
pub fn encode_data(recipe: u8, payload: &[u8], out: &mut Vec<u8>) -> Result<(), CodecError> {
    package(PackageType::Data, out, |out| {
        out.push(recipe);
        out.extend_from_slice(payload);
        Ok(())
    })
}

/// Writes header + `body`, then patches the size field; undoes everything on error.
fn package(
    kind: PackageType,
    out: &mut Vec<u8>,
    body: impl FnOnce(&mut Vec<u8>) -> Result<(), CodecError>,
) -> Result<(), CodecError> {
    let start = out.len();
    out.extend_from_slice(&[0, 0, kind.code()]);
    let result = body(out).and_then(|()| {
        let len = out.len() - start;
        let size = u16::try_from(len).map_err(|_| CodecError::PackageTooLarge { kind, len })?;
        if let Some(field) = out.get_mut(start..start + 2) {
            field.copy_from_slice(&size.to_be_bytes());
        }
        Ok(())
    });
    if result.is_err() {
        out.truncate(start);
    }
    result
}

fn text(message: &str, source: &str, level: u8, out: &mut Vec<u8>) -> Result<(), CodecError> {
    for (what, part) in [("message", message), ("source", source)] {
        let len = u8::try_from(part.len()).map_err(|_| CodecError::TextTooLong {
            what,
            len: part.len(),
        })?;
        out.push(len);
        out.extend_from_slice(part.as_bytes());
    }
    out.push(level);
    Ok(())
}
