//! RTDE sessions on port 30004, the controller side of `crate::rtde`'s codec. Each connection
//! gets exactly one reply per setup request (V, v, O, I, S, P; never an unsolicited text
//! message), input recipes numbered 1, 2, 3 … per connection (ur-rtde hard-codes those ids),
//! `NOT_FOUND` per unknown name and `IN_USE` per input name another connection controls, and
//! every variable packed with its real type. Once started, the output recipe streams from the
//! 500 Hz cycle at the requested rate (500 / f cycles apart, the newest snapshot when the
//! session falls behind). Inputs go into the controller's bank and apply at the next cycle. A
//! peer that closes without `P` simply ends its session and frees its input names.
//!
//! A session is two threads: this reader (requests, replies, input data) and a streamer that
//! waits for each cycle and writes data packages; both write through one locked socket.

use super::variables::{InputSink, OutputSource};
use super::{Shared, log};
use crate::rtde::{
    DataType, IN_USE, NOT_FOUND, Reply, Request, Value, decode_request, encode_data, encode_reply,
    input_type, next_frame, output_type,
};
use std::io::{ErrorKind, Read, Write};
use std::net::TcpStream;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Mutex, PoisonError};

/// The controller version the emulator reports (a 5.x e-Series, so ur-rtde asks for 500 Hz and
/// its full receive recipe).
pub const CONTROLLER_VERSION: (u32, u32, u32, u32) = (5, 15, 0, 12345);

/// The controller's real-time rate, the highest output frequency (Hz).
pub const MAX_FREQUENCY_HZ: f64 = 500.0;

/// A peer that takes no bytes for this long is dropped (a real controller drops slow readers
/// too, and a blocked write would hold the session's socket lock forever).
const WRITE_TIMEOUT: std::time::Duration = std::time::Duration::from_secs(2);

/// The output recipe a session streams once started.
struct OutputSetup {
    fields: Vec<(OutputSource, DataType)>,
    /// Cycles between packages (500 / f, rounded).
    divisor: u64,
}

/// What the reader and the streamer of one connection share.
struct SessionShared {
    writer: Mutex<TcpStream>,
    output: Mutex<Option<OutputSetup>>,
    started: AtomicBool,
    closed: AtomicBool,
}

impl SessionShared {
    fn write(&self, bytes: &[u8]) -> std::io::Result<()> {
        self.writer
            .lock()
            .unwrap_or_else(PoisonError::into_inner)
            .write_all(bytes)
    }
}

/// Serves one RTDE connection (`connection` is unique per connection: it owns input names).
pub(crate) fn session(stream: TcpStream, shared: Arc<Shared>, connection: u64) {
    let peer = stream
        .peer_addr()
        .map_or_else(|_| "?".to_string(), |a| a.to_string());
    let setup = stream
        .set_read_timeout(Some(super::POLL))
        .and_then(|()| stream.set_write_timeout(Some(WRITE_TIMEOUT)))
        .and_then(|()| stream.try_clone());
    let writer = match setup {
        Ok(writer) => writer,
        Err(e) => {
            log(&format!("rtde: {peer}: setting up the connection: {e}"));
            return;
        }
    };
    let _ = stream.set_nodelay(true);
    let session = Arc::new(SessionShared {
        writer: Mutex::new(writer),
        output: Mutex::new(None),
        started: AtomicBool::new(false),
        closed: AtomicBool::new(false),
    });
    let streamer = {
        let (session, shared) = (Arc::clone(&session), Arc::clone(&shared));
        std::thread::Builder::new()
            .name("rtde-stream".into())
            .spawn(move || stream_outputs(&session, &shared))
    };
    if let Err(e) = read_requests(stream, &shared, &session, connection) {
        log(&format!("rtde: {peer}: {e}"));
    }
    session.closed.store(true, Ordering::SeqCst);
    match streamer {
        Ok(handle) => {
            let _ = handle.join();
        }
        Err(e) => log(&format!("rtde: {peer}: starting the stream thread: {e}")),
    }
    shared.lock().input_owners.retain(|_, owner| *owner != connection);
}

fn read_requests(
    mut stream: TcpStream,
    shared: &Shared,
    session: &SessionShared,
    connection: u64,
) -> Result<(), String> {
    let mut buffer: Vec<u8> = Vec::with_capacity(4096);
    let mut chunk = [0u8; 4096];
    let mut inputs: Vec<Vec<(InputSink, DataType, usize)>> = Vec::new();
    let mut reply = Vec::with_capacity(256);
    while !shared.is_shutting_down() && !session.closed.load(Ordering::SeqCst) {
        match stream.read(&mut chunk) {
            Ok(0) => return Ok(()),
            Ok(n) => buffer.extend_from_slice(&chunk[..n]),
            Err(e) if super::nothing_yet(&e) => {
                continue;
            }
            Err(e)
                if matches!(
                    e.kind(),
                    ErrorKind::ConnectionReset | ErrorKind::ConnectionAborted
                ) =>
            {
                return Ok(());
            }
            Err(e) => return Err(format!("reading: {e}")),
        }
        while let Some(frame) = next_frame(&buffer).map_err(|e| format!("framing the stream: {e}"))? {
            let request =
                decode_request(&buffer[..frame.total_len]).map_err(|e| format!("decoding a package: {e}"))?;
            buffer.drain(..frame.total_len);
            reply.clear();
            if let Some(answer) = handle(request, shared, session, connection, &mut inputs) {
                encode_reply(&answer, &mut reply).map_err(|e| format!("encoding a reply: {e}"))?;
                session.write(&reply).map_err(|e| format!("replying: {e}"))?;
            }
        }
    }
    Ok(())
}

/// One request's effect and its reply (`None` for data and text, which get none).
fn handle(
    request: Request,
    shared: &Shared,
    session: &SessionShared,
    connection: u64,
    inputs: &mut Vec<Vec<(InputSink, DataType, usize)>>,
) -> Option<Reply> {
    match request {
        Request::ProtocolVersion(version) => Some(Reply::ProtocolVersion {
            accepted: version == 2,
        }),
        Request::UrcontrolVersion => {
            let (major, minor, bugfix, build) = CONTROLLER_VERSION;
            Some(Reply::UrcontrolVersion {
                major,
                minor,
                bugfix,
                build,
            })
        }
        Request::SetupOutputs { frequency_hz, names } => {
            let types: Vec<Option<DataType>> = names.iter().map(|n| output_type(n)).collect();
            let valid = types.iter().all(Option::is_some)
                && frequency_hz.is_finite()
                && frequency_hz > 0.0
                && frequency_hz <= MAX_FREQUENCY_HZ;
            let mut output = session.output.lock().unwrap_or_else(PoisonError::into_inner);
            *output = valid.then(|| OutputSetup {
                fields: names
                    .iter()
                    .zip(&types)
                    .filter_map(|(n, t)| t.map(|t| (OutputSource::of(n, t), t)))
                    .collect(),
                divisor: (MAX_FREQUENCY_HZ / frequency_hz).round().max(1.0) as u64,
            });
            if !valid && types.iter().all(Option::is_some) {
                log(&format!(
                    "rtde: output frequency {frequency_hz} Hz is outside (0, 500] Hz; recipe refused"
                ));
            }
            Some(Reply::SetupOutputs {
                recipe: u8::from(valid),
                types: type_names(&types, &[]),
            })
        }
        Request::SetupInputs { names } => {
            let types: Vec<Option<DataType>> = names.iter().map(|n| input_type(n)).collect();
            let mut core = shared.lock();
            let in_use: Vec<bool> = names
                .iter()
                .map(|n| core.input_owners.get(n).is_some_and(|owner| *owner != connection))
                .collect();
            let id = u8::try_from(inputs.len() + 1).ok();
            let valid = types.iter().all(Option::is_some) && !in_use.contains(&true) && id.is_some();
            if valid {
                let mut offset = 0;
                let mut fields = Vec::with_capacity(names.len());
                for (name, ty) in names.iter().zip(types.iter().flatten()) {
                    core.input_owners.insert(name.clone(), connection);
                    fields.push((InputSink::of(name), *ty, offset));
                    offset += ty.size();
                }
                inputs.push(fields);
            }
            Some(Reply::SetupInputs {
                recipe: if valid { id.unwrap_or(0) } else { 0 },
                types: type_names(&types, &in_use),
            })
        }
        Request::Start => {
            session.started.store(true, Ordering::SeqCst);
            Some(Reply::Start { accepted: true })
        }
        Request::Pause => {
            session.started.store(false, Ordering::SeqCst);
            Some(Reply::Pause { accepted: true })
        }
        Request::Text {
            message,
            source,
            level,
        } => {
            log(&format!("rtde: text from `{source}` (level {level}): {message}"));
            None
        }
        Request::Data { recipe, payload } => {
            apply_inputs(recipe, &payload, shared, inputs);
            None
        }
    }
}

/// Reply type strings: the type name, `IN_USE`, or `NOT_FOUND`.
fn type_names(types: &[Option<DataType>], in_use: &[bool]) -> Vec<String> {
    types
        .iter()
        .enumerate()
        .map(|(i, ty)| match ty {
            None => NOT_FOUND.to_string(),
            Some(_) if in_use.get(i).copied().unwrap_or(false) => IN_USE.to_string(),
            Some(ty) => ty.name().to_string(),
        })
        .collect()
}

/// Writes one input data package into the bank, all fields under one lock.
fn apply_inputs(recipe: u8, payload: &[u8], shared: &Shared, inputs: &[Vec<(InputSink, DataType, usize)>]) {
    let Some(fields) = usize::from(recipe).checked_sub(1).and_then(|i| inputs.get(i)) else {
        log(&format!(
            "rtde: data for input recipe {recipe}, which this connection did not set up; ignored"
        ));
        return;
    };
    let expected: usize = fields.iter().map(|(_, ty, _)| ty.size()).sum();
    if payload.len() != expected {
        log(&format!(
            "rtde: input recipe {recipe} data is {} bytes, expected {expected}; ignored",
            payload.len()
        ));
        return;
    }
    let mut core = shared.lock();
    for (sink, ty, offset) in fields {
        if let Some(value) = payload
            .get(*offset..*offset + ty.size())
            .and_then(|b| Value::decode(*ty, b))
        {
            core.inputs.apply(*sink, value);
        }
    }
    core.inputs.packages += 1;
}

/// The streamer: after every controller cycle, the output package when one is due.
fn stream_outputs(session: &SessionShared, shared: &Shared) {
    let mut last_cycle = shared.lock().cycles;
    let mut payload = Vec::with_capacity(2048);
    let mut package = Vec::with_capacity(2048);
    while !session.closed.load(Ordering::SeqCst) && !shared.is_shutting_down() {
        let Some((cycle, outputs)) = shared.wait_cycle(last_cycle) else {
            continue;
        };
        let previous = last_cycle;
        last_cycle = cycle;
        if !session.started.load(Ordering::SeqCst) {
            continue;
        }
        payload.clear();
        {
            let output = session.output.lock().unwrap_or_else(PoisonError::into_inner);
            let Some(setup) = output.as_ref() else {
                continue;
            };
            if cycle / setup.divisor == previous / setup.divisor {
                continue;
            }
            for (source, ty) in &setup.fields {
                outputs.encode(*source, *ty, &mut payload);
            }
        }
        package.clear();
        if let Err(e) = encode_data(1, &payload, &mut package) {
            log(&format!("rtde: encoding a data package: {e}"));
            session.closed.store(true, Ordering::SeqCst);
            return;
        }
        if session.write(&package).is_err() {
            // The peer went away; the reader notices the close and ends the session.
            session.closed.store(true, Ordering::SeqCst);
            return;
        }
    }
}
