//! The virtual UR5e controller: plain data stepped by [`Controller::cycle`] once per 2 ms, the
//! controller's real-time period. It runs shovel's robot program (the register protocol of
//! `robot::program`: HOLD / SERVO / STOP in `input_int_register_24`, the sequence in register 25,
//! the joint target in `input_double_register_24..29`) with a documented servo model, the RTDE
//! watchdog, the terrain's wrench on the scoop and the cell's protective stop, and publishes every
//! cycle an [`Outputs`] snapshot that the RTDE server packs. No sockets and no threads here, so
//! each behaviour is unit-tested by stepping cycles.
//!
//! # One cycle, in order
//! 1. The clock advances by [`CYCLE_S`].
//! 2. The program (if one runs) checks its watchdog, reads command, sequence and target, echoes
//!    the sequence and writes its state.
//! 3. The arm moves: servo dynamics while the program runs, a linear joint-space deceleration
//!    after a stop, at rest otherwise.
//! 4. The terrain answers the scoop's motion with a wrench; beyond the cell's limits it is a
//!    protective stop: the arm halts and the program ends.
//! 5. The outputs (joints, TCP pose / speed / force, modes, status bits, registers) are published.

use super::program::{DEFAULT_STOP_DECELERATION, ProgramSettings};
use crate::backend::pstop::ProtectiveStop;
use crate::backend::realistic::{ArmModel, FtSensor, ServoLag};
use crate::backend::sim::Medium;
use crate::geometry::{Pose, diff};
use crate::robot::preflight::HOME;
use crate::robot::ur5e::{self, JOINT_SPEED, Joints};
use crate::routine::{Cell, Tool};
use nalgebra::Vector3;

pub use super::status::{
    ProgramState, RobotMode, RuntimeState, SafetyMode, StartRefused, Status, StopReason, StopReport,
    UnlockTooEarly,
};
pub use super::variables::{InputBank, Outputs};

/// The controller's real-time period (s): 500 Hz on the e-Series.
pub const CYCLE_S: f64 = 0.002;

/// Earliest time after a protective stop at which the dashboard may unlock it (s), as on the
/// real controller.
pub const UNLOCK_DELAY_S: f64 = 5.0;

pub use crate::backend::realistic::sensor::SENSOR_BIAS;

/// A change of the speed slider at a controller time (`shovel emulate --speed-scaling`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SpeedChange {
    pub at_s: f64,
    pub fraction: f64,
}

/// What the running program holds between cycles.
#[derive(Debug, Clone, Copy)]
struct Running {
    settings: ProgramSettings,
    /// The servo target at the start and at the end of this cycle (rad).
    path_start: Joints,
    target: Joints,
    target_velocity: Joints,
    /// Write count of the watched register last seen, and when it last changed.
    seen_writes: Option<u64>,
    last_write_s: f64,
}

#[derive(Debug, Clone, Copy, PartialEq)]
enum Motion {
    AtRest,
    Servo,
    Decelerate { rad_per_s2: f64 },
}

/// The virtual controller: arm, program, safety, terrain.
pub struct Controller {
    medium: Box<dyn Medium + Send>,
    tool_flange_inverse: Pose,
    /// The cell's stop rule on the terrain's wrench, filtered as the virtual sensor reports it.
    pstop: ProtectiveStop,
    cycles: u64,
    q: Joints,
    qd: Joints,
    start_joints: Joints,
    motion: Motion,
    program: Option<Running>,
    last_program: Option<ProgramSettings>,
    program_state: ProgramState,
    runtime_state: RuntimeState,
    robot_mode: RobotMode,
    safety: SafetyMode,
    /// The fraction of full speed the program runs at (`speed_scaling`).
    speed_scaling: f64,
    pstop_at_s: Option<f64>,
    seen_packages: u64,
    last_input_write_s: Option<f64>,
    rested_at_s: Option<f64>,
    stopped_at_s: Option<f64>,
    moved: bool,
    last_stop: Option<StopReason>,
    /// The last program's end, until the emulator's loop has logged it.
    unreported_stop: Option<StopReport>,
    flange: Pose,
    outputs: Outputs,
    /// The realistic model's servo (one per program, for its lookahead and gain) and sensor;
    /// `None` in the ideal model.
    realistic: Option<Realistic>,
    /// Speed-slider changes still to come, in time order.
    speed_schedule: Vec<SpeedChange>,
}

/// The realistic arm's state ([`crate::backend::realistic`]).
struct Realistic {
    servo: Option<ServoLag>,
    sensor: FtSensor,
    /// The tool's true mass (kg): what the set payload leaves unmodelled is the difference.
    tool_mass_kg: Option<f64>,
}

impl Controller {
    /// A controller with the arm at rest at [`HOME`], no program, safety normal.
    pub fn new(tool: &Tool, cell: &Cell, medium: Box<dyn Medium + Send>) -> Controller {
        let flange = ur5e::forward(&HOME);
        let mut controller = Controller {
            medium,
            tool_flange_inverse: tool.flange.inverse(),
            pstop: ProtectiveStop::new(&cell.limits, tool),
            cycles: 0,
            q: HOME,
            qd: [0.0; 6],
            start_joints: HOME,
            motion: Motion::AtRest,
            program: None,
            last_program: None,
            program_state: ProgramState::NotRunning,
            runtime_state: RuntimeState::Stopped,
            robot_mode: RobotMode::Running,
            safety: SafetyMode::Normal,
            speed_scaling: 1.0,
            pstop_at_s: None,
            seen_packages: 0,
            last_input_write_s: None,
            rested_at_s: None,
            stopped_at_s: None,
            moved: false,
            last_stop: None,
            unreported_stop: None,
            flange,
            outputs: Outputs::default(),
            realistic: None,
            speed_schedule: Vec::new(),
        };
        controller.publish([0.0; 6], &[0.0; 6], &nalgebra::Vector6::zeros());
        controller
    }

    /// Runs the arm and sensor on `model`; with the realistic one, `tool_mass_kg` is the tool's
    /// true mass, whose weight beyond the payload a program sets is in every reading (`None`:
    /// the payload is always right).
    pub fn set_arm(&mut self, model: &ArmModel, tool_mass_kg: Option<f64>) {
        self.realistic = model.sensor().map(|settings| Realistic {
            servo: None,
            sensor: FtSensor::new(*settings),
            tool_mass_kg,
        });
        self.set_unmodelled_mass();
    }

    /// Changes the speed slider at the given controller times (sorted here).
    pub fn set_speed_schedule(&mut self, mut changes: Vec<SpeedChange>) {
        changes.sort_by(|a, b| b.at_s.total_cmp(&a.at_s));
        self.speed_schedule = changes;
    }

    /// The realistic sensor's unmodelled mass: the tool's minus the payload set (none: zero).
    fn set_unmodelled_mass(&mut self) {
        let payload = self.last_program.and_then(|p| p.payload);
        if let Some(realistic) = self.realistic.as_mut() {
            let set_kg = payload.map_or(0.0, |p| p.mass_kg);
            let cog_m = payload.map_or([0.0; 3], |p| p.cog_m);
            let mass_kg = realistic.tool_mass_kg.map_or(0.0, |tool| tool - set_kg);
            realistic.sensor.set_unmodelled_mass(mass_kg, cog_m);
        }
    }

    /// The last program's end if it has not been taken yet (each end is reported once).
    pub fn take_stop_report(&mut self) -> Option<StopReport> {
        self.unreported_stop.take()
    }

    /// Controller time (s since start).
    pub fn time_s(&self) -> f64 {
        self.cycles as f64 * CYCLE_S
    }

    /// The snapshot of the last cycle, what RTDE serves.
    pub fn outputs(&self) -> &Outputs {
        &self.outputs
    }

    pub fn status(&self) -> Status {
        Status {
            time_s: self.time_s(),
            joints: self.q,
            joint_velocity: self.qd,
            runtime_state: self.runtime_state,
            safety: self.safety,
            program_state: self.program_state,
            last_input_write_s: self.last_input_write_s,
            rested_at_s: self.rested_at_s,
            stopped_at_s: self.stopped_at_s,
            moved: self.moved,
            held_volume_m3: self.medium.held_volume(),
            last_stop: self.last_stop,
            payload: self.last_program.and_then(|p| p.payload),
        }
    }

    pub fn robot_mode(&self) -> RobotMode {
        self.robot_mode
    }

    pub fn program_running(&self) -> bool {
        self.program.is_some()
    }

    /// Starts (or replaces) shovel's program: it holds the current joints and reports READY.
    pub fn start_program(&mut self, settings: ProgramSettings) -> Result<(), StartRefused> {
        if !matches!(self.safety, SafetyMode::Normal | SafetyMode::Reduced) {
            return Err(StartRefused::ProtectiveStop);
        }
        if self.robot_mode != RobotMode::Running {
            return Err(StartRefused::NotRunning);
        }
        let now = self.time_s();
        self.program = Some(Running {
            settings,
            path_start: self.q,
            target: self.q,
            target_velocity: [0.0; 6],
            seen_writes: None,
            last_write_s: now,
        });
        self.last_program = Some(settings);
        if let Some(realistic) = self.realistic.as_mut() {
            realistic.servo = Some(ServoLag::new(
                settings.lookahead_time_s,
                settings.gain,
                CYCLE_S,
                &self.q,
            ));
        }
        self.set_unmodelled_mass();
        self.motion = Motion::Servo;
        self.program_state = ProgramState::Ready;
        self.runtime_state = RuntimeState::Playing;
        self.rested_at_s = None;
        Ok(())
    }

    /// Dashboard `play`: restarts the last program; false when none was ever uploaded.
    pub fn play(&mut self) -> Result<bool, StartRefused> {
        match self.last_program {
            Some(settings) => self.start_program(settings).map(|()| true),
            None => Ok(false),
        }
    }

    /// Ends the program; the arm decelerates at `deceleration` (rad/s²) or halts at once.
    fn end_program(&mut self, reason: StopReason, deceleration: Option<f64>) {
        if self.program.take().is_none() {
            // No program: only a halt (P-stop, power off) cuts a running deceleration short.
            if deceleration.is_none() && self.motion != Motion::AtRest {
                self.qd = [0.0; 6];
                self.motion = Motion::AtRest;
                self.runtime_state = RuntimeState::Stopped;
                self.rested_at_s = Some(self.time_s());
            }
            return;
        }
        self.program_state = ProgramState::Stopped;
        self.last_stop = Some(reason);
        self.unreported_stop = Some(StopReport {
            reason,
            at_s: self.time_s(),
            silence_s: None,
        });
        self.stopped_at_s = Some(self.time_s());
        self.rested_at_s = None;
        match deceleration {
            Some(rad_per_s2) => {
                self.motion = Motion::Decelerate { rad_per_s2 };
                self.runtime_state = RuntimeState::Stopping;
            }
            None => {
                self.qd = [0.0; 6];
                self.motion = Motion::AtRest;
                self.runtime_state = RuntimeState::Stopped;
                self.rested_at_s = Some(self.time_s());
            }
        }
    }

    /// Dashboard `stop`: the program ends, the arm decelerates like stopj.
    pub fn stop_program(&mut self) {
        let deceleration = self.stop_deceleration();
        self.end_program(StopReason::Dashboard, Some(deceleration));
    }

    fn stop_deceleration(&self) -> f64 {
        self.program.map_or(DEFAULT_STOP_DECELERATION, |p| {
            p.settings.stop_deceleration_rad_per_s2
        })
    }

    /// Dashboard `power off`: the program ends and the arm halts.
    pub fn power_off(&mut self) {
        self.end_program(StopReason::Dashboard, None);
        self.robot_mode = RobotMode::PowerOff;
    }

    /// Dashboard `power on`: powered, brakes still engaged (IDLE).
    pub fn power_on(&mut self) {
        if self.robot_mode == RobotMode::PowerOff {
            self.robot_mode = RobotMode::Idle;
        }
    }

    /// Dashboard `brake release`: RUNNING once powered.
    pub fn brake_release(&mut self) {
        if self.robot_mode != RobotMode::PowerOff {
            self.robot_mode = RobotMode::Running;
        }
    }

    /// A protective stop now: the arm halts, the program ends.
    pub fn protective_stop(&mut self) {
        if self.safety == SafetyMode::ProtectiveStop {
            return;
        }
        self.safety = SafetyMode::ProtectiveStop;
        self.pstop_at_s = Some(self.time_s());
        self.end_program(StopReason::ProtectiveStop, None);
    }

    /// The emergency-stop button: the arm halts at once, the program ends, and nothing clears it
    /// but `restart safety` (on a robot: releasing the button, then the pendant).
    pub fn emergency_stop(&mut self) {
        self.safety = SafetyMode::RobotEmergencyStop;
        self.pstop_at_s = None;
        self.end_program(StopReason::EmergencyStop, None);
    }

    /// Dashboard `unlock protective stop`: accepted only [`UNLOCK_DELAY_S`] after the stop (a
    /// controller that is not stopped accepts it as a no-op, like the real one).
    pub fn unlock_protective_stop(&mut self) -> Result<(), UnlockTooEarly> {
        if self.safety == SafetyMode::RobotEmergencyStop {
            return Ok(());
        }
        if let Some(at) = self.pstop_at_s {
            let elapsed_s = self.time_s() - at;
            if elapsed_s < UNLOCK_DELAY_S - 1e-9 {
                return Err(UnlockTooEarly { elapsed_s });
            }
        }
        self.safety = SafetyMode::Normal;
        self.pstop_at_s = None;
        Ok(())
    }

    /// Scales the arm's speed to `fraction` (0–1), as the speed slider or a safety limit would:
    /// reported as `speed_scaling`, and the servo follows at that fraction of its speed.
    pub fn set_speed_scaling(&mut self, fraction: f64) {
        self.speed_scaling = fraction.clamp(0.0, 1.0);
    }

    /// Switches reduced mode on or off (a safety input); no effect in a stop.
    pub fn set_reduced_mode(&mut self, on: bool) {
        self.safety = match (self.safety, on) {
            (SafetyMode::Normal, true) => SafetyMode::Reduced,
            (SafetyMode::Reduced, false) => SafetyMode::Normal,
            (other, _) => other,
        };
    }

    /// Dashboard `restart safety`: clears the stop, and (as on the real controller) the arm
    /// comes back powered off.
    pub fn restart_safety(&mut self) {
        self.end_program(StopReason::Dashboard, None);
        self.safety = SafetyMode::Normal;
        self.pstop_at_s = None;
        self.robot_mode = RobotMode::PowerOff;
    }

    /// One 2 ms cycle (see the module doc for the order).
    pub fn cycle(&mut self, inputs: &InputBank) {
        self.cycles += 1;
        let now = self.time_s();
        while let Some(change) = self.speed_schedule.last().filter(|c| c.at_s <= now + 1e-9) {
            self.speed_scaling = change.fraction.clamp(0.0, 1.0);
            self.speed_schedule.pop();
        }
        if inputs.packages != self.seen_packages {
            self.seen_packages = inputs.packages;
            self.last_input_write_s = Some(now);
        }
        self.run_program(inputs, now);
        let previous_qd = self.qd;
        self.move_arm(now);
        let qdd = std::array::from_fn(|i| (self.qd[i] - previous_qd[i]) / CYCLE_S);
        let from = self.flange;
        self.flange = ur5e::forward(&self.q);
        let tcp = self.flange * self.tool_flange_inverse;
        let raw = self
            .medium
            .step(&(from * self.tool_flange_inverse), &tcp, CYCLE_S);
        let reading = self.pstop.read(&raw, &tcp);
        if reading.tripped {
            self.protective_stop();
        }
        let tcp_speed = diff(&self.flange, &from) / CYCLE_S;
        self.publish(qdd, &tcp_speed.into(), &reading.wrench);
    }

    /// Step 2: the program's main loop for this cycle.
    fn run_program(&mut self, inputs: &InputBank, now: f64) {
        let Some(program) = self.program.as_mut() else {
            return;
        };
        if let Some(watchdog) = program.settings.watchdog {
            let writes = inputs.int_writes[watchdog.register];
            match program.seen_writes {
                Some(seen) if seen == writes => {
                    let (silence, period) = (now - program.last_write_s, 1.0 / watchdog.frequency_hz);
                    if silence > period + 1e-9 {
                        let deceleration = program.settings.stop_deceleration_rad_per_s2;
                        self.end_program(StopReason::Watchdog, Some(deceleration));
                        if let Some(report) = self.unreported_stop.as_mut() {
                            report.silence_s = Some((silence, period));
                        }
                        return;
                    }
                }
                Some(_) => {
                    program.seen_writes = Some(writes);
                    program.last_write_s = now;
                }
                None => program.seen_writes = Some(writes),
            }
        }
        program.path_start = program.target;
        program.target_velocity = [0.0; 6];
        let target = std::array::from_fn(|i| inputs.double[24 + i]);
        match inputs.int[24] {
            1 if target.iter().all(|x: &f64| x.is_finite()) => {
                program.target_velocity = std::array::from_fn(|i| (target[i] - program.target[i]) / CYCLE_S);
                program.target = target;
                self.program_state = ProgramState::Servoing;
            }
            2 => {
                self.outputs.int_registers[25] = inputs.int[25];
                let deceleration = program.settings.stop_deceleration_rad_per_s2;
                self.end_program(StopReason::Command, Some(deceleration));
                return;
            }
            // HOLD, and anything the program does not know (or a non-finite target): hold.
            _ => self.program_state = ProgramState::Ready,
        }
        self.outputs.int_registers[25] = inputs.int[25];
    }

    /// Step 3. Servo model (UR's filter is unpublished): q̇ = q̇_target + (q_target − q)/τ with
    /// τ = lookahead_time · 300 / gain, each joint clamped to π rad/s. The target moves along a
    /// ramp from the previous target to the new one over the cycle, and the error is taken
    /// against the ramp's start, so a constant-speed target is followed with no steady lag.
    fn move_arm(&mut self, now: f64) {
        match self.motion {
            Motion::AtRest => self.qd = [0.0; 6],
            Motion::Servo => {
                // Speed scaling slows the program's time: servoj follows at that fraction.
                let scale = self.speed_scaling;
                let servo = self.realistic.as_mut().and_then(|r| r.servo.as_mut());
                if let (Some(program), Some(servo)) = (&self.program, servo) {
                    self.qd = servo.step(&self.q, &program.target, scale, JOINT_SPEED, CYCLE_S);
                } else if let Some(program) = &self.program {
                    let tau = program.settings.time_constant_s();
                    for i in 0..6 {
                        let qd =
                            scale * (program.target_velocity[i] + (program.path_start[i] - self.q[i]) / tau);
                        self.qd[i] = qd.clamp(-JOINT_SPEED, JOINT_SPEED);
                    }
                }
            }
            Motion::Decelerate { rad_per_s2 } => {
                // stopj: linear in joint space, the fastest joint slows at the deceleration.
                let fastest = self.qd.iter().fold(0.0_f64, |m, v| m.max(v.abs()));
                let step = rad_per_s2 * CYCLE_S;
                if fastest <= step {
                    self.qd = [0.0; 6];
                    self.motion = Motion::AtRest;
                    self.runtime_state = RuntimeState::Stopped;
                    self.rested_at_s = Some(now);
                } else {
                    let scale = (fastest - step) / fastest;
                    self.qd = self.qd.map(|v| v * scale);
                }
            }
        }
        for i in 0..6 {
            self.q[i] += self.qd[i] * CYCLE_S;
        }
        if !self.moved && ur5e::joint_distance(&self.q, &self.start_joints) > 1e-12 {
            self.moved = true;
        }
    }

    /// Step 5: fills the snapshot RTDE serves.
    fn publish(&mut self, qdd: Joints, tcp_speed: &[f64; 6], wrench: &nalgebra::Vector6<f64>) {
        let out = &mut self.outputs;
        out.timestamp = self.cycles as f64 * CYCLE_S;
        out.actual_q = self.q;
        out.actual_qd = self.qd;
        // Ideal joint servos: the joints are where the motion generator puts them.
        out.target_q = self.q;
        out.target_qd = self.qd;
        out.target_qdd = qdd;
        let position = self.flange.translation.vector;
        let rotation = self.flange.rotation.scaled_axis();
        out.tcp_pose = [
            position.x, position.y, position.z, rotation.x, rotation.y, rotation.z,
        ];
        out.tcp_speed = *tcp_speed;
        // The terrain's wrench is about the TCP (the scoop frame); the controller reports
        // torques about the flange: τ_flange = τ_tcp + (p_tcp − p_flange) × F.
        let force = Vector3::new(wrench[0], wrench[1], wrench[2]);
        let tcp = (self.flange * self.tool_flange_inverse).translation.vector;
        let torque = Vector3::new(wrench[3], wrench[4], wrench[5]) + (tcp - position).cross(&force);
        let measured = [force.x, force.y, force.z, torque.x, torque.y, torque.z];
        out.tcp_force = match self.realistic.as_mut() {
            Some(realistic) => realistic.sensor.read(&measured, &self.flange.rotation, CYCLE_S),
            None => std::array::from_fn(|i| measured[i] + SENSOR_BIAS[i]),
        };
        out.elbow_position = ur5e::link_frames(&self.q)[1].translation.vector.into();
        out.robot_mode = self.robot_mode as i32;
        out.safety_mode = self.safety as i32;
        out.speed_scaling = self.speed_scaling;
        out.safety_status_bits = match self.safety {
            SafetyMode::Normal => 1,
            // Reduced mode (bit 1).
            SafetyMode::Reduced => 1 << 1,
            // Protective stopped (bit 2) and stopped due to safety (bit 10).
            SafetyMode::ProtectiveStop => (1 << 2) | (1 << 10),
            // Robot emergency stop (bit 6), emergency stopped (bit 7), stopped due to safety.
            SafetyMode::RobotEmergencyStop => (1 << 6) | (1 << 7) | (1 << 10),
        };
        let powered = self.robot_mode != RobotMode::PowerOff;
        out.robot_status_bits = u32::from(powered) | (u32::from(self.program.is_some()) << 1);
        out.runtime_state = self.runtime_state as u32;
        out.int_registers[24] = self.program_state as i32;
    }
}

#[cfg(test)]
#[path = "controller_tests.rs"]
mod tests;

/// A controller with the stdlib lab cell and scoop in free air: what the unit tests of the
/// controller, the dashboard and the script ports start from.
#[cfg(test)]
pub(crate) fn in_air() -> Controller {
    let (cell, tool) = crate::check::equipment::lab_equipment().expect("stdlib equipment");
    Controller::new(&tool, &cell, Box::new(crate::backend::sim::Air))
}

#[cfg(test)]
#[path = "realistic_tests.rs"]
mod realistic_tests;
