#!/usr/bin/env python3
"""An ESC the project did not write: a pydronecan node that does what a DroneCAN ESC does
(AP_Periph's behaviour), standing for a real or another stack's ESC on the bus of a HIL run.
It answers GetNodeInfo (pydronecan's node does), takes esc.RPMCommand and RawCommand from any
node, drives a first-order motor of its own (time constant --tau-s, unlike the project's
5 ms), outputs nothing until commanded and stops 200 ms after the last command, and
broadcasts esc.Status (rpm, esc_index) at --status-hz. Like a real ESC's CAN controller, it
lets in only those commands and the services addressed to it. It writes what it received and
sent as JSON for tests/test_dronecan_tools.cpp; it ends after --seconds, or once the commands
stopped for --quiet-s after having come.

    foreign_esc.py --iface vcan0 --node-id 20 --esc-index 0 --out esc.json
"""
import argparse
import json
import math
import time

import dronecan
from dronecan import uavcan

from esc_master import accept_only, make_node, receive_counts

COMMAND_TIMEOUT_S = 0.2
RAW_COMMAND, RPM_COMMAND = 1030, 1031  # uavcan.equipment.esc data type ids
MESSAGE_TYPE_MASK = 0xFFFF << 8 | 1 << 7  # a message's type id and the service bit (0)
SERVICE_TO_NODE_MASK = 0x7F << 8 | 1 << 7  # a service frame's destination and the service bit (1)
RPM_PER_RAW = 12000 / 8191  # RawCommand full scale as this ESC's maximum speed


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--iface", default="vcan0")
    ap.add_argument("--node-id", type=int, required=True)
    ap.add_argument("--esc-index", type=int, required=True)
    ap.add_argument("--tau-s", type=float, default=0.02)
    ap.add_argument("--status-hz", type=float, default=100.0)
    ap.add_argument("--seconds", type=float, default=120.0)
    ap.add_argument("--quiet-s", type=float, default=2.0)
    ap.add_argument("--ready", help="a file made once the ESC is on the bus")
    ap.add_argument("--out", required=True)
    a = ap.parse_args()
    node = make_node(a.iface, a.node_id, "org.example.pydronecan_esc")
    node.node_info.software_version.major = 1
    node.mode = uavcan.protocol.NodeStatus().MODE_OPERATIONAL
    node.health = uavcan.protocol.NodeStatus().HEALTH_OK
    # What an ESC's CAN controller lets in: the two commands and the services addressed to it.
    # Without the filter this Python stack reads every other ESC's Status too (about 1,700
    # frames/s in a HIL flight) and, sharing the sandbox's one CPU with the flight, fell 2 s
    # behind the bus: it spun its motor on commands the flight had sent seconds before.
    accept_only(node, [(RAW_COMMAND << 8, MESSAGE_TYPE_MASK), (RPM_COMMAND << 8, MESSAGE_TYPE_MASK),
                       (1 << 7 | a.node_id << 8, SERVICE_TO_NODE_MASK)])

    state = {"setpoint_rpm": 0.0, "rpm": 0.0, "last_cmd": None}
    seen = {"commands": 0, "sources": set(), "first_cmd_t": None, "max_cmd_rpm": 0.0, "status_sent": 0,
            "errors": [], "node_info_requests": 0, "samples": []}

    def take(rpm, source):
        now = time.monotonic()
        state["setpoint_rpm"] = max(0.0, float(rpm))
        state["last_cmd"] = now
        seen["commands"] += 1
        seen["sources"].add(source)
        seen["max_cmd_rpm"] = max(seen["max_cmd_rpm"], state["setpoint_rpm"])
        if seen["first_cmd_t"] is None:
            seen["first_cmd_t"] = now

    def on_rpm(e):
        if len(e.message.rpm) > a.esc_index:
            take(e.message.rpm[a.esc_index], e.transfer.source_node_id)

    def on_raw(e):
        if len(e.message.cmd) > a.esc_index:
            take(e.message.cmd[a.esc_index] * RPM_PER_RAW, e.transfer.source_node_id)

    def on_transfer(t):
        if t.direction == "rx" and t.service_not_message and t.request_not_response and t.data_type_id == 1:
            seen["node_info_requests"] += 1

    node.add_handler(uavcan.equipment.esc.RPMCommand, on_rpm)
    node.add_handler(uavcan.equipment.esc.RawCommand, on_raw)
    node.add_transfer_hook(on_transfer)
    if a.ready:
        open(a.ready, "w").close()
    t0 = last = next_status = time.monotonic()
    while True:
        now = time.monotonic()
        if now - t0 > a.seconds:
            break
        if state["last_cmd"] is not None and now - state["last_cmd"] > a.quiet_s:
            break
        if state["last_cmd"] is not None and now - state["last_cmd"] > COMMAND_TIMEOUT_S:
            state["setpoint_rpm"] = 0.0
        state["rpm"] += (state["setpoint_rpm"] - state["rpm"]) * (1.0 - math.exp(-(now - last) / a.tau_s))
        last = now
        if now >= next_status:
            next_status = max(next_status + 1.0 / a.status_hz, now)
            node.broadcast(uavcan.equipment.esc.Status(rpm=int(round(state["rpm"])), esc_index=a.esc_index,
                                                       voltage=16.0, current=1.0, temperature=300.0))
            seen["status_sent"] += 1
            if state["last_cmd"] is not None:
                seen["samples"].append([now - seen["first_cmd_t"], state["setpoint_rpm"], state["rpm"]])
        try:
            node.spin(0.002)
        except dronecan.transport.TransferError as ex:
            seen["errors"].append(str(ex))
    seen["sources"] = sorted(seen["sources"])
    seen.update(receive_counts(node))
    seen["first_cmd_t"] = None if seen["first_cmd_t"] is None else seen["first_cmd_t"] - t0
    with open(a.out, "w") as f:
        json.dump(seen, f)


if __name__ == "__main__":
    main()
