//! The resolved routine's parameters as CSV columns: every number in SI with its unit in the
//! column name (`penetrate_depth_m`, `swivel_omega_rad_per_s`), so a results file says exactly
//! what ran — the stdlib defaults and a `Hz` frequency's ω included — without the script beside
//! it. A part that is off leaves its columns empty.

use crate::routine::{Band, ControllerKind, Gain, Oscillation, Routine};

/// The column names, in order; [`values`] gives a routine's cells in the same order.
pub fn names() -> Vec<&'static str> {
    columns(None).into_iter().map(|(name, _)| name).collect()
}

/// The cells of one routine, in the order of [`names`]; numbers at full round-trip precision.
pub fn values(routine: &Routine) -> Vec<String> {
    columns(Some(routine))
        .into_iter()
        .map(|(_, value)| value)
        .collect()
}

/// The user primitives' parameters the routines use, as `part.parameter` keys in first-seen
/// order: their columns follow the built-in ones (a routine without the part leaves them empty).
pub fn primitive_columns(routines: &[&Routine]) -> Vec<String> {
    let mut keys: Vec<String> = Vec::new();
    for routine in routines {
        for primitive in &routine.primitives {
            for (param, _) in &primitive.values {
                let key = format!("{}.{param}", primitive.name);
                if !keys.contains(&key) {
                    keys.push(key);
                }
            }
        }
    }
    keys
}

/// A routine's cells for [`primitive_columns`]: SI values at full precision, empty where the
/// routine does not use the part.
pub fn primitive_values(routine: &Routine, keys: &[String]) -> Vec<String> {
    let value = |key: &String| {
        let (part, param) = key.split_once('.')?;
        let primitive = routine.primitives.iter().find(|p| p.name == part)?;
        primitive
            .values
            .iter()
            .find(|(name, _)| name == param)
            .map(|(_, v)| v.to_string())
    };
    keys.iter().map(|key| value(key).unwrap_or_default()).collect()
}

type Column = (&'static str, String);

/// One list, so names and values cannot drift apart: `None` yields the names with empty cells.
fn columns(routine: Option<&Routine>) -> Vec<Column> {
    let number = |value: Option<f64>| value.map_or_else(String::new, |v| v.to_string());
    let text = |value: Option<&str>| value.unwrap_or_default().to_owned();
    let start = routine.map(|r| r.start);
    let penetrate = routine.map(|r| r.penetrate);
    let drag = routine.and_then(|r| r.drag);
    let scoop = routine.map(|r| r.scoop);
    let controller = routine.map(|r| &r.controller);
    let mut out: Vec<Column> = vec![
        ("start_x_m", number(start.map(|s| s.entry.x))),
        ("start_y_m", number(start.map(|s| s.entry.y))),
        ("start_z_m", number(start.map(|s| s.entry.z))),
        ("start_heading_rad", number(start.map(|s| s.heading))),
        ("penetrate_attack_rad", number(penetrate.map(|p| p.attack))),
        ("penetrate_depth_m", number(penetrate.map(|p| p.depth))),
        ("penetrate_speed_m_per_s", number(penetrate.map(|p| p.speed))),
        ("drag_length_m", number(drag.map(|d| d.length))),
        ("drag_speed_m_per_s", number(drag.map(|d| d.speed))),
        ("scoop_close_rad", number(scoop.map(|s| s.close))),
        ("scoop_lift_m", number(scoop.map(|s| s.lift))),
        ("scoop_rate_rad_per_s", number(scoop.map(|s| s.rate))),
        ("scoop_speed_m_per_s", number(scoop.map(|s| s.speed))),
    ];
    let oscillation = |out: &mut Vec<Column>, names: [&'static str; 2], o: Option<Oscillation>| {
        out.push((names[0], number(o.map(|o| o.amplitude))));
        out.push((names[1], number(o.map(|o| o.omega))));
    };
    oscillation(
        &mut out,
        ["swivel_amplitude_rad", "swivel_omega_rad_per_s"],
        routine.and_then(|r| r.swivel),
    );
    oscillation(
        &mut out,
        ["twist_amplitude_rad", "twist_omega_rad_per_s"],
        routine.and_then(|r| r.twist),
    );
    out.push((
        "dive_curve",
        number(routine.and_then(|r| r.dive).map(|d| d.curve)),
    ));
    let kind = controller.map(|c| match c.kind {
        ControllerKind::Raic => "raic",
        ControllerKind::Impedance => "impedance",
    });
    out.push(("controller_kind", text(kind)));
    let gain = |out: &mut Vec<Column>, names: [&'static str; 2], g: Option<Gain>| {
        out.push((names[0], number(g.map(|g| g.linear))));
        out.push((names[1], number(g.map(|g| g.angular))));
    };
    gain(
        &mut out,
        [
            "controller_stiffness_linear_n_per_m",
            "controller_stiffness_angular_nm_per_rad",
        ],
        controller.map(|c| c.stiffness),
    );
    gain(
        &mut out,
        [
            "controller_damping_linear_ns_per_m",
            "controller_damping_angular_nms_per_rad",
        ],
        controller.map(|c| c.damping),
    );
    out.push((
        "controller_force_limit_n",
        number(controller.map(|c| c.force_limit)),
    ));
    out.push((
        "controller_torque_limit_nm",
        number(controller.map(|c| c.torque_limit)),
    ));
    let band = |out: &mut Vec<Column>, names: [&'static str; 2], b: Option<Band>| {
        out.push((names[0], number(b.map(|b| b.cutoff))));
        out.push((names[1], number(b.map(|b| b.band))));
    };
    // Fractions of the controller's limit (the script writes them in %).
    band(
        &mut out,
        ["controller_feedforward_cutoff", "controller_feedforward_band"],
        controller.map(|c| c.feedforward),
    );
    band(
        &mut out,
        ["controller_feedback_cutoff", "controller_feedback_band"],
        controller.map(|c| c.feedback),
    );
    out.push(("tool", text(routine.map(|r| r.tool.name.as_str()))));
    out.push(("cell", text(routine.map(|r| r.cell.name.as_str()))));
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::compile::test_routines::paper_routine;

    #[test]
    fn every_name_has_a_value_and_numbers_round_trip() {
        let routine = paper_routine();
        let names = names();
        let values = values(&routine);
        assert_eq!(names.len(), values.len());
        let cell = |name: &str| &values[names.iter().position(|n| *n == name).expect(name)];
        assert_eq!(
            cell("penetrate_depth_m").parse::<f64>().ok(),
            Some(routine.penetrate.depth)
        );
        assert_eq!(
            cell("start_heading_rad").parse::<f64>().ok(),
            Some(routine.start.heading)
        );
        let mut unique = names.clone();
        unique.sort();
        unique.dedup();
        assert_eq!(unique.len(), names.len(), "column names are unique");
    }

    #[test]
    fn a_part_that_is_off_leaves_its_cells_empty() {
        let mut routine = paper_routine();
        routine.twist = None;
        let names = names();
        let values = values(&routine);
        let at = names
            .iter()
            .position(|n| *n == "twist_amplitude_rad")
            .expect("column");
        assert_eq!(values[at], "");
    }
}
