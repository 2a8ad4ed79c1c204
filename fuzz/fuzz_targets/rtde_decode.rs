//! The RTDE codec never panics, whatever the bytes: each input is framed as a stream with
//! `next_frame`, and every frame (and the raw input) goes through both decoders:
//! `cargo fuzz run -s none rtde_decode`.
#![no_main]

use libfuzzer_sys::fuzz_target;
use shovel::rtde::{decode_reply, decode_request, next_frame};

fuzz_target!(|data: &[u8]| {
    let _ = decode_request(data);
    let _ = decode_reply(data);
    let mut rest = data;
    while let Ok(Some(frame)) = next_frame(rest) {
        let Some(package) = rest.get(..frame.total_len) else { break };
        let _ = decode_request(package);
        let _ = decode_reply(package);
        rest = rest.get(frame.total_len..).unwrap_or_default();
    }
});
