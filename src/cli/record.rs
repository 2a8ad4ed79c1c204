//! `shovel record repair IN.mcap -o OUT.mcap` and `shovel record export REC.mcap --format csv
//! [--topic T] [-o FILE|DIR]`: the recordings' own tools, at the edge: read the file, call
//! [`crate::record::repair`] or [`crate::record::export`], write the result whole
//! ([`crate::output::replace`]) and say what was done.

use super::args::{ExportFormat, RecordArgs, RecordCommand};
use super::failure::{Failure, Outcome, cannot_read};
use super::{outputs, stdio};
use crate::output;
use crate::record::export::{self, Table};
use crate::record::repair;
use std::path::Path;

pub(super) fn run(args: &RecordArgs) -> Outcome {
    match &args.command {
        RecordCommand::Repair { input, output } => repair(input, output),
        RecordCommand::Export {
            input,
            format: ExportFormat::Csv,
            topic,
            output,
        } => export(input, topic.as_deref(), output.as_deref()),
    }
}

fn read(path: &Path) -> Result<Vec<u8>, Failure> {
    std::fs::read(path).map_err(|err| Failure::user(cannot_read(path, err)))
}

fn write(path: &Path, bytes: &[u8]) -> Outcome {
    output::replace(path, bytes).map_err(|err| stdio::written_to(&format!("`{}`", path.display()), err))
}

fn repair(input: &Path, out: &Path) -> Outcome {
    outputs::refuse_overwriting("-o", Some(out), &[input.to_path_buf()])?;
    let bytes = read(input)?;
    let salvage = repair::repair(&bytes, input).map_err(|err| Failure::user(err.to_string()))?;
    let until = salvage.last_log_time_ns.map_or(String::new(), |ns| {
        format!(", up to t = {:.3} s", ns as f64 * 1e-9)
    });
    let Some(cut) = &salvage.cut else {
        write(out, &salvage.bytes)?;
        return stdio::println(format!(
            "`{}` was complete: copied {} messages on {} channels{until} to `{}`",
            input.display(),
            salvage.messages,
            salvage.channels,
            out.display()
        ));
    };
    if salvage.messages == 0 {
        return Err(Failure::user(format!(
            "nothing to salvage in `{}`: no complete chunk before the cut ({cut}); `{}` not written",
            input.display(),
            out.display()
        )));
    }
    write(out, &salvage.bytes)?;
    stdio::println(format!(
        "salvaged {} messages on {} channels{until} from `{}` into `{}`; reading stopped where the file is cut ({cut}): the unfinished last chunk is lost",
        salvage.messages,
        salvage.channels,
        input.display(),
        out.display()
    ))
}

fn export(input: &Path, topic: Option<&str>, out: Option<&Path>) -> Outcome {
    if let Some(out) = out {
        outputs::refuse_overwriting("-o", Some(out), &[input.to_path_buf()])?;
    }
    let bytes = read(input)?;
    let tables = export::tables(&bytes, input).map_err(|err| Failure::user(err.to_string()))?;
    let csv = |table: &Table| {
        table
            .csv()
            .map_err(|err| Failure::user(format!("cannot make the `{}` table: {err}", table.topic)))
    };
    match (topic, out) {
        (Some(topic), out) => {
            let Some(table) = tables.iter().find(|t| t.topic == topic) else {
                let topics: Vec<&str> = tables.iter().map(|t| t.topic.as_str()).collect();
                return Err(Failure::usage(format!(
                    "`--topic {topic}`: `{}` has no such topic; it has {}",
                    input.display(),
                    if topics.is_empty() {
                        "no messages".to_owned()
                    } else {
                        topics.join(", ")
                    }
                )));
            };
            let text = csv(table)?;
            match out {
                Some(path) => write(path, &text),
                None => stdio::print(String::from_utf8_lossy(&text)),
            }
        }
        (None, Some(dir)) => {
            std::fs::create_dir_all(dir).map_err(|err| {
                Failure::user(format!("cannot create the folder `{}`: {err}", dir.display()))
            })?;
            let mut written = Vec::with_capacity(tables.len());
            for table in &tables {
                write(&dir.join(table.file_name()), &csv(table)?)?;
                written.push(format!("{} ({} rows)", table.file_name(), table.rows.len()));
            }
            stdio::println(format!(
                "wrote {} tables to `{}`: {}",
                tables.len(),
                dir.display(),
                written.join(", ")
            ))
        }
        (None, None) => Err(Failure::usage(
            "`record export` needs `--topic TOPIC` (one table, to standard output) or `-o DIR` (one file per topic)",
        )),
    }
}
