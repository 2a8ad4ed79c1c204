//! The terrain simulator (SPEC §6): a height map over the cell's box, a granular material that
//! pushes back on the scoop's plates, force chains, fibres, buried rigid obstacles and the scoop's
//! contents. It sits behind the simulator backend; the control loop never sees it.

pub mod spec;
