#!/usr/bin/env python3
"""pydronecan's node monitor (what the DroneCAN GUI tool's node list shows) on a run's bus:
every node it saw, with its last NodeStatus and GetNodeInfo, the esc.Status transfers it
decoded per node, and every receive error. Stops after --seconds or when the bus has been
quiet for --quiet-s after traffic; writes JSON for tests/test_dronecan_tools.cpp.

    bus_monitor.py --iface vcan0 --node-id 101 --seconds 60 --out monitor.json
"""
import argparse
import json
import sys
import time

from dronecan.app.node_monitor import NodeMonitor

from esc_master import MODE_NAMES, Bus, make_node, receive_counts


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--iface", default="vcan0")
    ap.add_argument("--node-id", type=int, default=101)
    ap.add_argument("--seconds", type=float, default=60.0)
    ap.add_argument("--quiet-s", type=float, default=2.0)
    ap.add_argument("--out", required=True)
    ap.add_argument("--ready", help="a file made once the monitor listens")
    a = ap.parse_args()
    node = make_node(a.iface, a.node_id, "org.example.pydronecan_monitor")
    bus = Bus(node)
    frames = {"n": 0, "last": time.monotonic()}

    def on_frame(transfer):
        if transfer.direction == "rx":
            frames["n"] += 1
            frames["last"] = time.monotonic()

    node.add_transfer_hook(on_frame)
    mon = NodeMonitor(node)
    if a.ready:
        open(a.ready, "w").close()
    nodes = {}
    t0 = time.monotonic()
    while time.monotonic() - t0 < a.seconds:
        bus.spin(0.1)
        for n in list(mon.get_all_node_id()):  # kept as last seen: the monitor forgets nodes gone offline
            try:
                e = mon.get(n)
            except KeyError:  # gone offline just now
                continue
            nodes[str(n)] = {
                "health": e.status.health if e.status else None,
                "mode": MODE_NAMES.get(e.status.mode) if e.status else None,
                "name": e.info.name.decode() if e.info else None,
                "unique_id": bytes(e.info.hardware_version.unique_id).hex() if e.info else None,
            }
        if frames["n"] > 0 and time.monotonic() - frames["last"] > a.quiet_s:
            break
    status = {}
    for s in bus.status:
        status[str(s[1])] = status.get(str(s[1]), 0) + 1
    res = {"nodes": nodes, "status_transfers": status, "transfers": frames["n"],
           "receive_error_count": len(bus.receive_errors), "receive_errors": bus.receive_errors[:20], **receive_counts(node)}
    with open(a.out, "w") as f:
        json.dump(res, f, indent=1)
    mon.close()
    node.close()
    return 0


if __name__ == "__main__":
    sys.exit(main())
