"""Decoders of the hil DDS types (idl/*.idl) from their recorded bytes: a 4-byte encapsulation
header, then CDR (XCDR1): little-endian when the header says so, every primitive aligned to
its size from the start of the CDR data, sequences and strings behind a u32 length (strings
count their NUL). Columns and their order are those of `hil log export --csv`
(logs/src/decoders.cpp); a sequence becomes groups of columns per element (rotor<i>_...)."""

import struct


class CdrError(Exception):
    pass


class Cdr:
    def __init__(self, sample):
        if len(sample) < 4:
            raise CdrError("shorter than its encapsulation header")
        kind = sample[1]  # 0x00 CDR_BE, 0x01 CDR_LE (and the PL variants 2, 3)
        self.e = "<" if kind & 1 else ">"
        self.b = sample
        self.base = 4
        self.at = 4

    def _take(self, fmt, size):
        self.at += (-(self.at - self.base)) % size
        try:
            v = struct.unpack_from(self.e + fmt, self.b, self.at)
        except struct.error as e:
            raise CdrError(str(e)) from None
        self.at += struct.calcsize(fmt)
        return v

    def u8(self):
        return self._take("B", 1)[0]

    def u32(self):
        return self._take("I", 4)[0]

    def u64(self):
        return self._take("Q", 8)[0]

    def i32(self):
        return self._take("i", 4)[0]

    def f32(self):
        return self._take("f", 4)[0]

    def f64(self):
        return self._take("d", 8)[0]

    def f64s(self, n):
        return list(self._take("%dd" % n, 8)) if n else []

    def octets(self, n):
        return list(self._take("%dB" % n, 1)) if n else []

    def string(self):
        n = self.u32()
        s = bytes(self.b[self.at:self.at + n])
        if len(s) != n:
            raise CdrError("string runs past the sample")
        self.at += n
        return s.rstrip(b"\x00").decode("utf-8", "replace")


MAX_ROTORS = 16
XYZ = ("_x", "_y", "_z")
Q = ("q_WB_w", "q_WB_x", "q_WB_y", "q_WB_z")


def _xyz(name):
    return [name + a for a in XYZ]


# Each type: (fixed columns, per-element columns or None, element prefix, decode).
# decode(Cdr) -> (fixed values, list of per-element value lists).

def _vehicle_state(c):
    return [c.u64(), c.u32()] + c.f64s(3) + c.f64s(3) + c.f64s(4) + c.f64s(3), []


def _state_measurement(c):
    return [c.u64(), c.u32(), c.u64(), c.u8()] + c.f64s(3) + c.f64s(3) + c.f64s(4) + c.f64s(3), []


def _controller_status(c):
    head = [c.u64(), c.u32(), c.u8(), c.i32(), c.i32(), c.u32(), c.u32(), c.u8()]
    return head + c.f64s(3) + c.f64s(3) + c.f64s(3) + [c.f64()] + c.f64s(3) + c.f64s(3) + c.f64s(3), []


def _rotor_command(c):
    head = [c.u64(), c.u32(), c.i32(), c.u32()]
    n = c.u32()
    if n > MAX_ROTORS:
        raise CdrError(f"{n} rotors, more than MAX_ROTORS")
    return head + [n], [[w] for w in c.f64s(n)]


def _esc_telemetry(c):
    head = [c.u64(), c.u32()]
    n = c.u32()
    if n > MAX_ROTORS:
        raise CdrError(f"{n} rotors, more than MAX_ROTORS")
    rotors = []
    for _ in range(n):
        rotors.append([c.u8(), c.f64(), c.u32(), c.i32(), c.u32(), c.u32(), c.u8(), c.f32(), c.f32(), c.f32(), c.u8()])
    return head + [n], rotors


def _node_state(c):
    return [c.u64(), c.u32(), c.string(), c.i32(), c.string()], []


def _run_event(c):
    return [c.u64(), c.u32(), c.string(), c.i32(), c.string(), c.string()], []


def _can_frame_batch(c):
    head = [c.u64(), c.u32()]
    n = c.u32()
    if n > 256:
        raise CdrError(f"{n} frames, more than 256")
    frames = []
    for _ in range(n):
        stamp, fid, length = c.u64(), c.u32(), c.u8()
        data = c.octets(8)
        frames.append([stamp, fid, length, bytes(data[:length]).hex(), c.u8(), c.u8()])
    return head + [c.u64(), n], frames  # frames_not_recorded follows the sequence in the IDL


ROTOR_TELEMETRY = ("node_id", "omega_radps", "failure_flags", "health", "error_count", "status_age_us", "online",
                   "voltage_V", "current_A", "temperature_K", "power_rating_pct")

# type name -> (fixed columns, element columns, element prefix, decode, float32 columns)
TYPES = {
    "hil::msg::VehicleState": (["sim_time_ns", "seq"] + _xyz("p_W_m") + _xyz("v_W_mps") + list(Q) + _xyz("omega_B_radps"),
                               None, "", _vehicle_state, ()),
    "hil::msg::StateMeasurement": (["sim_time_ns", "seq", "sample_time_ns", "valid"] + _xyz("p_W_m") + _xyz("v_W_mps") +
                                   list(Q) + _xyz("omega_B_radps"), None, "", _state_measurement, ()),
    "hil::msg::ControllerStatus": (["sim_time_ns", "seq", "measurement_valid", "mode", "law", "failed_rotors_mask",
                                    "saturated_rotors_mask", "moment_scaled"] + _xyz("d_star_B") + _xyz("e_p_W_m") +
                                   _xyz("e_R") + ["psi"] + _xyz("f_r_W_N") + _xyz("tau_r_B_Nm") +
                                   _xyz("spurious_force_W_N"), None, "", _controller_status, ()),
    "hil::msg::RotorCommand": (["sim_time_ns", "seq", "controller_mode", "disabled_rotors_mask", "n_rotors"],
                               ["omega_cmd_radps"], "rotor", _rotor_command, ()),
    "hil::msg::EscTelemetry": (["sim_time_ns", "seq", "n_rotors"], list(ROTOR_TELEMETRY), "rotor", _esc_telemetry,
                               ("voltage_V", "current_A", "temperature_K")),
    "hil::msg::NodeState": (["sim_time_ns", "seq", "node", "state", "detail"], None, "", _node_state, ()),
    "hil::msg::RunEvent": (["sim_time_ns", "seq", "node", "severity", "kind", "text"], None, "", _run_event, ()),
    "hil::msg::CanFrameBatch": (["sim_time_ns", "seq", "frames_not_recorded", "n_frames"],
                                ["timestamp_us", "id", "len", "data", "tx", "extended"], "frame", _can_frame_batch, ()),
}
