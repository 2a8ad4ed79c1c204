//! `shovel emulate [--bind 127.0.0.1] [--terrain T] [--seed S]`: a virtual UR5e
//! serving RTDE (30004), the script ports (30001–30003) and the dashboard (29999) on one
//! address, backed by the simulator with the stdlib lab cell and scoop. Runs until killed.

use super::render::render_text;
use super::{Output, exit};
use crate::check::scope::Workspace;
use crate::check::terrain::read_terrain;
use crate::diag::has_errors;
use crate::emulate::{Emulator, EmulatorOptions};
use std::net::IpAddr;

pub fn run(bind: IpAddr, terrain: &str, seed: u64, output: Output) -> i32 {
    let mut ws = Workspace::new();
    let mut diags = Vec::new();
    let read = ws
        .eval_text("--terrain", terrain)
        .and_then(|node| read_terrain(&node, &mut diags));
    ws.diagnostics.append(&mut diags);
    let terrain = match read {
        Some(terrain) if !has_errors(&ws.diagnostics) => terrain,
        _ => {
            if ws.diagnostics.is_empty() {
                eprintln!("error: `--terrain {terrain}` is not a terrain");
            }
            eprint!("{}", render_text(&ws.sources, &ws.diagnostics, output.color));
            return exit::USAGE;
        }
    };
    let mut options = match crate::check::equipment::lab_equipment() {
        Ok((cell, tool)) => EmulatorOptions::new(bind, cell, tool),
        Err(error) => {
            eprintln!("error: {error}");
            return exit::USER;
        }
    };
    let name = terrain.name.clone();
    options.terrain = Some(terrain);
    options.seed = seed;
    match Emulator::start(options) {
        Ok(handle) => {
            eprintln!(
                "virtual UR5e on {bind}: RTDE {}, dashboard {}, script ports {:?}; terrain `{name}`, seed {seed}; Ctrl-C to stop",
                handle.rtde_address().port(),
                handle.dashboard_address().port(),
                handle.script_addresses().map(|a| a.port())
            );
            handle.wait();
            exit::OK
        }
        Err(error) => {
            eprintln!("error: {error}");
            exit::ROBOT
        }
    }
}
