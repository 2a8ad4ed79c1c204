//! Property tests of the codec: every request and reply survives encode → decode unchanged, a
//! stream of them frames back package by package, and no byte sequence makes framing, decoding or
//! unpacking panic.

use proptest::prelude::*;

use super::*;
use crate::rtde::Recipe;

fn name() -> impl Strategy<Value = String> {
    "[A-Za-z_][A-Za-z0-9_]{0,24}"
}

fn names() -> impl Strategy<Value = Vec<String>> {
    prop::collection::vec(name(), 0..12)
}

/// Any UTF-8 up to 63 characters (at most 252 bytes, so it fits the u8 length).
fn text() -> impl Strategy<Value = String> {
    "\\PC{0,63}"
}

fn request() -> impl Strategy<Value = Request> {
    prop_oneof![
        any::<u16>().prop_map(Request::ProtocolVersion),
        Just(Request::UrcontrolVersion),
        (-1e9f64..1e9, names())
            .prop_map(|(frequency_hz, names)| Request::SetupOutputs { frequency_hz, names }),
        names().prop_map(|names| Request::SetupInputs { names }),
        Just(Request::Start),
        Just(Request::Pause),
        (text(), text(), any::<u8>()).prop_map(|(message, source, level)| Request::Text {
            message,
            source,
            level
        }),
        (any::<u8>(), prop::collection::vec(any::<u8>(), 0..300))
            .prop_map(|(recipe, payload)| Request::Data { recipe, payload }),
    ]
}

fn reply() -> impl Strategy<Value = Reply> {
    let types = prop::collection::vec(
        prop_oneof![
            Just("DOUBLE".to_string()),
            Just("VECTOR6D".to_string()),
            Just("NOT_FOUND".to_string()),
            name()
        ],
        0..12,
    );
    prop_oneof![
        any::<bool>().prop_map(|accepted| Reply::ProtocolVersion { accepted }),
        any::<[u32; 4]>().prop_map(|[major, minor, bugfix, build]| Reply::UrcontrolVersion {
            major,
            minor,
            bugfix,
            build
        }),
        (any::<u8>(), types.clone()).prop_map(|(recipe, types)| Reply::SetupOutputs { recipe, types }),
        (any::<u8>(), types).prop_map(|(recipe, types)| Reply::SetupInputs { recipe, types }),
        any::<bool>().prop_map(|accepted| Reply::Start { accepted }),
        any::<bool>().prop_map(|accepted| Reply::Pause { accepted }),
        (text(), text(), any::<u8>()).prop_map(|(message, source, level)| Reply::Text {
            message,
            source,
            level
        }),
        (any::<u8>(), prop::collection::vec(any::<u8>(), 0..300))
            .prop_map(|(recipe, payload)| Reply::Data { recipe, payload }),
    ]
}

/// Bytes whose size field tells their true length, so decoding gets past framing.
fn framed(code: u8, payload: &[u8]) -> Vec<u8> {
    let size = u16::try_from(payload.len() + 3).unwrap_or(u16::MAX);
    [&size.to_be_bytes()[..], &[code], payload].concat()
}

proptest! {
    #[test]
    fn requests_round_trip(request in request()) {
        let mut bytes = Vec::new();
        encode_request(&request, &mut bytes).unwrap();
        let frame = next_frame(&bytes).unwrap().unwrap();
        prop_assert_eq!(frame.total_len, bytes.len());
        prop_assert_eq!(decode_request(&bytes).unwrap(), request);
    }

    #[test]
    fn replies_round_trip(reply in reply()) {
        let mut bytes = Vec::new();
        encode_reply(&reply, &mut bytes).unwrap();
        prop_assert_eq!(decode_reply(&bytes).unwrap(), reply);
    }

    /// A stream of replies arriving in two reads, cut anywhere, frames back into the same replies.
    #[test]
    fn a_stream_of_replies_frames_back(replies in prop::collection::vec(reply(), 1..6), cut in 0usize..2000) {
        let mut stream = Vec::new();
        for reply in &replies {
            encode_reply(reply, &mut stream).unwrap();
        }
        let cut = cut.min(stream.len());
        let mut received: Vec<u8> = stream[..cut].to_vec();
        let mut decoded = Vec::new();
        for last_read in [false, true] {
            if last_read {
                received.extend_from_slice(&stream[cut..]);
            }
            while let Some(frame) = next_frame(&received).unwrap() {
                decoded.push(decode_reply(&received[..frame.total_len]).unwrap());
                received.drain(..frame.total_len);
            }
        }
        prop_assert!(received.is_empty());
        prop_assert_eq!(decoded, replies);
    }

    #[test]
    fn arbitrary_bytes_never_panic(bytes in prop::collection::vec(any::<u8>(), 0..600)) {
        let _ = next_frame(&bytes);
        let _ = decode_request(&bytes);
        let _ = decode_reply(&bytes);
        let recipe = Recipe::outputs(1, &["timestamp", "actual_q", "robot_mode", "joint_mode"]).unwrap();
        let _ = recipe.unpack(&bytes);
        let _ = recipe.read_vector6(&bytes, 1);
    }

    #[test]
    fn arbitrary_payloads_never_panic(code in prop::sample::select(b"VvMOISPU".to_vec()),
                                      payload in prop::collection::vec(any::<u8>(), 0..300)) {
        let bytes = framed(code, &payload);
        let _ = decode_request(&bytes);
        let _ = decode_reply(&bytes);
    }
}
