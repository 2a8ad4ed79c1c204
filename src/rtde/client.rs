//! The blocking RTDE client: a thin shell over [`codec`] and
//! [`recipe`](super::recipe) on one `std::net::TcpStream`. Setup (`V`, `v`, `O`, `I`, `S`, `P`)
//! sends one request and waits for its one reply; streaming reads the newest data package with
//! [`RtdeClient::receive_data`] and writes inputs with [`RtdeClient::send_data`].
//!
//! Failure is loud: every read waits at most the timeout, a timeout or a closed socket is an error,
//! and the client never reconnects — the caller decides (the backend stops the run). In the
//! streaming state nothing allocates: one read buffer and one write buffer are reused, and text
//! messages are copied into reused strings.

use std::io::ErrorKind;
use std::net::{SocketAddr, TcpStream};
use std::ops::Range;
use std::time::{Duration, Instant};

use super::codec::{self, MAX_PACKAGE_LEN, PackageType, Reply, Request};
use super::recipe::Recipe;
use super::types::{input_type, output_type};
use super::{CodecError, FieldError, RtdeError};
use setup::{owned, recipe_from_reply, unexpected};

/// Two whole packages of the largest size: after compaction a partial package always fits, and
/// one read can take many queued 500 Hz packages at once.
const READ_CAPACITY: usize = 2 * (MAX_PACKAGE_LEN + 1);

/// The controller software version (`v` reply), e.g. 5.15.0.12345.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct ControllerVersion {
    pub major: u32,
    pub minor: u32,
    pub bugfix: u32,
    pub build: u32,
}

impl std::fmt::Display for ControllerVersion {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}.{}.{}.{}", self.major, self.minor, self.bugfix, self.build)
    }
}

/// A text message from the controller, kept for diagnostics.
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct TextMessage {
    pub message: String,
    pub source: String,
    /// 0 EXCEPTION, 1 ERROR, 2 WARNING, 3 INFO.
    pub level: u8,
}

/// One RTDE connection. See the module documentation for the failure policy.
pub struct RtdeClient {
    stream: TcpStream,
    timeout: Duration,
    read_buf: Vec<u8>,
    /// `read_buf[consumed..filled]` is received but not yet handled.
    consumed: usize,
    filled: usize,
    write_buf: Vec<u8>,
    output_recipe: Option<Recipe>,
    skipped: u64,
    last_text: Option<TextMessage>,
}

impl RtdeClient {
    /// Connects with TCP_NODELAY (a 2 ms cycle cannot wait for Nagle); `timeout` bounds the
    /// connect and then every read and write.
    pub fn connect(addr: SocketAddr, timeout: Duration) -> Result<RtdeClient, RtdeError> {
        let doing = "connecting";
        check_timeout(doing, timeout)?;
        let stream = TcpStream::connect_timeout(&addr, timeout).map_err(|source| match source.kind() {
            ErrorKind::TimedOut | ErrorKind::WouldBlock => RtdeError::Timeout {
                doing,
                waited: timeout,
            },
            _ => RtdeError::Connect { doing, addr, source },
        })?;
        stream
            .set_nodelay(true)
            .map_err(|source| RtdeError::Io { doing, source })?;
        let mut client = RtdeClient {
            stream,
            timeout,
            read_buf: vec![0; READ_CAPACITY],
            consumed: 0,
            filled: 0,
            write_buf: Vec::with_capacity(MAX_PACKAGE_LEN),
            output_recipe: None,
            skipped: 0,
            last_text: None,
        };
        client.set_timeout(timeout)?;
        Ok(client)
    }

    /// Changes the read and write timeout (not zero).
    pub fn set_timeout(&mut self, timeout: Duration) -> Result<(), RtdeError> {
        let doing = "setting the timeout";
        check_timeout(doing, timeout)?;
        let io = |source| RtdeError::Io { doing, source };
        self.stream.set_read_timeout(Some(timeout)).map_err(io)?;
        self.stream.set_write_timeout(Some(timeout)).map_err(io)?;
        self.timeout = timeout;
        Ok(())
    }

    pub fn timeout(&self) -> Duration {
        self.timeout
    }

    /// Asks for protocol `version`; this client speaks only version 2, so that is the one to ask.
    pub fn request_protocol_version(&mut self, version: u16) -> Result<(), RtdeError> {
        let doing = "requesting the protocol version";
        if version != 2 {
            let what = format!("this client speaks RTDE protocol version 2, not {version}");
            return Err(RtdeError::Usage { doing, what });
        }
        match self.exchange(&Request::ProtocolVersion(version), doing)? {
            Reply::ProtocolVersion { accepted: true } => Ok(()),
            Reply::ProtocolVersion { accepted: false } => Err(RtdeError::Refused { doing }),
            other => Err(unexpected(doing, PackageType::ProtocolVersion, &other)),
        }
    }

    pub fn controller_version(&mut self) -> Result<ControllerVersion, RtdeError> {
        let doing = "asking the controller version";
        match self.exchange(&Request::UrcontrolVersion, doing)? {
            Reply::UrcontrolVersion {
                major,
                minor,
                bugfix,
                build,
            } => Ok(ControllerVersion {
                major,
                minor,
                bugfix,
                build,
            }),
            other => Err(unexpected(doing, PackageType::UrcontrolVersion, &other)),
        }
    }

    /// Sets the connection's one output recipe, streamed at `frequency_hz` after [`start`].
    /// Unknown names are an error naming them all.
    ///
    /// [`start`]: RtdeClient::start
    pub fn setup_outputs(&mut self, frequency_hz: f64, names: &[&str]) -> Result<Recipe, RtdeError> {
        let doing = "setting up outputs";
        if !(frequency_hz.is_finite() && frequency_hz > 0.0) {
            let what = format!("the output frequency must be a positive number of Hz, not {frequency_hz}");
            return Err(RtdeError::Usage { doing, what });
        }
        let request = Request::SetupOutputs {
            frequency_hz,
            names: owned(names),
        };
        let recipe = match self.exchange(&request, doing)? {
            Reply::SetupOutputs { recipe, types } => {
                recipe_from_reply(doing, recipe, names, &types, output_type)?
            }
            other => return Err(unexpected(doing, PackageType::SetupOutputs, &other)),
        };
        self.output_recipe = Some(recipe.clone());
        Ok(recipe)
    }

    /// Adds an input recipe. Unknown names and names another client or a fieldbus owns are an
    /// error naming them.
    pub fn setup_inputs(&mut self, names: &[&str]) -> Result<Recipe, RtdeError> {
        let doing = "setting up inputs";
        match self.exchange(&Request::SetupInputs { names: owned(names) }, doing)? {
            Reply::SetupInputs { recipe, types } => {
                recipe_from_reply(doing, recipe, names, &types, input_type)
            }
            other => Err(unexpected(doing, PackageType::SetupInputs, &other)),
        }
    }

    /// Starts streaming the output recipe.
    pub fn start(&mut self) -> Result<(), RtdeError> {
        let doing = "starting the data stream";
        match self.exchange(&Request::Start, doing)? {
            Reply::Start { accepted: true } => Ok(()),
            Reply::Start { accepted: false } => Err(RtdeError::Refused { doing }),
            other => Err(unexpected(doing, PackageType::Start, &other)),
        }
    }

    /// Pauses streaming; data packages still in flight are dropped.
    pub fn pause(&mut self) -> Result<(), RtdeError> {
        let doing = "pausing the data stream";
        match self.exchange(&Request::Pause, doing)? {
            Reply::Pause { accepted: true } => Ok(()),
            Reply::Pause { accepted: false } => Err(RtdeError::Refused { doing }),
            other => Err(unexpected(doing, PackageType::Pause, &other)),
        }
    }

    /// Sends a text message to the controller's log.
    pub fn send_text(&mut self, message: &str, source: &str, level: u8) -> Result<(), RtdeError> {
        let doing = "sending a text message";
        let request = Request::Text {
            message: message.to_owned(),
            source: source.to_owned(),
            level,
        };
        self.write_buf.clear();
        codec::encode_request(&request, &mut self.write_buf)
            .map_err(|source| RtdeError::Codec { doing, source })?;
        self.flush(doing)
    }

    /// The payload (after the recipe id) of the newest data package of the output recipe, waiting
    /// up to the timeout for one. Older complete packages already received are skipped and counted
    /// in [`skipped_packages`](RtdeClient::skipped_packages): a control loop wants the present
    /// state, not a backlog. Text messages are kept as [`last_text`](RtdeClient::last_text).
    pub fn receive_data(&mut self) -> Result<&[u8], RtdeError> {
        let doing = "receiving data";
        let Some(recipe) = self.output_recipe.as_ref() else {
            let what = "no output recipe; set up outputs first".to_owned();
            return Err(RtdeError::Usage { doing, what });
        };
        let (id, size) = (recipe.id, recipe.size);
        self.compact();
        let started = Instant::now();
        loop {
            let mut newest: Option<Range<usize>> = None;
            while let Some(frame) = self.peek_frame(doing)? {
                let at = self.consumed;
                let payload = at + frame.payload.start..at + frame.payload.end;
                match frame.kind {
                    PackageType::Data => {
                        let recipe_id = self.read_buf.get(payload.clone()).and_then(|p| p.first());
                        let Some(&got) = recipe_id else {
                            let source = CodecError::PayloadLength {
                                kind: PackageType::Data,
                                expected: "at least 1",
                                got: 0,
                            };
                            return Err(RtdeError::Codec { doing, source });
                        };
                        if got != id {
                            return Err(RtdeError::WrongRecipe {
                                doing,
                                expected: id,
                                got,
                            });
                        }
                        let fields = payload.start + 1..payload.end;
                        if fields.len() != size {
                            let source = FieldError::PayloadSize {
                                recipe: id,
                                expected: size,
                                got: fields.len(),
                            };
                            return Err(RtdeError::Field { doing, source });
                        }
                        if newest.replace(fields).is_some() {
                            self.skipped += 1;
                        }
                    }
                    PackageType::Text => self.keep_text(payload, doing)?,
                    other => {
                        return Err(RtdeError::UnexpectedPackage {
                            doing,
                            expected: PackageType::Data,
                            got: other,
                        });
                    }
                }
                self.consumed += frame.total_len;
            }
            if let Some(fields) = newest {
                return Ok(self.read_buf.get(fields).unwrap_or_default());
            }
            self.fill(doing, started)?;
        }
    }

    /// Sends one data package of input recipe `recipe`; `payload` is exactly `recipe.size` bytes.
    pub fn send_data(&mut self, recipe: &Recipe, payload: &[u8]) -> Result<(), RtdeError> {
        let doing = "sending data";
        if payload.len() != recipe.size {
            let source = FieldError::PayloadSize {
                recipe: recipe.id,
                expected: recipe.size,
                got: payload.len(),
            };
            return Err(RtdeError::Field { doing, source });
        }
        self.write_buf.clear();
        codec::encode_data(recipe.id, payload, &mut self.write_buf)
            .map_err(|source| RtdeError::Codec { doing, source })?;
        self.flush(doing)
    }

    /// Data packages [`receive_data`](RtdeClient::receive_data) skipped because a newer one was
    /// already there (the loop fell behind the stream).
    pub fn skipped_packages(&self) -> u64 {
        self.skipped
    }

    /// The latest text message from the controller, if any arrived.
    pub fn last_text(&self) -> Option<&TextMessage> {
        self.last_text.as_ref()
    }

    /// The output recipe set by the last successful [`setup_outputs`](RtdeClient::setup_outputs).
    pub fn output_recipe(&self) -> Option<&Recipe> {
        self.output_recipe.as_ref()
    }

    /// Sends a setup request and returns its reply, keeping text messages and dropping data
    /// packages that arrive first (a pause can cross packages in flight).
    fn exchange(&mut self, request: &Request, doing: &'static str) -> Result<Reply, RtdeError> {
        self.write_buf.clear();
        codec::encode_request(request, &mut self.write_buf)
            .map_err(|source| RtdeError::Codec { doing, source })?;
        self.flush(doing)?;
        let expected = request.kind();
        self.compact();
        let started = Instant::now();
        loop {
            while let Some(frame) = self.peek_frame(doing)? {
                let at = self.consumed;
                self.consumed += frame.total_len;
                match frame.kind {
                    kind if kind == expected => {
                        let package = self.read_buf.get(at..self.consumed).unwrap_or_default();
                        return codec::decode_reply(package)
                            .map_err(|source| RtdeError::Codec { doing, source });
                    }
                    PackageType::Text => {
                        self.keep_text(at + frame.payload.start..at + frame.payload.end, doing)?
                    }
                    PackageType::Data => {}
                    got => return Err(RtdeError::UnexpectedPackage { doing, expected, got }),
                }
            }
            self.fill(doing, started)?;
        }
    }
}

fn check_timeout(doing: &'static str, timeout: Duration) -> Result<(), RtdeError> {
    if timeout.is_zero() {
        return Err(RtdeError::Usage {
            doing,
            what: "the timeout must be longer than zero".to_owned(),
        });
    }
    Ok(())
}

mod io;
mod setup;
#[cfg(test)]
mod tests;
