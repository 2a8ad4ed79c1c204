//! Recordings: an MCAP file per run, JSON messages with JSON Schemas, readable by the
//! official `mcap` readers and by Foxglove. The recorder sits beside the control loop: each tick
//! the loop hands [`Recorder::tick`] a plain [`TickRecord`] (a `Copy` value), which is pushed
//! into a wait-free single-producer ring ([`rtrb`]) — no allocation, no lock, no I/O on the tick
//! path. A writer thread (`writer.rs`) pops the ring, encodes the messages
//! ([`message`], shaped by [`schema`]) and writes zstd-compressed, indexed chunks.
//!
//! | channel | schema | per |
//! |---|---|---|
//! | `/plan`, `/attractor`, `/tool`, `/measured` | `foxglove.PoseInFrame` (frame `base`) | tick |
//! | `/tf` | `foxglove.FrameTransform` (`base` → `tool`) | tick |
//! | `/wrench` | `shovel.Wrench` | tick |
//! | `/gains` | `shovel.Gains` | tick |
//! | `/joints` | `shovel.Joints` | tick |
//! | `/phase` | `shovel.Phase` | tick |
//! | `/events` | `foxglove.Log` | [`Recorder::event`] |
//! | `/terrain` | `foxglove.Grid` | [`Recorder::terrain`] |
//!
//! Time: tick k is at log_time = publish_time = k · 2 000 000 ns from the start of the run, and
//! every `timestamp` field is the same time as `{sec, nsec}`. Nothing reads the wall clock, so the
//! same inputs give byte-identical files.
//!
//! Completeness: [`Recorder::finish`] drains the ring and writes the summary; if it is never
//! called (an error return, a panic unwinding through the loop), `Drop` does the same, best
//! effort. Only a hard kill loses the unfinished last chunk (about 0.2 s of ticks): chunks end
//! between ticks and go to the file whole, so what precedes the cut is whole ticks that the
//! official readers stream, and that `shovel record repair` ([`repair`]) copies into a
//! complete file.
//!
//! Nothing is ever dropped: when the ring is full (the writer has fallen ~8 s of robot time
//! behind, or a simulation outruns it), [`Recorder::tick`] waits for room — spinning, then
//! yielding, then sleeping 50 µs at a time (a real-time loop's yield would not let the writer
//! run on its CPU) — rather than losing data. On the robot at 500 Hz the writer keeps up with a wide
//! margin (see the throughput test in `tests/recording.rs`); a simulation is paced by it.

mod channel;
mod error;
pub mod export;
pub mod message;
pub mod repair;
pub mod schema;
mod writer;

pub use channel::Channel;
pub use error::RecordError;
pub use writer::{CHUNK_SIZE, LIBRARY};

use crate::geometry::Pose;
use crate::trajectory::Phase;
use nalgebra::Vector6;
use rtrb::{Producer, PushError, RingBuffer};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::thread::JoinHandle;
use writer::{Item, Sink, Written};

/// Ring capacity in items: 4096 ticks, about 8 s at 500 Hz (≈ 1.8 MB, touched once at creation
/// so the tick path takes no page faults).
pub const RING_CAPACITY: usize = 4096;

/// The state of one tick, as the loop hands it over (the state at the start of tick t
/// and what tick t computed from it).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TickRecord {
    /// t = tick · DT; log_time = publish_time = tick · 2 000 000 ns exactly.
    pub tick: u64,
    /// T_plan(t) (held at the final pose after the plan ends).
    pub plan: Pose,
    /// T_att(t).
    pub attractor: Pose,
    /// T(t), the controller pose: what tick t - 1 commanded.
    pub tool: Pose,
    /// The tool pose the arm reports at the start of tick t (the simulated arm's; on the robot,
    /// the forward kinematics of `actual_q`).
    pub measured: Pose,
    /// The f used by tick t, translation first [fx, fy, fz, τx, τy, τz] (N, N·m; world axes, at
    /// the TCP).
    pub wrench: Vector6<f64>,
    /// diag(D), translation first.
    pub feedforward: [f64; 6],
    /// diag(F), translation first.
    pub feedback: [f64; 6],
    /// Joint angles (rad), base to wrist 3.
    pub joints: [f64; 6],
    /// Joint velocities (rad/s).
    pub joint_velocity: [f64; 6],
    /// What the arm was doing: approaching the entry, a plan phase, or settling after the plan.
    pub phase: Stage,
}

/// The `/phase` of a tick: the plan's phases, `settle` once the plan has ended, and `approach`
/// for the robot's descent to the entry point that precedes a routine.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Stage {
    Approach,
    Plan(Phase),
    Settle,
}

impl Stage {
    /// The plan's phase at a tick, `None` once the plan has ended.
    pub fn of(phase: Option<Phase>) -> Stage {
        phase.map_or(Stage::Settle, Stage::Plan)
    }

    pub fn name(self) -> &'static str {
        match self {
            Stage::Approach => "approach",
            Stage::Plan(phase) => phase.name(),
            Stage::Settle => "settle",
        }
    }
}

/// What the run is: written into the metadata record `shovel`.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct RunInfo {
    pub routine: String,
    /// The routine's `.dig` source text.
    pub source: String,
    /// The controller and its parameters, as text (e.g. its JSON).
    pub controller: String,
    /// The terrain (`pebbles`, …), or the robot's host for a run on the UR5e.
    pub terrain: String,
    pub seed: u64,
    /// The P-stop limits the run was held to, when shovel knows them: the simulated cell's.
    /// `None` on the robot, whose own safety configuration decides. `shovel plot` draws them
    /// over the recorded wrench.
    pub pstop_limits: Option<PstopLimits>,
}

/// The protective-stop thresholds on the norms of the force and the torque.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PstopLimits {
    /// |f_trans| limit (N).
    pub force: f64,
    /// |f_rot| limit (N·m).
    pub torque: f64,
}

/// Metadata keys of [`PstopLimits`] (values in N and N·m, full precision).
pub const FORCE_LIMIT_KEY: &str = "force_limit_n";
pub const TORQUE_LIMIT_KEY: &str = "torque_limit_nm";

impl RunInfo {
    /// The `shovel` metadata record, every value a string: `routine`, `source`, `controller`,
    /// `terrain`, `seed`, `version` (the shovel version), `dt_ns`, a note on `time`, and
    /// `force_limit_n` / `torque_limit_nm` when the P-stop limits are known.
    pub fn metadata(&self) -> BTreeMap<String, String> {
        let limits = self.pstop_limits.iter().flat_map(|l| {
            [
                (FORCE_LIMIT_KEY, l.force.to_string()),
                (TORQUE_LIMIT_KEY, l.torque.to_string()),
            ]
        });
        let fields = [
            ("routine", self.routine.clone()),
            ("source", self.source.clone()),
            ("controller", self.controller.clone()),
            ("terrain", self.terrain.clone()),
            ("seed", self.seed.to_string()),
            ("version", env!("CARGO_PKG_VERSION").to_owned()),
            ("dt_ns", message::DT_NS.to_string()),
            (
                "time",
                "log_time = publish_time = tick · dt_ns since the run's start".to_owned(),
            ),
        ];
        fields
            .into_iter()
            .chain(limits)
            .map(|(k, v)| (k.to_owned(), v))
            .collect()
    }
}

/// Severity of an `/events` message (Foxglove log levels INFO, WARNING, ERROR).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Level {
    Info,
    Warning,
    Error,
}

/// A height map: `heights[row * columns + column]`, rows along +y, columns along +x, the first
/// cell's corner at (origin_x, origin_y, z) in the base frame.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct GridSnapshot {
    pub origin_x: f64,
    pub origin_y: f64,
    pub z: f64,
    /// Cell edge length (m), the same along x and y.
    pub cell_size: f64,
    pub columns: u32,
    pub rows: u32,
    /// Heights (m), `columns × rows` of them (a grid of another length is not recorded; a
    /// warning on `/events` says so).
    pub heights: Vec<f32>,
}

/// One scoop of a job as `/scoop` carries it (see the `shovel.Scoop` schema).
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct ScoopRecord {
    pub scoop: u32,
    pub retry: bool,
    pub routine: String,
    pub entry: [f64; 3],
    #[serde(skip_serializing_if = "Option::is_none")]
    pub touch_depth_m: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub volume_cm3: Option<f64>,
    pub pstop: bool,
    pub completion: f64,
    pub ending: String,
    pub job_time_s: f64,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub refused: Option<String>,
}

/// What a finished recording holds.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct RecordingSummary {
    pub path: PathBuf,
    /// Messages per topic, every channel listed.
    pub messages: BTreeMap<String, u64>,
    pub ticks: u64,
    /// File size in bytes.
    pub bytes: u64,
}

/// An open recording. See the module docs.
pub struct Recorder {
    path: PathBuf,
    items: Producer<Item>,
    /// `None` once finished (by [`Recorder::finish`] or by `Drop`).
    thread: Option<JoinHandle<Result<Written, RecordError>>>,
    /// Added to every tick handed in: see [`Recorder::start_at`].
    offset: u64,
    /// Where the current segment starts: see [`Recorder::begin_segment`].
    base: u64,
    /// One past the last tick recorded.
    next: u64,
}

impl Recorder {
    /// Creates the file at `path` (replacing one that is there), writes the header, schemas,
    /// channels and the `shovel` metadata, and starts the writer thread.
    pub fn create(path: &Path, info: &RunInfo) -> Result<Recorder, RecordError> {
        let sink = Sink::create(path, info)?;
        let (mut items, mut ring_end) = RingBuffer::new(RING_CAPACITY);
        // Touch every slot once, so the first pass of the loop through the ring takes no page
        // faults.
        while items.push(Item::End).is_ok() {}
        while ring_end.pop().is_ok() {}
        let thread = std::thread::Builder::new()
            .name("shovel-record".to_owned())
            .spawn(move || sink.run(ring_end))
            .map_err(|source| RecordError::Spawn {
                path: path.to_owned(),
                source,
            })?;
        Ok(Recorder {
            path: path.to_owned(),
            items,
            thread: Some(thread),
            offset: 0,
            base: 0,
            next: 0,
        })
    }

    /// Records one tick. Wait-free unless the ring is full: no allocation, no lock, no I/O (the
    /// record is copied into a preallocated slot). When the ring is full it waits for room, so
    /// nothing is ever dropped.
    pub fn tick(&mut self, record: &TickRecord) {
        let mut record = *record;
        record.tick += self.offset;
        self.next = self.next.max(record.tick + 1);
        self.push(Item::Tick(record));
    }

    /// From now on, tick k is recorded at tick `offset + k` of the recording. On the robot the
    /// recording starts with the descent to the entry point; the routine's own tick 0
    /// follows it, so the routine's loop numbers its ticks from 0 as in the simulator.
    pub fn start_at(&mut self, offset: u64) {
        self.offset = self.base + offset;
    }

    /// Starts a new segment after everything recorded so far: from now on tick k (and
    /// [`Recorder::start_at`]'s offsets) count from one past the last tick recorded. A job records
    /// its scoops one after another in one file this way, each numbering its ticks from 0.
    pub fn begin_segment(&mut self) {
        self.base = self.next;
        self.offset = self.base;
    }

    /// One past the last tick recorded (the recording's length in ticks).
    pub fn ticks(&self) -> u64 {
        self.next
    }

    /// A `foxglove.Log` message on `/events` (name `shovel`) at tick `tick`'s time. The string
    /// is moved into the ring (no allocation here); keep it off the per-tick path all the same.
    pub fn event(&mut self, tick: u64, level: Level, message: String) {
        let tick = tick + self.offset;
        self.push(Item::Event { tick, level, message });
    }

    /// A `foxglove.Grid` message on `/terrain` at tick `tick`'s time: frame `base`, one
    /// `float32` field `height`, the cells base64-encoded.
    pub fn terrain(&mut self, tick: u64, grid: GridSnapshot) {
        let tick = tick + self.offset;
        self.push(Item::Terrain { tick, grid });
    }

    /// A `shovel.Scoop` message on `/scoop` at the last tick recorded (a job's scoop has ended).
    pub fn scoop(&mut self, record: ScoopRecord) {
        let tick = self.next.saturating_sub(1);
        self.push(Item::Scoop {
            tick,
            record: Box::new(record),
        });
    }

    /// The file being written.
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// Drains the ring, writes the summary section (channel, schema, chunk and metadata indexes,
    /// statistics) and the footer, and joins the writer thread. Returns the first error the
    /// writer met, if any (the file is then finished as far as it could be).
    pub fn finish(mut self) -> Result<RecordingSummary, RecordError> {
        self.close()
    }

    fn close(&mut self) -> Result<RecordingSummary, RecordError> {
        let path = self.path.clone();
        // Only `finish` and `Drop` take the handle, and `finish` consumes the recorder.
        let Some(thread) = self.thread.take() else {
            return Err(RecordError::Panicked { path });
        };
        self.push(Item::End);
        let written = thread
            .join()
            .map_err(|_| RecordError::Panicked { path: path.clone() })??;
        let messages = Channel::ALL
            .iter()
            .map(|c| (c.topic().to_owned(), written.messages[c.index()]))
            .collect();
        Ok(RecordingSummary {
            path,
            messages,
            ticks: written.ticks,
            bytes: written.bytes,
        })
    }

    /// Pushes into the ring, waiting for room while the writer is alive; if the writer thread
    /// has died (it panicked) the item has nowhere to go and is dropped.
    fn push(&mut self, mut item: Item) {
        let mut spins = 0u32;
        loop {
            match self.items.push(item) {
                Ok(()) => return,
                Err(PushError::Full(back)) => {
                    if self.items.is_abandoned() {
                        return;
                    }
                    item = back;
                    spins = spins.saturating_add(1);
                    if spins <= 100 {
                        std::hint::spin_loop();
                    } else if spins <= 1_000 {
                        std::thread::yield_now();
                    } else {
                        // A real-time loop's yield gives no core to the writer (normal
                        // priority) on the same CPU; a short sleep does.
                        std::thread::sleep(std::time::Duration::from_micros(50));
                    }
                }
            }
        }
    }
}

impl Drop for Recorder {
    /// A recorder that was not finished (an early return, a panic unwinding through the loop)
    /// still drains and finishes its file; errors are dropped here, `finish` reports them.
    fn drop(&mut self) {
        if self.thread.is_some() {
            let _ = self.close();
        }
    }
}

impl std::fmt::Debug for Recorder {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Recorder")
            .field("path", &self.path)
            .finish_non_exhaustive()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_channel_has_a_schema() {
        for channel in Channel::ALL {
            assert!(
                schema::json_schema(channel.schema()).is_some(),
                "{}",
                channel.topic()
            );
        }
    }

    #[test]
    fn metadata_has_the_run_and_the_version() {
        let info = RunInfo {
            routine: "r".into(),
            seed: 7,
            ..RunInfo::default()
        };
        let metadata = info.metadata();
        assert_eq!(metadata["routine"], "r");
        assert_eq!(metadata["seed"], "7");
        assert_eq!(metadata["version"], env!("CARGO_PKG_VERSION"));
        for key in ["source", "controller", "terrain", "dt_ns"] {
            assert!(metadata.contains_key(key), "{key}");
        }
        assert!(
            !metadata.contains_key(FORCE_LIMIT_KEY),
            "no limits given, none written"
        );
    }

    #[test]
    fn metadata_carries_the_pstop_limits_when_known() {
        let info = RunInfo {
            pstop_limits: Some(PstopLimits {
                force: 60.0,
                torque: 12.5,
            }),
            ..RunInfo::default()
        };
        let metadata = info.metadata();
        assert_eq!(metadata[FORCE_LIMIT_KEY].parse::<f64>(), Ok(60.0));
        assert_eq!(metadata[TORQUE_LIMIT_KEY].parse::<f64>(), Ok(12.5));
    }

    #[test]
    fn a_tick_record_fits_a_ring_slot_without_boxing() {
        // The ring holds items by value; keep them small enough that 4096 of them stay a few MB.
        assert!(
            std::mem::size_of::<Item>() <= 512,
            "{}",
            std::mem::size_of::<Item>()
        );
    }
}
