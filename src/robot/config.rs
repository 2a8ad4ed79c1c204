//! The robot settings (`shovel run --config FILE`): ports, servo parameters, payload,
//! the force/torque pipeline, the approach and the link timeouts, read from TOML. Every key has
//! a default, documented in `stdlib/robot.toml`; a file names only what it changes.
//!
//! Problems — TOML syntax, unknown keys, wrong types, values out of range — come back as
//! [`ConfigError`], which turns into [`Diagnostic`]s pointing at the offending key, so the CLI
//! renders them like script errors.

use super::program::{Payload, ServoSettings};
use super::wrench::ReportedAt;
use crate::diag::Diagnostic;
use crate::source::{SourceFile, SourceMap, Span};
use serde::Deserialize;
use std::ops::Range;
use std::path::{Path, PathBuf};
use std::time::Duration;
use toml::de::{DeTable, DeValue};

/// Everything shovel needs to know about the robot beyond its address.
#[derive(Debug, Clone, PartialEq, Default, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct RobotConfig {
    pub ports: Ports,
    pub servo: ServoSettings,
    pub payload: Payload,
    pub wrench: WrenchSettings,
    pub approach: Approach,
    pub link: Link,
    pub realtime: Realtime,
    pub weigh: Weigh,
}

/// Weighing the held load at rest after the lift (`robot::weigh`).
#[derive(Debug, Clone, Copy, PartialEq, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Weigh {
    /// Weigh after every routine that reaches its end.
    pub enabled: bool,
    /// Wait after the stop before the window, for the arm to stop ringing.
    pub settle_s: f64,
    /// Readings averaged (500 a second).
    pub window_s: f64,
    /// The F/T sensor's expected offset drift (N/√s), a random walk: its spread since the bias
    /// was measured enters the weighing's stated uncertainty.
    pub drift_n_per_sqrt_s: f64,
}

impl Default for Weigh {
    fn default() -> Self {
        Weigh {
            enabled: true,
            settle_s: 0.5,
            window_s: 2.0,
            drift_n_per_sqrt_s: 0.02,
        }
    }
}

/// TCP ports on the controller (UR's fixed defaults; change them only behind a port forward).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Ports {
    pub rtde: u16,
    /// The real-time script port the program is uploaded to.
    pub script: u16,
    pub dashboard: u16,
}

impl Default for Ports {
    fn default() -> Self {
        Ports {
            rtde: 30004,
            script: 30003,
            dashboard: 29999,
        }
    }
}

/// How the reported wrench becomes `f` (see [`crate::robot::wrench`]).
#[derive(Debug, Clone, Copy, PartialEq, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct WrenchSettings {
    /// Where the controller reports torques; shovel shifts them to the scoop's TCP.
    pub reported_at: ReportedAt,
    /// First-order low-pass cutoff (Hz); 0 turns the filter off.
    pub filter_cutoff_hz: f64,
    /// Readings averaged at rest at the hover pose for the bias (500 per second).
    pub bias_samples: u32,
}

impl Default for WrenchSettings {
    fn default() -> Self {
        WrenchSettings {
            reported_at: ReportedAt::Flange,
            filter_cutoff_hz: 0.0,
            bias_samples: 1000,
        }
    }
}

/// The move from wherever the arm is to the routine's entry point, and the rise out of the box
/// after it.
#[derive(Debug, Clone, Copy, PartialEq, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Approach {
    /// Height of the hover pose above the entry point, where the bias is measured.
    pub hover_height_m: f64,
    /// Peak joint speed of the joint move to the hover pose.
    pub joint_speed_rad_s: f64,
    /// Speed of the straight descent from the hover pose to the entry point.
    pub descent_speed_m_s: f64,
    /// Wait at the hover pose before measuring the bias, for the arm to stop ringing.
    pub settle_s: f64,
    /// Peak speed of the straight rise to the cell's clearance height: first in an approach
    /// that starts below it, after every routine and Ctrl-C, and before `robot home`'s joint move.
    pub rise_speed_m_s: f64,
}

impl Approach {
    /// The motions' settings, as the planners take them.
    pub fn settings(&self) -> crate::robot::approach::ApproachSettings {
        crate::robot::approach::ApproachSettings {
            hover_height_m: self.hover_height_m,
            joint_speed_rad_s: self.joint_speed_rad_s,
            descent_speed_m_s: self.descent_speed_m_s,
            rise_speed_m_s: self.rise_speed_m_s,
        }
    }
}

impl Default for Approach {
    fn default() -> Self {
        Approach {
            hover_height_m: 0.05,
            joint_speed_rad_s: 0.5,
            descent_speed_m_s: 0.01,
            settle_s: 0.5,
            rise_speed_m_s: 0.05,
        }
    }
}

/// The 500 Hz loop's thread, as UR's own client library sets it up (ur_rtde's control interface
/// asks for SCHED_FIFO at priority 80–90): real-time scheduling so other work on the PC cannot
/// delay a command, memory locked so no page fault can. If the system refuses, the run warns
/// and goes on at normal priority (docs/data.md).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Realtime {
    /// Ask for any of it; `false` runs the loop as an ordinary thread.
    pub enabled: bool,
    /// SCHED_FIFO priority, 1–99.
    pub priority: u32,
    /// `mlockall` of the pages mapped when the run starts (the loop allocates nothing later).
    pub lock_memory: bool,
    /// Pin the loop's thread to this CPU (0-based); absent: not pinned.
    pub cpu: Option<u32>,
}

impl Default for Realtime {
    fn default() -> Self {
        Realtime {
            enabled: true,
            priority: 80,
            lock_memory: true,
            cpu: None,
        }
    }
}

/// When the connection counts as lost.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Link {
    /// No state package within this → the link is lost and the run ends.
    pub timeout_ms: u64,
    /// Longest wait for a TCP connection to any of the controller's ports.
    pub connect_timeout_ms: u64,
}

impl Default for Link {
    fn default() -> Self {
        Link {
            timeout_ms: 100,
            connect_timeout_ms: 2000,
        }
    }
}

impl Link {
    pub fn timeout(&self) -> Duration {
        Duration::from_millis(self.timeout_ms)
    }

    pub fn connect_timeout(&self) -> Duration {
        Duration::from_millis(self.connect_timeout_ms)
    }
}

/// One problem in a settings file, at a byte range of its text.
#[derive(Debug, Clone, PartialEq)]
pub struct Problem {
    pub span: Range<usize>,
    pub message: String,
    pub hint: Option<String>,
}

#[derive(Debug, thiserror::Error)]
pub enum ConfigError {
    #[error("cannot read robot settings `{}`: {source}", path.display())]
    Read { path: PathBuf, source: std::io::Error },
    /// The file was read but is not valid settings; `problems` is never empty.
    #[error("{}", summary(file, problems))]
    Invalid {
        file: SourceFile,
        problems: Vec<Problem>,
    },
}

fn summary(file: &SourceFile, problems: &[Problem]) -> String {
    let Some(first) = problems.first() else {
        return format!("{}: invalid robot settings", file.name);
    };
    let (line, col) = file.line_col(first.span.start);
    let more = match problems.len() {
        1 => String::new(),
        n => format!(" (and {} more)", n - 1),
    };
    format!("{}:{line}:{col}: {}{more}", file.name, first.message)
}

impl ConfigError {
    /// The problems as diagnostics, with the settings text registered in `sources` so the
    /// renderer can show the excerpt. `None` when the file could not be read: there is no text
    /// to point into, and the error's own message says what happened.
    pub fn diagnostics(&self, sources: &mut SourceMap) -> Option<Vec<Diagnostic>> {
        let ConfigError::Invalid { file, problems } = self else {
            return None;
        };
        let id = sources.add(file.name.clone(), file.dir.clone(), file.text.clone());
        let diagnostics = problems
            .iter()
            .map(|problem| {
                let diagnostic = Diagnostic::error(Span::new(id, problem.span.clone()), &problem.message);
                match &problem.hint {
                    Some(hint) => diagnostic.with_hint(hint),
                    None => diagnostic,
                }
            })
            .collect();
        Some(diagnostics)
    }
}

impl RobotConfig {
    /// Reads and checks a settings file.
    pub fn load(path: &Path) -> Result<RobotConfig, ConfigError> {
        let text = std::fs::read_to_string(path).map_err(|source| ConfigError::Read {
            path: path.to_path_buf(),
            source,
        })?;
        Self::parse(&text, &path.display().to_string())
    }

    /// Parses and checks settings text; `origin` names it in diagnostics.
    pub fn parse(text: &str, origin: &str) -> Result<RobotConfig, ConfigError> {
        let invalid = |problems: Vec<Problem>| ConfigError::Invalid {
            file: SourceFile {
                name: origin.to_string(),
                dir: None,
                text: text.to_string(),
            },
            problems,
        };
        let document = DeTable::parse(text).map_err(|e| invalid(vec![from_toml(&e, text)]))?;
        let config: RobotConfig = toml::from_str(text).map_err(|e| invalid(vec![from_toml(&e, text)]))?;
        let problems = config.range_problems(document.get_ref());
        if problems.is_empty() {
            Ok(config)
        } else {
            Err(invalid(problems))
        }
    }

    /// Every value outside its range, each pointing at its key's value.
    fn range_problems(&self, document: &DeTable<'_>) -> Vec<Problem> {
        let mut problems = Vec::new();
        let mut check = |section: &str, key: &str, value: f64, min: f64, max: f64, unit: &str| {
            if !(min..=max).contains(&value) {
                let unit = if unit.is_empty() {
                    String::new()
                } else {
                    format!(" {unit}")
                };
                problems.push(Problem {
                    span: value_span(document, section, key),
                    message: format!("`{section}.{key}` is {value}{unit}, outside {min}–{max}{unit}"),
                    hint: None,
                });
            }
        };
        for (key, port) in [
            ("rtde", self.ports.rtde),
            ("script", self.ports.script),
            ("dashboard", self.ports.dashboard),
        ] {
            check("ports", key, f64::from(port), 1.0, 65535.0, "");
        }
        if let Err(servo) = self.servo.validate() {
            check("servo", servo.key, servo.value, servo.min, servo.max, servo.unit);
        }
        // The UR5e's rated payload; the centre of gravity within a metre of the flange; an
        // inertia a 5 kg tool within a metre of the flange stays under.
        if let Some(mass) = self.payload.mass_kg {
            check("payload", "mass_kg", mass, 0.0, 5.0, "kg");
        }
        for &c in &self.payload.cog_m {
            check("payload", "cog_m", c, -1.0, 1.0, "m");
        }
        for &i in &self.payload.inertia_kg_m2 {
            check("payload", "inertia_kg_m2", i, -5.0, 5.0, "kg·m²");
        }
        // Below the 250 Hz Nyquist limit of the 500 Hz stream, with margin.
        let wrench = &self.wrench;
        check(
            "wrench",
            "filter_cutoff_hz",
            wrench.filter_cutoff_hz,
            0.0,
            200.0,
            "Hz",
        );
        check(
            "wrench",
            "bias_samples",
            f64::from(wrench.bias_samples),
            1.0,
            5000.0,
            "",
        );
        let approach = &self.approach;
        check(
            "approach",
            "hover_height_m",
            approach.hover_height_m,
            0.01,
            0.3,
            "m",
        );
        // π rad/s is the UR5e's joint speed limit.
        check(
            "approach",
            "joint_speed_rad_s",
            approach.joint_speed_rad_s,
            0.01,
            std::f64::consts::PI,
            "rad/s",
        );
        check(
            "approach",
            "descent_speed_m_s",
            approach.descent_speed_m_s,
            0.001,
            0.1,
            "m/s",
        );
        check("approach", "settle_s", approach.settle_s, 0.0, 10.0, "s");
        check("weigh", "settle_s", self.weigh.settle_s, 0.0, 10.0, "s");
        // At least two readings; at most half a minute at rest.
        check("weigh", "window_s", self.weigh.window_s, 0.004, 30.0, "s");
        // Up to a sensor that wanders by 1 N in a second.
        check(
            "weigh",
            "drift_n_per_sqrt_s",
            self.weigh.drift_n_per_sqrt_s,
            0.0,
            1.0,
            "N/√s",
        );
        // Out of the terrain as fast as the cell's own path-speed ceiling allows, and no faster.
        check(
            "approach",
            "rise_speed_m_s",
            approach.rise_speed_m_s,
            0.005,
            0.25,
            "m/s",
        );
        // At least two 2 ms cycles; at most the 2.5 s after which ur_rtde itself gives up.
        check(
            "link",
            "timeout_ms",
            self.link.timeout_ms as f64,
            4.0,
            2500.0,
            "ms",
        );
        check(
            "link",
            "connect_timeout_ms",
            self.link.connect_timeout_ms as f64,
            100.0,
            60000.0,
            "ms",
        );
        check(
            "realtime",
            "priority",
            f64::from(self.realtime.priority),
            1.0,
            99.0,
            "",
        );
        if let Some(cpu) = self.realtime.cpu {
            check("realtime", "cpu", f64::from(cpu), 0.0, 1023.0, "");
        }
        problems.dedup();
        problems
    }
}

/// Where `section.key`'s value is written (the section's header when the key is missing, the
/// start of the file when neither is: only a default could be out of range then).
fn value_span(document: &DeTable<'_>, section: &str, key: &str) -> Range<usize> {
    let Some((_, table)) = document.iter().find(|(name, _)| name.get_ref() == section) else {
        return 0..0;
    };
    let DeValue::Table(entries) = table.get_ref() else {
        return table.span();
    };
    entries
        .iter()
        .find(|(name, _)| name.get_ref() == key)
        .map_or(table.span(), |(_, value)| value.span())
}

/// A toml parse or deserialisation error as a problem (its message's first letter lowered, as
/// diagnostics are; the whole file when toml knows no place).
fn from_toml(error: &toml::de::Error, text: &str) -> Problem {
    let message = plain_types(error.message().trim());
    let mut chars = message.chars();
    let message = match chars.next() {
        Some(first) => first.to_lowercase().chain(chars).collect(),
        None => "invalid TOML".to_string(),
    };
    Problem {
        span: error.span().unwrap_or(0..text.len()),
        message,
        hint: None,
    }
}

/// serde's Rust type names in a message as a settings file's reader says them: "expected f64"
/// becomes "expected a number".
fn plain_types(message: &str) -> String {
    const NAMES: [(&str, &str); 9] = [
        ("expected f64", "expected a number (e.g. `300.0`)"),
        ("expected f32", "expected a number (e.g. `300.0`)"),
        ("expected u8", "expected a whole number"),
        ("expected u16", "expected a whole number (a port: 1-65535)"),
        ("expected u32", "expected a whole number"),
        ("expected u64", "expected a whole number"),
        ("expected a boolean", "expected `true` or `false`"),
        ("expected a sequence", "expected a list, e.g. `[0.0, 0.0, 0.0]`"),
        ("expected an array", "expected a list, e.g. `[0.0, 0.0, 0.0]`"),
    ];
    let mut plain = message.to_owned();
    for (rust, said) in NAMES {
        if let Some(at) = plain.find(rust) {
            let end = at + rust.len();
            // Only the whole word: `expected u16` is not `expected u1`.
            if !plain[end..].starts_with(|c: char| c.is_alphanumeric()) {
                plain.replace_range(at..end, said);
            }
        }
    }
    plain
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A wrong type is said in the settings file's words, not Rust's.
    #[test]
    fn type_errors_name_toml_types_not_rust_types() {
        let error = RobotConfig::parse("[servo]\ngain = \"high\"\n", "cell.toml")
            .expect_err("a string is not a gain");
        let text = error.to_string();
        assert!(text.contains("expected a number (e.g. `300.0`)"), "{text}");
        assert!(!text.contains("f64"), "{text}");
        assert_eq!(
            plain_types("invalid type: string \"x\", expected u16"),
            "invalid type: string \"x\", expected a whole number (a port: 1-65535)"
        );
    }

    const DOCUMENTED: &str = include_str!("../../stdlib/robot.toml");

    /// The first problem's 1-based line and column.
    fn position(error: &ConfigError) -> (usize, usize, String) {
        let ConfigError::Invalid { file, problems } = error else {
            panic!("not an invalid-settings error: {error}");
        };
        let (line, col) = file.line_col(problems[0].span.start);
        (line, col, problems[0].message.clone())
    }

    #[test]
    fn the_documented_file_is_exactly_the_defaults() {
        assert_eq!(
            RobotConfig::parse(DOCUMENTED, "stdlib/robot.toml").unwrap(),
            RobotConfig::default()
        );
        assert_eq!(
            RobotConfig::parse("", "empty.toml").unwrap(),
            RobotConfig::default()
        );
    }

    #[test]
    fn a_file_names_only_what_it_changes() {
        let text = "[servo]\ngain = 500\n\n[wrench]\nreported_at = \"tcp\"\nfilter_cutoff_hz = 20\n";
        let config = RobotConfig::parse(text, "mine.toml").unwrap();
        assert_eq!(config.servo.gain, 500.0);
        assert_eq!(config.servo.lookahead_time, 0.1);
        assert_eq!(config.wrench.reported_at, ReportedAt::Tcp);
        assert_eq!(config.wrench.filter_cutoff_hz, 20.0);
        assert_eq!(config.ports, Ports::default());
    }

    #[test]
    fn bad_syntax_names_line_and_column() {
        let error = RobotConfig::parse("[servo]\ngain = = 3\n", "bad.toml").unwrap_err();
        let (line, col, _) = position(&error);
        assert_eq!(line, 2);
        assert!(col >= 6, "column {col}");
        assert!(error.to_string().starts_with("bad.toml:2:"), "{error}");
    }

    #[test]
    fn an_unknown_key_is_refused_where_it_is_written() {
        let error =
            RobotConfig::parse("[servo]\nlookahead_time = 0.1\ngian = 300\n", "typo.toml").unwrap_err();
        let (line, col, message) = position(&error);
        assert_eq!((line, col), (3, 1));
        assert!(message.contains("`gian`"), "{message}");
        let error = RobotConfig::parse("[serv]\n", "typo.toml").unwrap_err();
        assert!(position(&error).2.contains("`serv`"), "{error}");
    }

    #[test]
    fn an_out_of_range_value_points_at_its_value() {
        let text = "[ports]\nrtde = 30004\n\n[servo]\nlookahead_time = 0.5\n";
        let error = RobotConfig::parse(text, "range.toml").unwrap_err();
        let (line, col, message) = position(&error);
        assert_eq!((line, col), (5, 18));
        assert_eq!(message, "`servo.lookahead_time` is 0.5 s, outside 0.03–0.2 s");

        let error = RobotConfig::parse("[link]\ntimeout_ms = 1\n", "range.toml").unwrap_err();
        assert_eq!(position(&error).0, 2);
        // A dotted key at the top level is located too.
        let error = RobotConfig::parse("approach.settle_s = -1\n", "dotted.toml").unwrap_err();
        assert_eq!(position(&error).0, 1);
        assert!(position(&error).2.contains("`approach.settle_s`"));
    }

    #[test]
    fn problems_become_diagnostics_in_the_source_map() {
        let error = RobotConfig::parse("[payload]\nmass_kg = 9\n", "heavy.toml").unwrap_err();
        let mut sources = SourceMap::new();
        let diagnostics = error.diagnostics(&mut sources).unwrap();
        assert_eq!(diagnostics.len(), 1);
        let span = diagnostics[0].span;
        assert_eq!(sources.get(span.file).name, "heavy.toml");
        assert_eq!(sources.slice(span), "9");
        let unreadable = RobotConfig::load(Path::new("/nonexistent/robot.toml")).unwrap_err();
        assert!(unreadable.diagnostics(&mut sources).is_none());
        assert!(unreadable.to_string().contains("/nonexistent/robot.toml"));
    }
}
