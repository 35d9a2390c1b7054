"""python/hil_log against the C++ reader on real run logs.

AgainstExport flies the default SIL drill once and compares, for every topic, hil_log.read()
with `hil log export --csv` (column names and every value), in format 1.2 as recorded and
in 1.1 and 1.0 (the same run written again in those layouts by log_relayout), then damages
the log (bytes changed inside a compressed chunk, the end cut off) and compares again,
rows and the damaged regions `hil log info` reports. Basics: errors and `pip install`.

Environment (python/CMakeLists.txt sets it): HIL_BINARY, HIL_LOG_RELAYOUT, HIL_PYTHON_SOURCE.
"""

import csv
import io
import math
import os
import re
import shutil
import subprocess
import sys
import tempfile
import unittest

import numpy as np

HIL = os.environ.get("HIL_BINARY", "hil")
RELAYOUT = os.environ.get("HIL_LOG_RELAYOUT", "log_relayout")
SOURCE = os.environ.get("HIL_PYTHON_SOURCE", os.path.join(os.path.dirname(__file__), ".."))
sys.path.insert(0, SOURCE)

import hil_log  # noqa: E402


def run(*args, ok=True):
    r = subprocess.run(list(args), capture_output=True, text=True)
    if ok and r.returncode != 0:
        raise AssertionError(f"{' '.join(args)}: exit {r.returncode}\n{r.stdout}\n{r.stderr}")
    return r


def cpp_topics(path):
    """The topic names, as the C++ export lists them when asked for one that does not exist."""
    r = run(HIL, "log", "export", path, "--topic", "no such topic", ok=False)
    m = re.search(r"\(topics: (.*)\)", r.stderr)
    assert m, r.stderr
    return set(m.group(1).split(", "))


def cpp_export(path, topic):
    rows = list(csv.reader(io.StringIO(run(HIL, "log", "export", path, "--topic", topic, "--csv").stdout)))
    return rows[0], rows[1:]


def cpp_damage(path):
    """(offset, length, records, exact, reason) of each region `hil log info` lists."""
    out = run(HIL, "log", "info", path).stdout
    regions = re.findall(r"^  offset (\d+): (\d+) bytes, (~?)(\d+) records \((.*)\)$", out, re.M)
    return [(int(o), int(n), int(k), not t, why) for o, n, t, k, why in regions]


def same_cell(text, value, dtype):
    if text == "":
        return (isinstance(value, float) and math.isnan(value)) or value == ""
    if dtype == object:
        return text == value
    if dtype == np.float32:
        return np.float32(float(text)) == value
    if np.issubdtype(dtype, np.floating):
        return float(text) == float(value)
    return int(text) == int(value)


class AgainstExport(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.dir = tempfile.mkdtemp(prefix="hil_log_test_")
        run_dir = os.path.join(cls.dir, "run")
        run(HIL, "drill", "tilt-hex-rotor1", "--sil", "--quiet", "--run-dir", run_dir)
        cls.log = os.path.join(run_dir, "run.hlog")

    @classmethod
    def tearDownClass(cls):
        shutil.rmtree(cls.dir, ignore_errors=True)

    def compare(self, path, version):
        log = hil_log.read(path)
        self.assertEqual(log.version, version)
        self.assertEqual(set(log.topics), cpp_topics(path))
        for name, topic in log.topics.items():
            header, rows = cpp_export(path, name)
            self.assertEqual(topic.columns[0], "t_s")
            self.assertEqual(topic.columns[1:], header, name)
            self.assertEqual(len(topic), len(rows), name)
            self.assertEqual(topic.undecodable_samples, 0, name)
            np.testing.assert_array_equal(topic["t_s"], topic["source_time_ns"] * 1e-9)
            for k, column in enumerate(header):
                values, dtype = topic[column], topic[column].dtype
                bad = [i for i, row in enumerate(rows) if not same_cell(row[k], values[i], dtype)]
                self.assertEqual(bad, [], f"{name} {column}: {len(bad)} cells differ, first at row {bad[:1]}")
        return log

    def test_a_recorded_1_2_log_reads_as_the_cpp_export(self):
        log = self.compare(self.log, "1.2")
        self.assertTrue(log.clean_close)
        self.assertEqual(log.damaged, [])
        self.assertGreater(log.chunks, 10)
        self.assertIn("hil/vehicle_state", log.topics)
        self.assertGreater(len(log.topics["hil/vehicle_state"]), 1000)
        self.assertIn("config.yaml", log.attachments)
        self.assertIn(b"seed:", log.attachments["config.yaml"])
        self.assertGreater(len(log.events), 0)
        self.assertEqual(len(log.sessions), 1)

    def test_the_same_run_in_format_1_1_and_1_0(self):
        reference = hil_log.read(self.log)
        for minor in (1, 0):
            path = os.path.join(self.dir, f"run-1.{minor}.hlog")
            run(RELAYOUT, self.log, path, str(minor))
            log = self.compare(path, f"1.{minor}")
            self.assertEqual(log.chunks, 0)
            self.assertEqual(set(log.attachments), set(reference.attachments) if minor == 1 else set())
            for name, topic in reference.topics.items():
                for column in topic.columns:
                    a, b = topic[column], log.topics[name][column]
                    self.assertTrue(np.array_equal(a, b) if a.dtype == object else np.array_equal(a, b, equal_nan=True),
                                    f"1.{minor} {name} {column}")

    def test_a_damaged_and_cut_log_loses_what_the_cpp_reader_loses(self):
        path = os.path.join(self.dir, "damaged.hlog")
        with open(self.log, "rb") as f:
            data = bytearray(f.read())
        middle = len(data) // 2
        for k in range(16):
            data[middle + k] ^= 0xA5  # inside a compressed chunk: its record CRC fails
        cut = len(data) - len(data) // 20
        with open(path, "wb") as f:
            f.write(bytes(data[:cut]))
        reference = hil_log.read(self.log)
        log = self.compare(path, "1.2")
        self.assertFalse(log.clean_close)
        got = [(d.offset, d.length_bytes, d.records_lost, d.records_lost_exact, d.reason) for d in log.damaged]
        self.assertEqual(got, cpp_damage(path))
        self.assertGreaterEqual(len(got), 2)
        self.assertEqual(got[0][4], "record CRC mismatch")
        self.assertTrue(got[0][3], "the loss in the middle is exact (SYNC counts)")
        self.assertEqual(got[-1][4], "record cut off by the end of the file")
        self.assertEqual(got[-1][0] + got[-1][1], cut)
        self.assertGreater(got[0][2], 0)
        # Samples are lost in the middle and with the cut (what lay wholly past the cut is not
        # countable by any reader: the count of the cut chunk is the estimate).
        lost = sum(len(t) for t in reference.topics.values()) - sum(len(t) for t in log.topics.values())
        self.assertGreater(lost, got[0][2] // 2)


class Basics(unittest.TestCase):
    def test_errors_name_the_file(self):
        with tempfile.TemporaryDirectory() as d:
            missing = os.path.join(d, "missing.hlog")
            with self.assertRaisesRegex(hil_log.LogError, re.escape(missing)):
                hil_log.read(missing)
            for name, content, why in (("empty.hlog", b"", "empty"), ("text.hlog", b"hello world\n", "bad magic"),
                                       ("v2.hlog", b"\x89HILLOG\n\x02\x00\x00\x00" + bytes(30), "version 2.0")):
                path = os.path.join(d, name)
                with open(path, "wb") as f:
                    f.write(content)
                with self.assertRaisesRegex(hil_log.LogError, re.escape(path) + ".*" + why):
                    hil_log.read(path)

    def test_pip_install_of_python_gives_the_package(self):
        with tempfile.TemporaryDirectory() as d:
            src, target = os.path.join(d, "src"), os.path.join(d, "site")
            shutil.copytree(SOURCE, src, ignore=shutil.ignore_patterns("build", "*.egg-info", "__pycache__", "tests"))
            run(sys.executable, "-m", "pip", "install", "-q", "--no-build-isolation", "--no-deps", "--no-index",
                "--target", target, src)
            r = subprocess.run([sys.executable, "-c", "import hil_log; print(hil_log.__file__); print(hil_log.__version__)"],
                               capture_output=True, text=True, env={**os.environ, "PYTHONPATH": target}, cwd=d)
            self.assertEqual(r.returncode, 0, r.stderr)
            self.assertTrue(r.stdout.startswith(os.path.join(target, "hil_log")), r.stdout)
            self.assertEqual(r.stdout.split()[1], hil_log.__version__)


if __name__ == "__main__":
    unittest.main()
