//! Parser, checker, compiler and preflight never panic on any script: `cargo fuzz run -s none check`.
#![no_main]

use libfuzzer_sys::fuzz_target;
use shovel::check::{self, scope::Workspace};

fuzz_target!(|data: &[u8]| {
    if let Ok(text) = std::str::from_utf8(data) {
        let mut ws = Workspace::new();
        let file = ws.sources.add("fuzz.dig", None, text);
        let module = ws.load_module(file, "fuzz", false);
        for routine in check::check_module(&mut ws, module) {
            let _ = shovel::pipeline::compile_and_preflight(&routine, &shovel::robot::preflight::HOME);
        }
    }
});
