//! What the virtual controller reports: the enums behind `runtime_state`, `safety_mode`,
//! `robot_mode` and the program's state register, why a program ended or could not start, and
//! the [`Status`] view the emulator's handle gives tests and the CLI.

use crate::robot::ur5e::Joints;

/// The program register protocol's state word (`output_int_register_24`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ProgramState {
    NotRunning = 0,
    Ready = 1,
    Servoing = 2,
    /// Ended: by STOP, the watchdog, a protective stop, the dashboard or power off.
    Stopped = 3,
}

/// `runtime_state` (ur_rtde's enum; only the states this controller passes through).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum RuntimeState {
    /// The program ended and the arm is still decelerating.
    Stopping = 0,
    Stopped = 1,
    Playing = 2,
}

/// `safety_mode` values the emulator produces.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SafetyMode {
    Normal = 1,
    /// Reduced mode (a safety input or plane switched the reduced limits on); programs run.
    Reduced = 2,
    ProtectiveStop = 3,
    /// The robot's emergency-stop button (the teach pendant's): only a test presses it here.
    RobotEmergencyStop = 7,
}

/// `robot_mode` values the emulator passes through (dashboard power commands).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum RobotMode {
    PowerOff = 3,
    Idle = 5,
    Running = 7,
}

/// Why the last program ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum StopReason {
    /// The program's STOP command (stopj).
    Command,
    /// The RTDE watchdog's register was not written in time.
    Watchdog,
    ProtectiveStop,
    EmergencyStop,
    /// Dashboard `stop`, `power off` or a newly uploaded program refused.
    Dashboard,
}

impl StopReason {
    /// What stopped the program, as the emulator's log says it.
    pub fn describe(self) -> &'static str {
        match self {
            StopReason::Command => "its STOP command",
            StopReason::Watchdog => "the RTDE watchdog (its input register was not written in time)",
            StopReason::ProtectiveStop => "a protective stop",
            StopReason::EmergencyStop => "an emergency stop",
            StopReason::Dashboard => "the dashboard (stop, power off or a newly uploaded program)",
        }
    }
}

/// A program's end, once, for the emulator's log: why, when, and for the watchdog how long the
/// inputs had been silent against its period.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StopReport {
    pub reason: StopReason,
    /// Controller time of the stop (s).
    pub at_s: f64,
    /// For the watchdog: time since the last write of its register, and its period (s).
    pub silence_s: Option<(f64, f64)>,
}

impl std::fmt::Display for StopReport {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "the program stopped at t = {:.3} s: {}",
            self.at_s,
            self.reason.describe()
        )?;
        if let Some((silence, period)) = self.silence_s {
            write!(
                f,
                " — no write for {:.0} ms, the watchdog's period is {:.0} ms",
                silence * 1e3,
                period * 1e3
            )?;
        }
        Ok(())
    }
}

/// Why a program could not start.
#[derive(Debug, Clone, Copy, PartialEq, Eq, thiserror::Error)]
pub enum StartRefused {
    #[error("the robot is protective-stopped; unlock it from the dashboard first")]
    ProtectiveStop,
    #[error("the robot is not running (power on and release the brakes from the dashboard)")]
    NotRunning,
}

/// Why the dashboard's unlock was refused.
#[derive(Debug, Clone, Copy, PartialEq, thiserror::Error)]
#[error("the protective stop happened {elapsed_s:.3} s ago; it can be unlocked 5 s after")]
pub struct UnlockTooEarly {
    pub elapsed_s: f64,
}

/// What tests and the CLI see of the controller.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Status {
    /// Controller time (s since start).
    pub time_s: f64,
    pub joints: Joints,
    pub joint_velocity: Joints,
    pub runtime_state: RuntimeState,
    pub safety: SafetyMode,
    pub program_state: ProgramState,
    /// Controller time of the last cycle that saw a new input package.
    pub last_input_write_s: Option<f64>,
    /// Controller time at which the arm came to rest after the last stop.
    pub rested_at_s: Option<f64>,
    /// Controller time at which the last stop began (the program ended: a command, the
    /// watchdog, a P-stop or the dashboard; [`Status::last_stop`] says which).
    pub stopped_at_s: Option<f64>,
    /// Whether the arm ever left its start joints.
    pub moved: bool,
    /// Bank volume the scoop holds (m³).
    pub held_volume_m3: f64,
    pub last_stop: Option<StopReason>,
    /// The payload the last program set (`None`: it set none, or no program ran).
    pub payload: Option<super::program::PayloadSet>,
}
