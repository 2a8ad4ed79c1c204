//! One JSON message per channel (message encoding `json`), shaped by the schemas in
//! [`schema`](super::schema). The writer thread turns the plain values the loop handed over
//! ([`TickRecord`](super::TickRecord), events, grids) into these borrowed structs and serialises
//! them straight into its one reusable buffer; nothing here runs on the tick path.
//!
//! Numbers are written at full round-trip precision (serde_json's shortest form). A non-finite
//! number (NaN, ±∞ — the guard keeps them out of commanded poses, but a sensor may report one)
//! has no JSON form and is written as `null`, as serde_json does.

use super::{GridSnapshot, Level, Stage};
use crate::geometry::Pose;
use base64::Engine as _;
use nalgebra::Vector6;
use serde::Serialize;

/// The control period in nanoseconds: tick k is at k · 2 000 000 ns exactly.
pub const DT_NS: u64 = 2_000_000;

/// The frame every pose is expressed in (the robot base = the world frame).
pub const BASE_FRAME: &str = "base";
/// The child frame of `/tf`: the controller pose T(t).
pub const TOOL_FRAME: &str = "tool";
/// The `name` of every `/events` message.
pub const LOG_NAME: &str = "shovel";

/// log_time = publish_time of tick `tick`, in ns from the start of the run.
pub fn tick_ns(tick: u64) -> u64 {
    tick.saturating_mul(DT_NS)
}

/// Foxglove's `time`: `{sec, nsec}`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub struct Time {
    pub sec: u32,
    pub nsec: u32,
}

impl Time {
    pub fn from_ns(ns: u64) -> Time {
        Time {
            // u32 seconds last 136 years of run time; saturate rather than wrap beyond that.
            sec: u32::try_from(ns / 1_000_000_000).unwrap_or(u32::MAX),
            nsec: (ns % 1_000_000_000) as u32,
        }
    }
}

#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Vector3 {
    pub x: f64,
    pub y: f64,
    pub z: f64,
}

#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Quaternion {
    pub x: f64,
    pub y: f64,
    pub z: f64,
    pub w: f64,
}

#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct PoseMessage {
    pub position: Vector3,
    pub orientation: Quaternion,
}

impl PoseMessage {
    /// The pose with its quaternion in the qw ≥ 0 hemisphere (as in the plan CSV).
    pub fn from_pose(pose: &Pose) -> PoseMessage {
        let p = pose.translation.vector;
        let q = pose.rotation.quaternion();
        let sign = if q.w < 0.0 { -1.0 } else { 1.0 };
        PoseMessage {
            position: Vector3 {
                x: p.x,
                y: p.y,
                z: p.z,
            },
            orientation: Quaternion {
                x: sign * q.i,
                y: sign * q.j,
                z: sign * q.k,
                w: sign * q.w,
            },
        }
    }
}

/// `foxglove.PoseInFrame` (`/plan`, `/attractor`, `/tool`).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct PoseInFrame {
    pub timestamp: Time,
    pub frame_id: &'static str,
    pub pose: PoseMessage,
}

impl PoseInFrame {
    pub fn new(timestamp: Time, pose: &Pose) -> PoseInFrame {
        PoseInFrame {
            timestamp,
            frame_id: BASE_FRAME,
            pose: PoseMessage::from_pose(pose),
        }
    }
}

/// `foxglove.FrameTransform` (`/tf`): `base` → `tool`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct FrameTransform {
    pub timestamp: Time,
    pub parent_frame_id: &'static str,
    pub child_frame_id: &'static str,
    pub translation: Vector3,
    pub rotation: Quaternion,
}

impl FrameTransform {
    pub fn tool(timestamp: Time, pose: &Pose) -> FrameTransform {
        let PoseMessage {
            position,
            orientation,
        } = PoseMessage::from_pose(pose);
        FrameTransform {
            timestamp,
            parent_frame_id: BASE_FRAME,
            child_frame_id: TOOL_FRAME,
            translation: position,
            rotation: orientation,
        }
    }
}

/// `shovel.Wrench` (`/wrench`).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Wrench {
    pub timestamp: Time,
    pub force: Vector3,
    pub torque: Vector3,
}

impl Wrench {
    /// From f = [fx, fy, fz, τx, τy, τz].
    pub fn new(timestamp: Time, f: &Vector6<f64>) -> Wrench {
        Wrench {
            timestamp,
            force: Vector3 {
                x: f[0],
                y: f[1],
                z: f[2],
            },
            torque: Vector3 {
                x: f[3],
                y: f[4],
                z: f[5],
            },
        }
    }
}

/// `shovel.Gains` (`/gains`).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Gains<'a> {
    pub timestamp: Time,
    pub feedforward: &'a [f64; 6],
    pub feedback: &'a [f64; 6],
}

/// `shovel.Joints` (`/joints`).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Joints<'a> {
    pub timestamp: Time,
    pub position: &'a [f64; 6],
    pub velocity: &'a [f64; 6],
}

/// `shovel.Phase` (`/phase`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub struct PhaseMessage {
    pub timestamp: Time,
    pub phase: &'static str,
}

impl PhaseMessage {
    pub fn new(timestamp: Time, stage: Stage) -> PhaseMessage {
        PhaseMessage {
            timestamp,
            phase: stage.name(),
        }
    }
}

/// `shovel.Scoop` (`/scoop`): one scoop of a job, when it has ended.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ScoopMessage<'a> {
    pub timestamp: Time,
    #[serde(flatten)]
    pub record: &'a super::ScoopRecord,
}

/// `foxglove.Log` (`/events`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub struct Log<'a> {
    pub timestamp: Time,
    pub level: u8,
    pub message: &'a str,
    pub name: &'static str,
    pub file: &'static str,
    pub line: u32,
}

impl<'a> Log<'a> {
    pub fn new(timestamp: Time, level: Level, message: &'a str) -> Log<'a> {
        let level = match level {
            Level::Info => 2,
            Level::Warning => 3,
            Level::Error => 4,
        };
        Log {
            timestamp,
            level,
            message,
            name: LOG_NAME,
            file: "",
            line: 0,
        }
    }
}

#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Vector2 {
    pub x: f64,
    pub y: f64,
}

/// `foxglove.PackedElementField`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub struct PackedElementField {
    pub name: &'static str,
    pub offset: u32,
    #[serde(rename = "type")]
    pub kind: u8,
}

/// Foxglove's `NumericType::FLOAT32`.
const FLOAT32: u8 = 7;

/// `foxglove.Grid` (`/terrain`): one `float32` field `height` per cell.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Grid<'a> {
    pub timestamp: Time,
    pub frame_id: &'static str,
    pub pose: PoseMessage,
    pub column_count: u32,
    pub cell_size: Vector2,
    pub row_stride: u32,
    pub cell_stride: u32,
    pub fields: [PackedElementField; 1],
    pub data: &'a str,
}

impl<'a> Grid<'a> {
    /// The grid's corner at (origin_x, origin_y, z) in `base`, axes aligned with `base`; `data`
    /// is [`encode_heights`] of its cells.
    pub fn new(timestamp: Time, grid: &GridSnapshot, data: &'a str) -> Grid<'a> {
        let corner = Pose::translation(grid.origin_x, grid.origin_y, grid.z);
        Grid {
            timestamp,
            frame_id: BASE_FRAME,
            pose: PoseMessage::from_pose(&corner),
            column_count: grid.columns,
            cell_size: Vector2 {
                x: grid.cell_size,
                y: grid.cell_size,
            },
            row_stride: grid.columns.saturating_mul(4),
            cell_stride: 4,
            fields: [PackedElementField {
                name: "height",
                offset: 0,
                kind: FLOAT32,
            }],
            data,
        }
    }
}

/// Base64 of the heights as little-endian `f32`s, into `out` (cleared first); `bytes` is scratch.
pub fn encode_heights(heights: &[f32], bytes: &mut Vec<u8>, out: &mut String) {
    bytes.clear();
    bytes.extend(heights.iter().flat_map(|h| h.to_le_bytes()));
    out.clear();
    base64::engine::general_purpose::STANDARD.encode_string(bytes, out);
}

#[cfg(test)]
mod tests {
    use super::super::schema::{json_schema, validate};
    use super::*;
    use crate::geometry;
    use crate::trajectory::Phase;
    use nalgebra::Vector3 as V3;
    use serde_json::{Value, json};

    fn check(schema: &str, message: &impl Serialize) -> Value {
        let value = serde_json::to_value(message).expect("serialises");
        let schema_value = json_schema(schema).expect("known schema");
        if let Err(e) = validate(&schema_value, &value, schema) {
            panic!("{e}\nmessage: {value}");
        }
        value
    }

    fn flipped_pose() -> Pose {
        // A rotation whose quaternion nalgebra stores with w < 0 after negation.
        let mut pose = geometry::pose(V3::new(0.5, -0.25, 0.125), 0.3, 0.4, -0.2);
        pose.rotation = nalgebra::UnitQuaternion::new_unchecked(-pose.rotation.into_inner());
        assert!(pose.rotation.w < 0.0);
        pose
    }

    #[test]
    fn time_splits_ns_into_sec_and_nsec() {
        assert_eq!(Time::from_ns(tick_ns(0)), Time { sec: 0, nsec: 0 });
        assert_eq!(
            Time::from_ns(tick_ns(1)),
            Time {
                sec: 0,
                nsec: 2_000_000
            }
        );
        assert_eq!(
            Time::from_ns(tick_ns(501)),
            Time {
                sec: 1,
                nsec: 2_000_000
            }
        );
        assert_eq!(tick_ns(u64::MAX), u64::MAX);
        assert_eq!(DT_NS as f64 * 1e-9, crate::trajectory::DT);
    }

    #[test]
    fn pose_messages_validate_and_keep_qw_non_negative() {
        let t = Time::from_ns(tick_ns(7));
        let pose = flipped_pose();
        let value = check("foxglove.PoseInFrame", &PoseInFrame::new(t, &pose));
        assert_eq!(value["frame_id"], "base");
        assert_eq!(value["timestamp"], json!({"sec": 0, "nsec": 14_000_000}));
        assert_eq!(
            value["pose"]["position"],
            json!({"x": 0.5, "y": -0.25, "z": 0.125})
        );
        let q = &value["pose"]["orientation"];
        assert!(q["w"].as_f64().expect("number") >= 0.0);
        assert_eq!(q["x"].as_f64(), Some(-pose.rotation.i));

        let value = check("foxglove.FrameTransform", &FrameTransform::tool(t, &pose));
        assert_eq!(
            (&value["parent_frame_id"], &value["child_frame_id"]),
            (&json!("base"), &json!("tool"))
        );
        assert_eq!(value["rotation"], q.clone());
    }

    #[test]
    fn tick_channel_messages_validate() {
        let t = Time::from_ns(tick_ns(3));
        let f = Vector6::new(1.0, 2.0, 3.0, 0.1, 0.2, 0.3);
        let value = check("shovel.Wrench", &Wrench::new(t, &f));
        assert_eq!(value["force"], json!({"x": 1.0, "y": 2.0, "z": 3.0}));
        assert_eq!(value["torque"], json!({"x": 0.1, "y": 0.2, "z": 0.3}));

        let (d, fb) = ([1.0, 0.5, 0.25, 1.0, 1.0, 0.0], [0.0; 6]);
        let value = check(
            "shovel.Gains",
            &Gains {
                timestamp: t,
                feedforward: &d,
                feedback: &fb,
            },
        );
        assert_eq!(value["feedforward"], json!(d));

        let (q, qd) = ([0.0, -1.5, 1.5, -1.5, -1.5, 0.0], [0.1; 6]);
        let value = check(
            "shovel.Joints",
            &Joints {
                timestamp: t,
                position: &q,
                velocity: &qd,
            },
        );
        assert_eq!(value["velocity"], json!(qd));

        for (stage, name) in Phase::ALL
            .map(|p| (Stage::Plan(p), p.name()))
            .into_iter()
            .chain([(Stage::Settle, "settle"), (Stage::Approach, "approach")])
        {
            let value = check("shovel.Phase", &PhaseMessage::new(t, stage));
            assert_eq!(value["phase"], name);
        }
    }

    /// A scoop with every optional field and one without: both validate, and what is absent is
    /// left out (not `null`, which the schema's numbers would refuse).
    #[test]
    fn scoop_messages_validate_with_and_without_their_optional_fields() {
        let t = Time::from_ns(4_000_000);
        let mut record = crate::record::ScoopRecord {
            scoop: 3,
            retry: true,
            routine: "raic_primitives".into(),
            entry: [0.62, -0.12, -0.104],
            touch_depth_m: Some(0.004),
            volume_cm3: Some(88.0),
            pstop: false,
            completion: 100.0,
            ending: "completed".into(),
            job_time_s: 107.9,
            refused: Some("the touch found no surface".into()),
        };
        let value = check(
            "shovel.Scoop",
            &ScoopMessage {
                timestamp: t,
                record: &record,
            },
        );
        assert_eq!(value["scoop"], 3);
        assert_eq!(value["retry"], true);
        assert_eq!(value["entry"], json!([0.62, -0.12, -0.104]));
        assert_eq!(value["timestamp"], json!({"sec": 0, "nsec": 4_000_000}));
        (record.touch_depth_m, record.volume_cm3, record.refused) = (None, None, None);
        let value = check(
            "shovel.Scoop",
            &ScoopMessage {
                timestamp: t,
                record: &record,
            },
        );
        for absent in ["touch_depth_m", "volume_cm3", "refused"] {
            assert!(value.get(absent).is_none(), "{value}");
        }
    }

    #[test]
    fn log_messages_validate_with_foxglove_levels() {
        let t = Time::from_ns(0);
        for (level, n) in [(Level::Info, 2), (Level::Warning, 3), (Level::Error, 4)] {
            let value = check(
                "foxglove.Log",
                &Log::new(t, level, "p-stop: |f| = 61 N \"quoted\""),
            );
            assert_eq!(value["level"], n);
            assert_eq!(value["name"], "shovel");
            assert_eq!(value["message"], "p-stop: |f| = 61 N \"quoted\"");
        }
    }

    #[test]
    fn grid_messages_validate_and_carry_little_endian_f32_heights() {
        let grid = GridSnapshot {
            origin_x: 0.25,
            origin_y: -0.5,
            z: 0.0,
            cell_size: 0.01,
            columns: 3,
            rows: 2,
            heights: vec![0.0, 0.5, -1.0, 2.0, 0.25, 1e-3],
        };
        let (mut bytes, mut data) = (Vec::new(), String::new());
        encode_heights(&grid.heights, &mut bytes, &mut data);
        let value = check("foxglove.Grid", &Grid::new(Time::from_ns(0), &grid, &data));
        assert_eq!(value["column_count"], 3);
        assert_eq!(
            (value["row_stride"].as_u64(), value["cell_stride"].as_u64()),
            (Some(12), Some(4))
        );
        assert_eq!(
            value["fields"],
            json!([{"name": "height", "offset": 0, "type": 7}])
        );
        assert_eq!(value["pose"]["position"], json!({"x": 0.25, "y": -0.5, "z": 0.0}));
        assert_eq!(
            value["pose"]["orientation"],
            json!({"x": 0.0, "y": 0.0, "z": 0.0, "w": 1.0})
        );

        let decoded = base64::engine::general_purpose::STANDARD
            .decode(value["data"].as_str().expect("string"))
            .expect("base64");
        let heights: Vec<f32> = decoded
            .chunks_exact(4)
            .map(|c| f32::from_le_bytes([c[0], c[1], c[2], c[3]]))
            .collect();
        assert_eq!(heights, grid.heights);
        // Reusing the buffers gives the same text.
        let first = data.clone();
        encode_heights(&grid.heights, &mut bytes, &mut data);
        assert_eq!(data, first);
    }

    #[test]
    fn numbers_are_written_at_full_round_trip_precision() {
        let v = Vector3 {
            x: -2.4989583594106486e-5,
            y: 0.1 + 0.2,
            z: 1.0 / 3.0,
        };
        let text = serde_json::to_string(&v).expect("serialises");
        // Parse the number texts with std's exact parser (serde_json's default one may be an
        // ulp off).
        let numbers: Vec<f64> = text
            .trim_matches(|c| c == '{' || c == '}')
            .split(',')
            .map(|field| {
                field
                    .split(':')
                    .nth(1)
                    .expect("a value")
                    .parse()
                    .expect("a number")
            })
            .collect();
        assert_eq!(numbers, [v.x, v.y, v.z], "{text}");
    }

    #[test]
    fn non_finite_numbers_become_null_not_invalid_json() {
        let f = Vector6::new(f64::NAN, f64::INFINITY, 0.0, 0.0, 0.0, 0.0);
        let text = serde_json::to_string(&Wrench::new(Time::from_ns(0), &f)).expect("serialises");
        let value: Value = serde_json::from_str(&text).expect("valid JSON");
        assert_eq!(value["force"]["x"], Value::Null);
    }
}
