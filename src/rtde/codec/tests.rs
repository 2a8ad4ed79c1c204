//! Byte fixtures for every package type in each direction, written out by hand from the wire
//! layout of the RTDE guide, and the errors malformed packages give.

use super::*;

fn cat(parts: &[&[u8]]) -> Vec<u8> {
    parts.concat()
}

fn request_bytes(request: &Request) -> Vec<u8> {
    let mut out = Vec::new();
    encode_request(request, &mut out).unwrap();
    out
}

fn reply_bytes(reply: &Reply) -> Vec<u8> {
    let mut out = Vec::new();
    encode_reply(reply, &mut out).unwrap();
    out
}

/// Each request encodes to exactly these bytes and decodes back from them.
#[test]
fn requests_match_their_byte_fixtures() {
    let names = |list: &[&str]| list.iter().map(|s| s.to_string()).collect::<Vec<_>>();
    let cases: Vec<(Request, Vec<u8>)> = vec![
        (Request::ProtocolVersion(2), vec![0x00, 0x05, 0x56, 0x00, 0x02]),
        (Request::UrcontrolVersion, vec![0x00, 0x03, 0x76]),
        (
            Request::SetupOutputs {
                frequency_hz: 500.0,
                names: names(&["timestamp", "actual_q"]),
            },
            cat(&[
                &[0x00, 0x1d, 0x4f, 0x40, 0x7f, 0x40, 0, 0, 0, 0, 0],
                b"timestamp,actual_q",
            ]),
        ),
        (
            Request::SetupInputs {
                names: names(&["input_int_register_24"]),
            },
            cat(&[&[0x00, 0x18, 0x49], b"input_int_register_24"]),
        ),
        (Request::Start, vec![0x00, 0x03, 0x53]),
        (Request::Pause, vec![0x00, 0x03, 0x50]),
        (
            Request::Text {
                message: "hi".into(),
                source: "sh".into(),
                level: 3,
            },
            vec![0x00, 0x0a, 0x4d, 0x02, b'h', b'i', 0x02, b's', b'h', 0x03],
        ),
        (
            Request::Data {
                recipe: 1,
                payload: vec![0x00, 0x00, 0x00, 0x0b],
            },
            vec![0x00, 0x08, 0x55, 0x01, 0x00, 0x00, 0x00, 0x0b],
        ),
    ];
    for (request, bytes) in cases {
        assert_eq!(request_bytes(&request), bytes, "{request:?}");
        assert_eq!(decode_request(&bytes).unwrap(), request);
    }
}

/// Each reply encodes to exactly these bytes and decodes back from them.
#[test]
fn replies_match_their_byte_fixtures() {
    let types = |list: &[&str]| list.iter().map(|s| s.to_string()).collect::<Vec<_>>();
    let cases: Vec<(Reply, Vec<u8>)> = vec![
        (
            Reply::ProtocolVersion { accepted: true },
            vec![0x00, 0x04, 0x56, 0x01],
        ),
        (
            Reply::ProtocolVersion { accepted: false },
            vec![0x00, 0x04, 0x56, 0x00],
        ),
        (
            Reply::UrcontrolVersion {
                major: 5,
                minor: 15,
                bugfix: 0,
                build: 12345,
            },
            vec![
                0x00, 0x13, 0x76, 0, 0, 0, 0x05, 0, 0, 0, 0x0f, 0, 0, 0, 0, 0, 0, 0x30, 0x39,
            ],
        ),
        (
            Reply::SetupOutputs {
                recipe: 1,
                types: types(&["DOUBLE", "VECTOR6D"]),
            },
            cat(&[&[0x00, 0x13, 0x4f, 0x01], b"DOUBLE,VECTOR6D"]),
        ),
        (
            Reply::SetupInputs {
                recipe: 2,
                types: types(&["INT32", "IN_USE", "NOT_FOUND"]),
            },
            cat(&[&[0x00, 0x1a, 0x49, 0x02], b"INT32,IN_USE,NOT_FOUND"]),
        ),
        (Reply::Start { accepted: true }, vec![0x00, 0x04, 0x53, 0x01]),
        (Reply::Pause { accepted: true }, vec![0x00, 0x04, 0x50, 0x01]),
        (
            Reply::Text {
                message: "ok".into(),
                source: "".into(),
                level: 1,
            },
            vec![0x00, 0x08, 0x4d, 0x02, b'o', b'k', 0x00, 0x01],
        ),
        (
            Reply::Data {
                recipe: 1,
                payload: vec![0x3f, 0xf8, 0, 0, 0, 0, 0, 0],
            },
            vec![0x00, 0x0c, 0x55, 0x01, 0x3f, 0xf8, 0, 0, 0, 0, 0, 0],
        ),
    ];
    for (reply, bytes) in cases {
        assert_eq!(reply_bytes(&reply), bytes, "{reply:?}");
        assert_eq!(decode_reply(&bytes).unwrap(), reply);
    }
}

#[test]
fn encode_data_is_the_data_request_without_allocating_one() {
    let mut out = vec![0xaa];
    encode_data(3, &[1, 2], &mut out).unwrap();
    assert_eq!(
        out,
        [0xaa, 0x00, 0x06, 0x55, 0x03, 0x01, 0x02],
        "appends after existing bytes"
    );
}

/// ur-rtde ends its name lists with a comma; empty items are dropped.
#[test]
fn trailing_commas_and_empty_names_are_dropped() {
    let bytes = cat(&[&[0x00, 0x0a, 0x49], b"a,b,,c,"]);
    assert_eq!(
        decode_request(&bytes).unwrap(),
        Request::SetupInputs {
            names: vec!["a".into(), "b".into(), "c".into()]
        }
    );
    let outputs = cat(&[&[0x00, 0x0d, 0x4f, 0x40, 0x7f, 0x40, 0, 0, 0, 0, 0], b"x,"]);
    let Request::SetupOutputs { names, .. } = decode_request(&outputs).unwrap() else {
        panic!()
    };
    assert_eq!(names, ["x"]);
}

#[test]
fn next_frame_waits_for_whole_packages_and_splits_a_stream() {
    assert_eq!(next_frame(&[]), Ok(None));
    assert_eq!(next_frame(&[0x00, 0x05]), Ok(None));
    assert_eq!(next_frame(&[0x00, 0x05, 0x56, 0x00]), Ok(None));
    let stream = [0x00, 0x05, 0x56, 0x00, 0x02, 0x00, 0x03, 0x76, 0x00];
    let first = next_frame(&stream).unwrap().unwrap();
    assert_eq!(
        first,
        Frame {
            kind: PackageType::ProtocolVersion,
            payload: 3..5,
            total_len: 5
        }
    );
    let second = next_frame(&stream[5..]).unwrap().unwrap();
    assert_eq!(
        second,
        Frame {
            kind: PackageType::UrcontrolVersion,
            payload: 3..3,
            total_len: 3
        }
    );
    assert_eq!(next_frame(&stream[8..]), Ok(None));
}

#[test]
fn unframeable_headers_are_errors() {
    assert_eq!(
        next_frame(&[0x00, 0x02, 0x56]),
        Err(CodecError::SizeFieldTooSmall { size: 2 })
    );
    assert_eq!(
        next_frame(&[0x00, 0x00, 0x56]),
        Err(CodecError::SizeFieldTooSmall { size: 0 })
    );
    assert_eq!(
        next_frame(&[0x00, 0x03, 0x41]),
        Err(CodecError::UnknownType { code: 0x41 })
    );
    assert_eq!(
        decode_reply(&[0x00]),
        Err(CodecError::TooShort { needed: 3, got: 1 })
    );
}

/// A host that answers in text (a web server on the port) is named as such, with what it said,
/// not as an unknown package type.
#[test]
fn a_peer_answering_in_text_is_not_called_an_unknown_package() {
    let answer = b"HTTP/1.1 400 Bad Request\r\nContent-Length: 0\r\n\r\n";
    let err = next_frame(answer).expect_err("not RTDE");
    assert_eq!(
        err,
        CodecError::Text {
            start: "HTTP/1.1 400 Bad Request".into()
        }
    );
    assert!(err.to_string().contains("not RTDE"), "{err}");
    // Binary garbage is still an unknown type.
    assert_eq!(
        next_frame(&[0x00, 0x05, 0x01, 0x00, 0x00]),
        Err(CodecError::UnknownType { code: 0x01 })
    );
}

#[test]
fn packages_must_be_exactly_as_long_as_their_size_field() {
    let trailing = [0x00, 0x05, 0x56, 0x00, 0x02, 0xff];
    assert_eq!(
        decode_request(&trailing),
        Err(CodecError::SizeMismatch { size: 5, actual: 6 })
    );
    let truncated = [0x00, 0x05, 0x56, 0x00];
    assert_eq!(
        decode_request(&truncated),
        Err(CodecError::SizeMismatch { size: 5, actual: 4 })
    );
}

#[test]
fn payloads_of_the_wrong_length_are_errors() {
    let wrong = |bytes: &[u8], reply: bool| {
        let result = if reply {
            decode_reply(bytes).map(|_| ())
        } else {
            decode_request(bytes).map(|_| ())
        };
        assert!(
            matches!(result, Err(CodecError::PayloadLength { .. })),
            "{bytes:02x?}: {result:?}"
        );
    };
    wrong(&[0x00, 0x04, 0x56, 0x02], false); // V request: u16, not u8
    wrong(&[0x00, 0x04, 0x76, 0x00], false); // v request has no payload
    wrong(&[0x00, 0x06, 0x4f, 0x40, 0x7f, 0x40], false); // O request without a whole double
    wrong(&[0x00, 0x04, 0x53, 0x01], false); // S request has no payload
    wrong(&[0x00, 0x03, 0x55], false); // U without a recipe id
    wrong(&[0x00, 0x05, 0x56, 0x01, 0x00], true); // V reply: one byte
    wrong(&[0x00, 0x07, 0x76, 0, 0, 0, 5], true); // v reply: 16 bytes
    wrong(&[0x00, 0x03, 0x4f], true); // O reply without a recipe id
    wrong(&[0x00, 0x03, 0x50], true); // P reply without the flag
    wrong(&[0x00, 0x05, 0x4d, 0x05, b'a'], true); // text shorter than its length byte
    wrong(&[0x00, 0x07, 0x4d, 0x00, 0x00, 0x03, 0x00], true); // text with a byte after the level
}

#[test]
fn name_lists_are_ascii_and_at_most_2048_bytes() {
    let non_ascii = cat(&[&[0x00, 0x05, 0x49], &[b'a', 0xc3]]);
    assert_eq!(
        decode_request(&non_ascii),
        Err(CodecError::NotAscii { byte: 0xc3 })
    );
    let long = vec![b'a'; MAX_NAME_LIST_BYTES + 1];
    let size = (3 + long.len()) as u16;
    let package = cat(&[&size.to_be_bytes(), &[0x49], &long]);
    assert_eq!(
        decode_request(&package),
        Err(CodecError::NameListTooLong { len: 2049 })
    );
    let fits = cat(&[&(size - 1).to_be_bytes(), &[0x49], &long[1..]]);
    assert!(decode_request(&fits).is_ok());
}

#[test]
fn encoding_refuses_what_would_not_decode_back_and_leaves_the_buffer_alone() {
    let mut out = vec![7];
    let bad_name = Request::SetupInputs {
        names: vec!["a,b".into()],
    };
    assert_eq!(
        encode_request(&bad_name, &mut out),
        Err(CodecError::InvalidName { name: "a,b".into() })
    );
    let empty_name = Request::SetupInputs {
        names: vec![String::new()],
    };
    assert!(encode_request(&empty_name, &mut out).is_err());
    let long_text = Request::Text {
        message: "x".repeat(256),
        source: String::new(),
        level: 0,
    };
    assert_eq!(
        encode_request(&long_text, &mut out),
        Err(CodecError::TextTooLong {
            what: "message",
            len: 256
        })
    );
    let too_many = Request::SetupInputs {
        names: vec!["input_int_register_0".to_string(); 100],
    };
    assert!(matches!(
        encode_request(&too_many, &mut out),
        Err(CodecError::NameListTooLong { .. })
    ));
    let huge = Request::Data {
        recipe: 1,
        payload: vec![0; MAX_PACKAGE_LEN],
    };
    assert!(matches!(
        encode_request(&huge, &mut out),
        Err(CodecError::PackageTooLarge { .. })
    ));
    assert_eq!(out, [7]);
}

#[test]
fn text_is_decoded_lossily_and_errors_name_the_package() {
    let latin1 = [0x00, 0x07, 0x4d, 0x01, 0xe9, 0x00, 0x02];
    let Reply::Text { message, level, .. } = decode_reply(&latin1).unwrap() else {
        panic!()
    };
    assert_eq!((message.as_str(), level), ("\u{fffd}", 2));
    let error = decode_reply(&[0x00, 0x03, 0x4f]).unwrap_err();
    assert_eq!(
        error.to_string(),
        "`O` (setup outputs) payload is 0 bytes, expected at least 1"
    );
}
