//! `shovel plan FILE [--routine R] [--format csv|json] [-o OUT]`: the sampled trajectory of
//! one routine. Compiles without refusing on preflight, but prints its findings as warnings.

use super::args::{PlanArgs, PlanFormat};
use super::failure::Outcome;
use super::{Output, load, outputs, stdio};
use crate::trajectory::Trajectory;
use std::io::Write;

pub(super) fn run(args: &PlanArgs, output: Output) -> Outcome {
    let loaded = load::routine(&args.file, args.routine.as_deref())?;
    outputs::refuse_overwriting("-o", args.output.as_deref(), &outputs::inputs(&loaded.ws.sources))?;
    let trajectory = loaded.compile_showing_preflight(output)?;
    let text = match args.format {
        PlanFormat::Csv => to_csv(&trajectory),
        PlanFormat::Json => to_json(&trajectory),
    };
    let written = match args.output.as_deref() {
        Some(path) => crate::output::replace(path, text).map_err(|e| (format!("`{}`", path.display()), e)),
        None => std::io::stdout()
            .lock()
            .write_all(text.as_bytes())
            .map_err(|e| ("standard output".to_string(), e)),
    };
    written.map_err(|(target, err)| stdio::written_to(&format!("the plan to {target}"), err))
}

/// The `t,x,y,z,qx,qy,qz,qw,phase` CSV of `shovel plan`: every number at full round-trip
/// precision (the shortest decimal that reads back to the same f64), in exponent form when it is
/// tiny or huge (`1.584809575715882e-17`, not seventeen zeros first), qw ≥ 0.
pub(super) fn to_csv(trajectory: &Trajectory) -> String {
    let mut out = String::with_capacity(trajectory.len() * 120);
    out.push_str("t,x,y,z,qx,qy,qz,qw,phase\n");
    for row in rows(trajectory) {
        let [t, x, y, z, qx, qy, qz, qw] = row.numbers;
        out.push_str(&format!(
            "{t:?},{x:?},{y:?},{z:?},{qx:?},{qy:?},{qz:?},{qw:?},{}\n",
            row.phase
        ));
    }
    out
}

/// The same fields as an array of objects.
pub(super) fn to_json(trajectory: &Trajectory) -> String {
    let rows: Vec<serde_json::Value> = rows(trajectory)
        .map(|row| {
            let [t, x, y, z, qx, qy, qz, qw] = row.numbers;
            serde_json::json!({"t": t, "x": x, "y": y, "z": z, "qx": qx, "qy": qy, "qz": qz, "qw": qw, "phase": row.phase})
        })
        .collect();
    let mut text = serde_json::Value::Array(rows).to_string();
    text.push('\n');
    text
}

struct Row {
    numbers: [f64; 8],
    phase: &'static str,
}

fn rows(trajectory: &Trajectory) -> impl Iterator<Item = Row> + '_ {
    trajectory.samples.iter().map(|s| {
        let p = s.pose.translation.vector;
        let q = s.pose.rotation.quaternion();
        let sign = if q.w < 0.0 { -1.0 } else { 1.0 };
        Row {
            numbers: [s.t, p.x, p.y, p.z, sign * q.i, sign * q.j, sign * q.k, sign * q.w],
            phase: s.phase.name(),
        }
    })
}
