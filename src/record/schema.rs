//! The JSON Schemas a recording carries (schema encoding `jsonschema`), written once into the
//! file's header section when the recorder is created. The `foxglove.*` ones follow the structure
//! of the official Foxglove schemas field for field — names, nesting, types, the `time` object,
//! the enum values — because the schema *name* and that structure are what Foxglove's 3D, Log and
//! Grid panels key on (the optional `message_id` / `lineage` fields are left out: this recorder
//! never writes them). The `shovel.*` ones describe the project's own per-tick channels.
//! [`message`](super::message) builds the values that match them.

use serde_json::{Value, json};

/// Every schema a recording registers, by name.
pub const NAMES: [&str; 9] = [
    "foxglove.PoseInFrame",
    "foxglove.FrameTransform",
    "foxglove.Log",
    "foxglove.Grid",
    "shovel.Wrench",
    "shovel.Gains",
    "shovel.Joints",
    "shovel.Phase",
    "shovel.Scoop",
];

/// The phases `/phase` may carry: the plan's phases, `settle` (after the plan has ended) and
/// `approach` (the robot's descent to the entry point before the routine).
pub const PHASES: [&str; 6] = ["penetrate", "drag", "scoop", "lift", "settle", "approach"];

/// Every schema, in [`NAMES`] order, with its name.
pub fn all() -> [(&'static str, Value); 9] {
    [
        (NAMES[0], pose_in_frame()),
        (NAMES[1], frame_transform()),
        (NAMES[2], log()),
        (NAMES[3], grid()),
        (NAMES[4], wrench()),
        (NAMES[5], gains()),
        (NAMES[6], joints()),
        (NAMES[7], phase()),
        (NAMES[8], scoop()),
    ]
}

/// The JSON Schema named `name` (one of [`NAMES`]).
pub fn json_schema(name: &str) -> Option<Value> {
    all()
        .into_iter()
        .find(|(n, _)| *n == name)
        .map(|(_, schema)| schema)
}

fn time(description: &str) -> Value {
    json!({
        "type": "object",
        "title": "time",
        "description": description,
        "properties": {
            "sec": {"type": "integer", "minimum": 0},
            "nsec": {"type": "integer", "minimum": 0, "maximum": 999_999_999}
        },
        "required": ["sec", "nsec"]
    })
}

fn vector3(description: &str) -> Value {
    json!({
        "title": "foxglove.Vector3",
        "description": description,
        "type": "object",
        "properties": {
            "x": {"type": "number", "description": "x component"},
            "y": {"type": "number", "description": "y component"},
            "z": {"type": "number", "description": "z component"}
        },
        "required": ["x", "y", "z"]
    })
}

fn quaternion(description: &str) -> Value {
    json!({
        "title": "foxglove.Quaternion",
        "description": description,
        "type": "object",
        "properties": {
            "x": {"type": "number", "description": "x component"},
            "y": {"type": "number", "description": "y component"},
            "z": {"type": "number", "description": "z component"},
            "w": {"type": "number", "description": "w component (scalar part)"}
        },
        "required": ["x", "y", "z", "w"]
    })
}

fn pose(description: &str) -> Value {
    json!({
        "title": "foxglove.Pose",
        "description": description,
        "type": "object",
        "properties": {
            "position": vector3("position (m)"),
            "orientation": quaternion("orientation, a unit quaternion")
        },
        "required": ["position", "orientation"]
    })
}

/// `{"title": "NAME", "const": VALUE}` entries of a Foxglove enum.
fn one_of(values: &[(&str, u8)]) -> Value {
    Value::Array(
        values
            .iter()
            .map(|(title, value)| json!({"title": title, "const": value}))
            .collect(),
    )
}

fn six_numbers(description: &str) -> Value {
    json!({
        "type": "array",
        "description": description,
        "items": {"type": "number"},
        "minItems": 6,
        "maxItems": 6
    })
}

fn pose_in_frame() -> Value {
    json!({
        "title": "foxglove.PoseInFrame",
        "description": "A timestamped pose in a named reference frame",
        "type": "object",
        "properties": {
            "timestamp": time("time of the pose"),
            "frame_id": {"type": "string", "description": "frame the pose is expressed in"},
            "pose": pose("the pose")
        },
        "required": ["timestamp", "frame_id", "pose"]
    })
}

fn frame_transform() -> Value {
    json!({
        "title": "foxglove.FrameTransform",
        "description": "The pose of a child frame in its parent frame (translation, then rotation)",
        "type": "object",
        "properties": {
            "timestamp": time("time of the transform"),
            "parent_frame_id": {"type": "string", "description": "parent frame"},
            "child_frame_id": {"type": "string", "description": "child frame"},
            "translation": vector3("the child frame's origin in the parent frame (m)"),
            "rotation": quaternion("the child frame's orientation in the parent frame")
        },
        "required": ["timestamp", "parent_frame_id", "child_frame_id", "translation", "rotation"]
    })
}

fn log() -> Value {
    json!({
        "title": "foxglove.Log",
        "description": "A log message",
        "type": "object",
        "properties": {
            "timestamp": time("time of the message"),
            "level": {
                "title": "foxglove.LogLevel",
                "description": "severity",
                "oneOf": one_of(&[
                    ("UNKNOWN", 0), ("DEBUG", 1), ("INFO", 2), ("WARNING", 3), ("ERROR", 4),
                    ("FATAL", 5),
                ])
            },
            "message": {"type": "string", "description": "the message"},
            "name": {"type": "string", "description": "process or node that logged it"},
            "file": {"type": "string", "description": "source file (empty when not known)"},
            "line": {"type": "integer", "minimum": 0, "description": "source line (0 when not known)"}
        },
        "required": ["timestamp", "level", "message", "name", "file", "line"]
    })
}

fn grid() -> Value {
    json!({
        "title": "foxglove.Grid",
        "description": "A 2D grid of packed cells",
        "type": "object",
        "properties": {
            "timestamp": time("time of the grid"),
            "frame_id": {"type": "string", "description": "frame of reference"},
            "pose": pose("the grid's corner in the frame; the grid lies in that pose's x-y plane"),
            "column_count": {"type": "integer", "minimum": 0, "description": "number of columns (along x)"},
            "cell_size": {
                "title": "foxglove.Vector2",
                "description": "cell size along x and y (m)",
                "type": "object",
                "properties": {
                    "x": {"type": "number", "description": "x component"},
                    "y": {"type": "number", "description": "y component"}
                },
                "required": ["x", "y"]
            },
            "row_stride": {"type": "integer", "minimum": 0, "description": "bytes between rows in `data`"},
            "cell_stride": {"type": "integer", "minimum": 0, "description": "bytes between cells in a row"},
            "fields": {
                "type": "array",
                "description": "the fields packed in each cell",
                "items": {
                    "title": "foxglove.PackedElementField",
                    "description": "one field of a packed cell",
                    "type": "object",
                    "properties": {
                        "name": {"type": "string", "description": "field name"},
                        "offset": {"type": "integer", "minimum": 0, "description": "byte offset in the cell"},
                        "type": {
                            "title": "foxglove.NumericType",
                            "description": "numeric type (little-endian)",
                            "oneOf": one_of(&[
                                ("UNKNOWN", 0), ("UINT8", 1), ("INT8", 2), ("UINT16", 3),
                                ("INT16", 4), ("UINT32", 5), ("INT32", 6), ("FLOAT32", 7),
                                ("FLOAT64", 8),
                            ])
                        }
                    },
                    "required": ["name", "offset", "type"]
                }
            },
            "data": {
                "type": "string",
                "contentEncoding": "base64",
                "description": "cells in row-major order: each row along +x, rows along +y"
            }
        },
        "required": [
            "timestamp", "frame_id", "pose", "column_count", "cell_size", "row_stride",
            "cell_stride", "fields", "data"
        ]
    })
}

fn wrench() -> Value {
    json!({
        "title": "shovel.Wrench",
        "description": "The external wrench on the tool at the TCP, world axes: the f the tick used",
        "type": "object",
        "properties": {
            "timestamp": time("time of the tick"),
            "force": vector3("force (N)"),
            "torque": vector3("torque about the TCP (N·m)")
        },
        "required": ["timestamp", "force", "torque"]
    })
}

fn gains() -> Value {
    json!({
        "title": "shovel.Gains",
        "description": "The RAIC gains the tick used, translation first [x, y, z, rx, ry, rz]; all 1 under standard impedance control",
        "type": "object",
        "properties": {
            "timestamp": time("time of the tick"),
            "feedforward": six_numbers("diagonal of D, in [0, 1]"),
            "feedback": six_numbers("diagonal of F, in [0, 1]")
        },
        "required": ["timestamp", "feedforward", "feedback"]
    })
}

fn joints() -> Value {
    json!({
        "title": "shovel.Joints",
        "description": "UR5e joint state, base to wrist 3",
        "type": "object",
        "properties": {
            "timestamp": time("time of the tick"),
            "position": six_numbers("joint angles (rad)"),
            "velocity": six_numbers("joint velocities (rad/s)")
        },
        "required": ["timestamp", "position", "velocity"]
    })
}

fn phase() -> Value {
    json!({
        "title": "shovel.Phase",
        "description": "The plan phase at the tick; `settle` once the plan has ended; `approach` during the robot's descent to the entry point",
        "type": "object",
        "properties": {
            "timestamp": time("time of the tick"),
            "phase": {"type": "string", "enum": PHASES}
        },
        "required": ["timestamp", "phase"]
    })
}

fn scoop() -> Value {
    json!({
        "title": "shovel.Scoop",
        "description": "One scoop of a job, when it has ended (and been dumped)",
        "type": "object",
        "properties": {
            "timestamp": time("when the scoop ended"),
            "scoop": {"type": "integer", "description": "which scoop of the job, from 1"},
            "retry": {"type": "boolean", "description": "whether this was the retry of that scoop"},
            "routine": {"type": "string"},
            "entry": {
                "type": "array", "items": {"type": "number"}, "minItems": 3, "maxItems": 3,
                "description": "the entry point it started at, base frame (m)"
            },
            "touch_depth_m": {"type": "number", "description": "how far below the assumed surface a touch found it (m); absent without a touch"},
            "volume_cm3": {"type": "number", "description": "bank volume dumped (cm³); absent on the robot"},
            "pstop": {"type": "boolean"},
            "completion": {"type": "number", "minimum": 0, "maximum": 100},
            "ending": {"type": "string"},
            "job_time_s": {"type": "number", "description": "job time when it ended (s)"},
            "refused": {"type": "string", "description": "why it did not run, when it did not"}
        },
        "required": ["timestamp", "scoop", "retry", "routine", "entry", "pstop", "completion", "ending", "job_time_s"]
    })
}

/// A structural JSON Schema check covering the keywords these schemas use (`type`,
/// `properties`, `required`, `items`, `minItems`/`maxItems`, `minimum`/`maximum`, `enum`,
/// `oneOf` of `const`s); properties the schema does not declare are an error, to catch typos.
#[cfg(test)]
pub(crate) fn validate(schema: &Value, value: &Value, at: &str) -> Result<(), String> {
    if let Some(kind) = schema.get("type").and_then(Value::as_str) {
        let ok = match kind {
            "object" => value.is_object(),
            "array" => value.is_array(),
            "string" => value.is_string(),
            "number" => value.is_number(),
            "integer" => value.is_u64() || value.is_i64(),
            "boolean" => value.is_boolean(),
            other => return Err(format!("{at}: the schema uses type `{other}`")),
        };
        if !ok {
            return Err(format!("{at}: expected {kind}, found {value}"));
        }
    }
    if let Some(n) = value.as_f64() {
        if let Some(min) = schema.get("minimum").and_then(Value::as_f64)
            && n < min
        {
            return Err(format!("{at}: {n} is below the minimum {min}"));
        }
        if let Some(max) = schema.get("maximum").and_then(Value::as_f64)
            && n > max
        {
            return Err(format!("{at}: {n} is above the maximum {max}"));
        }
    }
    if let Some(allowed) = schema.get("enum").and_then(Value::as_array)
        && !allowed.contains(value)
    {
        return Err(format!("{at}: {value} is not one of {allowed:?}"));
    }
    if let Some(options) = schema.get("oneOf").and_then(Value::as_array)
        && !options.iter().any(|o| o.get("const") == Some(value))
    {
        return Err(format!("{at}: {value} matches none of the `oneOf` constants"));
    }
    if let Some(object) = value.as_object() {
        let properties = schema.get("properties").and_then(Value::as_object);
        for name in schema
            .get("required")
            .and_then(Value::as_array)
            .into_iter()
            .flatten()
        {
            let name = name.as_str().unwrap_or_default();
            if !object.contains_key(name) {
                return Err(format!("{at}: missing required field `{name}`"));
            }
        }
        for (name, field) in object {
            let Some(sub) = properties.and_then(|p| p.get(name)) else {
                return Err(format!("{at}: field `{name}` is not in the schema"));
            };
            validate(sub, field, &format!("{at}.{name}"))?;
        }
    }
    if let Some(items) = value.as_array() {
        if let Some(min) = schema.get("minItems").and_then(Value::as_u64)
            && (items.len() as u64) < min
        {
            return Err(format!("{at}: {} items, at least {min} expected", items.len()));
        }
        if let Some(max) = schema.get("maxItems").and_then(Value::as_u64)
            && (items.len() as u64) > max
        {
            return Err(format!("{at}: {} items, at most {max} expected", items.len()));
        }
        if let Some(item) = schema.get("items") {
            for (i, v) in items.iter().enumerate() {
                validate(item, v, &format!("{at}[{i}]"))?;
            }
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Every `required` name is a declared property, at every level.
    fn required_are_declared(schema: &Value, at: &str) {
        if let Some(required) = schema.get("required").and_then(Value::as_array) {
            let properties = schema["properties"].as_object().expect("properties");
            for name in required {
                let name = name.as_str().expect("required names are strings");
                assert!(
                    properties.contains_key(name),
                    "{at}: `{name}` required, not declared"
                );
            }
        }
        for (name, sub) in schema
            .get("properties")
            .and_then(Value::as_object)
            .into_iter()
            .flatten()
        {
            required_are_declared(sub, &format!("{at}.{name}"));
        }
        if let Some(items) = schema.get("items") {
            required_are_declared(items, &format!("{at}[]"));
        }
    }

    #[test]
    fn every_schema_is_an_object_schema_titled_by_its_name_and_parses_back() {
        for name in NAMES {
            let schema = json_schema(name).expect("known name");
            assert_eq!(schema["title"], name);
            assert_eq!(schema["type"], "object");
            let bytes = serde_json::to_vec(&schema).expect("serialises");
            let back: Value = serde_json::from_slice(&bytes).expect("parses");
            assert_eq!(back, schema);
            required_are_declared(&schema, name);
            let required = schema["required"].as_array().expect("required list");
            assert!(
                required.contains(&json!("timestamp")),
                "{name} requires a timestamp"
            );
            assert_eq!(schema["properties"]["timestamp"]["title"], "time");
        }
        assert_eq!(json_schema("foxglove.Unknown"), None);
    }

    #[test]
    fn foxglove_schemas_require_what_foxglove_requires() {
        let required = |name: &str| -> Vec<String> {
            let schema = json_schema(name).expect("known name");
            let list = schema["required"].as_array().expect("required").clone();
            list.into_iter()
                .map(|v| v.as_str().unwrap_or_default().to_owned())
                .collect()
        };
        assert_eq!(
            required("foxglove.PoseInFrame"),
            ["timestamp", "frame_id", "pose"]
        );
        assert_eq!(
            required("foxglove.FrameTransform"),
            [
                "timestamp",
                "parent_frame_id",
                "child_frame_id",
                "translation",
                "rotation"
            ]
        );
        assert_eq!(
            required("foxglove.Log"),
            ["timestamp", "level", "message", "name", "file", "line"]
        );
        let grid = json_schema("foxglove.Grid").expect("grid");
        assert_eq!(grid["properties"]["data"]["contentEncoding"], "base64");
        let types = &grid["properties"]["fields"]["items"]["properties"]["type"]["oneOf"];
        assert!(
            types
                .as_array()
                .expect("oneOf")
                .contains(&json!({"title": "FLOAT32", "const": 7}))
        );
        let pose = &json_schema("foxglove.PoseInFrame").expect("pose")["properties"]["pose"];
        assert_eq!(
            pose["properties"]["orientation"]["required"],
            json!(["x", "y", "z", "w"])
        );
    }

    #[test]
    fn the_validator_rejects_what_it_should() {
        let schema = phase();
        let good = json!({"timestamp": {"sec": 1, "nsec": 2}, "phase": "drag"});
        assert_eq!(validate(&schema, &good, "m"), Ok(()));
        for bad in [
            json!({"timestamp": {"sec": 1, "nsec": 2}}),
            json!({"timestamp": {"sec": 1, "nsec": 2}, "phase": "dig"}),
            json!({"timestamp": {"sec": -1, "nsec": 2}, "phase": "drag"}),
            json!({"timestamp": {"sec": 1.5, "nsec": 2}, "phase": "drag"}),
            json!({"timestamp": {"sec": 1, "nsec": 2}, "phase": "drag", "extra": 1}),
        ] {
            assert!(validate(&schema, &bad, "m").is_err(), "{bad} passed");
        }
        let short = json!({"timestamp": {"sec": 0, "nsec": 0}, "feedforward": [1.0], "feedback": [1.0, 1.0, 1.0, 1.0, 1.0, 1.0]});
        assert!(validate(&gains(), &short, "m").is_err());
    }
}
