//! The writer thread: the consumer end of the recorder's ring. The control loop pushes plain
//! values ([`Item`]s) into the ring and goes on; this thread pops them in order, encodes each as
//! JSON into one reusable buffer and appends it to the MCAP file (zstd chunks, indexed summary).
//! It sleeps briefly when the ring is empty, never touches the loop's state, and on an I/O error
//! keeps the first error and goes on draining — so the loop can never block on a dead writer —
//! until the recorder sends [`Item::End`] (or disappears), then finishes the file.
//!
//! Byte-identical output for identical input: no wall clock anywhere, a fixed `library` string,
//! single-threaded zstd (the multi-threaded encoder's output depends on its worker count, i.e. on
//! the machine), schemas and channels registered in a fixed order.

use super::channel::Channel;
use super::message::{
    FrameTransform, Gains, Grid, Joints, Log, PhaseMessage, PoseInFrame, Time, Wrench, encode_heights,
    tick_ns,
};
use super::{GridSnapshot, Level, RecordError, RunInfo, TickRecord, schema};
use mcap::records::{MessageHeader, Metadata};
use mcap::{Compression, WriteOptions};
use rtrb::{Consumer, PopError};
use serde::Serialize;
use std::collections::BTreeMap;
use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};
use std::time::Duration;

/// The header's `library` field: the recorder's version, not the mcap crate's, so files don't
/// change when the dependency does.
pub const LIBRARY: &str = concat!("shovel ", env!("CARGO_PKG_VERSION"));

/// Target uncompressed chunk size: about 0.2 s of ticks, so a hard kill (no `finish`, no
/// `Drop`) loses little, while zstd still sees enough repetition to compress well. The recorder
/// ends a chunk only between ticks, once it holds this much message data, and flushes it to the
/// file at once: after `kill -9` the file holds whole ticks in whole chunks, up to the last one.
pub const CHUNK_SIZE: u64 = 256 * 1024;

/// How every shovel MCAP file is written (recordings and their repaired copies): zstd chunks of
/// [`CHUNK_SIZE`], compressed on the writing thread, no profile.
pub(super) fn options(library: &str) -> WriteOptions {
    WriteOptions::new()
        .compression(Some(Compression::Zstd))
        .compression_threads(0)
        .profile("")
        .library(library)
        .chunk_size(Some(CHUNK_SIZE))
}

/// How long the thread sleeps when the ring is empty (ticks arrive every 2 ms on the robot).
const IDLE: Duration = Duration::from_millis(1);

/// What the recorder hands the writer thread. Events and grids travel through the same ring as
/// ticks, so they land in the file in the order the loop produced them; moving their owned
/// `String` / `Vec` in allocates nothing.
#[derive(Debug)]
#[expect(
    clippy::large_enum_variant,
    reason = "boxing the tick would allocate on the tick path; the ring's slots are preallocated"
)]
pub(super) enum Item {
    Tick(TickRecord),
    Event {
        tick: u64,
        level: Level,
        message: String,
    },
    Terrain {
        tick: u64,
        grid: GridSnapshot,
    },
    Scoop {
        tick: u64,
        record: Box<super::ScoopRecord>,
    },
    /// The recorder is finishing: stop after this.
    End,
}

/// What the writer thread reports when it has finished the file.
#[derive(Debug, Clone, PartialEq, Eq)]
pub(super) struct Written {
    /// Messages per channel, indexed by [`Channel::index`].
    pub messages: [u64; Channel::COUNT],
    pub ticks: u64,
    pub bytes: u64,
}

/// The writer thread's state: the open MCAP writer and its scratch buffers.
pub(super) struct Sink {
    path: PathBuf,
    mcap: mcap::Writer<BufWriter<File>>,
    channel_ids: [u16; Channel::COUNT],
    messages: [u64; Channel::COUNT],
    ticks: u64,
    /// Message bytes written into the open chunk.
    chunk_bytes: u64,
    /// The one serialisation buffer every message is encoded into.
    buffer: Vec<u8>,
    /// Grid scratch: the heights' bytes and their base64 text.
    grid_bytes: Vec<u8>,
    grid_text: String,
    /// The first error; once set, items are drained and dropped.
    error: Option<RecordError>,
}

impl Sink {
    /// Creates the file and writes everything that precedes the first message: the header,
    /// the `shovel` metadata record, the schemas and channels.
    pub(super) fn create(path: &Path, info: &RunInfo) -> Result<Sink, RecordError> {
        let header_error = |source| RecordError::Header {
            path: path.to_owned(),
            source,
        };
        let file = File::create(path).map_err(|source| RecordError::Create {
            path: path.to_owned(),
            source,
        })?;
        // Chunks are ended by `tick`, so that none splits a tick.
        let mut mcap = options(LIBRARY)
            .chunk_size(None)
            .create(BufWriter::new(file))
            .map_err(header_error)?;

        // Metadata first: schemas and channels then travel in the first chunk with the first
        // messages (written before it, they would make a chunk of their own, without messages).
        mcap.write_metadata(&Metadata {
            name: "shovel".to_owned(),
            metadata: info.metadata(),
        })
        .map_err(header_error)?;

        let mut schema_ids = BTreeMap::new();
        for (name, schema) in schema::all() {
            // Serialising a `Value` into a Vec cannot fail.
            let data = serde_json::to_vec_pretty(&schema).unwrap_or_default();
            let id = mcap.add_schema(name, "jsonschema", &data).map_err(header_error)?;
            schema_ids.insert(name, id);
        }
        let mut channel_ids = [0; Channel::COUNT];
        for channel in Channel::ALL {
            // Every channel's schema is in `schema::all` (tested); 0 would mean "no schema".
            let schema_id = schema_ids.get(channel.schema()).copied().unwrap_or(0);
            channel_ids[channel.index()] = mcap
                .add_channel(schema_id, channel.topic(), "json", &BTreeMap::new())
                .map_err(header_error)?;
        }

        Ok(Sink {
            path: path.to_owned(),
            mcap,
            channel_ids,
            messages: [0; Channel::COUNT],
            ticks: 0,
            chunk_bytes: 0,
            buffer: Vec::with_capacity(1024),
            grid_bytes: Vec::new(),
            grid_text: String::new(),
            error: None,
        })
    }

    /// The thread's body: drain the ring until [`Item::End`] (or until the recorder is gone and
    /// the ring is empty), then finish the file.
    pub(super) fn run(mut self, mut items: Consumer<Item>) -> Result<Written, RecordError> {
        loop {
            match items.pop() {
                Ok(Item::End) => break,
                Ok(item) => self.handle(item),
                Err(PopError::Empty) if items.is_abandoned() => {
                    // The producer is gone without an `End`: whatever it pushed before
                    // dropping is still here.
                    while let Ok(item) = items.pop() {
                        self.handle(item);
                    }
                    break;
                }
                Err(PopError::Empty) => std::thread::sleep(IDLE),
            }
        }
        self.close()
    }

    fn handle(&mut self, item: Item) {
        if self.error.is_some() {
            return;
        }
        let result = match item {
            Item::Tick(record) => self.tick(&record),
            Item::Event { tick, level, message } => self.event(tick, level, &message),
            Item::Terrain { tick, grid } => self.terrain(tick, &grid),
            Item::Scoop { tick, record } => {
                let ns = tick_ns(tick);
                let message = super::message::ScoopMessage {
                    timestamp: Time::from_ns(ns),
                    record: &record,
                };
                self.put(Channel::Scoop, ns, &message)
            }
            Item::End => Ok(()),
        };
        if let Err(error) = result {
            self.error = Some(error);
        }
    }

    fn tick(&mut self, r: &TickRecord) -> Result<(), RecordError> {
        let ns = tick_ns(r.tick);
        let t = Time::from_ns(ns);
        self.put(Channel::Plan, ns, &PoseInFrame::new(t, &r.plan))?;
        self.put(Channel::Attractor, ns, &PoseInFrame::new(t, &r.attractor))?;
        self.put(Channel::Tool, ns, &PoseInFrame::new(t, &r.tool))?;
        self.put(Channel::Measured, ns, &PoseInFrame::new(t, &r.measured))?;
        self.put(Channel::Tf, ns, &FrameTransform::tool(t, &r.tool))?;
        self.put(Channel::Wrench, ns, &Wrench::new(t, &r.wrench))?;
        let gains = Gains {
            timestamp: t,
            feedforward: &r.feedforward,
            feedback: &r.feedback,
        };
        self.put(Channel::Gains, ns, &gains)?;
        let joints = Joints {
            timestamp: t,
            position: &r.joints,
            velocity: &r.joint_velocity,
        };
        self.put(Channel::Joints, ns, &joints)?;
        self.put(Channel::Phase, ns, &PhaseMessage::new(t, r.phase))?;
        self.ticks += 1;
        if self.chunk_bytes >= CHUNK_SIZE {
            // Ends the chunk and pushes it, whole, to the file.
            self.mcap.flush().map_err(|source| RecordError::Write {
                path: self.path.clone(),
                topic: Channel::Phase.topic(),
                source,
            })?;
            self.chunk_bytes = 0;
        }
        Ok(())
    }

    fn event(&mut self, tick: u64, level: Level, message: &str) -> Result<(), RecordError> {
        let ns = tick_ns(tick);
        self.put(Channel::Events, ns, &Log::new(Time::from_ns(ns), level, message))
    }

    fn terrain(&mut self, tick: u64, grid: &GridSnapshot) -> Result<(), RecordError> {
        let cells = u64::from(grid.columns) * u64::from(grid.rows);
        if grid.heights.len() as u64 != cells {
            // A grid Foxglove would misdraw: say so in the recording instead of writing it.
            let message = format!(
                "terrain grid not recorded: {} heights, but {} columns × {} rows = {cells} cells",
                grid.heights.len(),
                grid.columns,
                grid.rows
            );
            return self.event(tick, Level::Warning, &message);
        }
        let ns = tick_ns(tick);
        let mut text = std::mem::take(&mut self.grid_text);
        encode_heights(&grid.heights, &mut self.grid_bytes, &mut text);
        let result = self.put(Channel::Terrain, ns, &Grid::new(Time::from_ns(ns), grid, &text));
        self.grid_text = text;
        result
    }

    /// Encodes `message` into the shared buffer and appends it to `channel`.
    fn put(&mut self, channel: Channel, ns: u64, message: &impl Serialize) -> Result<(), RecordError> {
        let topic = channel.topic();
        self.buffer.clear();
        serde_json::to_writer(&mut self.buffer, message).map_err(|source| RecordError::Encode {
            path: self.path.clone(),
            topic,
            source,
        })?;
        let i = channel.index();
        let header = MessageHeader {
            channel_id: self.channel_ids[i],
            // Per-channel, from 0: a gap in a channel's sequence is a lost message.
            sequence: self.messages[i] as u32,
            log_time: ns,
            publish_time: ns,
        };
        self.mcap
            .write_to_known_channel(&header, &self.buffer)
            .map_err(|source| RecordError::Write {
                path: self.path.clone(),
                topic,
                source,
            })?;
        self.messages[i] += 1;
        self.chunk_bytes += self.buffer.len() as u64;
        Ok(())
    }

    /// Writes the summary section and footer, flushes, and reports the counts — or the first
    /// error (after a best-effort finish, so whatever was written stays readable).
    fn close(mut self) -> Result<Written, RecordError> {
        let finished = self.mcap.finish();
        if let Some(error) = self.error.take() {
            return Err(error);
        }
        finished.map_err(|source| RecordError::Finish {
            path: self.path.clone(),
            source,
        })?;
        let flush_error = |source| RecordError::Flush {
            path: self.path.clone(),
            source,
        };
        let mut out = self.mcap.into_inner();
        out.flush().map_err(flush_error)?;
        let bytes = out.get_ref().metadata().map_err(flush_error)?.len();
        Ok(Written {
            messages: self.messages,
            ticks: self.ticks,
            bytes,
        })
    }
}
