//! Reading the tool (`std::tools::scoop`) and the cell (`std::cell::lab`) out of their value
//! trees: geometry and limits every later stage relies on.

use super::fields::{Bound, Fields};
use super::scope::Workspace;
use super::tree::Node;
use crate::diag::Diagnostic;
use crate::geometry;
use crate::routine::{Cell, ProtectiveLimits, Tool, TorquePoint};
use crate::units::Dim;
use nalgebra::Vector3;
use std::f64::consts::PI;

const POSITIVE: &[Bound] = &[Bound::Above(0.0)];

/// `(name, fields)` of an expanded item node.
pub fn item_parts(node: &Node) -> (String, Option<&super::tree::Map>) {
    match &node.kind {
        super::tree::NodeKind::Item { name, fields, .. } => (name.to_string(), Some(fields)),
        super::tree::NodeKind::Map(fields) => ("(inline)".into(), Some(fields)),
        _ => (String::new(), None),
    }
}

/// The stdlib's lab cell (`std::cell::lab`) and scoop (`std::tools::scoop`): the equipment the
/// emulated arm carries and the limits its protective stop uses, resolved as a routine's would be.
pub fn lab_equipment() -> Result<(Cell, Tool), String> {
    let mut workspace = Workspace::new();
    let mut diagnostics = Vec::new();
    let problems = |diagnostics: &[Diagnostic]| {
        let messages: Vec<&str> = diagnostics.iter().map(|d| d.message.as_str()).collect();
        if messages.is_empty() {
            "not found".to_string()
        } else {
            messages.join("; ")
        }
    };
    let cell = workspace
        .std_item("cell", "lab")
        .and_then(|node| read_cell(&node, &mut diagnostics))
        .filter(|_| diagnostics.is_empty())
        .ok_or_else(|| {
            format!(
                "reading the stdlib's `std::cell::lab`: {}",
                problems(&diagnostics)
            )
        })?;
    let tool = workspace
        .std_item("tools", "scoop")
        .and_then(|node| read_tool(&node, &mut diagnostics))
        .filter(|_| diagnostics.is_empty())
        .ok_or_else(|| {
            format!(
                "reading the stdlib's `std::tools::scoop`: {}",
                problems(&diagnostics)
            )
        })?;
    Ok((cell, tool))
}

pub fn read_tool(node: &Node, diags: &mut Vec<Diagnostic>) -> Option<Tool> {
    let (name, map) = item_parts(node);
    let map = map?;
    let mut f = Fields::new(format!("tool `{name}`"), map, node.span);
    let width = f.quantity("width", Dim::LENGTH, POSITIVE, diags);
    let length = f.quantity("length", Dim::LENGTH, POSITIVE, diags);
    let side_height = f.quantity("side_height", Dim::LENGTH, POSITIVE, diags);
    let capacity = f.quantity("capacity", Dim::VOLUME, POSITIVE, diags);
    let pivot = f.vector3("pivot", Dim::LENGTH, diags);
    let flange = f.block("flange", diags).and_then(|(flange_map, span)| {
        let mut g = Fields::new(format!("`flange` of tool `{name}`"), flange_map, span);
        let at = g.vector3("at", Dim::LENGTH, diags);
        let yaw = g.quantity("yaw", Dim::ANGLE, &[], diags);
        let pitch = g.quantity("pitch", Dim::ANGLE, &[], diags);
        let roll = g.quantity("roll", Dim::ANGLE, &[], diags);
        g.finish(diags);
        Some(geometry::pose(at?, yaw?, pitch?, roll?))
    });
    f.finish(diags);
    Some(Tool {
        name,
        width: width?,
        length: length?,
        side_height: side_height?,
        capacity: capacity?,
        pivot: pivot?,
        flange: flange?,
    })
}

pub fn read_cell(node: &Node, diags: &mut Vec<Diagnostic>) -> Option<Cell> {
    let (name, map) = item_parts(node);
    let map = map?;
    let owner = |part: &str| format!("`{part}` of cell `{name}`");
    let mut f = Fields::new(format!("cell `{name}`"), map, node.span);

    let terrain_box = f.block("box", diags).and_then(|(m, span)| {
        let mut g = Fields::new(owner("box"), m, span);
        let x = g.interval("x", Dim::LENGTH, diags);
        let y = g.interval("y", Dim::LENGTH, diags);
        let surface = g.quantity("surface", Dim::LENGTH, &[], diags);
        let depth = g.quantity("depth", Dim::LENGTH, POSITIVE, diags);
        g.finish(diags);
        let (x, y, surface, depth) = (x?, y?, surface?, depth?);
        Some((
            Vector3::new(x.0, y.0, surface - depth),
            Vector3::new(x.1, y.1, surface),
        ))
    });
    let pair = |f: &mut Fields<'_>,
                key: &'static str,
                dims: (Dim, Dim),
                names: (&'static str, &'static str),
                diags: &mut Vec<Diagnostic>| {
        f.block(key, diags).and_then(|(m, span)| {
            let mut g = Fields::new(owner(key), m, span);
            let a = g.quantity(names.0, dims.0, POSITIVE, diags);
            let b = g.quantity(names.1, dims.1, POSITIVE, diags);
            g.finish(diags);
            Some((a?, b?))
        })
    };
    let limits = f.block("limits", diags).and_then(|(m, span)| {
        let mut g = Fields::new(owner("limits"), m, span);
        let force = g.quantity("force", Dim::FORCE, POSITIVE, diags);
        let torque = g.quantity("torque", Dim::TORQUE, POSITIVE, diags);
        let about = g.choice("about", &["tcp", "flange"], diags);
        // A cutoff above the 250 Hz Nyquist rate of the 500 Hz loop would filter nothing.
        let filter_hz = g.optional_quantity(
            "filter",
            Dim::FREQUENCY,
            &[Bound::Above(0.0), Bound::AtMost(250.0)],
            diags,
        );
        g.finish(diags);
        Some(ProtectiveLimits {
            force: force?,
            torque: torque?,
            about: match about? {
                "flange" => TorquePoint::Flange,
                _ => TorquePoint::Tcp,
            },
            filter_hz: filter_hz?,
        })
    });
    let speed = pair(
        &mut f,
        "speed",
        (Dim::SPEED, Dim::ANGULAR_RATE),
        ("linear", "angular"),
        diags,
    );
    let accel = pair(
        &mut f,
        "acceleration",
        (Dim::ACCELERATION, Dim::ANGULAR_ACCELERATION),
        ("linear", "angular"),
        diags,
    );
    let joints = f.block("joints", diags).and_then(|(m, span)| {
        let mut g = Fields::new(owner("joints"), m, span);
        let limit = g.quantity(
            "limit",
            Dim::ANGLE,
            &[Bound::Above(0.0), Bound::AtMost(2.0 * PI + 1e-12)],
            diags,
        );
        let speed = g.quantity("speed", Dim::ANGULAR_RATE, POSITIVE, diags);
        g.finish(diags);
        Some((limit?, speed?))
    });
    let park = f.block("park", diags).and_then(|(m, span)| {
        let mut g = Fields::new(owner("park"), m, span);
        let home = g.joints("home", diags);
        let clearance = g.quantity(
            "clearance",
            Dim::LENGTH,
            &[Bound::Above(0.0), Bound::AtMost(0.5)],
            diags,
        );
        g.finish(diags);
        Some((home?, clearance?))
    });
    f.finish(diags);
    let (box_min, box_max) = terrain_box?;
    let (home, clearance) = park?;
    let limits = limits?;
    let (max_speed, max_rate) = speed?;
    let (linear_accel, angular_accel) = accel?;
    let (joint_limit, joint_speed) = joints?;
    Some(Cell {
        name,
        box_min,
        box_max,
        limits,
        max_speed,
        max_rate,
        linear_accel,
        angular_accel,
        joint_limit,
        joint_speed,
        home,
        clearance,
    })
}
