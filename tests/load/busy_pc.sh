#!/usr/bin/env bash
# The robot path on a busy PC: `shovel run` of a paper routine through the virtual UR5e while a
# busy loop runs on every core, with the loop's `[realtime]` scheduling on and off, with and
# without `--record`. Prints one line per run (exit code, the `latency` row) and a summary per
# configuration. Everything it starts (the emulator, the busy loops) it stops by PID.
#
#   bash tests/load/busy_pc.sh [RUNS_REALTIME_RECORD=10] [RUNS_OTHER=3]
#
# Takes about 25 s a run (≈ 8 min at the defaults) after a release build. Not part of
# `.ci/run`: it measures timing on whatever machine runs it; the README reports its numbers.
set -euo pipefail
cd "$(dirname "$0")/../.."
runs_main=${1:-10}
runs_other=${2:-3}
cargo build --release --quiet
bin=target/release/shovel
ip=127.0.0.77
work=$(mktemp -d)
pids=()
cleanup() {
    for pid in "${pids[@]}"; do kill "$pid" 2>/dev/null || true; done
    wait 2>/dev/null || true
    rm -rf "$work"
}
trap cleanup EXIT

"$bin" emulate --bind "$ip" --terrain pebbles 2> "$work/emulator.log" &
pids+=($!)
for _ in $(seq 50); do
    (exec 3<>/dev/tcp/$ip/29999) 2>/dev/null && break
    sleep 0.1
done
cores=$(nproc)
for _ in $(seq "$cores"); do
    (while :; do :; done) &
    pids+=($!)
done
echo "busy loops on $cores cores; emulator on $ip"

printf '[approach]\njoint_speed_rad_s = 1.5\ndescent_speed_m_s = 0.05\nsettle_s = 0.2\n\n[wrench]\nbias_samples = 50\n' > "$work/on.toml"
cp "$work/on.toml" "$work/off.toml"
printf '\n[realtime]\nenabled = false\n' >> "$work/off.toml"

measure() { # NAME CONFIG RECORD RUNS
    local name=$1 config=$2 record=$3 runs=$4 ok=0
    for k in $(seq "$runs"); do
        local args=(run scripts/paper/ablation.dig --routine raic_pds --robot "$ip" --config "$config")
        [ "$record" = yes ] && args+=(--record "$work/run-$name-$k.mcap")
        local code=0
        "$bin" "${args[@]}" > "$work/out" 2> "$work/err" || code=$?
        [ "$code" = 0 ] && ok=$((ok + 1))
        local latency
        latency=$(grep -o 'state → command.*' "$work/out" || tail -1 "$work/err")
        echo "$name run $k: exit $code; $latency"
    done
    echo "== $name: $ok of $runs completed"
}

measure "realtime-on-record" "$work/on.toml" yes "$runs_main"
measure "realtime-on-norecord" "$work/on.toml" no "$runs_other"
measure "realtime-off-record" "$work/off.toml" yes "$runs_other"
measure "realtime-off-norecord" "$work/off.toml" no "$runs_other"
