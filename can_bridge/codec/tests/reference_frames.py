"""The CAN frames the reference DroneCAN stack (pydronecan, PyPI `dronecan`) makes for the
transfers of test_reference_stack.cpp: one JSON object per line, {"case", "frames": [[id, hex]]}.
The C++ test builds the same transfers with our codec and compares frame by frame."""
import json

import dronecan
from dronecan.transport import Transfer

P = dronecan.uavcan.protocol


def frames(payload, src, dst, tid, prio, request):
    t = Transfer(transfer_id=tid, source_node_id=src, dest_node_id=dst, payload=payload, transfer_priority=prio,
                 service_not_message=dst is not None, request_not_response=request)
    return [[f.message_id, bytes(f.bytes).hex()] for f in t.to_frames()]


def getset_response(value, default, max_value, min_value, name):
    return P.param.GetSet.Response(value=value, default_value=default, max_value=max_value, min_value=min_value, name=name)


V, N = P.param.Value, P.param.NumericValue
uid = bytes(range(0x10, 0x20))
info = P.GetNodeInfo.Response(status=P.NodeStatus(uptime_sec=7, health=0, mode=1, sub_mode=0, vendor_specific_status_code=0),
                              software_version=P.SoftwareVersion(major=0, minor=1),
                              hardware_version=P.HardwareVersion(major=1, minor=0, unique_id=list(uid)),
                              name="org.hil.virtual_esc")
cases = {
    "getset_request_index": (P.param.GetSet.Request(index=3), 100, 20, 5, 30, True),
    "getset_request_set_integer": (P.param.GetSet.Request(value=V(integer_value=42), name="node_id"), 100, 21, 6, 16, True),
    "getset_request_set_real": (P.param.GetSet.Request(value=V(real_value=50.0), name="status_rate_hz"), 100, 22, 7, 16, True),
    "getset_request_set_string": (P.param.GetSet.Request(value=V(string_value="abc"), name="x"), 100, 22, 8, 16, True),
    "getset_request_set_boolean": (P.param.GetSet.Request(value=V(boolean_value=1), name="b"), 100, 22, 9, 16, True),
    "getset_response_integer": (getset_response(V(integer_value=20), V(integer_value=20), N(integer_value=125),
                                                N(integer_value=1), "node_id"), 20, 100, 5, 30, False),
    "getset_response_real": (getset_response(V(real_value=100.0), V(real_value=100.0), N(real_value=500.0),
                                             N(real_value=1.0), "status_rate_hz"), 23, 100, 31, 16, False),
    "getset_response_empty": (P.param.GetSet.Response(), 20, 100, 0, 30, False),
    "opcode_request_save": (P.param.ExecuteOpcode.Request(opcode=0, argument=0), 100, 20, 1, 16, True),
    "opcode_response_failed": (P.param.ExecuteOpcode.Response(argument=-5, ok=False), 20, 100, 1, 16, False),
    "opcode_response_ok": (P.param.ExecuteOpcode.Response(argument=0, ok=True), 20, 100, 2, 16, False),
    "restart_request": (P.RestartNode.Request(magic_number=P.RestartNode.Request().MAGIC_NUMBER), 100, 25, 3, 16, True),
    "restart_response": (P.RestartNode.Response(ok=True), 25, 100, 3, 16, False),
    "node_info_response": (info, 20, 100, 4, 30, False),
}
for name, (payload, src, dst, tid, prio, request) in cases.items():
    print(json.dumps({"case": name, "frames": frames(payload, src, dst, tid, prio, request)}))
