//! The parser never panics, whatever the bytes: `cargo fuzz run -s none parse`.
#![no_main]

use libfuzzer_sys::fuzz_target;
use shovel::source::FileId;

fuzz_target!(|data: &[u8]| {
    if let Ok(text) = std::str::from_utf8(data) {
        let _ = shovel::parse::parse_file(FileId(0), text);
        let _ = shovel::parse::parse_expr(FileId(0), text);
    }
});
