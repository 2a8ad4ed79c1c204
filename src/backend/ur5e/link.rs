//! The RTDE link to a UR5e as the robot loop uses it: the handshake, the one output
//! recipe the loop reads at 500 Hz, the one input recipe it writes (shovel's register protocol,
//! [`crate::robot::program`]), and the bookkeeping of how well the loop keeps up ([`Latency`]).
//! Reading and writing allocate nothing: fields are read at indices fixed at setup, commands are
//! written into one preallocated payload.
//!
//! Every read waits at most the link timeout; a timeout or a closed socket is an error that ends
//! the routine (no reconnecting mid-routine: the robot program's watchdog stops the arm).

use super::latency::Latency;
use crate::robot::program::{Command, ProgramState, registers};
use crate::robot::ur5e::Joints;
use crate::rtde::{ControllerVersion, Recipe, RtdeClient, RtdeError};
use crate::trajectory::DT;
use std::net::SocketAddr;
use std::time::{Duration, Instant};
use thiserror::Error;

/// The output recipe, in this order (indices below depend on it).
pub const STATE_VARIABLES: [&str; 15] = [
    "timestamp",
    "actual_q",
    "actual_qd",
    "actual_TCP_pose",
    "actual_TCP_force",
    "target_q",
    "robot_mode",
    "safety_mode",
    "safety_status_bits",
    "runtime_state",
    "robot_status_bits",
    "speed_scaling",
    "target_speed_fraction",
    "output_int_register_24",
    "output_int_register_25",
];

/// `robot_mode` RUNNING, `safety_mode` NORMAL, `runtime_state` PLAYING / STOPPED.
pub const ROBOT_MODE_RUNNING: i32 = 7;
pub const SAFETY_MODE_NORMAL: i32 = 1;
pub const SAFETY_MODE_REDUCED: i32 = 2;
pub const RUNTIME_PLAYING: u32 = 2;
/// `safety_status_bits`: protective stop (bit 2) and emergency stops (bits 5, 6, 7).
pub const BIT_PROTECTIVE_STOP: u32 = 1 << 2;
pub const BITS_EMERGENCY_STOP: u32 = (1 << 5) | (1 << 6) | (1 << 7);

/// One state package, decoded.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RobotState {
    /// Controller time (s since it started).
    pub timestamp: f64,
    pub q: Joints,
    pub qd: Joints,
    /// The controller's TCP pose: position and rotation vector, base frame.
    pub tcp_pose: [f64; 6],
    /// The controller's TCP wrench, base axes (torques about its TCP).
    pub tcp_force: [f64; 6],
    pub target_q: Joints,
    pub robot_mode: i32,
    pub safety_mode: i32,
    pub safety_bits: u32,
    pub runtime_state: u32,
    pub robot_status_bits: u32,
    pub speed_scaling: f64,
    pub speed_fraction: f64,
    /// shovel's program state word (`output_int_register_24`).
    pub program_state: i32,
    /// The last sequence number the program applied (`output_int_register_25`).
    pub applied_sequence: i32,
}

#[cfg(test)]
impl RobotState {
    /// A controller ready for a routine, for tests: RUNNING, NORMAL, no program playing, at
    /// full speed, the arm at zero joints.
    pub(crate) fn idle_for_tests() -> RobotState {
        RobotState {
            timestamp: 0.0,
            q: [0.0; 6],
            qd: [0.0; 6],
            tcp_pose: [0.0; 6],
            tcp_force: [0.0; 6],
            target_q: [0.0; 6],
            robot_mode: ROBOT_MODE_RUNNING,
            safety_mode: SAFETY_MODE_NORMAL,
            safety_bits: 1,
            runtime_state: 1,
            robot_status_bits: 0,
            speed_scaling: 1.0,
            speed_fraction: 1.0,
            program_state: 0,
            applied_sequence: 0,
        }
    }
}

impl RobotState {
    pub fn protective_stop(&self) -> bool {
        self.safety_bits & BIT_PROTECTIVE_STOP != 0
    }
    pub fn emergency_stop(&self) -> bool {
        self.safety_bits & BITS_EMERGENCY_STOP != 0
    }
    pub fn program(&self) -> Option<ProgramState> {
        ProgramState::from_code(self.program_state)
    }
}

#[derive(Debug, Error)]
pub enum LinkError {
    #[error(transparent)]
    Rtde(#[from] RtdeError),
    #[error(
        "the controller runs software {0}; shovel needs an e-Series controller (5.x or later) for 500 Hz RTDE"
    )]
    Version(ControllerVersion),
}

/// Indices into [`STATE_VARIABLES`].
mod at {
    pub(super) const TIMESTAMP: usize = 0;
    pub(super) const Q: usize = 1;
    pub(super) const QD: usize = 2;
    pub(super) const TCP_POSE: usize = 3;
    pub(super) const TCP_FORCE: usize = 4;
    pub(super) const TARGET_Q: usize = 5;
    pub(super) const ROBOT_MODE: usize = 6;
    pub(super) const SAFETY_MODE: usize = 7;
    pub(super) const SAFETY_BITS: usize = 8;
    pub(super) const RUNTIME: usize = 9;
    pub(super) const ROBOT_STATUS: usize = 10;
    pub(super) const SPEED_SCALING: usize = 11;
    pub(super) const SPEED_FRACTION: usize = 12;
    pub(super) const PROGRAM_STATE: usize = 13;
    pub(super) const APPLIED_SEQUENCE: usize = 14;
}

pub struct Link {
    client: RtdeClient,
    outputs: Recipe,
    inputs: Recipe,
    payload: Vec<u8>,
    /// The sequence number of the last command sent.
    sequence: i32,
    /// The sequence number sent after the previous state package (what this one should echo).
    answered: Option<i32>,
    /// When the newest state package arrived, until its command is sent.
    pending_since: Option<Instant>,
    last_timestamp: Option<f64>,
    last: Option<RobotState>,
    pub version: ControllerVersion,
    pub latency: Latency,
}

impl Link {
    /// Connects, negotiates protocol 2, checks the controller version and sets up both
    /// recipes, then starts the output stream at 500 Hz. Nothing here moves the arm: no data
    /// package is sent until [`Link::send`].
    pub fn connect(
        addr: SocketAddr,
        connect_timeout: Duration,
        link_timeout: Duration,
    ) -> Result<Link, LinkError> {
        // A controller frees a session's input registers some time after its client has gone:
        // a session that follows another at once (a job's next motion) waits for that, for as
        // long as a connection may take.
        let deadline = std::time::Instant::now() + connect_timeout;
        loop {
            match Link::connect_once(addr, connect_timeout, link_timeout) {
                Err(LinkError::Rtde(crate::rtde::RtdeError::InUse { .. }))
                    if std::time::Instant::now() < deadline =>
                {
                    std::thread::sleep(Duration::from_millis(50));
                }
                done => return done,
            }
        }
    }

    fn connect_once(
        addr: SocketAddr,
        connect_timeout: Duration,
        link_timeout: Duration,
    ) -> Result<Link, LinkError> {
        let mut client = RtdeClient::connect(addr, connect_timeout)?;
        client.request_protocol_version(2)?;
        let version = client.controller_version()?;
        if version.major < 5 {
            return Err(LinkError::Version(version));
        }
        let outputs = client.setup_outputs(1.0 / DT, &STATE_VARIABLES)?;
        let inputs = client.setup_inputs(&registers::INPUT_NAMES)?;
        client.start()?;
        client.set_timeout(link_timeout)?;
        let payload = vec![0; inputs.size];
        Ok(Link {
            client,
            outputs,
            inputs,
            payload,
            sequence: 0,
            answered: None,
            pending_since: None,
            last_timestamp: None,
            last: None,
            version,
            latency: Latency::new(),
        })
    }

    /// The next state package (the newest, if several are waiting).
    pub fn receive(&mut self) -> Result<RobotState, LinkError> {
        let payload = self.client.receive_data()?;
        let received_at = Instant::now();
        let state = decode(&self.outputs, payload)?;
        if let Some(previous) = self.last_timestamp {
            let cycles = ((state.timestamp - previous) / DT).round();
            if cycles > 1.0 {
                let skipped = cycles as u64 - 1;
                self.latency.skipped_packages += skipped;
                self.latency.missed_cycles += skipped;
            }
        }
        if let Some(answered) = self.answered.take()
            && state.applied_sequence < answered
        {
            self.latency.missed_cycles += 1;
        }
        self.last_timestamp = Some(state.timestamp);
        self.pending_since = Some(received_at);
        self.last = Some(state);
        Ok(state)
    }

    /// Sends one command package: the command word, the next sequence number, the target.
    /// Writes HOLD over whatever command the last session left in the registers: a program
    /// uploaded next reads its command register on its first cycle, and a STOP left there by the
    /// previous program's end would end the new one at once. Every upload is preceded by this.
    pub fn clear_command(&mut self, q: &Joints) -> Result<(), LinkError> {
        self.send(Command::Hold, q)
    }

    pub fn send(&mut self, command: Command, target: &Joints) -> Result<(), LinkError> {
        self.sequence = self.sequence.wrapping_add(1);
        let fields = |e| RtdeError::Field {
            doing: "writing a command",
            source: e,
        };
        self.inputs
            .write_i32(&mut self.payload, 0, command.code())
            .map_err(fields)?;
        self.inputs
            .write_i32(&mut self.payload, 1, self.sequence)
            .map_err(fields)?;
        for (j, &angle) in target.iter().enumerate() {
            self.inputs
                .write_f64(&mut self.payload, 2 + j, angle)
                .map_err(fields)?;
        }
        self.client.send_data(&self.inputs, &self.payload)?;
        if let Some(since) = self.pending_since.take() {
            self.latency.add(since.elapsed());
            self.answered = Some(self.sequence);
        }
        Ok(())
    }

    /// The last state package received, if any: what is known of the arm when the link fails.
    pub fn last(&self) -> Option<&RobotState> {
        self.last.as_ref()
    }

    /// The last text message the controller sent, for diagnostics.
    pub fn last_text(&self) -> Option<String> {
        self.client.last_text().map(|t| t.message.clone())
    }
}

/// Reads every field of a state package at its fixed index.
fn decode(recipe: &Recipe, payload: &[u8]) -> Result<RobotState, RtdeError> {
    let read = || -> Result<RobotState, crate::rtde::FieldError> {
        Ok(RobotState {
            timestamp: recipe.read_f64(payload, at::TIMESTAMP)?,
            q: recipe.read_vector6(payload, at::Q)?,
            qd: recipe.read_vector6(payload, at::QD)?,
            tcp_pose: recipe.read_vector6(payload, at::TCP_POSE)?,
            tcp_force: recipe.read_vector6(payload, at::TCP_FORCE)?,
            target_q: recipe.read_vector6(payload, at::TARGET_Q)?,
            robot_mode: recipe.read_i32(payload, at::ROBOT_MODE)?,
            safety_mode: recipe.read_i32(payload, at::SAFETY_MODE)?,
            safety_bits: recipe.read_u32(payload, at::SAFETY_BITS)?,
            runtime_state: recipe.read_u32(payload, at::RUNTIME)?,
            robot_status_bits: recipe.read_u32(payload, at::ROBOT_STATUS)?,
            speed_scaling: recipe.read_f64(payload, at::SPEED_SCALING)?,
            speed_fraction: recipe.read_f64(payload, at::SPEED_FRACTION)?,
            program_state: recipe.read_i32(payload, at::PROGRAM_STATE)?,
            applied_sequence: recipe.read_i32(payload, at::APPLIED_SEQUENCE)?,
        })
    };
    read().map_err(|source| RtdeError::Field {
        doing: "reading the robot state",
        source,
    })
}

// The register numbers in the recipes above are the program's.
const _: () = {
    assert!(registers::COMMAND_INT == 24 && registers::SEQUENCE_INT == 25);
    assert!(registers::TARGET_DOUBLE_FIRST == 24);
    assert!(registers::STATE_INT == 24 && registers::APPLIED_SEQUENCE_INT == 25);
};
