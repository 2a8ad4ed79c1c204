//! `shovel emulate [--bind 127.0.0.1] [--terrain T] [--seed S]`: a virtual UR5e
//! serving RTDE (30004), the script ports (30001–30003) and the dashboard (29999) on one
//! address, backed by the simulator with the stdlib lab cell and scoop. Runs until killed.

use super::args::EmulateArgs;
use super::failure::{Failure, Outcome};
use super::load::flag_failure;
use super::stdio;
use crate::check::flags;
use crate::check::scope::Workspace;
use crate::emulate::{Emulator, EmulatorOptions};

pub(super) fn run(args: &EmulateArgs) -> Outcome {
    let (bind, seed) = (args.bind, args.seed);
    let mut ws = Workspace::new();
    let terrain = flags::terrain(&mut ws, None, "--terrain", &args.terrain)
        .map_err(|diags| flag_failure(&ws.sources, diags, "--terrain", &args.terrain, "terrain"))?;
    let (cell, tool) = crate::check::equipment::lab_equipment().map_err(Failure::user)?;
    let mut options = EmulatorOptions::new(bind, cell, tool);
    let name = terrain.name.clone();
    options.terrain = Some(terrain);
    options.seed = seed;
    let handle = Emulator::start(options).map_err(|error| Failure::robot(error.to_string()))?;
    stdio::eprintln(format!(
        "virtual UR5e on {bind}: RTDE {}, dashboard {}, script ports {:?}; terrain `{name}`, seed {seed}; Ctrl-C to stop",
        handle.rtde_address().port(),
        handle.dashboard_address().port(),
        handle.script_addresses().map(|a| a.port())
    ));
    handle.wait();
    Ok(())
}
