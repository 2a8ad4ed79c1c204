#!/usr/bin/env python3
"""Read a (virtual) UR5e with SDU's `ur-rtde` package, a third-party RTDE client.

Usage: ur_rtde_receive.py HOST

Connects `rtde_receive.RTDEReceiveInterface(HOST)` (its default 58-variable recipe at 500 Hz, port
30004), reads the joints, the TCP pose and force, the robot and safety modes, the safety status
bits and the runtime state, waits 0.5 s and reads the timestamp again, then disconnects. Prints
one JSON object; exits 1 if the client cannot connect or read.
"""

import json
import sys
import time

import rtde_receive


def main() -> int:
    host = sys.argv[1]
    started = time.monotonic()
    receive = rtde_receive.RTDEReceiveInterface(host)
    connected_s = time.monotonic() - started
    first = receive.getTimestamp()
    report = {
        "connected_s": connected_s,
        "actual_q": list(receive.getActualQ()),
        "actual_tcp_pose": list(receive.getActualTCPPose()),
        "actual_tcp_force": list(receive.getActualTCPForce()),
        "robot_mode": receive.getRobotMode(),
        "safety_mode": receive.getSafetyMode(),
        "safety_status_bits": receive.getSafetyStatusBits(),
        "runtime_state": receive.getRuntimeState(),
        "is_protective_stopped": receive.isProtectiveStopped(),
        "is_emergency_stopped": receive.isEmergencyStopped(),
    }
    time.sleep(0.5)
    report["timestamp_advance_s"] = receive.getTimestamp() - first
    report["connected"] = receive.isConnected()
    receive.disconnect()
    print(json.dumps(report))
    return 0


if __name__ == "__main__":
    sys.exit(main())
