"""The run log's records (logs/FORMAT.md), read with the same recovery as the C++ reader:
every CRC checked, damage skipped to the next intact record header, what was lost reported."""

import struct
import zlib
from dataclasses import dataclass, field

from . import _zstd

FILE_MAGIC = b"\x89HILLOG\n"
TRAILER_MAGIC = b"\x89HILEND\n"
RECORD_MAGIC = b"\xd7\x4c"
SYNC_PATTERN = b"HILSYNC\x00\xff\x5a\xa5\xc3\x3c\x96\x69\x7e"
MAX_PAYLOAD = 64 << 20
HEADER = 12
OVERHEAD = 16
TRAILER = 24
NO_TIME = -(1 << 63)

SCHEMA, DATA, EVENT, SYNC, SESSION, INDEX, ATTACHMENT, CHUNK = range(1, 9)
SEVERITIES = ("DEBUG", "INFO", "WARNING", "ERROR", "CRITICAL")

_u16 = struct.Struct("<H")
_u32 = struct.Struct("<I")
_data_head = struct.Struct("<HqqI")  # topic, recv, source, seq
_event_head = struct.Struct("<qqB")
_sync = struct.Struct("<IQqq")
_chunk_head = struct.Struct("<BIII")  # codec, record count, raw bytes, raw CRC
_trailer = struct.Struct("<QII")


class LogError(Exception):
    """The file cannot be read as a run log; the message names it."""


@dataclass
class DamagedRegion:
    offset: int
    length_bytes: int
    records_lost: int
    records_lost_exact: bool
    reason: str


@dataclass
class Header:
    version_major: int = 0
    version_minor: int = 0
    header_bytes: int = 0
    created_wall_time_ns: int = 0
    label: str = ""
    damaged: bool = False


def _crc(b):
    return zlib.crc32(b) & 0xFFFFFFFF


def _str16(b, at):
    n = _u16.unpack_from(b, at)[0]
    return bytes(b[at + 2:at + 2 + n]).decode("utf-8", "replace"), at + 2 + n


def _str32(b, at):
    n = _u32.unpack_from(b, at)[0]
    return bytes(b[at + 4:at + 4 + n]), at + 4 + n


def parse_header(buf, path):
    if len(buf) < 8 or bytes(buf[:8]) != FILE_MAGIC:
        raise LogError(f"'{path}' is not a run log (bad magic bytes)")
    h = Header()
    if len(buf) < 16:
        h.damaged = True
        return h
    h.version_major, h.version_minor, hb = struct.unpack_from("<HHI", buf, 8)
    if h.version_major != 1:
        raise LogError(f"run log '{path}' has format version {h.version_major}.{h.version_minor}; "
                       "this reader reads version 1.x")
    if hb < 30 or hb > len(buf) or _u32.unpack_from(buf, hb - 4)[0] != _crc(buf[:hb - 4]):
        h.damaged = True
        return h
    h.header_bytes = hb
    h.created_wall_time_ns = struct.unpack_from("<q", buf, 16)[0]
    h.label = _str16(buf, 24)[0]
    return h


def _header_ok(buf, at):
    """Payload length if the 12 bytes at `at` are a valid record header, else None."""
    if buf[at:at + 2] != RECORD_MAGIC or _u32.unpack_from(buf, at + 8)[0] != _crc(buf[at:at + 8]):
        return None
    n = _u32.unpack_from(buf, at + 4)[0]
    return n if n <= MAX_PAYLOAD else None


@dataclass
class Scan:
    """What a full scan yields: records as (type, decoded body, offset), and damage."""
    header: Header
    records: list = field(default_factory=list)
    damaged: list = field(default_factory=list)
    clean_close: bool = False
    unknown_records: int = 0
    chunks: int = 0


class _Scanner:
    def __init__(self, mm, buf, header):
        self.mm = mm  # the file's bytes: find()
        self.buf = buf  # a memoryview of them: slices without copies
        self.out = Scan(header)
        self.end = len(buf)
        self.region = None  # [offset, reason, cause, known records]
        self.after_index = False
        self.count = 0  # records returned
        self.valid_bytes = 0
        self.session = None  # (id, base count, lost so far)
        self.since_sync = []

    def find_index(self, first):
        b, size = self.buf, len(self.buf)
        if size < first + OVERHEAD + TRAILER or bytes(b[size - 8:]) != TRAILER_MAGIC:
            return
        off, n, crc = _trailer.unpack_from(b, size - TRAILER)
        if crc != _crc(b[size - TRAILER:size - TRAILER + 12]) or off < first or n != size - TRAILER - off:
            return
        plen = _header_ok(b, off)
        if plen is None or b[off + 2] != INDEX or OVERHEAD + plen != n:
            return
        if _u32.unpack_from(b, off + HEADER + plen)[0] != _crc(b[off:off + HEADER + plen]):
            return
        self.out.clean_close = True
        self.end = size - TRAILER

    def check(self, at):
        """(payload length or None, cause): cause in ok, header, cut, crc."""
        b = self.buf
        if self.end - at < HEADER:
            return None, "cut", 0
        plen = _header_ok(b, at)
        if plen is None:
            return None, "header", 0
        if OVERHEAD + plen > self.end - at:
            known = 0
            if b[at + 2] == CHUNK and self.end - at >= HEADER + 13:
                known = min(_chunk_head.unpack_from(b, at + HEADER)[1], plen)
            return None, "cut", known
        if _u32.unpack_from(b, at + HEADER + plen)[0] != _crc(b[at:at + HEADER + plen]):
            return None, "crc", 0
        return plen, "ok", 0

    def next_header(self, at):
        b, end = self.buf, self.end
        while end - at >= HEADER:
            hit = self.mm.find(RECORD_MAGIC[:1], at, end - HEADER + 1)
            if hit < 0:
                return end
            if _header_ok(b, hit) is not None:
                return hit
            at = hit + 1
        return end

    def open_region(self, at, cause, known=0, detail=""):
        if self.region is not None:
            return
        reasons = {"header": "no valid record header", "cut": "record cut off by the end of the file",
                   "crc": "record CRC mismatch", "chunk": "chunk content damaged: " + detail}
        reason = "incomplete trailer after the INDEX (close was interrupted)" if self.after_index else reasons[cause]
        self.region = [at, reason, cause, known]

    def close_region(self, end):
        if self.region is None:
            return
        at, reason, cause, known = self.region
        self.region = None
        length = end - at
        if self.after_index:
            lost = 0
        elif cause in ("cut", "chunk"):
            lost = max(1, known)
        else:
            mean = max(self.valid_bytes // self.count, 16) if self.count else 64
            lost = max(1, (length + mean // 2) // mean)
        self.since_sync.append(len(self.out.damaged))
        self.out.damaged.append(DamagedRegion(at, length, lost, False, reason))

    def reconcile(self, session_id, session_count, before):
        """A SYNC marker: the shortfall since the previous one is exact for a lone region."""
        if self.session is None or self.session[0] != session_id:
            self.session = [session_id, max(before - session_count, 0), 0]
            self.since_sync = []
            return
        expected = self.session[1] + session_count
        lost_total = max(expected - before, 0)
        lost_new = max(lost_total - self.session[2], 0)
        if len(self.since_sync) == 1:
            r = self.out.damaged[self.since_sync[0]]
            r.records_lost, r.records_lost_exact = lost_new, True
        self.session[2] = max(self.session[2], lost_total)
        self.since_sync = []

    def emit(self, rtype, payload, offset, size, in_chunk):
        """An intact record: decoded and counted, or (undecodable) counted as unknown, as in C++."""
        try:
            body = DECODERS[rtype](payload)
        except (_Short, KeyError):
            self.out.unknown_records += 1
            return
        before = self.count
        self.count += 1
        if not in_chunk:
            self.valid_bytes += size
        self.after_index = rtype == INDEX
        if rtype == SYNC:
            self.reconcile(body[0], body[1], before)
        elif rtype == SESSION:
            self.session = [body[0], before, 0]
            self.since_sync = []
        self.out.records.append((rtype, body, offset))

    def open_chunk(self, payload, offset, size):
        """The records of a CHUNK, or the reason it is unusable."""
        if len(payload) < 13:
            return None, "shorter than a chunk header", 0
        codec, count, raw_bytes, raw_crc = _chunk_head.unpack_from(payload, 0)
        if raw_bytes > MAX_PAYLOAD:
            return None, f"raw size {raw_bytes} over the 64 MiB bound", count
        data = payload[13:]
        if codec == 0:
            if len(data) != raw_bytes:
                return None, "stored size differs from its raw size", count
            raw = bytes(data)
        elif codec == 1:
            try:
                raw = _zstd.decompress(bytes(data), raw_bytes)
            except _zstd.ZstdError as e:
                return None, f"zstd: {e}", count
            if len(raw) != raw_bytes:
                return None, f"decompresses to {len(raw)} bytes, not {raw_bytes}", count
        else:
            return None, f"unknown codec {codec}", count
        if _crc(raw) != raw_crc:
            return None, "CRC of the decompressed records mismatch", count
        inner, at, mv = [], 0, memoryview(raw)
        while len(raw) - at >= 5:
            n = _u32.unpack_from(raw, at + 1)[0]
            if n > len(raw) - at - 5:
                break
            inner.append((raw[at], mv[at + 5:at + 5 + n]))
            at += 5 + n
        if at != len(raw) or len(inner) != count:
            return None, "records do not frame as its header says", count
        return inner, "", count

    def run(self, first):
        b, at = self.buf, first
        while at < self.end:
            plen, cause, known = self.check(at)
            if plen is None:
                self.open_region(at, cause, known)
                at = self.next_header(at + 1)
                continue
            self.close_region(at)
            size, rtype = OVERHEAD + plen, b[at + 2]
            payload = b[at + HEADER:at + HEADER + plen]
            if rtype == CHUNK:
                inner, why, count = self.open_chunk(payload, at, size)
                if inner is None:
                    self.open_region(at, "chunk", count, why)
                else:
                    self.out.chunks += 1
                    self.valid_bytes += size
                    for itype, ipayload in inner:
                        if SCHEMA <= itype <= ATTACHMENT and itype not in (SYNC, SESSION, INDEX):
                            self.emit(itype, ipayload, at, size, True)
                        else:
                            self.out.unknown_records += 1
            elif SCHEMA <= rtype <= ATTACHMENT:
                self.emit(rtype, payload, at, size, False)
            else:
                self.out.unknown_records += 1
            at += size
        self.close_region(self.end)
        return self.out


def scan(path):
    """Every intact record of the file at `path`, in file order, and its damaged regions."""
    try:
        with open(path, "rb") as f:
            data = f.read()
    except OSError as e:
        raise LogError(f"cannot open run log '{path}': {e.strerror}") from e
    if not data:
        raise LogError(f"'{path}' is not a run log: the file is empty")
    buf = memoryview(data)
    header = parse_header(buf, path)
    first = 8 if header.damaged else header.header_bytes
    s = _Scanner(data, buf, header)
    s.find_index(first)
    try:
        return s.run(first)
    except _zstd.ZstdUnavailable as e:
        raise LogError(f"cannot read run log '{path}': {e}") from None


class _Short(Exception):
    """A payload shorter than its fields say."""


class _In:
    """Fields of a payload in order; _Short past its end (the C++ ByteReader)."""
    __slots__ = ("b", "at")

    def __init__(self, b):
        self.b, self.at = b, 0

    def take(self, st):
        if self.at + st.size > len(self.b):
            raise _Short
        v = st.unpack_from(self.b, self.at)
        self.at += st.size
        return v

    def raw(self, n):
        if self.at + n > len(self.b):
            raise _Short
        v = bytes(self.b[self.at:self.at + n])
        self.at += n
        return v

    def str16(self):
        return self.raw(self.take(_u16)[0])

    def str32(self):
        return self.raw(self.take(_u32)[0])


_i64 = struct.Struct("<q")
_session = struct.Struct("<IBqqQQI")
_index_topic = struct.Struct("<HQqqqq")
_index_tail = struct.Struct("<QII")
_index_sync = struct.Struct("<Qq")


def _text(b):
    return b.decode("utf-8", "replace")


def _schema(p):
    i = _In(p)
    topic = i.take(_u16)[0]
    return topic, _text(i.str16()), _text(i.str16()), _text(i.str32())


def _data(p):
    if len(p) < _data_head.size:
        raise _Short
    return _data_head.unpack_from(p, 0) + (p[_data_head.size:],)


def _event(p):
    i = _In(p)
    recv, source, severity = i.take(_event_head)
    return recv, source, severity, _text(i.str16()), _text(i.str32())


def _sync_record(p):
    if len(p) < 16 + _sync.size or bytes(p[:16]) != SYNC_PATTERN:
        raise _Short
    return _sync.unpack_from(p, 16)


def _session_record(p):
    i = _In(p)
    return i.take(_session) + (_text(i.str16()),)


def _index(p):
    i = _In(p)
    topics = [i.take(_index_topic) for _ in range(i.take(_u32)[0])]
    events, sessions, syncs = i.take(_index_tail)
    return topics, events, sessions, [i.take(_index_sync) for _ in range(syncs)]


def _attachment(p):
    i = _In(p)
    name = _text(i.str16())
    return name, i.str32()


# Record type -> its payload decoder (bytes after the known fields are ignored, as in C++).
DECODERS = {SCHEMA: _schema, DATA: _data, EVENT: _event, SYNC: _sync_record, SESSION: _session_record,
            INDEX: _index, ATTACHMENT: _attachment}
