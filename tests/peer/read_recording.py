#!/usr/bin/env python3
"""Read a shovel recording with the official `mcap` Python package (a peer of the Rust writer).

Usage: read_recording.py FILE.mcap [--ticks N]
       read_recording.py FILE.mcap --stream

With --stream, reads the file as a reader without the summary does (a recording cut short by
`kill -9` has none): linearly, message by message, until the end or the first record that is not
whole, and prints per-channel counts and why reading stopped (`stopped`, null when the file was
read to its end).

Prints a JSON summary (per channel: message count, schema name and encodings, first and last
log_time; metadata record names and keys; chunk count) and exits 1 if the file is structurally
wrong: no summary or chunk index, a channel missing or with the wrong schema or
encodings, a message that is not JSON or whose `timestamp` differs from its log_time,
log_time != publish_time, per-tick channels with different counts or not 2 ms apart from 0, no
`shovel` metadata record, or (with --ticks) a per-tick count other than N.
"""

import argparse
import json
import sys

from mcap.reader import NonSeekingReader, make_reader

DT_NS = 2_000_000
PER_TICK = {
    "/plan": "foxglove.PoseInFrame",
    "/attractor": "foxglove.PoseInFrame",
    "/tool": "foxglove.PoseInFrame",
    "/measured": "foxglove.PoseInFrame",
    "/tf": "foxglove.FrameTransform",
    "/wrench": "shovel.Wrench",
    "/gains": "shovel.Gains",
    "/joints": "shovel.Joints",
    "/phase": "shovel.Phase",
}
OCCASIONAL = {"/events": "foxglove.Log", "/terrain": "foxglove.Grid", "/scoop": "shovel.Scoop"}
CHANNELS = {**PER_TICK, **OCCASIONAL}
METADATA_KEYS = {"routine", "source", "controller", "terrain", "seed", "version"}


def stream(path: str) -> int:
    counts = {}
    stopped = None
    with open(path, "rb") as f:
        try:
            for _schema, channel, _message in NonSeekingReader(f).iter_messages(log_time_order=False):
                counts[channel.topic] = counts.get(channel.topic, 0) + 1
        except Exception as e:  # the cut: whatever the reader raises there
            stopped = f"{type(e).__name__}: {e}"
    print(json.dumps({"path": path, "counts": counts, "messages": sum(counts.values()), "stopped": stopped}))
    return 0


def main() -> int:
    parser = argparse.ArgumentParser()
    parser.add_argument("path")
    parser.add_argument("--ticks", type=int, default=None)
    parser.add_argument("--stream", action="store_true")
    args = parser.parse_args()
    if args.stream:
        return stream(args.path)

    problems = []
    with open(args.path, "rb") as f:
        reader = make_reader(f)
        header = reader.get_header()
        summary = reader.get_summary()
        if summary is None:
            print(json.dumps({"path": args.path, "problems": ["no summary section"]}))
            print("read_recording: no summary section", file=sys.stderr)
            return 1
        if not summary.chunk_indexes:
            problems.append("no chunk indexes")
        if summary.statistics is None:
            problems.append("no statistics record")
        if not header.library.startswith("shovel "):
            problems.append(f"header library is {header.library!r}")

        channels = {}
        by_topic = {}
        for channel in summary.channels.values():
            schema = summary.schemas.get(channel.schema_id)
            by_topic[channel.topic] = channel
            entry = {
                "schema": schema.name if schema else None,
                "schema_encoding": schema.encoding if schema else None,
                "message_encoding": channel.message_encoding,
                "count": 0,
                "first_log_time": None,
                "last_log_time": None,
            }
            channels[channel.topic] = entry
            if channel.message_encoding != "json":
                problems.append(f"{channel.topic}: message encoding {channel.message_encoding!r}")
            if schema is None:
                problems.append(f"{channel.topic}: no schema")
                continue
            if schema.encoding != "jsonschema":
                problems.append(f"{channel.topic}: schema encoding {schema.encoding!r}")
            try:
                title = json.loads(schema.data).get("title")
            except ValueError as e:
                problems.append(f"{channel.topic}: schema is not JSON ({e})")
                title = None
            if title != schema.name:
                problems.append(f"{channel.topic}: schema title {title!r} != name {schema.name!r}")
        for topic, schema_name in CHANNELS.items():
            if topic not in channels:
                problems.append(f"{topic}: channel missing")
            elif channels[topic]["schema"] != schema_name:
                problems.append(f"{topic}: schema {channels[topic]['schema']!r}, expected {schema_name!r}")

        for _schema, channel, message in reader.iter_messages(topics=list(CHANNELS)):
            topic = channel.topic
            entry = channels[topic]
            if message.log_time != message.publish_time:
                problems.append(f"{topic}: log_time {message.log_time} != publish_time {message.publish_time}")
            try:
                body = json.loads(message.data)
            except ValueError as e:
                problems.append(f"{topic}: message {entry['count']} is not JSON ({e})")
                body = {}
            stamp = body.get("timestamp")
            if not isinstance(stamp, dict) or stamp.get("sec", 0) * 1_000_000_000 + stamp.get("nsec", 0) != message.log_time:
                problems.append(f"{topic}: timestamp {stamp} != log_time {message.log_time}")
            if topic in PER_TICK and message.log_time != entry["count"] * DT_NS:
                problems.append(f"{topic}: message {entry['count']} at {message.log_time} ns")
            if entry["first_log_time"] is None:
                entry["first_log_time"] = message.log_time
            entry["last_log_time"] = message.log_time
            entry["count"] += 1
            if len(problems) > 20:
                break

        if summary.statistics is not None:
            for channel_id, count in summary.statistics.channel_message_counts.items():
                channel = summary.channels.get(channel_id)
                if channel is not None and channels[channel.topic]["count"] != count:
                    problems.append(f"{channel.topic}: {channels[channel.topic]['count']} read, statistics say {count}")
        tick_counts = {channels[t]["count"] for t in PER_TICK if t in channels}
        if len(tick_counts) > 1:
            problems.append(f"per-tick channels differ in count: {sorted(tick_counts)}")
        if args.ticks is not None and tick_counts != {args.ticks}:
            problems.append(f"per-tick counts {sorted(tick_counts)}, expected {args.ticks}")

        metadata = {m.name: sorted(m.metadata) for m in reader.iter_metadata()}
        if "shovel" not in metadata:
            problems.append("no `shovel` metadata record")
        elif not METADATA_KEYS <= set(metadata["shovel"]):
            problems.append(f"`shovel` metadata lacks {sorted(METADATA_KEYS - set(metadata['shovel']))}")

    print(json.dumps({
        "path": args.path,
        "library": header.library,
        "profile": header.profile,
        "chunks": len(summary.chunk_indexes),
        "compression": sorted({c.compression for c in summary.chunk_indexes}),
        "messages": sum(c["count"] for c in channels.values()),
        "channels": channels,
        "metadata": metadata,
        "problems": problems,
    }, indent=1, sort_keys=True))
    for problem in problems:
        print(f"read_recording: {problem}", file=sys.stderr)
    return 1 if problems else 0


if __name__ == "__main__":
    try:
        sys.exit(main())
    except Exception as e:  # the reader itself refused the file: that is a structural problem too
        print(f"read_recording: cannot read the file: {type(e).__name__}: {e}", file=sys.stderr)
        sys.exit(1)
