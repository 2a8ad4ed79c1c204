//! The controller's RTDE variables, between the sessions and the 500 Hz cycle: the
//! [`InputBank`] RTDE sessions write input registers into (applied at the next cycle), and the
//! [`Outputs`] snapshot each cycle publishes, with the name → field table the sessions use to
//! pack any output recipe with each variable's real type.

/// Number of integer and double registers of each kind (0..23 fieldbus, 24..47 external RTDE).
pub const REGISTERS: usize = 48;

/// The input registers as the last data packages left them.
#[derive(Debug, Clone, PartialEq)]
pub struct InputBank {
    pub int: [i32; REGISTERS],
    pub double: [f64; REGISTERS],
    /// `input_bit_register_64..127`, bit i − 64.
    pub bits: u64,
    /// How often each integer register was written (the watchdog watches writes, not values).
    pub int_writes: [u64; REGISTERS],
    /// Data packages applied so far.
    pub packages: u64,
}

impl Default for InputBank {
    fn default() -> InputBank {
        InputBank {
            int: [0; REGISTERS],
            double: [0.0; REGISTERS],
            bits: 0,
            int_writes: [0; REGISTERS],
            packages: 0,
        }
    }
}

impl InputBank {
    pub fn write_int(&mut self, register: usize, value: i32) {
        if let (Some(slot), Some(writes)) = (self.int.get_mut(register), self.int_writes.get_mut(register)) {
            *slot = value;
            *writes += 1;
        }
    }

    pub fn write_double(&mut self, register: usize, value: f64) {
        if let Some(slot) = self.double.get_mut(register) {
            *slot = value;
        }
    }

    /// `register` is the RTDE number, 64..127.
    pub fn write_bit(&mut self, register: usize, value: bool) {
        if let Some(shift) = register.checked_sub(64).filter(|s| *s < 64) {
            let mask = 1u64 << shift;
            self.bits = if value {
                self.bits | mask
            } else {
                self.bits & !mask
            };
        }
    }
}

/// Everything one cycle publishes (SI units; angles in rad; poses as position + rotation
/// vector in the base frame).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Outputs {
    pub timestamp: f64,
    pub actual_q: [f64; 6],
    pub actual_qd: [f64; 6],
    pub target_q: [f64; 6],
    pub target_qd: [f64; 6],
    pub target_qdd: [f64; 6],
    /// Flange pose (the TCP is unset): x, y, z, rx, ry, rz.
    pub tcp_pose: [f64; 6],
    pub tcp_speed: [f64; 6],
    /// Wrench on the tool, base axes, torques about the flange, plus the sensor bias.
    pub tcp_force: [f64; 6],
    pub elbow_position: [f64; 3],
    pub robot_mode: i32,
    pub safety_mode: i32,
    pub safety_status_bits: u32,
    pub robot_status_bits: u32,
    pub runtime_state: u32,
    /// The controller's speed scaling (1 at full speed; below after a slider move, a safety
    /// limit or on request).
    pub speed_scaling: f64,
    pub int_registers: [i32; REGISTERS],
    pub double_registers: [f64; REGISTERS],
    /// `output_bit_register_64..127`.
    pub bit_registers: u64,
}

impl Default for Outputs {
    fn default() -> Outputs {
        Outputs {
            timestamp: 0.0,
            actual_q: [0.0; 6],
            actual_qd: [0.0; 6],
            target_q: [0.0; 6],
            target_qd: [0.0; 6],
            target_qdd: [0.0; 6],
            tcp_pose: [0.0; 6],
            tcp_speed: [0.0; 6],
            tcp_force: [0.0; 6],
            elbow_position: [0.0; 3],
            robot_mode: 0,
            safety_mode: 0,
            safety_status_bits: 0,
            robot_status_bits: 0,
            runtime_state: 0,
            speed_scaling: 1.0,
            int_registers: [0; REGISTERS],
            double_registers: [0.0; REGISTERS],
            bit_registers: 0,
        }
    }
}

/// Where one output field's value comes from, resolved once per recipe so the 500 Hz stream
/// does no name lookups.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum OutputSource {
    Timestamp,
    ActualQ,
    ActualQd,
    TargetQ,
    TargetQd,
    TargetQdd,
    /// `actual_TCP_pose` and `target_TCP_pose` (the joints track their targets exactly).
    TcpPose,
    TcpSpeed,
    /// `actual_TCP_force` and `ft_raw_wrench`.
    TcpForce,
    ElbowPosition,
    RobotMode,
    /// `safety_mode` and `safety_status`.
    SafetyMode,
    SafetyStatusBits,
    RobotStatusBits,
    RuntimeState,
    SpeedScaling,
    IntRegister(usize),
    DoubleRegister(usize),
    /// `output_bit_register_N`, N in 64..127.
    BitRegister(usize),
    /// A variable the emulator does not model: a plausible constant of its real type.
    Constant(crate::rtde::Value),
}

/// `joint_mode` of a running joint (UR's JOINT_RUNNING_MODE).
const JOINT_RUNNING_MODE: i32 = 253;

impl OutputSource {
    /// The source of output variable `name` whose wire type is `ty`.
    pub fn of(name: &str, ty: crate::rtde::DataType) -> OutputSource {
        use crate::rtde::Value;
        let register = |prefix: &str| name.strip_prefix(prefix).and_then(|n| n.parse::<usize>().ok());
        if let Some(i) = register("output_int_register_").filter(|i| *i < REGISTERS) {
            return OutputSource::IntRegister(i);
        }
        if let Some(i) = register("output_double_register_").filter(|i| *i < REGISTERS) {
            return OutputSource::DoubleRegister(i);
        }
        if let Some(i) = register("output_bit_register_").filter(|i| (64..128).contains(i)) {
            return OutputSource::BitRegister(i);
        }
        match name {
            "timestamp" => OutputSource::Timestamp,
            "actual_q" => OutputSource::ActualQ,
            "actual_qd" => OutputSource::ActualQd,
            "target_q" => OutputSource::TargetQ,
            "target_qd" => OutputSource::TargetQd,
            "target_qdd" => OutputSource::TargetQdd,
            "actual_TCP_pose" | "target_TCP_pose" => OutputSource::TcpPose,
            "actual_TCP_speed" | "target_TCP_speed" => OutputSource::TcpSpeed,
            "actual_TCP_force" | "ft_raw_wrench" => OutputSource::TcpForce,
            "elbow_position" => OutputSource::ElbowPosition,
            "robot_mode" => OutputSource::RobotMode,
            "safety_mode" | "safety_status" => OutputSource::SafetyMode,
            "safety_status_bits" => OutputSource::SafetyStatusBits,
            "robot_status_bits" => OutputSource::RobotStatusBits,
            "runtime_state" => OutputSource::RuntimeState,
            "speed_scaling" => OutputSource::SpeedScaling,
            "target_speed_fraction" => OutputSource::Constant(Value::Double(1.0)),
            "joint_mode" => OutputSource::Constant(Value::Vector6Int32([JOINT_RUNNING_MODE; 6])),
            "joint_temperatures" => OutputSource::Constant(Value::Vector6d([35.0; 6])),
            "actual_main_voltage" | "actual_robot_voltage" => OutputSource::Constant(Value::Double(48.0)),
            "actual_joint_voltage" => OutputSource::Constant(Value::Vector6d([48.0; 6])),
            "actual_robot_current" => OutputSource::Constant(Value::Double(0.8)),
            "actual_execution_time" => OutputSource::Constant(Value::Double(0.3)),
            "actual_tool_accelerometer" => OutputSource::Constant(Value::Vector3d([0.0, 0.0, -9.81])),
            _ => OutputSource::Constant(zero(ty)),
        }
    }
}

/// The zero of a type (for variables the emulator does not model).
pub fn zero(ty: crate::rtde::DataType) -> crate::rtde::Value {
    use crate::rtde::{DataType, Value};
    match ty {
        DataType::Bool => Value::Bool(false),
        DataType::Uint8 => Value::Uint8(0),
        DataType::Uint32 => Value::Uint32(0),
        DataType::Uint64 => Value::Uint64(0),
        DataType::Int32 => Value::Int32(0),
        DataType::Double => Value::Double(0.0),
        DataType::Vector3d => Value::Vector3d([0.0; 3]),
        DataType::Vector6d => Value::Vector6d([0.0; 6]),
        DataType::Vector6Int32 => Value::Vector6Int32([0; 6]),
        DataType::Vector6Uint32 => Value::Vector6Uint32([0; 6]),
    }
}

impl Outputs {
    /// The value `source` has in this snapshot.
    pub fn value(&self, source: OutputSource) -> crate::rtde::Value {
        use crate::rtde::Value;
        match source {
            OutputSource::Timestamp => Value::Double(self.timestamp),
            OutputSource::ActualQ => Value::Vector6d(self.actual_q),
            OutputSource::ActualQd => Value::Vector6d(self.actual_qd),
            OutputSource::TargetQ => Value::Vector6d(self.target_q),
            OutputSource::TargetQd => Value::Vector6d(self.target_qd),
            OutputSource::TargetQdd => Value::Vector6d(self.target_qdd),
            OutputSource::TcpPose => Value::Vector6d(self.tcp_pose),
            OutputSource::TcpSpeed => Value::Vector6d(self.tcp_speed),
            OutputSource::TcpForce => Value::Vector6d(self.tcp_force),
            OutputSource::ElbowPosition => Value::Vector3d(self.elbow_position),
            OutputSource::RobotMode => Value::Int32(self.robot_mode),
            OutputSource::SafetyMode => Value::Int32(self.safety_mode),
            OutputSource::SafetyStatusBits => Value::Uint32(self.safety_status_bits),
            OutputSource::RobotStatusBits => Value::Uint32(self.robot_status_bits),
            OutputSource::RuntimeState => Value::Uint32(self.runtime_state),
            OutputSource::SpeedScaling => Value::Double(self.speed_scaling),
            OutputSource::IntRegister(i) => Value::Int32(self.int_registers.get(i).copied().unwrap_or(0)),
            OutputSource::DoubleRegister(i) => {
                Value::Double(self.double_registers.get(i).copied().unwrap_or(0.0))
            }
            OutputSource::BitRegister(i) => Value::Bool(
                i.checked_sub(64)
                    .is_some_and(|s| s < 64 && self.bit_registers >> s & 1 == 1),
            ),
            OutputSource::Constant(value) => value,
        }
    }

    /// Appends the field's bytes with its wire type `ty` (a source whose value had another type
    /// would be a table mismatch; it is sent as the type's zero so the stream stays parseable).
    pub fn encode(&self, source: OutputSource, ty: crate::rtde::DataType, out: &mut Vec<u8>) {
        let value = self.value(source);
        if value.data_type() == ty {
            value.encode(out)
        } else {
            zero(ty).encode(out)
        }
    }
}

/// Where one input field goes in the bank.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum InputSink {
    Int(usize),
    Double(usize),
    /// `input_bit_register_N`, N in 64..127.
    Bit(usize),
    /// Accepted and ignored (speed slider, fieldbus words, external wrench).
    Ignored,
}

impl InputSink {
    pub fn of(name: &str) -> InputSink {
        let register = |prefix: &str| name.strip_prefix(prefix).and_then(|n| n.parse::<usize>().ok());
        if let Some(i) = register("input_int_register_").filter(|i| *i < REGISTERS) {
            InputSink::Int(i)
        } else if let Some(i) = register("input_double_register_").filter(|i| *i < REGISTERS) {
            InputSink::Double(i)
        } else if let Some(i) = register("input_bit_register_").filter(|i| (64..128).contains(i)) {
            InputSink::Bit(i)
        } else {
            InputSink::Ignored
        }
    }
}

impl InputBank {
    /// Applies one decoded field.
    pub fn apply(&mut self, sink: InputSink, value: crate::rtde::Value) {
        use crate::rtde::Value;
        match (sink, value) {
            (InputSink::Int(i), Value::Int32(v)) => self.write_int(i, v),
            (InputSink::Double(i), Value::Double(v)) => self.write_double(i, v),
            (InputSink::Bit(i), Value::Bool(v)) => self.write_bit(i, v),
            _ => {}
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rtde::output_type;

    /// ur-rtde 1.6.5's default receive recipe for a 5.15 controller.
    fn ur_rtde_default_recipe() -> Vec<String> {
        let mut names: Vec<String> = [
            "timestamp",
            "target_q",
            "target_qd",
            "target_qdd",
            "target_current",
            "target_moment",
            "actual_q",
            "actual_qd",
            "actual_current",
            "joint_control_output",
            "actual_TCP_pose",
            "actual_TCP_speed",
            "actual_TCP_force",
            "target_TCP_pose",
            "target_TCP_speed",
            "actual_digital_input_bits",
            "joint_temperatures",
            "actual_execution_time",
            "robot_mode",
            "joint_mode",
            "safety_mode",
            "actual_tool_accelerometer",
            "speed_scaling",
            "target_speed_fraction",
            "actual_momentum",
            "actual_main_voltage",
            "actual_robot_voltage",
            "actual_robot_current",
            "actual_joint_voltage",
            "actual_digital_output_bits",
            "runtime_state",
            "standard_analog_input0",
            "standard_analog_input1",
            "standard_analog_output0",
            "standard_analog_output1",
            "robot_status_bits",
            "safety_status_bits",
            "ft_raw_wrench",
            "payload",
            "payload_cog",
            "payload_inertia",
            "output_int_register_2",
        ]
        .map(String::from)
        .into();
        names.extend((12..20).map(|i| format!("output_int_register_{i}")));
        names.extend((12..20).map(|i| format!("output_double_register_{i}")));
        names
    }

    #[test]
    fn every_default_receive_variable_is_served_with_its_real_type() {
        let names = ur_rtde_default_recipe();
        assert_eq!(names.len(), 58);
        let outputs = Outputs::default();
        for name in &names {
            let ty = output_type(name).unwrap_or_else(|| panic!("`{name}` is in the table"));
            let source = OutputSource::of(name, ty);
            assert_eq!(outputs.value(source).data_type(), ty, "`{name}`");
            let mut bytes = Vec::new();
            outputs.encode(source, ty, &mut bytes);
            assert_eq!(bytes.len(), ty.size(), "`{name}`");
        }
    }

    #[test]
    fn registers_map_to_their_bank_slots() {
        let mut bank = InputBank::default();
        bank.apply(
            InputSink::of("input_int_register_25"),
            crate::rtde::Value::Int32(7),
        );
        bank.apply(
            InputSink::of("input_double_register_29"),
            crate::rtde::Value::Double(0.5),
        );
        bank.apply(
            InputSink::of("input_bit_register_64"),
            crate::rtde::Value::Bool(true),
        );
        assert_eq!(
            (bank.int[25], bank.int_writes[25], bank.double[29], bank.bits),
            (7, 1, 0.5, 1)
        );
        assert_eq!(InputSink::of("input_int_register_48"), InputSink::Ignored);
        let mut outputs = Outputs::default();
        outputs.int_registers[24] = 3;
        outputs.bit_registers = 1 << 63;
        assert_eq!(
            outputs.value(OutputSource::IntRegister(24)),
            crate::rtde::Value::Int32(3)
        );
        assert_eq!(
            outputs.value(OutputSource::BitRegister(127)),
            crate::rtde::Value::Bool(true)
        );
    }
}
