//! The client against a tiny scripted server on 127.0.0.1: the handshake in ur-rtde's order
//! (V, v, O, S), newest-package-wins streaming, refusals, a silent controller and a closed socket.

use std::io::{Read, Write};
use std::net::{TcpListener, TcpStream};
use std::thread::JoinHandle;

use super::*;
use crate::rtde::codec::{decode_request, encode_reply, next_frame};
use crate::rtde::{IN_USE, NOT_FOUND};

const SHORT: Duration = Duration::from_millis(200);

/// The server side of one connection, speaking through the codec.
struct Peer {
    stream: TcpStream,
    buf: Vec<u8>,
}

impl Peer {
    fn request(&mut self) -> Option<Request> {
        loop {
            if let Some(frame) = next_frame(&self.buf).unwrap() {
                let request = decode_request(&self.buf[..frame.total_len]).unwrap();
                self.buf.drain(..frame.total_len);
                return Some(request);
            }
            let mut chunk = [0; 4096];
            match self.stream.read(&mut chunk) {
                Ok(0) | Err(_) => return None,
                Ok(n) => self.buf.extend_from_slice(&chunk[..n]),
            }
        }
    }

    fn send(&mut self, replies: &[Reply]) {
        let mut bytes = Vec::new();
        for reply in replies {
            encode_reply(reply, &mut bytes).unwrap();
        }
        self.stream.write_all(&bytes).unwrap();
    }

    /// Answers V, v, O (with `types`) and S as a 5.15 controller would.
    fn handshake(&mut self, types: &[&str]) {
        assert_eq!(self.request(), Some(Request::ProtocolVersion(2)));
        self.send(&[Reply::ProtocolVersion { accepted: true }]);
        assert_eq!(self.request(), Some(Request::UrcontrolVersion));
        self.send(&[Reply::UrcontrolVersion {
            major: 5,
            minor: 15,
            bugfix: 0,
            build: 12345,
        }]);
        let Some(Request::SetupOutputs { frequency_hz, .. }) = self.request() else {
            panic!("expected O")
        };
        assert_eq!(frequency_hz, 500.0);
        let types = types.iter().map(|t| t.to_string()).collect();
        self.send(&[Reply::SetupOutputs { recipe: 1, types }]);
        assert_eq!(self.request(), Some(Request::Start));
        self.send(&[Reply::Start { accepted: true }]);
    }
}

fn serve(script: impl FnOnce(&mut Peer) + Send + 'static) -> (SocketAddr, JoinHandle<()>) {
    let listener = TcpListener::bind("127.0.0.1:0").unwrap();
    let addr = listener.local_addr().unwrap();
    let handle = std::thread::spawn(move || {
        let (stream, _) = listener.accept().unwrap();
        script(&mut Peer {
            stream,
            buf: Vec::new(),
        });
    });
    (addr, handle)
}

fn data(timestamp: f64, robot_mode: i32) -> Reply {
    let mut payload = timestamp.to_be_bytes().to_vec();
    payload.extend_from_slice(&robot_mode.to_be_bytes());
    Reply::Data { recipe: 1, payload }
}

fn connect_and_start(addr: SocketAddr) -> (RtdeClient, Recipe) {
    let mut client = RtdeClient::connect(addr, Duration::from_secs(5)).unwrap();
    client.request_protocol_version(2).unwrap();
    let version = client.controller_version().unwrap();
    assert_eq!(version.to_string(), "5.15.0.12345");
    let recipe = client.setup_outputs(500.0, &["timestamp", "robot_mode"]).unwrap();
    client.start().unwrap();
    (client, recipe)
}

/// Several queued data packages: the newest is returned and the older ones counted; a text message
/// among them is kept; then the socket closes and the next read says so.
#[test]
fn streams_the_newest_package_and_reports_a_closed_socket() {
    let (go, wait) = std::sync::mpsc::channel::<()>();
    let (addr, server) = serve(move |peer| {
        peer.handshake(&["DOUBLE", "INT32"]);
        let text = Reply::Text {
            message: "hello".into(),
            source: "ctl".into(),
            level: 3,
        };
        peer.send(&[data(0.002, 7), text, data(0.004, 7), data(0.006, 7)]);
        wait.recv().unwrap();
        peer.send(&[data(0.008, 5)]);
        wait.recv().unwrap();
    });
    let (mut client, recipe) = connect_and_start(addr);
    assert_eq!(recipe.id, 1);
    assert_eq!(recipe.size, 12);
    std::thread::sleep(Duration::from_millis(50)); // let all three packages arrive
    let payload = client.receive_data().unwrap();
    assert_eq!(recipe.read_f64(payload, 0), Ok(0.006));
    assert_eq!(client.skipped_packages(), 2);
    let text = client.last_text().unwrap();
    assert_eq!(
        (text.message.as_str(), text.source.as_str(), text.level),
        ("hello", "ctl", 3)
    );
    go.send(()).unwrap();
    let payload = client.receive_data().unwrap();
    assert_eq!(recipe.read_f64(payload, 0), Ok(0.008));
    assert_eq!(recipe.read_i32(payload, 1), Ok(5));
    assert_eq!(client.skipped_packages(), 2);
    go.send(()).unwrap();
    server.join().unwrap();
    let error = client.receive_data().unwrap_err();
    assert!(
        matches!(
            error,
            RtdeError::Closed {
                doing: "receiving data"
            }
        ),
        "{error}"
    );
}

/// Bytes that are not a valid data package of the output recipe are errors, never a panic.
#[test]
fn malformed_data_packages_are_errors() {
    let cases: [&[u8]; 3] = [
        &[0x00, 0x03, 0x55],             // no recipe id
        &[0x00, 0x05, 0x55, 0x01, 0x00], // 1 byte instead of 12
        &[0x00, 0x03, 0x3f],             // `?`: no such package type
    ];
    for bytes in cases {
        let (done, wait) = std::sync::mpsc::channel::<()>();
        let (addr, server) = serve(move |peer| {
            peer.handshake(&["DOUBLE", "INT32"]);
            peer.stream.write_all(bytes).unwrap();
            wait.recv().unwrap();
        });
        let (mut client, _) = connect_and_start(addr);
        let error = client.receive_data().unwrap_err();
        assert!(error.to_string().starts_with("receiving data: "), "{error}");
        assert!(
            matches!(error, RtdeError::Codec { .. } | RtdeError::Field { .. }),
            "{error}"
        );
        done.send(()).unwrap();
        server.join().unwrap();
    }
}

#[test]
fn a_silent_controller_is_a_timeout() {
    let (done, wait) = std::sync::mpsc::channel::<()>();
    let (addr, server) = serve(move |peer| {
        peer.handshake(&["DOUBLE", "INT32"]);
        wait.recv().unwrap();
    });
    let (mut client, _) = connect_and_start(addr);
    client.set_timeout(SHORT).unwrap();
    let started = Instant::now();
    let error = client.receive_data().unwrap_err();
    assert!(
        matches!(error, RtdeError::Timeout { waited, .. } if waited >= SHORT),
        "{error}"
    );
    assert!(started.elapsed() < Duration::from_secs(2));
    assert!(
        error
            .to_string()
            .starts_with("receiving data: nothing from the controller for"),
        "{error}"
    );
    done.send(()).unwrap();
    server.join().unwrap();
}

#[test]
fn not_found_outputs_are_an_error_naming_them() {
    let (addr, server) = serve(|peer| {
        let Some(Request::SetupOutputs { names, .. }) = peer.request() else {
            panic!()
        };
        assert_eq!(names, ["timestamp", "actual_foo"]);
        peer.send(&[Reply::SetupOutputs {
            recipe: 0,
            types: vec!["DOUBLE".into(), NOT_FOUND.into()],
        }]);
    });
    let mut client = RtdeClient::connect(addr, SHORT).unwrap();
    let error = client
        .setup_outputs(125.0, &["timestamp", "actual_foo"])
        .unwrap_err();
    assert_eq!(
        error.to_string(),
        "setting up outputs: the controller does not know `actual_foo`"
    );
    assert!(client.output_recipe().is_none());
    server.join().unwrap();
}

#[test]
fn in_use_inputs_are_an_error_naming_them_and_data_goes_out_as_packed() {
    let (addr, server) = serve(|peer| {
        let Some(Request::SetupInputs { .. }) = peer.request() else {
            panic!()
        };
        peer.send(&[Reply::SetupInputs {
            recipe: 0,
            types: vec!["INT32".into(), IN_USE.into()],
        }]);
        let Some(Request::SetupInputs { .. }) = peer.request() else {
            panic!()
        };
        peer.send(&[Reply::SetupInputs {
            recipe: 2,
            types: vec!["INT32".into()],
        }]);
        assert_eq!(
            peer.request(),
            Some(Request::Data {
                recipe: 2,
                payload: vec![0, 0, 0, 9]
            })
        );
    });
    let mut client = RtdeClient::connect(addr, Duration::from_secs(5)).unwrap();
    let error = client
        .setup_inputs(&["input_int_register_24", "input_int_register_0"])
        .unwrap_err();
    assert!(
        matches!(&error, RtdeError::InUse { names, .. } if names == &["input_int_register_0"]),
        "{error}"
    );
    let recipe = client.setup_inputs(&["input_int_register_24"]).unwrap();
    assert_eq!(recipe.id, 2);
    let mut payload = vec![0; recipe.size];
    recipe.write_i32(&mut payload, 0, 9).unwrap();
    client.send_data(&recipe, &payload).unwrap();
    assert!(
        client.send_data(&recipe, &[0]).is_err(),
        "a payload of the wrong size is refused"
    );
    server.join().unwrap();
}

#[test]
fn refusals_and_type_disagreements_are_errors() {
    let (addr, server) = serve(|peer| {
        assert_eq!(peer.request(), Some(Request::ProtocolVersion(2)));
        peer.send(&[Reply::ProtocolVersion { accepted: false }]);
        let Some(Request::SetupOutputs { .. }) = peer.request() else {
            panic!()
        };
        peer.send(&[Reply::SetupOutputs {
            recipe: 1,
            types: vec!["VECTOR6D".into()],
        }]);
        assert_eq!(peer.request(), Some(Request::Start));
        peer.send(&[Reply::Pause { accepted: true }]);
    });
    let mut client = RtdeClient::connect(addr, Duration::from_secs(5)).unwrap();
    assert!(matches!(
        client.request_protocol_version(2),
        Err(RtdeError::Refused { .. })
    ));
    let error = client.setup_outputs(500.0, &["timestamp"]).unwrap_err();
    assert_eq!(
        error.to_string(),
        "setting up outputs: the controller says `timestamp` is VECTOR6D, but shovel reads it as DOUBLE"
    );
    let error = client.start().unwrap_err();
    assert!(
        matches!(
            error,
            RtdeError::UnexpectedPackage {
                got: PackageType::Pause,
                ..
            }
        ),
        "{error}"
    );
    assert!(
        client.request_protocol_version(1).is_err(),
        "only version 2 is spoken"
    );
    assert!(
        matches!(client.receive_data(), Err(RtdeError::Usage { .. })),
        "no output recipe yet"
    );
    server.join().unwrap();
}

#[test]
fn connecting_to_a_closed_port_names_the_address() {
    let addr = TcpListener::bind("127.0.0.1:0").unwrap().local_addr().unwrap();
    let error = RtdeClient::connect(addr, SHORT).err().unwrap();
    assert!(error.to_string().contains(&addr.to_string()), "{error}");
    assert!(RtdeClient::connect(addr, Duration::ZERO).is_err());
}
