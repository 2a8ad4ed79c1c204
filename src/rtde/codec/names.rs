//! Comma-separated name lists: variable names in setup requests, type names in setup replies.
//! ur-rtde ends its lists with a comma (`a,b,c,`), so empty items are dropped when decoding;
//! encoding writes no trailing comma and refuses names that would not decode back to themselves.

use super::CodecError;

/// The controller's limit on a setup request's name list (UR manual, "Real-Time Data Exchange").
pub const MAX_NAME_LIST_BYTES: usize = 2048;

/// Splits an ASCII list; `limited` applies the 2048-byte request limit (replies are not limited:
/// their type names can be longer than the names they answer).
pub(super) fn decode(bytes: &[u8], limited: bool) -> Result<Vec<String>, CodecError> {
    if limited && bytes.len() > MAX_NAME_LIST_BYTES {
        return Err(CodecError::NameListTooLong { len: bytes.len() });
    }
    if let Some(&byte) = bytes.iter().find(|b| !b.is_ascii()) {
        return Err(CodecError::NotAscii { byte });
    }
    Ok(bytes
        .split(|&b| b == b',')
        .filter(|item| !item.is_empty())
        .map(|item| item.iter().map(|&b| char::from(b)).collect())
        .collect())
}

pub(super) fn encode(names: &[String], limited: bool, out: &mut Vec<u8>) -> Result<(), CodecError> {
    if let Some(bad) = names
        .iter()
        .find(|n| n.is_empty() || n.contains(',') || !n.is_ascii())
    {
        return Err(CodecError::InvalidName { name: bad.clone() });
    }
    let len = names.iter().map(String::len).sum::<usize>() + names.len().saturating_sub(1);
    if limited && len > MAX_NAME_LIST_BYTES {
        return Err(CodecError::NameListTooLong { len });
    }
    for (k, name) in names.iter().enumerate() {
        if k > 0 {
            out.push(b',');
        }
        out.extend_from_slice(name.as_bytes());
    }
    Ok(())
}
