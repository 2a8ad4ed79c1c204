//! What the emulator reads from an uploaded URScript program. The emulator does not interpret
//! URScript: it runs shovel's register protocol natively, and takes from the program text only
//! the numbers that shape it — the watchdog (`rtde_set_watchdog(register, hz, "stop")`), the
//! servo filter (`servoj(…, lookahead_time=L, gain=G)`), the STOP deceleration (`stopj(a)`) and
//! the payload (`set_target_payload(m, [cog], [inertia])`, or the older `set_payload(m, [cog])`).
//! Parsing is tolerant (whitespace, comments, a number given through a `NAME = value`
//! assignment) but values outside the ranges shovel's program generator enforces are refused,
//! as is any program that is not shovel's `def shovel_servo():`.

/// servoj's defaults (URScript manual), used when the program leaves them out.
pub const DEFAULT_LOOKAHEAD_TIME_S: f64 = 0.1;
pub const DEFAULT_GAIN: f64 = 300.0;
/// stopj deceleration when the program's `stopj` argument cannot be read (rad/s²).
pub const DEFAULT_STOP_DECELERATION: f64 = 4.0;

/// The name of shovel's program.
pub const PROGRAM_NAME: &str = "shovel_servo";

const LOOKAHEAD_RANGE_S: (f64, f64) = (0.03, 0.2);
const GAIN_RANGE: (f64, f64) = (100.0, 2000.0);
const WATCHDOG_RANGE_HZ: (f64, f64) = (10.0, 500.0);
const STOP_DECELERATION_RANGE: (f64, f64) = (0.1, 40.0);

/// The RTDE watchdog the program arms (action "stop").
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Watchdog {
    /// The watched `input_int_register_N`.
    pub register: usize,
    pub frequency_hz: f64,
}

/// The payload a program set.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PayloadSet {
    pub mass_kg: f64,
    /// Centre of gravity, flange frame (m).
    pub cog_m: [f64; 3],
    /// Ixx, Iyy, Izz, Ixy, Ixz, Iyz about the centre of gravity (kg·m²); zeros when not given.
    pub inertia_kg_m2: [f64; 6],
}

/// The numbers the emulated program runs with.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ProgramSettings {
    pub watchdog: Option<Watchdog>,
    pub lookahead_time_s: f64,
    pub gain: f64,
    pub stop_deceleration_rad_per_s2: f64,
    /// What `set_target_payload` (or `set_payload`) set; `None`: the installation's payload.
    pub payload: Option<PayloadSet>,
}

impl Default for ProgramSettings {
    fn default() -> ProgramSettings {
        ProgramSettings {
            watchdog: Some(Watchdog {
                register: 25,
                frequency_hz: 50.0,
            }),
            lookahead_time_s: DEFAULT_LOOKAHEAD_TIME_S,
            gain: DEFAULT_GAIN,
            stop_deceleration_rad_per_s2: DEFAULT_STOP_DECELERATION,
            payload: None,
        }
    }
}

impl ProgramSettings {
    /// The servo model's time constant τ = lookahead_time · 300 / gain (s): 0.1 s at the
    /// defaults, 4.5 ms at the stiffest settings (still above the 2 ms cycle, so the model's
    /// explicit step is stable).
    pub fn time_constant_s(&self) -> f64 {
        self.lookahead_time_s * 300.0 / self.gain
    }
}

/// Why a program is refused.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ProgramError {
    #[error("`sec {name}():` is a secondary program; the emulator runs only `def shovel_servo():`")]
    Secondary { name: String },
    #[error("`def {name}():` is not shovel's program; the emulator runs only `def shovel_servo():`")]
    NotShovel { name: String },
    #[error("no `def …():` line in column 1 of the {bytes}-byte program")]
    NoDefinition { bytes: usize },
    #[error("`{parameter}` is {value}{unit}, outside {min}–{max}{unit}")]
    OutOfRange {
        parameter: &'static str,
        value: f64,
        min: f64,
        max: f64,
        unit: &'static str,
    },
    #[error("`{parameter}`: cannot read `{text}` as a number")]
    NotANumber { parameter: &'static str, text: String },
    #[error("the watchdog watches `{name}`; the emulator watches only `input_int_register_0..47`")]
    WatchdogRegister { name: String },
    #[error("the watchdog action is `{action}`; the emulator supports only \"stop\"")]
    WatchdogAction { action: String },
    #[error(
        "`{call}({arguments})` needs a mass, a centre of gravity [x, y, z] and optionally an inertia [6 values], all numbers"
    )]
    Payload { call: &'static str, arguments: String },
}

/// Reads the settings of shovel's program from its text.
pub fn parse_program(text: &str) -> Result<ProgramSettings, ProgramError> {
    let code: Vec<&str> = text.lines().map(strip_comment).collect();
    let header = code
        .iter()
        .find_map(|line| {
            let keyword = ["def ", "sec "].into_iter().find(|k| line.starts_with(k))?;
            let name = line[keyword.len()..].split('(').next().unwrap_or("").trim();
            Some((keyword, name))
        })
        .ok_or(ProgramError::NoDefinition { bytes: text.len() })?;
    match header {
        ("sec ", name) => return Err(ProgramError::Secondary { name: name.into() }),
        (_, name) if name != PROGRAM_NAME => return Err(ProgramError::NotShovel { name: name.into() }),
        _ => {}
    }
    let mut settings = ProgramSettings {
        watchdog: None,
        ..ProgramSettings::default()
    };
    if let Some(args) = call_arguments(&code, "rtde_set_watchdog") {
        let args: Vec<&str> = args.split(',').map(str::trim).collect();
        let name = unquote(args.first().copied().unwrap_or(""));
        let register = name
            .strip_prefix("input_int_register_")
            .and_then(|n| n.parse::<usize>().ok())
            .filter(|n| *n < super::variables::REGISTERS)
            .ok_or_else(|| ProgramError::WatchdogRegister { name: name.into() })?;
        let text = args.get(1).copied().unwrap_or("");
        let frequency_hz = number(&code, "rtde_set_watchdog min_frequency", text)?;
        check_range(
            "rtde_set_watchdog min_frequency",
            frequency_hz,
            WATCHDOG_RANGE_HZ,
            " Hz",
        )?;
        let action = unquote(args.get(2).copied().unwrap_or("\"pause\""));
        if action != "stop" {
            return Err(ProgramError::WatchdogAction {
                action: action.into(),
            });
        }
        settings.watchdog = Some(Watchdog {
            register,
            frequency_hz,
        });
    }
    if let Some(args) = call_arguments(&code, "servoj") {
        for part in args.split(',') {
            let Some((key, value)) = part.split_once('=') else {
                continue;
            };
            match key.trim() {
                "lookahead_time" => {
                    let v = number(&code, "servoj lookahead_time", value)?;
                    check_range("servoj lookahead_time", v, LOOKAHEAD_RANGE_S, " s")?;
                    settings.lookahead_time_s = v;
                }
                "gain" => {
                    let v = number(&code, "servoj gain", value)?;
                    check_range("servoj gain", v, GAIN_RANGE, "")?;
                    settings.gain = v;
                }
                _ => {}
            }
        }
    }
    for call in ["set_target_payload", "set_payload"] {
        if let Some(args) = call_arguments(&code, call) {
            settings.payload = Some(payload(&code, call, args)?);
            break;
        }
    }
    if let Some(args) = call_arguments(&code, "stopj") {
        let first = args.split(',').next().unwrap_or("");
        let first = first.split_once('=').map_or(first, |(_, v)| v);
        if let Ok(v) = number(&code, "stopj a", first) {
            check_range("stopj a", v, STOP_DECELERATION_RANGE, " rad/s²")?;
            settings.stop_deceleration_rad_per_s2 = v;
        }
    }
    Ok(settings)
}

/// The payload of `call(args)`: a mass, a `[x, y, z]` centre of gravity, and, for
/// `set_target_payload`, an optional six-value inertia; the mass within the UR5e's rated 5 kg.
fn payload(code: &[&str], call: &'static str, args: &str) -> Result<PayloadSet, ProgramError> {
    let refused = || ProgramError::Payload {
        call,
        arguments: args.trim().to_string(),
    };
    let flat: Vec<&str> = args
        .split([',', '[', ']'])
        .map(str::trim)
        .filter(|part| !part.is_empty() && !part.contains('='))
        .collect();
    let values: Vec<f64> = flat
        .iter()
        .map(|text| number(code, "payload", text))
        .collect::<Result<_, _>>()
        .map_err(|_| refused())?;
    if !(values.len() == 4 || (call == "set_target_payload" && values.len() == 10)) {
        return Err(refused());
    }
    check_range("payload mass", values[0], (0.0, 5.0), " kg")?;
    let mut inertia_kg_m2 = [0.0; 6];
    if values.len() == 10 {
        inertia_kg_m2.copy_from_slice(&values[4..10]);
    }
    Ok(PayloadSet {
        mass_kg: values[0],
        cog_m: [values[1], values[2], values[3]],
        inertia_kg_m2,
    })
}

/// A line without its `#` comment (a `#` inside a string literal is kept).
fn strip_comment(line: &str) -> &str {
    let mut quoted = false;
    for (i, c) in line.char_indices() {
        match c {
            '"' => quoted = !quoted,
            '#' if !quoted => return &line[..i],
            _ => {}
        }
    }
    line
}

/// The text between the parentheses of the first call of `function` (nested parentheses
/// kept), on one line.
fn call_arguments<'a>(code: &[&'a str], function: &str) -> Option<&'a str> {
    code.iter().find_map(|line| {
        let mut from = 0;
        while let Some(found) = line[from..].find(function) {
            let start = from + found;
            let before = line[..start].chars().next_back();
            let rest = line[start + function.len()..].trim_start();
            let is_call = rest.starts_with('(') && !before.is_some_and(|c| c.is_alphanumeric() || c == '_');
            if is_call {
                let open = line.len() - rest.len();
                let mut depth = 0;
                for (i, c) in line[open..].char_indices() {
                    match c {
                        '(' => depth += 1,
                        ')' if depth == 1 => return Some(&line[open + 1..open + i]),
                        ')' => depth -= 1,
                        _ => {}
                    }
                }
                return None;
            }
            from = start + function.len();
        }
        None
    })
}

fn unquote(text: &str) -> &str {
    text.trim().trim_matches('"').trim_matches('\'')
}

/// A number literal, or a name assigned a literal somewhere in the program (`NAME = 0.1`).
fn number(code: &[&str], parameter: &'static str, text: &str) -> Result<f64, ProgramError> {
    let text = text.trim();
    if let Ok(v) = text.parse::<f64>() {
        return Ok(v);
    }
    let is_name = !text.is_empty() && text.chars().all(|c| c.is_alphanumeric() || c == '_');
    let assigned = is_name
        .then(|| {
            code.iter().find_map(|line| {
                let line = line.trim().strip_prefix("global ").unwrap_or(line.trim());
                let (name, value) = line.split_once('=')?;
                (name.trim() == text).then(|| value.trim().parse::<f64>().ok())?
            })
        })
        .flatten();
    assigned.ok_or_else(|| ProgramError::NotANumber {
        parameter,
        text: text.into(),
    })
}

fn check_range(
    parameter: &'static str,
    value: f64,
    (min, max): (f64, f64),
    unit: &'static str,
) -> Result<(), ProgramError> {
    if value >= min && value <= max {
        Ok(())
    } else {
        Err(ProgramError::OutOfRange {
            parameter,
            value,
            min,
            max,
            unit,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const PROGRAM: &str = "def shovel_servo():\n  # servoj(q, lookahead_time=9, gain=1) in a comment\n  STOP_DECELERATION = 3.0\n  rtde_set_watchdog(\"input_int_register_25\", 125.0, \"stop\")\n  thread servo():\n    servoj(target, t=0.002, lookahead_time=0.05, gain=600)\n  end\n  stopj(STOP_DECELERATION)\nend\n";

    #[test]
    fn the_watchdog_servo_and_stop_numbers_are_read_from_the_text() {
        let settings = parse_program(PROGRAM).expect("shovel's program");
        assert_eq!(
            settings.watchdog,
            Some(Watchdog {
                register: 25,
                frequency_hz: 125.0
            })
        );
        assert_eq!(settings.lookahead_time_s, 0.05);
        assert_eq!(settings.gain, 600.0);
        assert_eq!(settings.stop_deceleration_rad_per_s2, 3.0);
        assert!((settings.time_constant_s() - 0.025).abs() < 1e-15);
    }

    /// The payload shovel's generator writes arrives as it was set; a program without one
    /// leaves the installation's; a malformed or over-rated one is refused.
    #[test]
    fn the_payload_a_program_sets_is_read_back() {
        use crate::robot::program::{Payload, ServoSettings, program};
        let payload = Payload {
            mass_kg: Some(0.85),
            cog_m: [0.0, 0.01, 0.06],
            inertia_kg_m2: [0.002, 0.002, 0.001, 0.0, 0.0, 0.0],
        };
        let read = parse_program(&program(&ServoSettings::default(), &payload)).expect("shovel's program");
        assert_eq!(
            read.payload,
            Some(PayloadSet {
                mass_kg: 0.85,
                cog_m: [0.0, 0.01, 0.06],
                inertia_kg_m2: [0.002, 0.002, 0.001, 0.0, 0.0, 0.0],
            })
        );
        let none = parse_program(&program(&ServoSettings::default(), &Payload::default()))
            .expect("shovel's program");
        assert_eq!(none.payload, None);
        let older =
            parse_program("def shovel_servo():\n  set_payload(1.5, [0, 0, 0.1])\nend\n").expect("parses");
        assert_eq!(
            older.payload.map(|p| (p.mass_kg, p.inertia_kg_m2)),
            Some((1.5, [0.0; 6]))
        );
        for bad in [
            "def shovel_servo():\n  set_target_payload(0.8, [0, 0])\nend\n",
            "def shovel_servo():\n  set_target_payload(heavy, [0, 0, 0])\nend\n",
        ] {
            assert!(
                matches!(parse_program(bad), Err(ProgramError::Payload { .. })),
                "{bad}"
            );
        }
        let over = parse_program("def shovel_servo():\n  set_target_payload(6.0, [0, 0, 0])\nend\n");
        assert!(matches!(over, Err(ProgramError::OutOfRange { .. })), "{over:?}");
    }

    #[test]
    fn other_programs_are_refused_by_name() {
        let other = parse_program("def rtde_control():\n  sync()\nend\n");
        assert_eq!(
            other,
            Err(ProgramError::NotShovel {
                name: "rtde_control".into()
            })
        );
        let secondary = parse_program("sec shovel_servo():\n  textmsg(\"x\")\nend\n");
        assert!(matches!(secondary, Err(ProgramError::Secondary { .. })));
        assert!(matches!(
            parse_program("movej([0,0,0,0,0,0])\n"),
            Err(ProgramError::NoDefinition { .. })
        ));
    }

    #[test]
    fn values_outside_the_generator_ranges_are_refused() {
        let fast = PROGRAM.replace("125.0", "1000");
        assert!(matches!(
            parse_program(&fast),
            Err(ProgramError::OutOfRange { value: 1000.0, .. })
        ));
        let soft = PROGRAM.replace("gain=600", "gain=50");
        assert!(matches!(
            parse_program(&soft),
            Err(ProgramError::OutOfRange { value: 50.0, .. })
        ));
        let pause = PROGRAM.replace("\"stop\"", "\"pause\"");
        assert!(matches!(
            parse_program(&pause),
            Err(ProgramError::WatchdogAction { .. })
        ));
        let garbled = PROGRAM.replace("0.05", "fast");
        assert!(matches!(
            parse_program(&garbled),
            Err(ProgramError::NotANumber { .. })
        ));
    }
}
