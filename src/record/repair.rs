//! `shovel record repair`: a recording cut short — the process killed with `kill -9`, the power
//! lost, the disk full — ends inside its last chunk and has no summary, so the seeking readers
//! refuse it. Every chunk before the cut is whole (the writer completes one about every 0.2 s),
//! and this copies everything in them into a new, complete file: the metadata, the schemas and
//! channels, and every message in order, byte for byte. Chunks are checked against their CRCs, so
//! a damaged one ends the salvage rather than being copied.

use super::RecordError;
use super::writer::options;
use mcap::read::{ChunkFlattener, Options};
use mcap::records::Record;
use std::collections::BTreeSet;
use std::io::Cursor;
use std::path::Path;

/// What was salvaged, and the repaired file.
#[derive(Debug)]
pub struct Salvage {
    /// The repaired recording: a complete MCAP file with a summary.
    pub bytes: Vec<u8>,
    pub messages: u64,
    pub channels: usize,
    pub metadata: usize,
    /// The last message's log time.
    pub last_log_time_ns: Option<u64>,
    /// Why reading stopped before the end of the data, when it did: what the reader found.
    pub cut: Option<String>,
}

/// Reads `input` (the bytes of the recording at `path`) up to the first record that is not
/// whole and writes everything before it into a new file.
pub fn repair(input: &[u8], path: &Path) -> Result<Salvage, RecordError> {
    let copy_error = |source| RecordError::Copy {
        path: path.to_owned(),
        source,
    };
    if !input.starts_with(mcap::MAGIC) {
        return Err(RecordError::NoHeader {
            path: path.to_owned(),
        });
    }
    let read_options = Options::IgnoreEndMagic | Options::ValidateChunkCrcs;
    let mut records =
        ChunkFlattener::new_with_options(input, read_options).map_err(|source| RecordError::Read {
            path: path.to_owned(),
            source,
        })?;
    let header = match records.next() {
        Some(Ok(Record::Header(header))) => header,
        Some(Err(source)) => {
            return Err(RecordError::Read {
                path: path.to_owned(),
                source,
            });
        }
        _ => {
            return Err(RecordError::NoHeader {
                path: path.to_owned(),
            });
        }
    };
    let mut writer = options(&header.library)
        .profile(header.profile.as_str())
        .create(Cursor::new(Vec::new()))
        .map_err(copy_error)?;
    let mut salvage = Salvage {
        bytes: Vec::new(),
        messages: 0,
        channels: 0,
        metadata: 0,
        last_log_time_ns: None,
        cut: Some("the file ends before its data end record".to_owned()),
    };
    let mut schemas = BTreeSet::new();
    let mut channels = BTreeSet::new();
    for record in records {
        match record {
            Ok(Record::Schema { header, data }) => {
                if schemas.insert(header.id) {
                    writer
                        .add_schema_with_id(header.id, &header.name, &header.encoding, &data)
                        .map_err(copy_error)?;
                }
            }
            Ok(Record::Channel(channel)) => {
                if channels.insert(channel.id) {
                    writer
                        .add_channel_with_id(
                            channel.id,
                            channel.schema_id,
                            &channel.topic,
                            &channel.message_encoding,
                            &channel.metadata,
                        )
                        .map_err(copy_error)?;
                }
            }
            Ok(Record::Message { header, data }) => {
                if !channels.contains(&header.channel_id) {
                    salvage.cut = Some(format!(
                        "a message on channel {} comes before that channel's record",
                        header.channel_id
                    ));
                    break;
                }
                writer
                    .write_to_known_channel(&header, &data)
                    .map_err(copy_error)?;
                salvage.messages += 1;
                salvage.last_log_time_ns = Some(header.log_time);
            }
            Ok(Record::Metadata(metadata)) => {
                writer.write_metadata(&metadata).map_err(copy_error)?;
                salvage.metadata += 1;
            }
            Ok(Record::DataEnd(_)) => {
                salvage.cut = None;
                break;
            }
            // Indexes and statistics are rebuilt by the writer; shovel writes no attachments.
            Ok(_) => {}
            Err(error) => {
                salvage.cut = Some(error.to_string());
                break;
            }
        }
    }
    writer.finish().map_err(copy_error)?;
    salvage.channels = channels.len();
    salvage.bytes = writer.into_inner().into_inner();
    Ok(salvage)
}

#[cfg(test)]
pub(super) mod tests {
    use super::*;
    use crate::record::{Recorder, RunInfo, TickRecord};

    /// The bytes of a recording of `ticks` made-up ticks (also `export`'s fixture).
    pub(in crate::record) fn recording(ticks: u64) -> Vec<u8> {
        let path = std::env::temp_dir().join(format!("shovel-repair-{}-{ticks}.mcap", std::process::id()));
        let mut recorder = Recorder::create(&path, &RunInfo::default()).expect("create");
        for tick in 0..ticks {
            // Varying numbers, so chunks compress as a run's do rather than to nothing.
            let x = (tick as f64 * 0.01).sin();
            let pose = crate::geometry::pose(nalgebra::Vector3::new(0.4 + x, -0.1, 0.2), x, 0.5, 0.0);
            recorder.tick(&TickRecord {
                tick,
                plan: pose,
                attractor: pose,
                tool: pose,
                measured: pose,
                wrench: nalgebra::Vector6::repeat(20.0 * x),
                feedforward: [x; 6],
                feedback: [x; 6],
                joints: [x; 6],
                joint_velocity: [x; 6],
                phase: crate::record::Stage::Settle,
            });
        }
        recorder.finish().expect("finish");
        let bytes = std::fs::read(&path).expect("read");
        let _ = std::fs::remove_file(&path);
        bytes
    }

    fn messages(bytes: &[u8]) -> Vec<(String, u64, u32, Vec<u8>)> {
        mcap::MessageStream::new(bytes)
            .expect("mcap")
            .map(|m| m.expect("message"))
            .map(|m| {
                (
                    m.channel.topic.clone(),
                    m.log_time,
                    m.sequence,
                    m.data.into_owned(),
                )
            })
            .collect()
    }

    /// A complete recording is copied whole: the same messages, and nothing said to be cut.
    #[test]
    fn a_complete_recording_is_copied_message_for_message() {
        let bytes = recording(300);
        let salvage = repair(&bytes, Path::new("whole.mcap")).expect("repair");
        assert_eq!(salvage.cut, None);
        assert_eq!(messages(&salvage.bytes), messages(&bytes));
        assert_eq!(salvage.messages, messages(&bytes).len() as u64);
        assert_eq!(salvage.metadata, 1);
        assert_eq!(salvage.channels, crate::record::Channel::COUNT);
    }

    /// Cut anywhere, a recording gives back every message of its whole chunks and nothing
    /// else: the salvage is a prefix of the original messages, and only the last chunk is lost.
    #[test]
    fn a_cut_recording_gives_back_a_prefix_of_its_messages() {
        let bytes = recording(3000);
        let all = messages(&bytes);
        let chunk_ticks = (crate::record::CHUNK_SIZE / 2500) as usize;
        for cut_at in [bytes.len() / 10, bytes.len() / 3, bytes.len() * 2 / 3] {
            let salvage = repair(&bytes[..cut_at], Path::new("cut.mcap")).expect("repair");
            assert!(salvage.cut.is_some(), "cut at {cut_at}");
            let kept = messages(&salvage.bytes);
            assert_eq!(kept.len() as u64, salvage.messages);
            assert_eq!(kept[..], all[..kept.len()], "a prefix, byte for byte");
            let fraction = cut_at as f64 / bytes.len() as f64;
            let expected = fraction * all.len() as f64;
            assert!(
                kept.len() as f64 > expected - (chunk_ticks * 2 * crate::record::Channel::COUNT) as f64,
                "cut at {cut_at}: {} of {} messages kept",
                kept.len(),
                all.len()
            );
            assert!(kept.len() < all.len());
        }
    }

    /// A file that is not an MCAP recording is refused with its name, not copied.
    #[test]
    fn a_file_that_is_not_mcap_is_refused() {
        let error = repair(b"routine r { }\n", Path::new("r.dig")).expect_err("not mcap");
        assert!(error.to_string().contains("r.dig"), "{error}");
    }
}
