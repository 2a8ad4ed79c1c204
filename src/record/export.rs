//! `shovel record export`: a recording's channels as tables, for people who analyse runs in a
//! spreadsheet, pandas or R rather than Foxglove. One table per topic: a `log_time_ns` column,
//! then one column per leaf of the messages' JSON, named by its dotted path (`force.x`,
//! `position.3`), in the order the leaves first appear. The `timestamp` of every message is its
//! log time by the recording's contract, so it is not repeated. A leaf a message lacks is an
//! empty cell.

use super::RecordError;
use serde_json::Value;
use std::collections::BTreeMap;
use std::path::Path;

/// One topic's messages as rows.
#[derive(Debug, Clone, PartialEq)]
pub struct Table {
    pub topic: String,
    /// After `log_time_ns`: the leaves' dotted paths.
    pub columns: Vec<String>,
    /// The log time and, per column, the leaf's text (numbers as written, strings unquoted).
    pub rows: Vec<(u64, Vec<String>)>,
}

impl Table {
    /// The table as CSV (RFC 4180 quoting), header first.
    pub fn csv(&self) -> Result<Vec<u8>, csv::Error> {
        let mut out = csv::Writer::from_writer(Vec::new());
        out.write_record(std::iter::once("log_time_ns").chain(self.columns.iter().map(String::as_str)))?;
        for (log_time, cells) in &self.rows {
            out.write_record(std::iter::once(log_time.to_string()).chain(cells.iter().cloned()))?;
        }
        out.into_inner().map_err(|err| csv::Error::from(err.into_error()))
    }

    /// A file name for the table: the topic without its slashes (`/wrench` → `wrench.csv`).
    pub fn file_name(&self) -> String {
        let name: String = self
            .topic
            .trim_start_matches('/')
            .chars()
            .map(|c| {
                if c.is_ascii_alphanumeric() || c == '-' || c == '_' {
                    c
                } else {
                    '_'
                }
            })
            .collect();
        format!("{}.csv", if name.is_empty() { "root" } else { &name })
    }
}

/// Every topic of the recording at `path` (its bytes `input`) as a table, in topic order. A
/// recording that is cut short is refused: `shovel record repair` makes it whole first.
pub fn tables(input: &[u8], path: &Path) -> Result<Vec<Table>, RecordError> {
    let stream = mcap::MessageStream::new(input).map_err(|source| RecordError::Read {
        path: path.to_owned(),
        source,
    })?;
    let mut builders: BTreeMap<String, Builder> = BTreeMap::new();
    for message in stream {
        let message = message.map_err(|source| RecordError::Cut {
            path: path.to_owned(),
            source,
        })?;
        let topic = &message.channel.topic;
        let value: Value = serde_json::from_slice(&message.data).map_err(|source| RecordError::NotJson {
            path: path.to_owned(),
            topic: topic.clone(),
            source,
        })?;
        builders
            .entry(topic.clone())
            .or_default()
            .push(message.log_time, &value);
    }
    Ok(builders
        .into_iter()
        .map(|(topic, builder)| builder.finish(topic))
        .collect())
}

/// A table being filled: columns are added as new leaves appear.
#[derive(Default)]
struct Builder {
    columns: Vec<String>,
    index: BTreeMap<String, usize>,
    rows: Vec<(u64, Vec<(usize, String)>)>,
}

impl Builder {
    fn push(&mut self, log_time: u64, message: &Value) {
        let mut leaves = Vec::new();
        flatten("", message, &mut leaves);
        let cells = leaves
            .into_iter()
            .filter(|(path, _)| path != "timestamp" && !path.starts_with("timestamp."))
            .map(|(path, text)| {
                let next = self.columns.len();
                let column = *self.index.entry(path.clone()).or_insert(next);
                if column == next {
                    self.columns.push(path);
                }
                (column, text)
            })
            .collect();
        self.rows.push((log_time, cells));
    }

    fn finish(self, topic: String) -> Table {
        let width = self.columns.len();
        let rows = self
            .rows
            .into_iter()
            .map(|(log_time, cells)| {
                let mut row = vec![String::new(); width];
                for (column, text) in cells {
                    row[column] = text;
                }
                (log_time, row)
            })
            .collect();
        Table {
            topic,
            columns: self.columns,
            rows,
        }
    }
}

/// The leaves of `value` under `prefix`, depth first: objects by key, arrays by index.
fn flatten(prefix: &str, value: &Value, leaves: &mut Vec<(String, String)>) {
    let join = |key: &str| {
        if prefix.is_empty() {
            key.to_owned()
        } else {
            format!("{prefix}.{key}")
        }
    };
    match value {
        Value::Object(map) => map.iter().for_each(|(key, v)| flatten(&join(key), v, leaves)),
        Value::Array(items) => items
            .iter()
            .enumerate()
            .for_each(|(i, v)| flatten(&join(&i.to_string()), v, leaves)),
        Value::String(text) => leaves.push((prefix.to_owned(), text.clone())),
        Value::Null => leaves.push((prefix.to_owned(), String::new())),
        other => leaves.push((prefix.to_owned(), other.to_string())),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use serde_json::json;

    /// Nested objects and arrays become dotted columns in first-seen order; the timestamp is
    /// left out; a leaf one message lacks is an empty cell.
    #[test]
    fn messages_flatten_to_dotted_columns() {
        let mut builder = Builder::default();
        builder.push(
            2_000_000,
            &json!({"timestamp": {"sec": 0, "nsec": 2000000}, "force": {"x": 1.5, "y": -2}, "q": [0.1, 0.2]}),
        );
        builder.push(4_000_000, &json!({"force": {"x": 3}, "name": "drag"}));
        let table = builder.finish("/wrench".into());
        assert_eq!(table.columns, ["force.x", "force.y", "q.0", "q.1", "name"]);
        assert_eq!(
            table.rows[0],
            (
                2_000_000,
                vec![
                    "1.5".into(),
                    "-2".into(),
                    "0.1".into(),
                    "0.2".into(),
                    String::new()
                ]
            )
        );
        assert_eq!(table.rows[1].1, ["3", "", "", "", "drag"]);
        let csv = String::from_utf8(table.csv().expect("csv")).expect("utf-8");
        assert_eq!(
            csv.lines().next(),
            Some("log_time_ns,force.x,force.y,q.0,q.1,name")
        );
        assert_eq!(csv.lines().nth(2), Some("4000000,3,,,,drag"));
        assert_eq!(table.file_name(), "wrench.csv");
    }

    /// A recording's tables: every channel, a row per message, the tick channels a row per tick
    /// at 2 ms steps, and the columns of the channel's message.
    #[test]
    fn a_recording_becomes_a_table_per_channel() {
        let bytes = crate::record::repair::tests::recording(50);
        let all = tables(&bytes, Path::new("run.mcap")).expect("tables");
        let topics: Vec<&str> = all.iter().map(|t| t.topic.as_str()).collect();
        for topic in ["/plan", "/tool", "/wrench", "/joints", "/phase"] {
            assert!(topics.contains(&topic), "{topics:?}");
        }
        let wrench = all.iter().find(|t| t.topic == "/wrench").expect("/wrench");
        assert_eq!(wrench.rows.len(), 50);
        assert_eq!(wrench.rows[1].0 - wrench.rows[0].0, 2_000_000);
        assert!(
            wrench.columns.iter().any(|c| c == "force.x"),
            "{:?}",
            wrench.columns
        );
        assert!(
            tables(&bytes[..bytes.len() / 2], Path::new("cut.mcap")).is_err(),
            "a cut file is refused"
        );
    }

    /// A topic becomes a file name: slashes and other punctuation as `_`, `-` and `_` kept, the
    /// root topic `root`.
    #[test]
    fn topics_become_safe_file_names() {
        let name = |topic: &str| Builder::default().finish(topic.into()).file_name();
        assert_eq!(name("/arm-1/joint_states"), "arm-1_joint_states.csv");
        assert_eq!(name("/a b.c"), "a_b_c.csv");
        assert_eq!(name("/"), "root.csv");
    }

    /// Text with commas, quotes or line breaks stays one cell.
    #[test]
    fn text_cells_are_quoted() {
        let mut builder = Builder::default();
        builder.push(0, &json!({"message": "P-stop: |f| = 61 N, limit \"60 N\"\nheld"}));
        let csv = builder.finish("/events".into()).csv().expect("csv");
        let mut reader = csv::Reader::from_reader(&csv[..]);
        let row = reader.records().next().expect("a row").expect("valid");
        assert_eq!(&row[1], "P-stop: |f| = 61 N, limit \"60 N\"\nheld");
    }
}
