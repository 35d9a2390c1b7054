"""log_sizes.py RUN.hlog [LEVEL] [CHUNK_KIB]: where a run log's bytes go, by topic, per
simulated second: framed one by one (the 1.1 layout: 16 bytes of framing + payload), and
compressed alone (the topic's inner records, `u8 type, u32 length, payload`, in chunks of
CHUNK_KIB compressed with zstd LEVEL, as format 1.2 would if the topic were alone; topics
interleave in a real chunk, so the sum differs a little from the file). Also the whole
file's records at other levels and chunk sizes. Not a test: run by hand
(logs/FORMAT.md, docs/log-compression.md). Needs python/ on PYTHONPATH and libzstd."""

import ctypes
import ctypes.util
import struct
import sys
import time

from hil_log import _format as F

_z = ctypes.CDLL(ctypes.util.find_library("zstd") or "libzstd.so.1")
_z.ZSTD_compressBound.restype = ctypes.c_size_t
_z.ZSTD_compressBound.argtypes = [ctypes.c_size_t]
_z.ZSTD_compress.restype = ctypes.c_size_t
_z.ZSTD_compress.argtypes = [ctypes.c_void_p, ctypes.c_size_t, ctypes.c_char_p, ctypes.c_size_t, ctypes.c_int]


def zstd(data, level):
    bound = _z.ZSTD_compressBound(len(data))
    out = ctypes.create_string_buffer(bound)
    return _z.ZSTD_compress(out, bound, data, len(data), level)


def chunked(records, level, chunk_bytes):
    """Bytes in the file of `records` (inner records) in CHUNKs with their SYNC markers."""
    total, chunk = 0, bytearray()
    for r in records:
        if chunk and len(chunk) + len(r) > chunk_bytes:
            total += 60 + 16 + 13 + min(zstd(bytes(chunk), level), len(chunk))
            chunk = bytearray()
        chunk += r
    if chunk:
        total += 60 + 16 + 13 + min(zstd(bytes(chunk), level), len(chunk))
    return total


def inner(rtype, payload):
    return struct.pack("<BI", rtype, len(payload)) + bytes(payload)


def main():
    path = sys.argv[1]
    level = int(sys.argv[2]) if len(sys.argv) > 2 else 3
    chunk_bytes = (int(sys.argv[3]) if len(sys.argv) > 3 else 256) * 1024
    raw = open(path, "rb").read()
    scan = F.scan(path)
    names, per_topic, other = {}, {}, []
    t_min, t_max = None, None
    for rtype, body, _ in scan.records:
        if rtype == F.SCHEMA:
            names[body[0]] = body[1]
        if rtype == F.DATA:
            payload = struct.pack("<HqqI", *body[:4]) + bytes(body[4])
            per_topic.setdefault(body[0], []).append(inner(rtype, payload))
            t_min = body[2] if t_min is None else min(t_min, body[2])
            t_max = body[2] if t_max is None else max(t_max, body[2])
    sim_s = (t_max - t_min) * 1e-9
    print(f"{path}: {len(raw)} bytes, format {scan.header.version_major}.{scan.header.version_minor}, "
          f"{scan.chunks} chunks, {sim_s:.2f} simulated s")
    print(f"{'topic':28s} {'samples':>8s} {'framed B/sim s':>15s} {'zstd B/sim s':>13s} {'ratio':>6s}")
    all_framed = all_z = 0
    for tid, recs in sorted(per_topic.items()):
        framed = sum(len(r) - 5 + 16 for r in recs)
        z = chunked(recs, level, chunk_bytes)
        all_framed += framed
        all_z += z
        print(f"{names.get(tid, tid):28s} {len(recs):8d} {framed / sim_s:15.0f} {z / sim_s:13.0f} {framed / z:6.1f}")
    print(f"{'all topics':28s} {'':8s} {all_framed / sim_s:15.0f} {all_z / sim_s:13.0f} {all_framed / all_z:6.1f}")
    everything = []
    for rtype, body, _ in scan.records:  # file order, as the recorder chunks them
        if rtype == F.DATA:
            everything.append(inner(rtype, struct.pack("<HqqI", *body[:4]) + bytes(body[4])))
    print("whole file's DATA records in file order, by level and chunk size (bytes; compression s):")
    for lv in (1, 3, 6):
        for kib in (16, 64, 256, 1024):
            t0 = time.perf_counter()
            n = chunked(everything, lv, kib * 1024)
            print(f"  level {lv:2d} chunk {kib:5d} KiB: {n:10d}  ({time.perf_counter() - t0:.2f} s)")


if __name__ == "__main__":
    main()
