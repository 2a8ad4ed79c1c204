//! `shovel emulate [--bind 127.0.0.1] [--terrain T] [--seed S] [--arm ideal|realistic …]
//! [--tool-mass-kg M] [--speed-scaling AT_S:FRACTION …]`: a virtual UR5e serving RTDE (30004),
//! the script ports (30001–30003) and the dashboard (29999) on one address, backed by the
//! simulator with the stdlib lab cell and scoop, on the ideal or the realistic arm and sensor
//! (docs/realistic.md). Runs until killed.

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
    options.arm = args.arm.model(seed).map_err(Failure::usage)?;
    if let Some(mass) = args.tool_mass_kg.filter(|m| !(m.is_finite() && *m >= 0.0)) {
        return Err(Failure::usage(format!(
            "`--tool-mass-kg` is {mass}; it must be 0 or more"
        )));
    }
    options.tool_mass_kg = args.tool_mass_kg;
    options.speed_schedule = args.speed_scaling.clone();
    let arm = options.arm.name();
    let handle = Emulator::start(options).map_err(|error| Failure::robot(error.to_string()))?;
    stdio::eprintln(format!(
        "virtual UR5e on {bind}: RTDE {}, dashboard {}, script ports {:?}; terrain `{name}`, seed {seed}; {arm} arm; Ctrl-C to stop",
        handle.rtde_address().port(),
        handle.dashboard_address().port(),
        handle.script_addresses().map(|a| a.port())
    ));
    handle.wait();
    Ok(())
}
