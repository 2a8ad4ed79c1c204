//! RTDE, the UR controller's Real-Time Data Exchange protocol (version 2), both sides and no
//! robot semantics: the backend uses it to talk to the arm at 500 Hz, the emulator to serve the
//! same bytes. [`types`] holds the data types and the controller's variable table, [`codec`] turns
//! bytes into packages and back without a socket, [`recipe`] reads and writes fields of a data
//! payload without allocating, and [`client`] is the blocking TCP client over all three.

pub mod client;
pub mod codec;
pub mod recipe;
pub mod types;

use std::time::Duration;

pub use client::{ControllerVersion, RtdeClient, TextMessage};
pub use codec::{
    CodecError, Frame, PackageType, Reply, Request, decode_reply, decode_request, encode_data, encode_reply,
    encode_request, next_frame,
};
pub use recipe::{Field, FieldError, IN_USE, NOT_FOUND, Recipe};
pub use types::{DataType, Value, input_type, output_type};

/// What went wrong talking to the controller. Every variant says what the client was doing
/// (`doing`: "setting up outputs", "receiving data", …), so a message reads as
/// "setting up outputs: the controller does not know `actual_foo`".
#[derive(Debug, thiserror::Error)]
pub enum RtdeError {
    #[error("{doing}: cannot connect to {addr}: {source}")]
    Connect {
        doing: &'static str,
        addr: std::net::SocketAddr,
        source: std::io::Error,
    },
    #[error("{doing}: {source}")]
    Io {
        doing: &'static str,
        source: std::io::Error,
    },
    #[error("{doing}: nothing from the controller for {} ms", waited.as_millis())]
    Timeout { doing: &'static str, waited: Duration },
    #[error("{doing}: the controller closed the connection")]
    Closed { doing: &'static str },
    #[error("{doing}: {source}")]
    Codec { doing: &'static str, source: CodecError },
    #[error("{doing}: {source}")]
    Field { doing: &'static str, source: FieldError },
    #[error("{doing}: expected a {expected} reply, got {got}")]
    UnexpectedPackage {
        doing: &'static str,
        expected: PackageType,
        got: PackageType,
    },
    #[error("{doing}: the controller refused")]
    Refused { doing: &'static str },
    #[error("{doing}: the controller does not know {}", backticked(names))]
    NotFound { doing: &'static str, names: Vec<String> },
    #[error(
        "{doing}: {} controlled by another RTDE client or a fieldbus (disable EtherNet/IP, PROFINET \
         or MODBUS)",
        backticked(names)
    )]
    InUse { doing: &'static str, names: Vec<String> },
    #[error("{doing}: the controller answered {types} types for {names} names")]
    TypeCount {
        doing: &'static str,
        names: usize,
        types: usize,
    },
    #[error("{doing}: the controller says `{name}` is {reported}, but shovel reads it as {expected}")]
    TypeMismatch {
        doing: &'static str,
        name: String,
        expected: DataType,
        reported: DataType,
    },
    #[error("{doing}: the controller says `{name}` is `{reported}`, a type shovel does not know")]
    UnknownType {
        doing: &'static str,
        name: String,
        reported: String,
    },
    #[error("{doing}: a data package for recipe {got}, but the output recipe is {expected}")]
    WrongRecipe {
        doing: &'static str,
        expected: u8,
        got: u8,
    },
    #[error("{doing}: {what}")]
    Usage { doing: &'static str, what: String },
}

fn backticked(names: &[String]) -> String {
    names
        .iter()
        .map(|name| format!("`{name}`"))
        .collect::<Vec<_>>()
        .join(", ")
}
