//! A client of the controller's dashboard server (port 29999): one text command per line, one
//! line back, after a banner on connect. shovel uses it only where RTDE cannot act — the
//! protective-stop unlock of `shovel robot unlock` and the safety pop-up it leaves.

use std::io::{BufRead, BufReader, Write};
use std::net::{SocketAddr, TcpStream};
use std::time::Duration;
use thiserror::Error;

/// The banner every dashboard server sends first.
const BANNER_START: &str = "Connected: Universal Robots Dashboard Server";

#[derive(Debug, Error)]
pub enum DashboardError {
    #[error("cannot reach the dashboard server at {addr}: {source}")]
    Connect {
        addr: SocketAddr,
        source: std::io::Error,
    },
    #[error("the dashboard server at {addr} {what}: {source}")]
    Io {
        addr: SocketAddr,
        what: &'static str,
        source: std::io::Error,
    },
    #[error("{addr} is not a dashboard server: it greeted with `{greeting}`")]
    NotDashboard { addr: SocketAddr, greeting: String },
    #[error("the dashboard server at {addr} closed the connection")]
    Closed { addr: SocketAddr },
}

/// A connected dashboard session.
pub struct Dashboard {
    addr: SocketAddr,
    reader: BufReader<TcpStream>,
    writer: TcpStream,
}

impl Dashboard {
    /// Connects and checks the banner.
    pub fn connect(addr: SocketAddr, timeout: Duration) -> Result<Dashboard, DashboardError> {
        let stream = TcpStream::connect_timeout(&addr, timeout)
            .map_err(|source| DashboardError::Connect { addr, source })?;
        let io = |what| move |source| DashboardError::Io { addr, what, source };
        stream
            .set_read_timeout(Some(timeout))
            .map_err(io("refused a timeout"))?;
        stream
            .set_write_timeout(Some(timeout))
            .map_err(io("refused a timeout"))?;
        let writer = stream.try_clone().map_err(io("could not be shared"))?;
        let mut dashboard = Dashboard {
            addr,
            reader: BufReader::new(stream),
            writer,
        };
        let greeting = dashboard.line()?;
        if !greeting.starts_with(BANNER_START) {
            return Err(DashboardError::NotDashboard { addr, greeting });
        }
        Ok(dashboard)
    }

    /// Sends `command` and returns the server's one-line answer.
    pub fn ask(&mut self, command: &str) -> Result<String, DashboardError> {
        let addr = self.addr;
        self.writer
            .write_all(format!("{command}\n").as_bytes())
            .map_err(|source| DashboardError::Io {
                addr,
                what: "did not take the command",
                source,
            })?;
        self.line()
    }

    fn line(&mut self) -> Result<String, DashboardError> {
        let mut line = String::new();
        let read = self
            .reader
            .read_line(&mut line)
            .map_err(|source| DashboardError::Io {
                addr: self.addr,
                what: "did not answer",
                source,
            })?;
        if read == 0 {
            return Err(DashboardError::Closed { addr: self.addr });
        }
        Ok(line.trim_end_matches(['\r', '\n']).to_owned())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::net::TcpListener;

    /// A server that greets with `banner` and answers each line with `reply: LINE`.
    fn server(banner: &'static str) -> SocketAddr {
        let listener = TcpListener::bind("127.0.0.1:0").expect("bind");
        let addr = listener.local_addr().expect("an address");
        std::thread::spawn(move || {
            let (stream, _) = listener.accept().expect("accept");
            let mut writer = stream.try_clone().expect("clone");
            writer
                .write_all(format!("{banner}\n").as_bytes())
                .expect("banner");
            for line in BufReader::new(stream).lines() {
                let Ok(line) = line else { return };
                if writer.write_all(format!("reply: {line}\r\n").as_bytes()).is_err() {
                    return;
                }
            }
        });
        addr
    }

    #[test]
    fn a_command_gets_its_one_line_answer_without_the_line_end() {
        let addr = server("Connected: Universal Robots Dashboard Server");
        let mut dashboard = Dashboard::connect(addr, Duration::from_secs(2)).expect("connects");
        assert_eq!(
            dashboard.ask("safetystatus").expect("answers"),
            "reply: safetystatus"
        );
        assert_eq!(dashboard.ask("robotmode").expect("answers"), "reply: robotmode");
    }

    #[test]
    fn a_server_that_is_not_a_dashboard_is_named_with_its_greeting() {
        let addr = server("HTTP/1.1 400 Bad Request");
        match Dashboard::connect(addr, Duration::from_secs(2)) {
            Err(DashboardError::NotDashboard { greeting, .. }) => {
                assert_eq!(greeting, "HTTP/1.1 400 Bad Request")
            }
            other => panic!("{:?}", other.err()),
        }
    }
}
