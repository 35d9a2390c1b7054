"""hil_log: the Python reader of hil run logs (logs/FORMAT.md, formats 1.0, 1.1 and 1.2).

    import hil_log
    log = hil_log.read("runs/2026-12-23T10-00-00-drill-tilt-hex-rotor1/run.hlog")
    state = log.topics["hil/vehicle_state"]
    state["t_s"], state["p_W_m_x"]          # numpy arrays, one value per sample
    log.events, log.attachments["config.yaml"], log.damaged

Columns and values are those of `hil log export --csv` (after t_s, the source time in
seconds). Needs numpy only; Topic.to_pandas() needs pandas. See python/README.md.
"""

from ._format import NO_TIME, DamagedRegion, Header, LogError
from ._reader import Event, Log, Session, Topic, read

__all__ = ["read", "Log", "Topic", "Event", "Session", "DamagedRegion", "Header", "LogError", "NO_TIME"]
__version__ = "1.2.0"
