"""hil_log.read(): a run log as topics of named numpy arrays, events, attachments, damage."""

from dataclasses import dataclass, field

import numpy as np

from . import _cdr
from . import _format as F

# Numpy types of the decoded columns, by column name (the rest are float64); an element
# column (rotor<i>_..., frame<i>_...) has the type of its field.
_INT_COLUMNS = {
    "sim_time_ns": np.uint64, "seq": np.uint32, "sample_time_ns": np.uint64, "valid": np.uint8,
    "measurement_valid": np.uint8, "mode": np.int32, "law": np.int32, "failed_rotors_mask": np.uint32,
    "saturated_rotors_mask": np.uint32, "moment_scaled": np.uint8, "controller_mode": np.int32,
    "disabled_rotors_mask": np.uint32, "n_rotors": np.uint32, "node_id": np.uint8, "failure_flags": np.uint32,
    "health": np.int32, "error_count": np.uint32, "status_age_us": np.uint32, "online": np.uint8,
    "power_rating_pct": np.uint8, "state": np.int32, "severity": np.int32, "frames_not_recorded": np.uint64,
    "n_frames": np.uint32, "timestamp_us": np.uint64, "id": np.uint32, "len": np.uint8, "tx": np.uint8,
    "extended": np.uint8,
}
_TEXT_COLUMNS = {"node", "detail", "kind", "text", "data"}
_RECORD_COLUMNS = ["t_s", "recv_time_ns", "source_time_ns", "record_seq"]


@dataclass
class Event:
    recv_time_ns: int
    source_time_ns: int  # NO_TIME (hil_log.NO_TIME) when the event has no simulation time
    severity: str        # DEBUG, INFO, WARNING, ERROR, CRITICAL
    node: str
    text: str


@dataclass
class Session:
    session_id: int
    start: str  # "new", "append after clean close", "append after unclean end"
    wall_time_ns: int
    truncated_bytes: int
    previous_record_count: int
    writer_pid: int
    label: str


@dataclass
class Topic:
    """One topic's samples. `columns` in order: t_s (source time in seconds), recv_time_ns,
    source_time_ns, record_seq, then the type's fields as `hil log export --csv` names them.
    topic[column] is a numpy array with one value per sample."""
    name: str
    type_name: str
    definition: str
    topic_ids: list
    columns: list = field(default_factory=list)
    arrays: dict = field(default_factory=dict)
    decoded: bool = True          # False: no decoder for the type; the column `payload` has the bytes
    undecodable_samples: int = 0  # intact records whose CDR did not decode (not in the arrays)

    def __getitem__(self, column):
        try:
            return self.arrays[column]
        except KeyError:
            raise KeyError(f"topic '{self.name}' has no column '{column}' (columns: {', '.join(self.columns)})") from None

    def __len__(self):
        return len(self.arrays["t_s"]) if "t_s" in self.arrays else 0

    def to_pandas(self):
        """A pandas DataFrame of the columns (pandas is optional: pip install ./python[pandas])."""
        import pandas as pd
        return pd.DataFrame({c: self.arrays[c] for c in self.columns})


@dataclass
class Log:
    path: str
    version: str  # "1.0", "1.1", "1.2"
    header: F.Header
    clean_close: bool
    topics: dict          # name -> Topic, in the order of first appearance
    events: list          # Event, in file order
    attachments: dict     # name -> bytes (config.yaml, airframe.yaml, drill.yaml, version)
    sessions: list        # Session, one per writer (a restarted recorder appends one)
    damaged: list         # DamagedRegion: offset, length_bytes, records_lost, records_lost_exact, reason
    records_lost: int     # sum over the damaged regions
    unknown_records: int  # intact records of a type this reader does not know (skipped)
    chunks: int           # CHUNK records read (format 1.2)


_STARTS = {0: "new", 1: "append after clean close", 2: "append after unclean end"}


def read(path):
    """Reads the run log at `path` (formats 1.0, 1.1, 1.2), recovering every intact record of
    a damaged or truncated file (see Log.damaged). Raises hil_log.LogError naming the file if
    it is not a run log."""
    scan = F.scan(str(path))
    schemas, samples = {}, {}
    events, attachments, sessions = [], {}, []
    for k, (rtype, body, _offset) in enumerate(scan.records):
        if rtype == F.DATA:
            samples.setdefault(body[0], []).append((k, body))
        elif rtype == F.SCHEMA:
            schemas.setdefault(body[1], {}).setdefault(body[0], body)
        elif rtype == F.EVENT:
            sev = F.SEVERITIES[body[2]] if body[2] < len(F.SEVERITIES) else str(body[2])
            events.append(Event(body[0], body[1], sev, body[3], body[4]))
        elif rtype == F.ATTACHMENT:
            attachments[body[0]] = body[1]
        elif rtype == F.SESSION:
            sessions.append(Session(body[0], _STARTS.get(body[1], str(body[1])), body[2], body[4], body[5], body[6],
                                    body[7]))
    topics = {name: _topic(name, by_id, samples) for name, by_id in schemas.items()}
    h = scan.header
    return Log(str(path), f"{h.version_major}.{h.version_minor}", h, scan.clean_close, topics, events, attachments,
               sessions, scan.damaged, sum(d.records_lost for d in scan.damaged), scan.unknown_records, scan.chunks)


def _topic(name, by_id, samples):
    """The samples of every id the topic had, in file order, decoded by its type."""
    first = next(iter(by_id.values()))
    ids = sorted(by_id)
    rows = _in_file_order(ids, samples)
    types = {b[2] for b in by_id.values()}
    topic = Topic(name, " + ".join(sorted(types)), first[3], ids)
    spec = _cdr.TYPES.get(topic.type_name) if len(types) == 1 else None
    if spec is None:
        topic.decoded = False
        _fill(topic, rows, ["payload"], [[bytes(r[4])] for r in rows], {"payload": object})
        return topic
    fixed, element, prefix, decode, f32 = spec
    decoded, kept = [], []
    for r in rows:
        try:
            decoded.append(decode(_cdr.Cdr(r[4])))
            kept.append(r)
        except _cdr.CdrError:
            topic.undecodable_samples += 1
    width = max((len(d[1]) for d in decoded), default=0)
    columns = list(fixed)
    for k in range(width if element else 0):
        columns += [f"{prefix}{k}_{c}" for c in element]
    values = []
    for head, elements in decoded:
        row = list(head)
        for e in elements:
            row += e
        values.append(row)
    dtypes = {c: _dtype(c, f32) for c in columns}
    _fill(topic, kept, columns, values, dtypes)
    return topic


def _in_file_order(ids, samples):
    """The DATA bodies of the ids, in file order (an id's samples are; several ids of one topic
    when its type changed between sessions are merged by their place in the file)."""
    if len(ids) == 1:
        return [body for _, body in samples.get(ids[0], [])]
    merged = sorted((kb for i in ids for kb in samples.get(i, [])), key=lambda kb: kb[0])
    return [body for _, body in merged]


def _dtype(column, f32):
    base = column.split("_", 1)[1] if column[:5] in ("rotor", "frame") and column[5:6].isdigit() else column
    if base in f32:
        return np.float32
    if base in _TEXT_COLUMNS:
        return object
    return _INT_COLUMNS.get(base, np.float64)


def _fill(topic, rows, columns, values, dtypes):
    """Arrays per column; cells of elements a shorter sample lacks are NaN (ints become
    float64 then), or "" for text."""
    n = len(rows)
    topic.columns = _RECORD_COLUMNS + columns
    source = np.array([r[2] for r in rows], dtype=np.int64)
    topic.arrays["t_s"] = source * 1e-9
    topic.arrays["recv_time_ns"] = np.array([r[1] for r in rows], dtype=np.int64)
    topic.arrays["source_time_ns"] = source
    topic.arrays["record_seq"] = np.array([r[3] for r in rows], dtype=np.uint32)
    for k, c in enumerate(columns):
        cells = [v[k] if k < len(v) else None for v in values]
        dtype = dtypes[c]
        if any(x is None for x in cells):
            if dtype is object:
                cells = ["" if x is None else x for x in cells]
            else:
                dtype = np.float64
                cells = [np.nan if x is None else x for x in cells]
        topic.arrays[c] = np.array(cells, dtype=dtype) if n else np.zeros(0, dtype=dtype)
