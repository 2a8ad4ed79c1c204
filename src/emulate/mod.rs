//! `shovel emulate`: a virtual UR5e on one IP address, so the whole robot path runs
//! in tests. The [`controller::Controller`] steps at 500 Hz in its own thread; RTDE sessions
//! (30004), the dashboard (29999) and the script ports (30001–30003) each serve their clients in
//! threads of their own and meet the controller under one lock. The arm is the UR5e's kinematics
//! with a documented servo model, the tool feels the terrain simulator's wrench, and the cell's
//! force / torque limits raise protective stops.

pub mod controller;
pub mod dashboard;
pub mod program;
pub mod rtde_server;
pub mod script;
pub mod status;
pub mod variables;

pub use status::{ProgramState, RuntimeState, SafetyMode, Status, StopReason, StopReport};

use crate::backend::realistic::ArmModel;
use crate::backend::sim::{Air, Medium};
use crate::routine::{Cell, Tool};
use crate::terrain::TerrainModel;
use crate::terrain::spec::Terrain;
use controller::{CYCLE_S, Controller, SpeedChange};
use std::collections::HashMap;
use std::net::{IpAddr, Ipv4Addr, SocketAddr, TcpListener, TcpStream};
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::sync::{Arc, Condvar, Mutex, MutexGuard, PoisonError};
use std::thread::JoinHandle;
use std::time::{Duration, Instant};

/// How often idle threads look at the shutdown flag (socket read timeouts, accept polling).
pub(crate) const POLL: Duration = Duration::from_millis(50);

/// A read that timed out after [`POLL`] (or was interrupted): nothing arrived yet, look at the
/// shutdown flag and read again.
pub(crate) fn nothing_yet(error: &std::io::Error) -> bool {
    use std::io::ErrorKind::{Interrupted, TimedOut, WouldBlock};
    matches!(error.kind(), WouldBlock | TimedOut | Interrupted)
}

/// How often the listeners look for a new connection (the accept latency a client sees).
const ACCEPT_POLL: Duration = Duration::from_millis(10);

/// The ports a UR controller serves (defaults: UR's fixed port numbers).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Ports {
    pub rtde: u16,
    pub dashboard: u16,
    /// Primary, secondary and real-time: each accepts program text.
    pub script: [u16; 3],
}

impl Default for Ports {
    fn default() -> Ports {
        Ports {
            rtde: 30004,
            dashboard: 29999,
            script: [30001, 30002, 30003],
        }
    }
}

/// How to run the emulator.
#[derive(Debug, Clone)]
pub struct EmulatorOptions {
    /// The one address every port binds on (tests give each emulator its own loopback address).
    pub bind: IpAddr,
    /// The bed under the arm; `None` is free air (no wrench, nothing to scoop).
    pub terrain: Option<Terrain>,
    /// Seeds the terrain's roughness and force chains.
    pub seed: u64,
    /// The tool the arm carries and the cell whose force / torque limits raise a P-stop.
    pub tool: Tool,
    pub cell: Cell,
    pub ports: Ports,
    /// The arm and sensor model (`--arm`): ideal, or realistic with its sensor's settings.
    pub arm: ArmModel,
    /// The tool's true mass (kg, `--tool-mass-kg`): with the realistic sensor, its weight beyond
    /// the payload a program sets is in every reading. `None`: the payload is always right.
    pub tool_mass_kg: Option<f64>,
    /// Speed-slider changes at controller times (`--speed-scaling AT_S:FRACTION`).
    pub speed_schedule: Vec<SpeedChange>,
}

impl EmulatorOptions {
    /// An arm carrying `tool` in `cell` (resolved values, e.g.
    /// [`crate::check::equipment::lab_equipment`]) on `bind`: free air, seed 0, UR's ports.
    pub fn new(bind: IpAddr, cell: Cell, tool: Tool) -> EmulatorOptions {
        EmulatorOptions {
            bind,
            terrain: None,
            seed: 0,
            tool,
            cell,
            ports: Ports::default(),
            arm: ArmModel::Ideal,
            tool_mass_kg: None,
            speed_schedule: Vec::new(),
        }
    }
}

/// The state every thread meets under one lock.
pub(crate) struct Core {
    pub controller: Controller,
    pub inputs: variables::InputBank,
    /// Input variable → the RTDE connection that controls it.
    pub input_owners: HashMap<String, u64>,
    /// Controller cycles run so far.
    pub cycles: u64,
}

pub(crate) struct Shared {
    core: Mutex<Core>,
    cycle_done: Condvar,
    shutdown: AtomicBool,
}

impl Shared {
    pub(crate) fn lock(&self) -> MutexGuard<'_, Core> {
        self.core.lock().unwrap_or_else(PoisonError::into_inner)
    }

    pub(crate) fn is_shutting_down(&self) -> bool {
        self.shutdown.load(Ordering::SeqCst)
    }

    /// Waits (at most [`POLL`]) for a cycle after `after`: its number and its outputs.
    pub(crate) fn wait_cycle(&self, after: u64) -> Option<(u64, variables::Outputs)> {
        let guard = self.lock();
        let (core, _) = self
            .cycle_done
            .wait_timeout_while(guard, POLL, |core| core.cycles <= after)
            .unwrap_or_else(PoisonError::into_inner);
        (core.cycles > after).then(|| (core.cycles, *core.controller.outputs()))
    }
}

/// Writes one line of the emulator's log (stderr; lost, not a panic, when nobody reads it).
pub(crate) fn log(message: &str) {
    use std::io::Write;
    let _ = writeln!(std::io::stderr().lock(), "shovel emulate: {message}");
}

/// The emulator.
pub struct Emulator;

/// A running emulator: its addresses, its status, and how to stop it.
pub struct EmulatorHandle {
    shared: Arc<Shared>,
    threads: Vec<JoinHandle<()>>,
    bind: IpAddr,
    ports: Ports,
}

impl Emulator {
    /// Binds every port on `options.bind` and starts the controller and the servers.
    pub fn start(options: EmulatorOptions) -> Result<EmulatorHandle, EmulateError> {
        let medium: Box<dyn Medium + Send> = match &options.terrain {
            Some(terrain) => Box::new(TerrainModel::new(
                terrain,
                &options.cell,
                &options.tool,
                options.seed,
            )?),
            None => Box::new(Air),
        };
        let ports = options.ports;
        let bind = |what: &'static str, port: u16| {
            let address = SocketAddr::new(options.bind, port);
            TcpListener::bind(address)
                .and_then(|listener| listener.set_nonblocking(true).map(|()| listener))
                .map_err(|source| EmulateError::Bind {
                    what,
                    address,
                    source,
                })
        };
        let rtde = bind("RTDE", ports.rtde)?;
        let dashboard = bind("the dashboard server", ports.dashboard)?;
        let scripts = [
            bind("the primary script port", ports.script[0])?,
            bind("the secondary script port", ports.script[1])?,
            bind("the real-time script port", ports.script[2])?,
        ];
        let mut controller = Controller::new(&options.tool, &options.cell, medium);
        controller.set_arm(&options.arm, options.tool_mass_kg);
        controller.set_speed_schedule(options.speed_schedule.clone());
        let shared = Arc::new(Shared {
            core: Mutex::new(Core {
                controller,
                inputs: variables::InputBank::default(),
                input_owners: HashMap::new(),
                cycles: 0,
            }),
            cycle_done: Condvar::new(),
            shutdown: AtomicBool::new(false),
        });
        let mut handle = EmulatorHandle {
            shared: Arc::clone(&shared),
            threads: Vec::new(),
            bind: options.bind,
            ports,
        };
        let spawn = |what: &'static str, body: Box<dyn FnOnce() + Send>| {
            std::thread::Builder::new()
                .name(what.into())
                .spawn(body)
                .map_err(|source| EmulateError::Thread { what, source })
        };
        let started = (|| {
            let s = Arc::clone(&shared);
            handle
                .threads
                .push(spawn("controller", Box::new(move || run_controller(&s)))?);
            let connections = Arc::new(AtomicU64::new(0));
            let s = Arc::clone(&shared);
            handle.threads.push(spawn(
                "rtde",
                Box::new(move || {
                    accept(rtde, &s, "rtde", move |stream, shared| {
                        let id = connections.fetch_add(1, Ordering::SeqCst);
                        rtde_server::session(stream, shared, id);
                    })
                }),
            )?);
            let s = Arc::clone(&shared);
            handle.threads.push(spawn(
                "dashboard",
                Box::new(move || accept(dashboard, &s, "dashboard", dashboard::session)),
            )?);
            for (listener, port) in scripts.into_iter().zip(ports.script) {
                let s = Arc::clone(&shared);
                handle.threads.push(spawn(
                    "script",
                    Box::new(move || {
                        accept(listener, &s, "script", move |stream, shared| {
                            script::session(stream, shared, port)
                        })
                    }),
                )?);
            }
            Ok(())
        })();
        match started {
            Ok(()) => Ok(handle),
            Err(e) => {
                handle.stop_threads();
                Err(e)
            }
        }
    }
}

/// The 500 Hz cycle, paced by absolute deadlines. A late cycle is not caught up: controller
/// time stretches instead, so an emulator starved of CPU never fires the watchdog by itself.
fn run_controller(shared: &Shared) {
    let period = Duration::from_secs_f64(CYCLE_S);
    let mut deadline = Instant::now() + period;
    while !shared.is_shutting_down() {
        let now = Instant::now();
        if let Some(wait) = deadline.checked_duration_since(now) {
            std::thread::sleep(wait);
        } else if now - deadline > period {
            deadline = now;
        }
        deadline += period;
        let stopped = {
            let mut core = shared.lock();
            let Core {
                controller,
                inputs,
                cycles,
                ..
            } = &mut *core;
            controller.cycle(inputs);
            *cycles += 1;
            controller.take_stop_report()
        };
        shared.cycle_done.notify_all();
        if let Some(report) = stopped {
            log(&report.to_string());
        }
    }
}

/// Accepts connections until shutdown; each one is served in a thread of its own.
fn accept(
    listener: TcpListener,
    shared: &Arc<Shared>,
    what: &'static str,
    serve: impl Fn(TcpStream, Arc<Shared>) + Send + Sync + Clone + 'static,
) {
    while !shared.is_shutting_down() {
        match listener.accept() {
            Ok((stream, _)) => {
                let (serve, shared) = (serve.clone(), Arc::clone(shared));
                let spawned = stream.set_nonblocking(false).and_then(|()| {
                    std::thread::Builder::new()
                        .name(format!("{what}-session"))
                        .spawn(move || serve(stream, shared))
                });
                if let Err(e) = spawned {
                    log(&format!("{what}: starting a session: {e}"));
                }
            }
            Err(e) if e.kind() == std::io::ErrorKind::WouldBlock => std::thread::sleep(ACCEPT_POLL),
            Err(e) => {
                log(&format!("{what}: accepting a connection: {e}"));
                std::thread::sleep(POLL);
            }
        }
    }
}

impl EmulatorHandle {
    /// The controller's state now.
    pub fn status(&self) -> Status {
        self.shared.lock().controller.status()
    }

    /// Presses the emulated robot's emergency-stop button (for tests of the E-stop path).
    pub fn press_emergency_stop(&self) {
        self.shared.lock().controller.emergency_stop();
    }

    /// Scales the emulated arm's speed (the speed slider, or a safety limit): for tests of the
    /// robot path's mid-run events.
    pub fn set_speed_scaling(&self, fraction: f64) {
        self.shared.lock().controller.set_speed_scaling(fraction);
    }

    /// Switches reduced mode on or off, as a safety input would.
    pub fn set_reduced_mode(&self, on: bool) {
        self.shared.lock().controller.set_reduced_mode(on);
    }

    /// The RTDE address (`bind`:30004 by default).
    pub fn rtde_address(&self) -> SocketAddr {
        SocketAddr::new(self.bind, self.ports.rtde)
    }

    pub fn dashboard_address(&self) -> SocketAddr {
        SocketAddr::new(self.bind, self.ports.dashboard)
    }

    /// The primary, secondary and real-time script addresses.
    pub fn script_addresses(&self) -> [SocketAddr; 3] {
        self.ports.script.map(|port| SocketAddr::new(self.bind, port))
    }

    /// Stops every thread and frees the ports (open sessions end within 50 ms).
    pub fn shutdown(mut self) {
        self.stop_threads();
    }

    /// Serves until the process is killed.
    pub fn wait(mut self) {
        for thread in self.threads.drain(..) {
            let _ = thread.join();
        }
    }

    fn stop_threads(&mut self) {
        self.shared.shutdown.store(true, Ordering::SeqCst);
        for thread in self.threads.drain(..) {
            let _ = thread.join();
        }
    }
}

impl Drop for EmulatorHandle {
    fn drop(&mut self) {
        self.stop_threads();
    }
}

/// The default bind address.
pub const DEFAULT_BIND: IpAddr = IpAddr::V4(Ipv4Addr::LOCALHOST);

/// What can go wrong starting or running the emulator.
#[derive(Debug, thiserror::Error)]
pub enum EmulateError {
    #[error("building the terrain: {0}")]
    Terrain(#[from] crate::terrain::TerrainError),
    #[error("binding {what} on {address}: {source}")]
    Bind {
        what: &'static str,
        address: std::net::SocketAddr,
        source: std::io::Error,
    },
    #[error("starting the {what} thread: {source}")]
    Thread {
        what: &'static str,
        source: std::io::Error,
    },
}
