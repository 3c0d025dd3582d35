"""read_mcap / read_metadata (thin wrappers of arrc-sim's one reader) and SimResult.to_mcap,
against the official `mcap` Python package: this project's protobuf logs, JSON files another
producer wrote, and corrupt files (flipped bytes, truncation, a zstd bomb).

"""

from __future__ import annotations

import json
import math
import pathlib
import subprocess
import sys
import time
from typing import Any, Dict, List

import numpy as np
import pytest

import arrc


mcap_reader = pytest.importorskip("mcap.reader")
mcap_writer = pytest.importorskip("mcap.writer")

LOOP = ["y_d", "v_d", "a_d", "y", "v", "x1", "x2", "e1", "d", "u_applied"]


@pytest.fixture(scope="module")
def sim_log(tmp_path_factory, tracking_arc) -> pathlib.Path:
    path = tmp_path_factory.mktemp("log") / "tracking-arc.mcap"
    tracking_arc.to_mcap(path)
    return path


def official_messages(path: pathlib.Path) -> Dict[str, List[int]]:
    """Log times of every message per topic, by the official reader (CRCs validated)."""
    out: Dict[str, List[int]] = {}
    with open(path, "rb") as f:
        reader = mcap_reader.make_reader(f, validate_crcs=True)
        for _schema, channel, message in reader.iter_messages(log_time_order=True):
            out.setdefault(channel.topic, []).append(message.log_time)
    return out


def test_project_log_topics_follow_the_signal_table(sim_log, tracking_arc) -> None:
    # One message a sample on /loop: the loop's signals (t is the log time), then the
    # controller's own and its estimate.
    r = tracking_arc
    logs = arrc.read_mcap(sim_log)
    assert set(logs) == {"/loop"}
    own = ["u", "u_a", "u_s1", "u_s2", "xi"]
    assert set(logs["/loop"]) == set(LOOP) | set(own) | {"theta_hat", "log_time"}
    ref = official_messages(sim_log)
    assert set(ref) == {"/loop"}
    assert logs["/loop"]["log_time"].dtype == np.int64
    np.testing.assert_array_equal(logs["/loop"]["log_time"], ref["/loop"])
    np.testing.assert_array_equal(logs["/loop"]["log_time"], np.round(r.t * 1e9).astype(np.int64))
    for name in LOOP + own:
        np.testing.assert_array_equal(logs["/loop"][name], getattr(r, name), err_msg=name)
    assert logs["/loop"]["theta_hat"].shape == (len(r), 4)
    np.testing.assert_array_equal(logs["/loop"]["theta_hat"], r.theta_hat)


def test_official_protobuf_decoder_reads_the_same_values(sim_log, tracking_arc) -> None:
    """Every field of every message, decoded by mcap-protobuf-support, equals arrc.read_mcap."""
    decoder = pytest.importorskip("mcap_protobuf.decoder")
    mine = arrc.read_mcap(sim_log)["/loop"]
    rows: Dict[str, List[Any]] = {}
    times: List[int] = []
    with open(sim_log, "rb") as f:
        reader = mcap_reader.make_reader(f, decoder_factories=[decoder.DecoderFactory()])
        for _s, channel, message, msg in reader.iter_decoded_messages(topics=["/loop"]):
            assert channel.topic == "/loop"
            times.append(message.log_time)
            for field in msg.DESCRIPTOR.fields:
                value = getattr(msg, field.name)  # a float, or a repeated container
                rows.setdefault(field.name, []).append(
                    value if isinstance(value, float) else list(value)
                )
    assert set(rows) | {"log_time"} == set(mine)
    np.testing.assert_array_equal(times, mine["log_time"])
    for name, values in rows.items():
        np.testing.assert_array_equal(np.array(values), mine[name], err_msg=name)
    np.testing.assert_array_equal(rows["u"], tracking_arc.u)
    np.testing.assert_array_equal(rows["theta_hat"], tracking_arc.theta_hat)


@pytest.mark.parametrize("controller, absent", [("dtrc", {"u_s1", "u_s2", "theta_hat"}),
                                                ("arrc", {"theta_hat"}), ("pid", {"u_r"})])
def test_each_controller_logs_its_own_names(tmp_path, controller, absent) -> None:
    scenario = "regulation" if controller == "dtrc" else "tracking"
    r = arrc.simulate(scenario, controller, duration=0.05)
    path = tmp_path / f"{controller}.mcap"
    r.to_mcap(path)
    logs = arrc.read_mcap(path)
    assert set(logs) == {"/loop"}
    control = logs["/loop"]
    own = [n for n in r.signals if n not in LOOP + ["t"]]
    assert set(control) == set(LOOP) | set(own) | {"log_time"}
    assert not absent & set(control)
    for name in own:
        np.testing.assert_array_equal(control[name], getattr(r, name), err_msg=name)


def test_keep_every_and_options(tmp_path) -> None:
    r = arrc.simulate("tracking", "arc", duration=0.05, keep_every=10)
    path = tmp_path / "every10.mcap"
    r.to_mcap(path, compression="lz4", precision="f32")
    logs = arrc.read_mcap(path)
    assert len(logs["/loop"]["log_time"]) == len(r) == 50
    np.testing.assert_array_equal(logs["/loop"]["u"], r.u.astype(np.float32))
    with pytest.raises(ValueError, match="compression"):
        r.to_mcap(tmp_path / "x.mcap", compression="gzip")
    with pytest.raises(ValueError, match="precision"):
        r.to_mcap(tmp_path / "x.mcap", precision="f16")


def test_topics_filter(sim_log) -> None:
    only = arrc.read_mcap(sim_log, topics=["/loop", "/nope"])
    assert list(only) == ["/loop"]
    with pytest.raises(TypeError, match="`topics`"):
        arrc.read_mcap(sim_log, topics=3)


def test_read_metadata(sim_log, tracking_arc) -> None:
    meta = arrc.read_metadata(sim_log)
    with open(sim_log, "rb") as f:
        ref = {m.name: dict(m.metadata) for m in mcap_reader.make_reader(f).iter_metadata()}
    assert meta == ref
    a = meta["arrc"]
    assert a["controller"] == "arc" and a["seed"] == "0"
    assert a["scenario"] == tracking_arc.scenario
    assert json.loads(a["controller_params"]) == tracking_arc.controller_params
    assert a["version"] == arrc.__version__


def write_foreign(path: pathlib.Path, extra_encoding: str | None = None) -> None:
    """A json MCAP from another producer: nested objects, bools, strings, arrays, nulls, a
    field that appears late, messages out of log-time order, a topic without messages."""
    with open(path, "wb") as f:
        w = mcap_writer.Writer(f)
        w.start(profile="", library="test-writer")
        sid = w.register_schema(name="Pose", encoding="jsonschema", data=b'{"type":"object"}')
        pose = w.register_channel(topic="/pose", message_encoding="json", schema_id=sid)
        status = w.register_channel(topic="/status", message_encoding="json", schema_id=sid)
        w.register_channel(topic="/empty", message_encoding="json", schema_id=sid)
        msgs = [
            (30, {"pos": {"x": 3.0, "y": -1.5}, "ok": True, "name": "c", "cov": [1, 2, 3]}),
            (10, {"pos": {"x": 1.0, "y": 0.5}, "ok": False, "name": "a", "cov": [4, 5, 6]}),
            (20, {"pos": {"x": 2, "y": None}, "ok": True, "name": "b", "cov": [7, None, 9],
                  "late": 42}),
        ]
        for t, m in msgs:
            w.add_message(channel_id=pose, log_time=t, publish_time=t,
                          data=json.dumps(m).encode(), sequence=0)
        for t, m in [(5, {"state": "idle", "n": 1}), (6, {"state": "run", "n": 2})]:
            w.add_message(channel_id=status, log_time=t, publish_time=t,
                          data=json.dumps(m).encode(), sequence=0)
        if extra_encoding:
            sid2 = w.register_schema(name="Thing", encoding="", data=b"")
            ch = w.register_channel(topic="/thing", message_encoding=extra_encoding,
                                    schema_id=sid2)
            w.add_message(channel_id=ch, log_time=1, publish_time=1, data=b"\x01", sequence=0)
        w.add_metadata(name="calibration", data={"gain": "2.5", "unit": "V"})
        w.finish()


def test_foreign_json_mcap(tmp_path) -> None:
    path = tmp_path / "foreign.mcap"
    write_foreign(path)
    got = arrc.read_mcap(str(path))
    assert {"/pose", "/status"} <= set(got)
    pose = got["/pose"]
    np.testing.assert_array_equal(pose["log_time"], [10, 20, 30])  # log-time order
    np.testing.assert_array_equal(pose["pos.x"], [1.0, 2.0, 3.0])
    np.testing.assert_array_equal(pose["pos.y"], [0.5, math.nan, -1.5])
    np.testing.assert_array_equal(pose["ok"], [0.0, 1.0, 1.0])
    np.testing.assert_array_equal(pose["cov"], [[4, 5, 6], [7, math.nan, 9], [1, 2, 3]])
    np.testing.assert_array_equal(pose["late"], [math.nan, 42.0, math.nan])
    assert "name" not in pose  # strings are not columns
    np.testing.assert_array_equal(got["/status"]["n"], [1.0, 2.0])
    np.testing.assert_array_equal(got["/pose"]["log_time"], official_messages(path)["/pose"])
    assert arrc.read_metadata(path) == {"calibration": {"gain": "2.5", "unit": "V"}}


def test_unsupported_channel_is_refused_or_skipped(tmp_path) -> None:
    path = tmp_path / "mixed.mcap"
    write_foreign(path, extra_encoding="cbor")
    with pytest.raises(ValueError) as info:
        arrc.read_mcap(path)
    msg = str(info.value)
    assert "/thing" in msg and "cbor" in msg and "skip_unsupported" in msg
    got = arrc.read_mcap(path, skip_unsupported=True)
    assert "/thing" not in got and "/pose" in got
    assert list(arrc.read_mcap(path, topics=["/pose"])) == ["/pose"]


def test_not_mcap_truncated_missing(tmp_path, sim_log) -> None:
    text = tmp_path / "notes.txt"
    text.write_text("hello, not an mcap file\n")
    with pytest.raises(ValueError, match="notes.txt"):
        arrc.read_mcap(text)
    with pytest.raises(ValueError, match="notes.txt"):
        arrc.read_metadata(text)
    cut = tmp_path / "cut.mcap"
    data = sim_log.read_bytes()
    cut.write_bytes(data[: len(data) // 2])
    with pytest.raises(ValueError, match="cut.mcap"):
        arrc.read_mcap(cut)
    empty = tmp_path / "empty.mcap"
    empty.write_bytes(b"")
    with pytest.raises(ValueError, match="empty.mcap"):
        arrc.read_mcap(empty)
    with pytest.raises(FileNotFoundError, match="missing.mcap"):
        arrc.read_mcap(tmp_path / "missing.mcap")
    with pytest.raises(FileNotFoundError):
        arrc.read_metadata(tmp_path / "missing.mcap")
    with pytest.raises(OSError):
        arrc.read_mcap(tmp_path)  # a directory
    with pytest.raises(TypeError, match="`path`"):
        arrc.read_mcap(42)


FLIPS = r"""
import sys, arrc
src, dst = sys.argv[1], sys.argv[2]
data = bytearray(open(src, "rb").read())
start, end = int(sys.argv[3]), int(sys.argv[4])
silent = []
for i in range(start, end, max(1, (end - start) // 40)):
    bad = bytearray(data)
    bad[i] ^= 0x5A
    open(dst, "wb").write(bad)
    try:
        arrc.read_mcap(dst)
        silent.append(i)
    except ValueError:
        pass
print("silent", silent)
"""


def test_a_flipped_byte_in_a_chunk_is_refused(tmp_path, sim_log) -> None:
    """40 flips spread over the chunks (in a subprocess: an abort would be a failure, not a
    crash of the suite); every one raises ValueError."""
    data = sim_log.read_bytes()
    with open(sim_log, "rb") as f:
        chunks = [(c.chunk_start_offset, c.chunk_start_offset + c.chunk_length)
                  for c in mcap_reader.make_reader(f).get_summary().chunk_indexes]
    assert chunks
    start, end = chunks[0][0], chunks[-1][1]
    assert 0 < start < end <= len(data)
    proc = subprocess.run([sys.executable, "-c", FLIPS, str(sim_log), str(tmp_path / "flip.mcap"),
                           str(start), str(end)], capture_output=True, text=True, timeout=600)
    assert proc.returncode == 0, proc.stderr
    assert proc.stdout.strip() == "silent []", proc.stdout


def test_a_zstd_bomb_is_refused_quickly(tmp_path) -> None:
    path = tmp_path / "bomb.mcap"
    with open(path, "wb") as f:
        w = mcap_writer.Writer(f, chunk_size=1 << 30, compression=mcap_writer.CompressionType.ZSTD)
        w.start()
        sid = w.register_schema(name="S", encoding="jsonschema", data=b"{}")
        ch = w.register_channel(topic="/t", message_encoding="json", schema_id=sid)
        w.add_message(channel_id=ch, log_time=0, publish_time=0,
                      data=b'{"a": 1' + b" " * (200 << 20) + b"}", sequence=0)
        w.finish()
    assert path.stat().st_size < 1 << 20
    start = time.perf_counter()
    with pytest.raises(ValueError, match="bomb.mcap"):
        arrc.read_mcap(path)
    assert time.perf_counter() - start < 1.0
