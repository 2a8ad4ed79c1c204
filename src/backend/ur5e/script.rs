//! Uploading shovel's robot program ([`crate::robot::program`]) to the controller's script port
//! (30003 by default, as SDU's ur_rtde does): the raw program text over TCP. A `def` program
//! replaces whatever runs there; the controller starts it at once.

use std::io::Write;
use std::net::{SocketAddr, TcpStream};
use std::time::Duration;
use thiserror::Error;

#[derive(Debug, Error)]
#[error("uploading the robot program to {addr}: {source}")]
pub struct UploadError {
    pub addr: SocketAddr,
    pub source: std::io::Error,
}

/// Sends `program` and closes the connection (the controller reads to the final `end`).
pub fn upload(addr: SocketAddr, program: &str, timeout: Duration) -> Result<(), UploadError> {
    let send = || -> std::io::Result<()> {
        let mut stream = TcpStream::connect_timeout(&addr, timeout)?;
        stream.set_write_timeout(Some(timeout))?;
        stream.write_all(program.as_bytes())?;
        if !program.ends_with('\n') {
            stream.write_all(b"\n")?;
        }
        stream.flush()?;
        stream.shutdown(std::net::Shutdown::Write)
    };
    send().map_err(|source| UploadError { addr, source })
}
