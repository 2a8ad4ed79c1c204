//! The URScript program shovel uploads to the controller before a run. The 500 Hz
//! loop runs in shovel, not on the robot: the program only servos the arm to the joint target
//! shovel writes into the RTDE input registers every 2 ms, echoes what it applied, and stops the
//! arm by itself — through the controller's RTDE watchdog — as soon as those writes stop.
//!
//! The register protocol (all in the 24..47 range UR reserves for external RTDE clients, so a
//! fieldbus on the real robot cannot collide with it) is in [`registers`], [`Command`] and
//! [`ProgramState`]. [`program`] generates the script text from [`ServoSettings`]; the default
//! program is kept as a golden file, `tests/fixtures/robot/shovel_servo.script`.

use serde::Deserialize;
use std::fmt::Write as _;

/// Register numbers of the protocol between shovel and its program.
pub mod registers {
    /// `input_int_register_24`: the [`Command`](super::Command) code.
    pub const COMMAND_INT: usize = 24;
    /// `input_int_register_25`: incremented by shovel on every package it sends. The watchdog
    /// watches it, because it is the one input that changes every cycle whatever the command.
    pub const SEQUENCE_INT: usize = 25;
    /// `input_double_register_24..29`: the joint target q1..q6 (rad).
    pub const TARGET_DOUBLE_FIRST: usize = 24;
    /// `output_int_register_24`: the [`ProgramState`](super::ProgramState) code.
    pub const STATE_INT: usize = 24;
    /// `output_int_register_25`: the last sequence number the program applied, so shovel can
    /// measure latency and missed cycles.
    pub const APPLIED_SEQUENCE_INT: usize = 25;

    /// The RTDE input names shovel writes every cycle, in recipe order: command, sequence,
    /// q1..q6.
    pub const INPUT_NAMES: [&str; 8] = [
        "input_int_register_24",
        "input_int_register_25",
        "input_double_register_24",
        "input_double_register_25",
        "input_double_register_26",
        "input_double_register_27",
        "input_double_register_28",
        "input_double_register_29",
    ];

    /// The RTDE output names the program writes: state, applied sequence.
    pub const OUTPUT_NAMES: [&str; 2] = ["output_int_register_24", "output_int_register_25"];
}

/// What shovel asks the program to do, in `input_int_register_24`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Command {
    /// Stand still: the servo thread stops commanding motion (it brakes once if it was moving).
    Hold,
    /// Servo to the joint target in `input_double_register_24..29`.
    Servo,
    /// Decelerate with `stopj` and end the program.
    Stop,
}

impl Command {
    pub const fn code(self) -> i32 {
        match self {
            Command::Hold => 0,
            Command::Servo => 1,
            Command::Stop => 2,
        }
    }

    pub fn from_code(code: i32) -> Option<Self> {
        [Command::Hold, Command::Servo, Command::Stop]
            .into_iter()
            .find(|c| c.code() == code)
    }
}

/// What the program reports in `output_int_register_24`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ProgramState {
    /// The register's value before the program ever ran.
    NotRunning,
    /// Started and holding.
    Ready,
    /// Servoing to shovel's targets.
    Servoing,
    /// Ended by [`Command::Stop`] or by the watchdog.
    Stopped,
}

impl ProgramState {
    pub const fn code(self) -> i32 {
        match self {
            ProgramState::NotRunning => 0,
            ProgramState::Ready => 1,
            ProgramState::Servoing => 2,
            ProgramState::Stopped => 3,
        }
    }

    pub fn from_code(code: i32) -> Option<Self> {
        [
            ProgramState::NotRunning,
            ProgramState::Ready,
            ProgramState::Servoing,
            ProgramState::Stopped,
        ]
        .into_iter()
        .find(|s| s.code() == code)
    }
}

/// The servo parameters baked into the program (the `[servo]` section of the robot settings).
#[derive(Debug, Clone, Copy, PartialEq, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ServoSettings {
    /// `servoj` look-ahead (s), 0.03–0.2: longer smooths the path and adds lag.
    pub lookahead_time: f64,
    /// `servoj` proportional gain, 100–2000: higher follows more tightly and rings more.
    pub gain: f64,
    /// Least rate (Hz) at which shovel must write the sequence register, 10–500; below it the
    /// controller stops the program. 50 Hz lets ten 2 ms cycles go missing.
    pub watchdog_hz: f64,
    /// Joint deceleration (rad/s²) of the `stopj` that ends a run, 0.5–40 (40 is the joint
    /// acceleration ceiling ur_rtde enforces).
    pub stop_deceleration: f64,
}

impl Default for ServoSettings {
    fn default() -> Self {
        ServoSettings {
            lookahead_time: 0.1,
            gain: 300.0,
            watchdog_hz: 50.0,
            stop_deceleration: 4.0,
        }
    }
}

/// The tool's mass properties for the controller's payload compensation (the `[payload]`
/// section): the program sets them before any motion, so the controller's force estimate and
/// its safety system know the scoop's weight.
#[derive(Debug, Clone, Copy, PartialEq, Default, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Payload {
    /// Tool mass (kg). Absent: the program sets no payload, and the one configured on the
    /// pendant (the installation's) stays in force.
    pub mass_kg: Option<f64>,
    /// Centre of gravity in the flange frame (m).
    pub cog_m: [f64; 3],
    /// Inertia about the centre of gravity, flange axes: Ixx, Iyy, Izz, Ixy, Ixz, Iyz (kg·m²);
    /// zeros let the controller treat the tool as a point mass.
    pub inertia_kg_m2: [f64; 6],
}

impl std::fmt::Display for Payload {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self.mass_kg {
            Some(mass) => write!(
                f,
                "payload {mass} kg at ({}, {}, {}) m from the flange, set by the program",
                self.cog_m[0], self.cog_m[1], self.cog_m[2]
            ),
            None => write!(
                f,
                "payload not set by shovel: the controller's installation payload applies"
            ),
        }
    }
}

/// A servo setting outside the range the controller (or a sane run) accepts.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("`{key}` is {value} {unit}, outside {min}–{max} {unit}")]
pub struct ServoSettingsError {
    /// The field's name, as written in the `[servo]` section.
    pub key: &'static str,
    pub value: f64,
    pub min: f64,
    pub max: f64,
    pub unit: &'static str,
}

impl ServoSettings {
    /// Checks every field against its range (NaN is out of every range); the first failure.
    pub fn validate(&self) -> Result<(), ServoSettingsError> {
        let checks = [
            ("lookahead_time", self.lookahead_time, 0.03, 0.2, "s"),
            ("gain", self.gain, 100.0, 2000.0, ""),
            ("watchdog_hz", self.watchdog_hz, 10.0, 500.0, "Hz"),
            ("stop_deceleration", self.stop_deceleration, 0.5, 40.0, "rad/s²"),
        ];
        for (key, value, min, max, unit) in checks {
            if !(min..=max).contains(&value) {
                return Err(ServoSettingsError {
                    key,
                    value,
                    min,
                    max,
                    unit,
                });
            }
        }
        Ok(())
    }
}

/// The program text for `settings`, which should have passed [`ServoSettings::validate`].
///
/// A script sent to a script port must start with `def name():` in column 1, indent every other
/// line and end with `end`. Globals are declared before the thread that reads them; the servo
/// thread calls `servoj` (which takes one 2 ms cycle) or `sync()` on every pass, and so does the
/// main loop, so neither ever spins without yielding a cycle.
pub fn program(settings: &ServoSettings, payload: &Payload) -> String {
    use registers::*;
    let lookahead = number(settings.lookahead_time);
    let gain = number(settings.gain);
    let watchdog = number(settings.watchdog_hz);
    let deceleration = number(settings.stop_deceleration);
    let (hold, servo, stop) = (Command::Hold.code(), Command::Servo.code(), Command::Stop.code());
    let (ready, servoing, stopped) = (
        ProgramState::Ready.code(),
        ProgramState::Servoing.code(),
        ProgramState::Stopped.code(),
    );
    let payload_line = match payload.mass_kg {
        Some(mass) => format!(
            "set_target_payload({}, [{}], [{}])",
            number(mass),
            payload.cog_m.map(number).join(", "),
            payload.inertia_kg_m2.map(number).join(", ")
        ),
        None => "# no payload in the settings: the installation's payload stays in force".to_string(),
    };
    let mut target_reads = String::new();
    for joint in 0..6 {
        let register = TARGET_DOUBLE_FIRST + joint;
        let _ = writeln!(
            target_reads,
            "      q[{joint}] = read_input_float_register({register})"
        );
    }
    format!(
        r#"def shovel_servo():
  # shovel's servo program. Inputs: int {COMMAND_INT} command ({hold} hold, {servo} servo, {stop} stop),
  # int {SEQUENCE_INT} sequence, doubles {TARGET_DOUBLE_FIRST}..{last_target} joint target (rad).
  # Outputs: int {STATE_INT} state ({ready} ready, {servoing} servoing, {stopped} stopped), int {APPLIED_SEQUENCE_INT} applied sequence.
  textmsg("shovel_servo: starting")
  {payload_line}
  rtde_set_watchdog("input_int_register_{SEQUENCE_INT}", {watchdog}, "stop")
  global latest_target_q = get_actual_joint_positions()
  global servoing = False
  thread servo_thread():
    was_servoing = False
    while True:
      enter_critical
      target_q = latest_target_q
      active = servoing
      exit_critical
      if active:
        servoj(target_q, t=0.002, lookahead_time={lookahead}, gain={gain})
      elif was_servoing:
        stopj({deceleration})
      else:
        sync()
      end
      was_servoing = active
    end
  end
  write_output_integer_register({APPLIED_SEQUENCE_INT}, read_input_integer_register({SEQUENCE_INT}))
  write_output_integer_register({STATE_INT}, {ready})
  servo_handle = run servo_thread()
  textmsg("shovel_servo: ready")
  while True:
    command = read_input_integer_register({COMMAND_INT})
    sequence = read_input_integer_register({SEQUENCE_INT})
    if command == {stop}:
      break
    end
    if command == {servo}:
      # A fresh list each cycle, so the servo thread's copy is never written in place.
      q = [0.0, 0.0, 0.0, 0.0, 0.0, 0.0]
{target_reads}      enter_critical
      latest_target_q = q
      servoing = True
      exit_critical
      write_output_integer_register({STATE_INT}, {servoing})
    else:
      enter_critical
      servoing = False
      exit_critical
      write_output_integer_register({STATE_INT}, {ready})
    end
    write_output_integer_register({APPLIED_SEQUENCE_INT}, sequence)
    sync()
  end
  kill servo_handle
  stopj({deceleration})
  write_output_integer_register({STATE_INT}, {stopped})
  textmsg("shovel_servo: stopped")
end
"#,
        last_target = TARGET_DOUBLE_FIRST + 5,
    )
}

/// Shortest text that reads back as the same `f64`, always with a decimal point (`300.0`).
fn number(value: f64) -> String {
    format!("{value:?}")
}

#[cfg(test)]
mod tests {
    use super::*;

    const GOLDEN: &str = include_str!("../../tests/fixtures/robot/shovel_servo.script");

    #[test]
    fn the_default_program_matches_the_golden_file() {
        assert_eq!(program(&ServoSettings::default(), &Payload::default()), GOLDEN);
    }

    #[test]
    fn the_program_is_a_well_formed_script() {
        let text = program(&ServoSettings::default(), &Payload::default());
        let mut lines = text.lines();
        assert_eq!(lines.next(), Some("def shovel_servo():"));
        assert_eq!(text.lines().next_back(), Some("end"));
        let body: Vec<&str> = text.lines().skip(1).collect();
        for line in &body[..body.len() - 1] {
            assert!(line.starts_with("  "), "not indented: {line:?}");
        }
    }

    #[test]
    fn the_settings_appear_in_the_forms_the_emulator_reads() {
        let settings = ServoSettings {
            lookahead_time: 0.05,
            gain: 1200.0,
            watchdog_hz: 125.0,
            stop_deceleration: 2.5,
        };
        settings.validate().unwrap();
        let text = program(&settings, &Payload::default());
        assert!(text.contains("\n  rtde_set_watchdog(\"input_int_register_25\", 125.0, \"stop\")\n"));
        assert!(text.contains("servoj(target_q, t=0.002, lookahead_time=0.05, gain=1200.0)"));
        assert_eq!(text.matches("stopj(2.5)").count(), 2);
    }

    #[test]
    fn a_payload_in_the_settings_is_set_before_the_watchdog_and_any_motion() {
        let payload = Payload {
            mass_kg: Some(0.85),
            cog_m: [0.0, 0.01, 0.06],
            inertia_kg_m2: [0.002, 0.002, 0.001, 0.0, 0.0, 0.0],
        };
        let text = program(&ServoSettings::default(), &payload);
        let line = "\n  set_target_payload(0.85, [0.0, 0.01, 0.06], [0.002, 0.002, 0.001, 0.0, 0.0, 0.0])\n";
        let at = text.find(line).expect("the payload line");
        assert!(at < text.find("rtde_set_watchdog").expect("the watchdog"));
        assert!(at < text.find("servoj").expect("servoj"));
        // Without a mass nothing is set (the golden program has only the comment).
        assert!(!GOLDEN.contains("set_target_payload"));
    }

    #[test]
    fn out_of_range_settings_are_refused_by_name() {
        let base = ServoSettings::default();
        let cases = [
            ServoSettings {
                lookahead_time: 0.01,
                ..base
            },
            ServoSettings { gain: 2500.0, ..base },
            ServoSettings {
                watchdog_hz: 5.0,
                ..base
            },
            ServoSettings {
                stop_deceleration: f64::NAN,
                ..base
            },
        ];
        let keys: Vec<&str> = cases.iter().map(|s| s.validate().unwrap_err().key).collect();
        assert_eq!(
            keys,
            ["lookahead_time", "gain", "watchdog_hz", "stop_deceleration"]
        );
        let message = cases[1].validate().unwrap_err().to_string();
        assert!(message.contains("`gain` is 2500"), "{message}");
        assert_eq!(base.validate(), Ok(()));
    }

    #[test]
    fn codes_round_trip_and_match_the_protocol() {
        for command in [Command::Hold, Command::Servo, Command::Stop] {
            assert_eq!(Command::from_code(command.code()), Some(command));
        }
        assert_eq!(Command::Stop.code(), 2);
        assert_eq!(Command::from_code(7), None);
        assert_eq!(ProgramState::from_code(3), Some(ProgramState::Stopped));
        assert_eq!(ProgramState::from_code(-1), None);
        assert_eq!(
            registers::INPUT_NAMES[1],
            format!("input_int_register_{}", registers::SEQUENCE_INT)
        );
        assert_eq!(
            registers::INPUT_NAMES[7],
            format!("input_double_register_{}", registers::TARGET_DOUBLE_FIRST + 5)
        );
    }
}
