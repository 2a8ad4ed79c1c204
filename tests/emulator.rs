//! The emulator end to end over real sockets, with nothing but `std::net` and the RTDE codec:
//! the handshake ur-rtde's receive interface performs, the 500 Hz stream, a program upload, the
//! register protocol moving a joint, and the watchdog stopping the arm when commands stop. Each
//! test binds its own loopback address so they run in parallel.

use shovel::emulate::controller::{RuntimeState, StopReason};
use shovel::emulate::{Emulator, EmulatorHandle, EmulatorOptions};
use shovel::rtde::{DataType, Recipe, Reply, Request, Value, decode_reply, encode_request, next_frame};
use std::io::{BufRead, BufReader, Read, Write};
use std::net::{IpAddr, Ipv4Addr, TcpStream};
use std::time::{Duration, Instant};

const OUTPUTS: &[&str] = &[
    "timestamp",
    "actual_q",
    "actual_qd",
    "runtime_state",
    "robot_mode",
    "safety_status_bits",
    "joint_mode",
    "actual_TCP_force",
    "output_int_register_24",
    "output_int_register_25",
];

const INPUTS: &[&str] = &shovel::robot::program::registers::INPUT_NAMES;

const PROGRAM: &str = "def shovel_servo():\n  rtde_set_watchdog(\"input_int_register_25\", 50, \"stop\")\n  thread servo():\n    while True:\n      servoj(target, t=0.002, lookahead_time=0.1, gain=300)\n    end\n  end\n  stopj(4.0)\nend\n";

fn emulator(last_octet: u8) -> EmulatorHandle {
    let bind = IpAddr::V4(Ipv4Addr::new(127, 0, 0, last_octet));
    let options = lab_options(bind);
    Emulator::start(options).expect("the emulator binds its ports")
}

/// A bare RTDE connection: framing and decoding with the codec, nothing else.
struct Connection {
    stream: TcpStream,
    buffer: Vec<u8>,
}

impl Connection {
    fn open(handle: &EmulatorHandle) -> Connection {
        let stream = TcpStream::connect(handle.rtde_address()).expect("connects");
        stream
            .set_read_timeout(Some(Duration::from_secs(3)))
            .expect("timeout");
        Connection {
            stream,
            buffer: Vec::new(),
        }
    }

    fn send(&mut self, request: &Request) {
        let mut bytes = Vec::new();
        encode_request(request, &mut bytes).expect("encodes");
        self.stream.write_all(&bytes).expect("sends");
    }

    /// The next package from the emulator.
    fn receive(&mut self) -> Reply {
        loop {
            if let Some(frame) = next_frame(&self.buffer).expect("framed") {
                let reply = decode_reply(&self.buffer[..frame.total_len]).expect("decodes");
                self.buffer.drain(..frame.total_len);
                return reply;
            }
            let mut chunk = [0u8; 4096];
            let n = self.stream.read(&mut chunk).expect("reads before the timeout");
            assert!(n > 0, "the emulator closed the connection");
            self.buffer.extend_from_slice(&chunk[..n]);
        }
    }

    /// The next output data package, unpacked.
    fn data(&mut self, recipe: &Recipe) -> Vec<Value> {
        match self.receive() {
            Reply::Data { recipe: 1, payload } => recipe.unpack(&payload).expect("unpacks"),
            other => panic!("expected a data package, got {other:?}"),
        }
    }

    /// Setup outputs as ur-rtde sends it: names joined with a trailing comma.
    fn setup_outputs_with_trailing_comma(&mut self, frequency_hz: f64, names: &[&str]) -> Reply {
        let list = format!("{},", names.join(","));
        let mut bytes = vec![0, 0, b'O'];
        bytes.extend_from_slice(&frequency_hz.to_be_bytes());
        bytes.extend_from_slice(list.as_bytes());
        let size = u16::try_from(bytes.len()).expect("fits").to_be_bytes();
        bytes[..2].copy_from_slice(&size);
        self.stream.write_all(&bytes).expect("sends");
        self.receive()
    }

    /// V, v, v, O, S like `RTDEReceiveInterface(host)`.
    fn handshake(&mut self, frequency_hz: f64, names: &[&str]) -> Recipe {
        self.send(&Request::ProtocolVersion(2));
        assert_eq!(self.receive(), Reply::ProtocolVersion { accepted: true });
        for _ in 0..2 {
            self.send(&Request::UrcontrolVersion);
            assert_eq!(
                self.receive(),
                Reply::UrcontrolVersion {
                    major: 5,
                    minor: 15,
                    bugfix: 0,
                    build: 12345
                }
            );
        }
        let reply = self.setup_outputs_with_trailing_comma(frequency_hz, names);
        let Reply::SetupOutputs { recipe: 1, types } = reply else {
            panic!("expected output recipe 1, got {reply:?}");
        };
        let recipe = Recipe::outputs(1, names).expect("known names");
        let expected: Vec<&str> = recipe.fields.iter().map(|f| f.ty.name()).collect();
        assert_eq!(types, expected, "the real types");
        recipe
    }

    fn start(&mut self) {
        self.send(&Request::Start);
        assert_eq!(self.receive(), Reply::Start { accepted: true });
    }
}

fn double(values: &[Value], index: usize) -> f64 {
    match values[index] {
        Value::Double(v) => v,
        ref other => panic!("field {index} is {other:?}"),
    }
}

fn vector6(values: &[Value], index: usize) -> [f64; 6] {
    match values[index] {
        Value::Vector6d(v) => v,
        ref other => panic!("field {index} is {other:?}"),
    }
}

fn int(values: &[Value], index: usize) -> i64 {
    match values[index] {
        Value::Int32(v) => i64::from(v),
        Value::Uint32(v) => i64::from(v),
        ref other => panic!("field {index} is {other:?}"),
    }
}

fn upload(handle: &EmulatorHandle, program: &str) {
    let mut script = TcpStream::connect(handle.script_addresses()[2]).expect("script port");
    script.write_all(program.as_bytes()).expect("uploads");
}

#[test]
fn the_register_protocol_moves_a_joint_and_the_watchdog_stops_it() {
    let handle = emulator(20);
    let mut rtde = Connection::open(&handle);
    let outputs = rtde.handshake(500.0, OUTPUTS);
    rtde.send(&Request::SetupInputs {
        names: INPUTS.iter().map(|n| n.to_string()).collect(),
    });
    let Reply::SetupInputs { recipe: 1, .. } = rtde.receive() else {
        panic!("input recipe 1")
    };
    let inputs = Recipe::inputs(1, INPUTS).expect("known inputs");
    rtde.start();

    // The stream: timestamps 2 ms apart (a late reader may see the newest only, so multiples).
    let mut stamps = Vec::new();
    let mut values = Vec::new();
    for _ in 0..50 {
        values = rtde.data(&outputs);
        stamps.push(double(&values, 0));
    }
    let steps: Vec<f64> = stamps.windows(2).map(|w| (w[1] - w[0]) / 0.002).collect();
    assert!(
        steps
            .iter()
            .all(|s| (s - s.round()).abs() < 1e-6 && s.round() >= 1.0),
        "{steps:?}"
    );
    assert!(
        steps.iter().filter(|s| (**s - 1.0).abs() < 1e-6).count() > 35,
        "mostly every cycle: {steps:?}"
    );
    assert_eq!(int(&values, 3), 1, "STOPPED before a program arrives");
    assert_eq!(int(&values, 4), 7, "RUNNING");
    assert_eq!(values[6], Value::Vector6Int32([253; 6]));
    let home = vector6(&values, 1);

    upload(&handle, PROGRAM);
    let deadline = Instant::now() + Duration::from_secs(3);
    while int(&values, 8) != 1 || int(&values, 3) != 2 {
        assert!(Instant::now() < deadline, "the program never reported READY");
        values = rtde.data(&outputs);
    }

    // SERVO: joint 1 to +0.05 rad, one package per data package received.
    let mut target = home;
    target[0] += 0.05;
    let mut payload = Vec::new();
    for sequence in 1..=400 {
        let mut fields = vec![Value::Int32(1), Value::Int32(sequence)];
        fields.extend(target.iter().map(|q| Value::Double(*q)));
        payload.clear();
        payload.extend(inputs.pack(&fields).expect("packs"));
        rtde.send(&Request::Data {
            recipe: 1,
            payload: payload.clone(),
        });
        values = rtde.data(&outputs);
    }
    let q = vector6(&values, 1);
    assert!(
        (q[0] - target[0]).abs() < 1e-3,
        "actual_q follows: {} vs {}",
        q[0],
        target[0]
    );
    assert_eq!(int(&values, 8), 2, "SERVOING");
    assert!(int(&values, 9) > 300, "the sequence is echoed");
    assert!(handle.status().moved);

    // Silence: the watchdog (50 Hz) stops the program and the arm comes to rest.
    let deadline = Instant::now() + Duration::from_secs(3);
    while int(&values, 3) != 1 {
        assert!(
            Instant::now() < deadline,
            "the watchdog never stopped the program"
        );
        values = rtde.data(&outputs);
    }
    assert_eq!(int(&values, 8), 3, "STOPPED");
    let status = handle.status();
    assert_eq!(status.last_stop, Some(StopReason::Watchdog));
    assert_eq!(status.runtime_state, RuntimeState::Stopped);
    assert_eq!(vector6(&rtde.data(&outputs), 2), [0.0; 6], "at rest");
    handle.shutdown();
}

#[test]
fn a_second_client_reads_while_inputs_stay_owned_by_the_first() {
    let handle = emulator(21);
    let mut first = Connection::open(&handle);
    first.handshake(500.0, &["timestamp"]);
    first.send(&Request::SetupInputs {
        names: vec!["input_int_register_24".into()],
    });
    assert!(matches!(first.receive(), Reply::SetupInputs { recipe: 1, .. }));
    first.send(&Request::SetupInputs {
        names: vec!["input_int_register_24".into(), "input_double_register_24".into()],
    });
    assert!(
        matches!(first.receive(), Reply::SetupInputs { recipe: 2, .. }),
        "ids count per connection"
    );

    let mut second = Connection::open(&handle);
    let outputs = second.handshake(125.0, &["timestamp", "actual_q"]);
    second.send(&Request::SetupInputs {
        names: vec!["input_int_register_24".into(), "input_int_register_30".into()],
    });
    assert_eq!(
        second.receive(),
        Reply::SetupInputs {
            recipe: 0,
            types: vec!["IN_USE".into(), "INT32".into()]
        }
    );
    second.setup_outputs_with_trailing_comma(500.0, &["timestamp", "no_such_variable"]);
    let reply = second.setup_outputs_with_trailing_comma(125.0, &["timestamp", "actual_q"]);
    assert!(matches!(reply, Reply::SetupOutputs { recipe: 1, .. }));
    second.start();
    // One package per 8 ms window of controller time (a streamer woken late by a busy machine
    // sends the window's package a cycle or two into it, never a second one in the same window).
    let windows: Vec<f64> = (0..6)
        .map(|_| (double(&second.data(&outputs), 0) / 0.008 + 1e-9).floor())
        .collect();
    assert!(
        windows.windows(2).all(|w| w[1] > w[0]),
        "125 Hz: one package per 8 ms window, got windows {windows:?}"
    );
    assert!(
        windows[5] - windows[0] <= 7.0,
        "at 125 Hz (62.5 Hz would span 10 windows): {windows:?}"
    );

    // The first client vanishes without a pause; its inputs become free.
    drop(first);
    std::thread::sleep(Duration::from_millis(300));
    second.send(&Request::Pause);
    loop {
        if let Reply::Pause { accepted } = second.receive() {
            assert!(accepted);
            break;
        }
    }
    second.send(&Request::SetupInputs {
        names: vec!["input_int_register_24".into()],
    });
    assert_eq!(
        second.receive(),
        Reply::SetupInputs {
            recipe: 1,
            types: vec!["INT32".into()]
        }
    );
    assert_eq!(DataType::from_name("INT32"), Some(DataType::Int32));
    handle.shutdown();
}

#[test]
fn the_dashboard_answers_line_by_line_and_foreign_programs_are_refused() {
    let handle = emulator(22);
    let stream = TcpStream::connect(handle.dashboard_address()).expect("dashboard");
    stream
        .set_read_timeout(Some(Duration::from_secs(3)))
        .expect("timeout");
    let mut writer = stream.try_clone().expect("clone");
    let mut reader = BufReader::new(stream);
    let mut line = String::new();
    reader.read_line(&mut line).expect("banner");
    assert_eq!(line, "Connected: Universal Robots Dashboard Server\n");
    let mut ask = |command: &str| {
        writer.write_all(format!("{command}\n").as_bytes()).expect("asks");
        let mut answer = String::new();
        reader.read_line(&mut answer).expect("answers");
        answer
    };
    assert_eq!(ask("robotmode"), "Robotmode: RUNNING\n");
    assert_eq!(ask("is in remote control"), "true\n");
    assert!(ask("PolyscopeVersion").starts_with("URSoftware 5.15.0.12345"));
    assert_eq!(ask("fly"), "could not understand: 'fly'\n");

    upload(&handle, "def rtde_control():\n  sync()\nend\n");
    std::thread::sleep(Duration::from_millis(200));
    assert_eq!(handle.status().runtime_state, RuntimeState::Stopped);
    assert_eq!(ask("running"), "Program running: false\n");
    upload(&handle, PROGRAM);
    let deadline = Instant::now() + Duration::from_secs(3);
    while handle.status().runtime_state != RuntimeState::Playing {
        assert!(Instant::now() < deadline, "shovel's program never started");
        std::thread::sleep(Duration::from_millis(10));
    }
    assert_eq!(ask("quit"), "Disconnected\n");
    handle.shutdown();
}

#[test]
fn a_port_already_taken_is_an_error_naming_the_address() {
    let handle = emulator(23);
    let bind = IpAddr::V4(Ipv4Addr::new(127, 0, 0, 23));
    let again = Emulator::start(lab_options(bind));
    let message = again.err().map(|e| e.to_string()).unwrap_or_default();
    assert!(message.contains("127.0.0.23:30004"), "{message}");
    handle.shutdown();
    let rebound = Emulator::start(lab_options(bind));
    assert!(rebound.is_ok(), "shutdown frees the ports");
}

/// The stdlib's lab cell and scoop on `bind`, free air.
fn lab_options(bind: std::net::IpAddr) -> EmulatorOptions {
    let (cell, tool) = shovel::check::equipment::lab_equipment().expect("the stdlib's lab cell and scoop");
    EmulatorOptions::new(bind, cell, tool)
}
