#!/usr/bin/env python3
"""A DroneCAN master the project did not write (pydronecan, the stack the DroneCAN GUI tool is
built on) beside ESCs on a SocketCAN bus, doing what a user does with the GUI tool or a script:
its node monitor, the parameter list read by index, a value changed and read back, RPMCommand,
the command timeout, save and RestartNode. It only observes and writes what it saw as JSON;
tests/test_dronecan_tools.cpp judges it.

    esc_master.py --iface vcan0 --node-id 100 --escs 20 21 22 23 24 25 --out result.json
"""
import argparse
import json
import socket
import struct
import sys
import time

import dronecan
from dronecan import uavcan
from dronecan.app.node_monitor import NodeMonitor

MODE_NAMES = {0: "OPERATIONAL", 1: "INITIALIZATION", 2: "MAINTENANCE", 3: "SOFTWARE_UPDATE", 7: "OFFLINE"}

SO_RCVBUFFORCE = 33  # linux/socket.h; Python's socket module names neither
SO_RXQ_OVFL = 40
SO_TIMESTAMP = 29  # pydronecan's driver turns it on
# The sandbox's one CPU runs every node of a flight beside this Python stack, which can go
# unscheduled for long enough that the default 212 KiB receive queue (about 300 frames, under
# 0.2 s of a HIL bus) overflows; pydronecan then joins frames of two transfers and reports a
# toggle-bit or transfer-id error that is not on the bus. 32 MiB holds a whole test's frames.
RECEIVE_BUFFER_BYTES = 32 << 20


class CountingSocket:
    """pydronecan's CAN socket with a large receive queue, the kernel's count of the frames it
    dropped because this process read too slowly (SO_RXQ_OVFL), and how far behind the bus this
    process read (the frame's kernel receive time to its read): both reported, never hidden."""

    def __init__(self, sock):
        self._sock = sock
        self.kernel_drops = 0
        self.max_receive_lag_s = 0.0
        try:
            sock.setsockopt(socket.SOL_SOCKET, SO_RCVBUFFORCE, RECEIVE_BUFFER_BYTES)
        except PermissionError:  # not root (a script run by hand): as large as rmem_max allows
            sock.setsockopt(socket.SOL_SOCKET, socket.SO_RCVBUF, RECEIVE_BUFFER_BYTES)
            print("note: receive queue %d bytes (SO_RCVBUFFORCE needs root); dropped frames are counted"
                  % sock.getsockopt(socket.SOL_SOCKET, socket.SO_RCVBUF), file=sys.stderr)
        sock.setsockopt(socket.SOL_SOCKET, SO_RXQ_OVFL, 1)

    def recvmsg(self, *args):
        data, ancillary, flags, address = self._sock.recvmsg(*args)
        for level, kind, payload in ancillary:
            if level == socket.SOL_SOCKET and kind == SO_RXQ_OVFL:
                self.kernel_drops = struct.unpack("=I", payload[:4])[0]  # since the socket opened
            elif level == socket.SOL_SOCKET and kind == SO_TIMESTAMP:
                sec, usec = struct.unpack("@ll", payload[:struct.calcsize("@ll")])
                self.max_receive_lag_s = max(self.max_receive_lag_s, time.time() - (sec + 1e-6 * usec))
        return data, ancillary, flags, address

    def __getattr__(self, name):
        return getattr(self._sock, name)


def make_node(iface, node_id, name):
    """A pydronecan node on a SocketCAN interface, reading through a CountingSocket."""
    node = dronecan.make_node(iface, node_id=node_id, bitrate=1000000)
    node.node_info.name = name
    node.can_driver.socket = CountingSocket(node.can_driver.socket)
    return node


def accept_only(node, filters):
    """Have the kernel pass the node only the frames matching one of FILTERS ((id, mask) pairs
    of 29-bit CAN ids), as a real node's CAN controller does with its acceptance filters."""
    eff = socket.CAN_EFF_FLAG
    packed = b"".join(struct.pack("=II", eff | can_id, eff | mask) for can_id, mask in filters)
    node.can_driver.socket.setsockopt(socket.SOL_CAN_RAW, socket.CAN_RAW_FILTER, packed)


def receive_counts(node):
    """What the script's socket reports: frames the kernel dropped, and the longest time a frame
    waited in the queue before this process read it (s)."""
    sock = node.can_driver.socket
    return {"kernel_drops": sock.kernel_drops, "max_receive_lag_s": round(sock.max_receive_lag_s, 4)}


class Bus:
    """The node, and every Status and NodeStatus it heard (with its receive time)."""

    def __init__(self, node):
        self.node = node
        self.receive_errors = []  # pydronecan's TransferError texts
        self.status = []  # (t, source node id, esc_index, rpm)
        self.node_status = []  # (t, source node id, mode, health, uptime_sec)
        node.add_handler(uavcan.equipment.esc.Status, self._on_status)
        node.add_handler(uavcan.protocol.NodeStatus, self._on_node_status)

    def _on_status(self, e):
        self.status.append((time.monotonic(), e.transfer.source_node_id, e.message.esc_index, e.message.rpm))

    def _on_node_status(self, e):
        m = e.message
        self.node_status.append((time.monotonic(), e.transfer.source_node_id, m.mode, m.health, m.uptime_sec))

    def spin(self, seconds):
        end = time.monotonic() + seconds
        while True:
            left = end - time.monotonic()
            if left <= 0:
                return
            try:
                self.node.spin(min(left, 0.02))
            except dronecan.transport.TransferError as ex:
                self.receive_errors.append(str(ex))

    def call(self, dest, request, timeout=1.0):
        """A service request, answered or None."""
        box = []
        self.node.request(request, dest, box.append, timeout=timeout)
        end = time.monotonic() + timeout + 0.2
        while not box and time.monotonic() < end:
            self.spin(0.005)
        return box[0].response if box and box[0] is not None else None

    def status_of(self, node_id, t0, t1=float("inf")):
        return [s for s in self.status if s[1] == node_id and t0 <= s[0] < t1]


def param_value(v):
    """A uavcan.protocol.param.Value (or NumericValue) as a Python value, None when empty."""
    field = dronecan.get_active_union_field(v)
    return None if field == "empty" else getattr(v, field)


def param_entry(r):
    return {
        "name": r.name.decode(),
        "value": param_value(r.value),
        "default": param_value(r.default_value),
        "min": param_value(r.min_value),
        "max": param_value(r.max_value),
        "type": dronecan.get_active_union_field(r.value),
    }


def get_set(bus, dest, index=0, name="", value=None):
    req = uavcan.protocol.param.GetSet.Request(index=index, name=name)
    if isinstance(value, float):
        req.value = uavcan.protocol.param.Value(real_value=value)
    elif isinstance(value, int):
        req.value = uavcan.protocol.param.Value(integer_value=value)
    r = bus.call(dest, req)
    return None if r is None else param_entry(r)


def monitor_nodes(bus, escs, seconds):
    """The node monitor, as the GUI tool's: NodeStatus, then GetNodeInfo of every node it sees."""
    mon = NodeMonitor(bus.node)
    end = time.monotonic() + seconds
    while time.monotonic() < end and not all(mon.exists(n) and mon.get(n).info for n in escs):
        bus.spin(0.1)
    nodes = {}
    for n in list(mon.get_all_node_id()):
        e = mon.get(n)
        nodes[str(n)] = {
            "health": e.status.health if e.status else None,
            "mode": MODE_NAMES.get(e.status.mode) if e.status else None,
            "name": e.info.name.decode() if e.info else None,
            "software_version": [e.info.software_version.major, e.info.software_version.minor] if e.info else None,
            "hardware_version": [e.info.hardware_version.major, e.info.hardware_version.minor] if e.info else None,
            "unique_id": bytes(e.info.hardware_version.unique_id).hex() if e.info else None,
        }
    mon.close()
    return nodes


def status_rates(bus, escs, seconds):
    t0 = time.monotonic()
    bus.spin(seconds)
    return {str(n): len(bus.status_of(n, t0)) / seconds for n in escs}


def command_rpm(bus, escs, rpm, seconds, rate_hz=50.0):
    """RPMCommand at rate_hz; each ESC's mean reported rpm over the last second."""
    n = max(escs) - min(escs) + 1
    t0 = time.monotonic()
    sent = 0
    while time.monotonic() - t0 < seconds:
        bus.node.broadcast(uavcan.equipment.esc.RPMCommand(rpm=[rpm] * n))
        sent += 1
        bus.spin(max(0.0, t0 + sent / rate_hz - time.monotonic()))
    t_end = time.monotonic()
    means = {}
    for node_id in escs:
        last = [s[3] for s in bus.status_of(node_id, t_end - 1.0, t_end)]
        means[str(node_id)] = sum(last) / len(last) if last else None
    return {"sent": sent, "mean_rpm_last_s": means, "t_end": t_end}


def after_stop(bus, escs, t_stop, seconds):
    """Each ESC's reported rpm, in 100 ms bins after the last command."""
    bus.spin(max(0.0, t_stop + seconds - time.monotonic()))
    out = {}
    for node_id in escs:
        rows = bus.status_of(node_id, t_stop)
        out[str(node_id)] = {"last_rpm": rows[-1][3] if rows else None,
                             "first_zero_after_s": next((s[0] - t_stop for s in rows if s[3] == 0), None)}
    return out


def restart(bus, dest):
    """Save a changed value, RestartNode, and what the node said afterwards."""
    out = {"set": get_set(bus, dest, name="command_timeout_ms", value=500)}
    save = bus.call(dest, uavcan.protocol.param.ExecuteOpcode.Request(opcode=0))
    out["save_ok"] = None if save is None else bool(save.ok)
    before = bus.node_status[-1][0] if bus.node_status else 0.0
    wrong = bus.call(dest, uavcan.protocol.RestartNode.Request(magic_number=0x1234))
    out["wrong_magic_ok"] = None if wrong is None else bool(wrong.ok)
    t0 = time.monotonic()
    r = bus.call(dest, uavcan.protocol.RestartNode.Request(magic_number=0xACCE551B1E))
    out["restart_ok"] = None if r is None else bool(r.ok)
    bus.spin(2.5)
    seen = [s for s in bus.node_status if s[1] == dest and s[0] > max(before, t0)]
    out["node_status_after"] = [{"after_s": round(s[0] - t0, 3), "mode": MODE_NAMES.get(s[2]), "uptime_sec": s[4]} for s in seen]
    out["after_restart"] = get_set(bus, dest, name="command_timeout_ms")
    return out


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--iface", default="vcan0")
    ap.add_argument("--node-id", type=int, default=100)
    ap.add_argument("--escs", type=int, nargs="+", required=True, help="the ESCs' node ids, esc_index = id - first")
    ap.add_argument("--out", required=True)
    a = ap.parse_args()
    node = make_node(a.iface, a.node_id, "org.example.pydronecan_master")
    bus = Bus(node)
    res = {"nodes": monitor_nodes(bus, a.escs, 10.0)}
    t = time.monotonic()
    bus.spin(0.5)
    res["rpm_without_command"] = {str(n): sorted({s[3] for s in bus.status_of(n, t)}) for n in a.escs}
    res["status_rate_hz"] = status_rates(bus, a.escs, 2.0)
    first, second, third = a.escs[0], a.escs[1], a.escs[2]
    params, i = [], 0
    while i < 64:
        p = get_set(bus, first, index=i)
        if p is None or p["name"] == "":
            res["param_list_end"] = "no answer" if p is None else "empty name"
            break
        params.append(p)
        i += 1
    res["params"] = params
    res["set_status_rate"] = get_set(bus, second, name="status_rate_hz", value=50.0)
    res["read_back_status_rate"] = get_set(bus, second, name="status_rate_hz")
    res["set_out_of_range"] = get_set(bus, second, name="esc_index", value=99)
    res["status_rate_after_set_hz"] = status_rates(bus, a.escs, 2.0)
    res["command"] = command_rpm(bus, a.escs, 3000, 3.0)
    res["after_stop"] = after_stop(bus, a.escs, res["command"].pop("t_end"), 1.5)
    res["restart"] = restart(bus, third)
    res["receive_errors"] = bus.receive_errors[:20]
    res["receive_error_count"] = len(bus.receive_errors)
    res.update(receive_counts(node))
    with open(a.out, "w") as f:
        json.dump(res, f, indent=1)
    node.close()
    return 0


if __name__ == "__main__":
    sys.exit(main())
