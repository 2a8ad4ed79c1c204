//! The sweep's grid, from the command line's text: each `--set KEY=V1,V2,...` is one axis, its
//! values split at top-level commas (a comma inside `( )`, `{ }`, `[ ]` or a string belongs to
//! the value); several axes make the full grid, the first axis varying slowest. Pure text work:
//! the values are evaluated and checked later, like any other dig value ([`super::settings`]).

use thiserror::Error;

/// One `--set` flag: a dotted path into the routine and the values it takes, as written.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Axis {
    /// As written: `swivel.amplitude`.
    pub key: String,
    pub values: Vec<String>,
}

impl Axis {
    /// The path's parts: `["swivel", "amplitude"]`.
    pub fn path(&self) -> Vec<&str> {
        self.key.split('.').collect()
    }
}

#[derive(Debug, Clone, PartialEq, Eq, Error)]
pub enum GridError {
    #[error("`--set {0}` needs the form KEY=V1,V2,... (e.g. `swivel.amplitude=pi/16 rad,pi/8 rad`)")]
    NoEquals(String),
    #[error("`--set {0}`: `{1}` is not a path into the routine (dot-separated names, e.g. `dive.curve`)")]
    BadKey(String, String),
    #[error("`--set {0}`: value {1} is empty")]
    EmptyValue(String, usize),
    #[error("`--set {key}` is given twice; one flag lists all the values of a key")]
    DuplicateKey { key: String },
    #[error("`--set {key}` lists `{value}` twice")]
    DuplicateValue { key: String, value: String },
}

/// Reads one `--set` argument.
pub fn parse_axis(arg: &str) -> Result<Axis, GridError> {
    let Some((key, values)) = arg.split_once('=') else {
        return Err(GridError::NoEquals(arg.to_owned()));
    };
    let key = key.trim();
    let is_name = |part: &str| {
        part.chars()
            .next()
            .is_some_and(|c| c.is_ascii_alphabetic() || c == '_')
            && part.chars().all(|c| c.is_ascii_alphanumeric() || c == '_')
    };
    if !key.split('.').all(is_name) {
        return Err(GridError::BadKey(arg.to_owned(), key.to_owned()));
    }
    let values: Vec<String> = split_top_level(values).into_iter().map(str::to_owned).collect();
    if let Some(empty) = values.iter().position(|v| v.is_empty()) {
        return Err(GridError::EmptyValue(arg.to_owned(), empty + 1));
    }
    for (i, value) in values.iter().enumerate() {
        if values[..i].contains(value) {
            return Err(GridError::DuplicateValue {
                key: key.to_owned(),
                value: value.clone(),
            });
        }
    }
    Ok(Axis {
        key: key.to_owned(),
        values,
    })
}

/// Reads every `--set` argument; a key may appear once.
pub fn parse_axes(args: &[String]) -> Result<Vec<Axis>, GridError> {
    let mut axes: Vec<Axis> = Vec::with_capacity(args.len());
    for arg in args {
        let axis = parse_axis(arg)?;
        if axes.iter().any(|a| a.key == axis.key) {
            return Err(GridError::DuplicateKey { key: axis.key });
        }
        axes.push(axis);
    }
    Ok(axes)
}

/// Splits at the commas that are not inside brackets or a string, trimming each part.
/// `pi/16 rad, { amplitude: 1 deg, frequency: 1 Hz }` is two values.
pub fn split_top_level(text: &str) -> Vec<&str> {
    let mut parts = Vec::new();
    let mut depth = 0usize;
    let mut in_string = false;
    let mut start = 0;
    for (i, c) in text.char_indices() {
        match c {
            '"' => in_string = !in_string,
            '(' | '{' | '[' if !in_string => depth += 1,
            ')' | '}' | ']' if !in_string => depth = depth.saturating_sub(1),
            ',' if !in_string && depth == 0 => {
                parts.push(text[start..i].trim());
                start = i + 1;
            }
            _ => {}
        }
    }
    parts.push(text[start..].trim());
    parts
}

/// Every combination of one value per axis, as value indices, the first axis varying slowest
/// (so a grid reads like nested loops in the order the flags were given).
pub fn combinations(axes: &[Axis]) -> Vec<Vec<usize>> {
    let mut out: Vec<Vec<usize>> = vec![Vec::new()];
    for axis in axes {
        out = out
            .into_iter()
            .flat_map(|prefix| {
                (0..axis.values.len()).map(move |v| {
                    let mut next = prefix.clone();
                    next.push(v);
                    next
                })
            })
            .collect();
    }
    out
}

/// What a setting is called in the CSV, the plots and messages: the value alone for a single
/// axis (`pi/8 rad`, the way Fig. 4 labels its levels), `key=value` pairs for a grid.
pub fn label(axes: &[Axis], choice: &[usize]) -> String {
    match (axes, choice) {
        ([axis], [v]) => axis.values[*v].clone(),
        _ => axes
            .iter()
            .zip(choice)
            .map(|(axis, v)| format!("{}={}", axis.key, axis.values[*v]))
            .collect::<Vec<_>>()
            .join(", "),
    }
}

/// The name a command-line value goes by in diagnostics: the flag, and which of its values it
/// is when it has several (each value is its own source text, so excerpts show the right one).
pub fn origin(flag: &str, index: usize, count: usize) -> String {
    if count > 1 {
        format!("{flag} (value {})", index + 1)
    } else {
        flag.to_owned()
    }
}

/// The label of the setting that runs the baseline routine.
pub const BASELINE: &str = "baseline";

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn values_split_at_top_level_commas_only() {
        assert_eq!(
            split_top_level("pi/16 rad, pi/8 rad,3*pi/16 rad"),
            ["pi/16 rad", "pi/8 rad", "3*pi/16 rad"]
        );
        assert_eq!(
            split_top_level("{ amplitude: 1 deg, frequency: 1 Hz }, off"),
            ["{ amplitude: 1 deg, frequency: 1 Hz }", "off"]
        );
        assert_eq!(
            split_top_level("(0.6 m, 0 m, -0.1 m),(0.65 m, 0.1 m, -0.1 m)"),
            ["(0.6 m, 0 m, -0.1 m)", "(0.65 m, 0.1 m, -0.1 m)"]
        );
        assert_eq!(split_top_level(r#""a,b", c"#), [r#""a,b""#, "c"]);
        assert_eq!(split_top_level("0.5"), ["0.5"]);
    }

    #[test]
    fn a_set_flag_is_a_dotted_key_and_its_values() {
        let axis = parse_axis("controller.stiffness.linear=600 N/m, 750 N/m").expect("valid");
        assert_eq!(axis.key, "controller.stiffness.linear");
        assert_eq!(axis.path(), ["controller", "stiffness", "linear"]);
        assert_eq!(axis.values, ["600 N/m", "750 N/m"]);
    }

    #[test]
    fn malformed_set_flags_are_refused_with_the_reason() {
        assert!(matches!(parse_axis("dive.curve"), Err(GridError::NoEquals(_))));
        assert!(matches!(parse_axis("dive..curve=1"), Err(GridError::BadKey(..))));
        assert!(matches!(parse_axis("1dive=1"), Err(GridError::BadKey(..))));
        assert_eq!(
            parse_axis("dive.curve=0.5,,1"),
            Err(GridError::EmptyValue("dive.curve=0.5,,1".into(), 2))
        );
        assert!(matches!(
            parse_axis("dive.curve=0.5, 0.5"),
            Err(GridError::DuplicateValue { .. })
        ));
        let twice = ["dive.curve=0.5".to_owned(), "dive.curve=1".to_owned()];
        assert!(matches!(parse_axes(&twice), Err(GridError::DuplicateKey { .. })));
    }

    #[test]
    fn several_axes_make_the_full_grid_first_axis_slowest() {
        let axes = parse_axes(&["a.x=1,2".to_owned(), "b.y=p,q,r".to_owned()]).expect("valid");
        let grid = combinations(&axes);
        assert_eq!(grid.len(), 6);
        assert_eq!(grid[0], [0, 0]);
        assert_eq!(grid[1], [0, 1]);
        assert_eq!(grid[3], [1, 0]);
        assert_eq!(label(&axes, &grid[5]), "a.x=2, b.y=r");
        assert_eq!(combinations(&axes[..1]).len(), 2);
        assert_eq!(label(&axes[..1], &[1]), "2");
    }
}
