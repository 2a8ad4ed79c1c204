//! The field reference of the language, generated from the checker itself: a script that uses
//! every part of every item kind is checked under [`record_schema`], and every field a read asked
//! for — its block, name, dimension, range and whether it may be left out — becomes a row.
//! `docs/fields.md` is this output; a test fails when the two differ, so the reference cannot
//! drift from what the checker accepts.

use super::fields::{FieldSchema, record_schema};
use super::scope::Workspace;
use crate::diag::has_errors;
use std::collections::BTreeMap;

/// Every item kind with every optional part present, deriving from the stdlib's presets so the
/// values are the shipped ones.
const EVERY_PART: &str = r#"
use std::literature::granular;

routine every_part {
    start:     { at: (0.62 m, 0 m, -0.10 m), heading: 180 deg },
    penetrate: { attack: 150 deg, depth: 5 cm, speed: 2 cm/s },
    drag:      { length: 20 cm, speed: 4 cm/s },
    scoop:     { close: 30 deg, lift: 10 cm, rate: 30 deg/s, speed: 5 cm/s },
    swivel:    { amplitude: pi/16 rad, frequency: pi rad/s },
    twist:     { amplitude: pi/24 rad, frequency: 1 rad/s },
    dive:      { curve: 0.5 },
    controller: std::controllers::raic_paper,
    tool:       std::tools::scoop,
    cell:       std::cell::lab,
}

controller adaptive = std::controllers::raic_paper {}
controller standard = std::controllers::impedance_paper {}
tool scoop_tool = std::tools::scoop {}
cell lab_cell = std::cell::lab {}
model constants = std::literature::granular {}
terrain granular_bed = std::terrains::gravel {}
terrain fibrous_bed = std::terrains::mulch {}
terrain with_rock = std::terrains::rock_in_soil {}
terrain with_bedrock = std::terrains::slope_in_gravel {}

test every_test_field {
    routine: every_part, terrain: gravel, controller: std::controllers::impedance_paper,
    trials: 2, seed: 0,
    expect: { pstop_rate: <= 100 %, completion: >= 0 %, volume: >= 0 cm^3, volume_pstop_zero: >= 0 cm^3,
              peak_force: >= 0 N, peak_torque: >= 0 N*m, duration: >= 0 s },
}

routine every_retry = every_part { swivel: off }

job every_job_field {
    routine: every_part,
    line: { from: (0.62 m, -0.10 m), to: (0.62 m, 0.10 m), spacing: 10 cm, heading: 180 deg },
    touch: { speed: 5 mm/s, force: 5 N, above: 3 cm, depth: 5 cm },
    dump: { at: (0.30 m, -0.55 m, 0.0 m), tilt: 120 deg, hold: 1 s,
            shake: { amplitude: 10 deg, frequency: 2 Hz, cycles: 2 } },
    until: { scoops: 4, volume: 500 cm^3, time: 10 min },
    after_stop: "retry",
    retry: every_retry,
    end: "home",
}

job every_grid_field {
    routine: every_part,
    grid: { corner: (0.62 m, -0.10 m), rows: 2, columns: 1, spacing: (10 cm, 10 cm), heading: 180 deg },
    dump: { at: (0.30 m, -0.55 m, 0.0 m), tilt: 120 deg },
}

test every_job_test_field {
    job: every_grid_field, terrain: pebbles, trials: 1, seed: 0,
    expect: { total_volume: >= 0 cm^3, scoops: >= 1, pstops: <= 2, job_time: >= 0 s },
}

calibration every_calibration_field {
    trials: 2, seed: 0,
    cells: {
        fitted_cell: { routine: every_part, terrain: gravel, controller: std::controllers::impedance_paper,
                       trials: 12, measured: { pstop_rate: 50 %, completion: 60 %, volume: 40 cm^3 } },
    },
    predict: { predicted_cell: { routine: every_part, terrain: pebbles } },
    free: { granular: { rft_scale: (0.05, 0.4) }, gravel: { grain: (2 cm, 5 cm) } },
    objective: { pstop: 1, completion: 1, volume: 1, completion_scale: 15 %, volume_floor: 5 cm^3,
                 volume_factor: 1.33, pstop_volume: "held" },
    search: { generations: 3, population: 4, seed: 1, step: 0.25, max_evaluations: 8 },
}
"#;

/// One row of the reference: a field of a block of an item kind.
#[derive(Debug, Clone, PartialEq, Eq, PartialOrd, Ord)]
struct Row {
    /// `routine`, `terrain`, …
    kind: String,
    /// The block inside the item, outermost first (`["chains"]`), empty for the item itself.
    block: Vec<String>,
    key: String,
    takes: String,
    optional: bool,
}

/// Where a read's owner (as the checker's messages name it) sits: `` `packing` of terrain
/// `granular_bed` `` is the `packing` block of a terrain; a bare `` `penetrate` `` is a routine's
/// part.
fn place(owner: &str) -> (String, Vec<String>) {
    let mut segments: Vec<&str> = owner.split(" of ").collect();
    let outer = segments.pop().unwrap_or_default();
    let (kind, mut block) = match outer.split_once(" `") {
        Some((kind, _name)) if !outer.starts_with('`') => (kind.to_owned(), Vec::new()),
        _ => ("routine".to_owned(), vec![outer.trim_matches('`').to_owned()]),
    };
    for segment in segments.iter().rev() {
        match segment.split_once(" `") {
            // An entry named by the user inside a block (a calibration's cell).
            Some((word, _name)) if !segment.starts_with('`') => block.push(format!("<{word}>")),
            _ => block.push(segment.trim_matches('`').to_owned()),
        }
    }
    (kind, block)
}

/// The reference as Markdown, or what went wrong if the script stopped checking.
pub fn field_reference() -> Result<String, String> {
    let mut ws = Workspace::new();
    let file = ws.sources.add("every_part.dig", None, EVERY_PART);
    let module = ws.load_module(file, "every_part", false);
    let (_, fields) = record_schema(|| super::check_module_items(&mut ws, module));
    if has_errors(&ws.diagnostics) {
        let messages: Vec<&str> = ws.diagnostics.iter().map(|d| d.message.as_str()).collect();
        return Err(format!(
            "the reference script does not check: {}",
            messages.join("; ")
        ));
    }
    Ok(render(&fields))
}

fn render(fields: &[FieldSchema]) -> String {
    let mut by_kind: BTreeMap<String, Vec<Row>> = BTreeMap::new();
    for field in fields {
        let (kind, block) = place(&field.owner);
        let rows = by_kind.entry(kind.clone()).or_default();
        let row = Row {
            kind,
            block,
            key: field.key.clone(),
            takes: field.takes.clone(),
            optional: field.optional,
        };
        if !rows.iter().any(|r| r.block == row.block && r.key == row.key) {
            rows.push(row);
        }
    }
    let mut out = String::from(
        "# Fields of every item\n\n\
         Generated from the checker's own reads (`src/check/reference.rs`): every field the checker \
         asks for, with what it takes. A test regenerates this file and fails when it differs \
         (`SHOVEL_BLESS=1 cargo test --test reference` rewrites it). What the fields mean, their \
         defaults and the item kinds' grammar are in [language.md](language.md).\n\n\
         \"optional\" fields may be left out (a part's defaults come from `stdlib/defaults.dig`, a \
         derived item's from its base); \"see below\" marks a field whose value is an item or a \
         block read by its own rules (listed under its own block).\n",
    );
    for (kind, rows) in &by_kind {
        out.push_str(&format!(
            "\n## `{kind}`\n\n| block | field | takes | |\n|---|---|---|---|\n"
        ));
        for row in rows {
            let block = if row.block.is_empty() {
                "—".to_owned()
            } else {
                format!("`{}`", row.block.join("."))
            };
            let optional = if row.optional { "optional" } else { "" };
            out.push_str(&format!(
                "| {block} | `{}` | {} | {optional} |\n",
                row.key, row.takes
            ));
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn owners_place_fields_in_their_item_and_block() {
        assert_eq!(place("`penetrate`"), ("routine".into(), vec!["penetrate".into()]));
        assert_eq!(place("terrain `gravel`"), ("terrain".into(), vec![]));
        assert_eq!(
            place("`packing` of terrain `gravel`"),
            ("terrain".into(), vec!["packing".into()])
        );
        assert_eq!(
            place("`measured` of cell `fit` of calibration `paper`"),
            ("calibration".into(), vec!["<cell>".into(), "measured".into()])
        );
    }

    #[test]
    fn the_reference_lists_the_fields_the_checker_reads_with_their_ranges() {
        let text = field_reference().expect("the reference script checks");
        for expected in [
            "| `penetrate` | `depth` | a length, above 0 m |",
            "## `terrain`",
            "## `calibration`",
            "| `swivel` | `frequency` |",
        ] {
            assert!(text.contains(expected), "missing {expected:?} in\n{text}");
        }
    }
}
