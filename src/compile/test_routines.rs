//! Routines for the compiler's tests, built in code with the paper's defaults:
//! entry (0.62, 0, −0.10) m, heading 180°, attack 150°, depth 7 cm at 2 cm/s, drag 25 cm at
//! 4 cm/s, scoop close 30°, lift 10 cm, rate 30°/s, lift speed 5 cm/s. [`paper_routine`] carries
//! a fixed hand-made scoop (10 × 15 × 6 cm, pivot 12 cm behind and 8 cm above the edge) and cell,
//! so the numbers its tests state do not move with the stdlib; [`stdlib_paper_routine`] has the
//! shipped scoop and cell, and the invariant tests run on it.

use crate::routine::{
    Band, Cell, Controller, ControllerKind, Drag, Gain, Oscillation, Penetrate, Routine, Scoop, Start, Tool,
};
use crate::source::Span;
use nalgebra::{Isometry3, Vector3};

pub(crate) fn paper_routine() -> Routine {
    Routine {
        name: "paper".to_string(),
        span: Span::default(),
        start: Start {
            entry: Vector3::new(0.62, 0.0, -0.10),
            heading: 180f64.to_radians(),
        },
        penetrate: Penetrate {
            attack: 150f64.to_radians(),
            depth: 0.07,
            speed: 0.02,
        },
        drag: Some(Drag {
            length: 0.25,
            speed: 0.04,
        }),
        scoop: Scoop {
            close: 30f64.to_radians(),
            lift: 0.10,
            rate: 30f64.to_radians(),
            speed: 0.05,
        },
        swivel: None,
        twist: None,
        dive: None,
        primitives: Vec::new(),
        controller: Controller {
            name: "raic_paper".to_string(),
            kind: ControllerKind::Raic,
            stiffness: Gain {
                linear: 750.0,
                angular: 80.0,
            },
            damping: Gain {
                linear: 320.0,
                angular: 12.0,
            },
            force_limit: 60.0,
            torque_limit: 10.0,
            feedforward: Band {
                cutoff: 0.25,
                band: 0.5,
            },
            feedback: Band {
                cutoff: 0.0,
                band: 0.25,
            },
        },
        tool: Tool {
            name: "scoop".to_string(),
            width: 0.10,
            length: 0.15,
            side_height: 0.06,
            capacity: 9e-4,
            pivot: Vector3::new(-0.12, 0.0, 0.08),
            flange: Isometry3::identity(),
        },
        cell: Cell {
            name: "lab".to_string(),
            box_min: Vector3::new(0.15, -0.45, -0.30),
            box_max: Vector3::new(0.75, 0.45, -0.10),
            limits: crate::routine::ProtectiveLimits {
                force: 60.0,
                torque: 10.0,
                about: crate::routine::TorquePoint::Tcp,
                filter_hz: Some(10.0),
            },
            max_speed: 0.25,
            max_rate: 3.0,
            linear_accel: 0.25,
            angular_accel: 1.0,
            joint_limit: 2.0 * std::f64::consts::PI,
            joint_speed: std::f64::consts::PI,
            home: crate::robot::preflight::HOME,
            clearance: 0.05,
        },
    }
}

/// The paper routine with a swivel of amplitude `amplitude` (rad) at ω = `omega` (rad/s).
pub(crate) fn with_swivel(mut routine: Routine, amplitude: f64, omega: f64) -> Routine {
    routine.swivel = Some(Oscillation { amplitude, omega });
    routine
}

/// The paper routine with a twist of amplitude `amplitude` (rad) at ω = `omega` (rad/s).
pub(crate) fn with_twist(mut routine: Routine, amplitude: f64, omega: f64) -> Routine {
    routine.twist = Some(Oscillation { amplitude, omega });
    routine
}

/// The paper routine with a dive of curve parameter `curve`.
pub(crate) fn with_dive(mut routine: Routine, curve: f64) -> Routine {
    routine.dive = Some(crate::routine::Dive { curve });
    routine
}

/// The stdlib's own cell and scoop, as routines get them.
pub(crate) fn stdlib_equipment() -> (Cell, Tool) {
    crate::check::equipment::lab_equipment().expect("std::cell::lab and std::tools::scoop")
}

/// The paper routine with the stdlib's scoop and cell: what a script's routine runs with.
pub(crate) fn stdlib_paper_routine() -> Routine {
    let (cell, tool) = stdlib_equipment();
    Routine {
        cell,
        tool,
        ..paper_routine()
    }
}

/// `tool` with its mount shifted 2 cm across and 1 cm along the flange: the stdlib scoop's mount
/// is its own inverse, which hides a mount applied the wrong way round; this one is not.
pub(crate) fn offset_mount(tool: &mut crate::routine::Tool) {
    tool.flange = nalgebra::Translation3::new(0.0, 0.02, 0.01) * tool.flange;
    assert!((tool.flange * tool.flange).translation.vector.norm() > 1e-3);
}
