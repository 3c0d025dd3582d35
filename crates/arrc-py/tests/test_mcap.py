"""read_mcap / read_metadata against the official `mcap` Python package, on this project's logs
and on files another producer (the `mcap` Python writer) wrote."""

from __future__ import annotations

import json
import math
import pathlib
from typing import Any, Dict, List

import numpy as np
import pytest
from mcap.reader import make_reader
from mcap.writer import Writer

import arrc

LOG_TOPICS = {
    "/reference": ["y_d", "v_d", "a_d"],
    "/measurement": ["y", "v"],
    "/state": ["x1", "x2"],
    "/error": ["e1", "xi"],
    "/control": ["u", "u_a", "u_s1", "u_s2", "u_applied"],
    "/estimate": ["theta_hat"],
    "/disturbance": ["d"],
}


def flatten(prefix: str, value: Any, out: Dict[str, Any]) -> None:
    if isinstance(value, dict) and (value or not prefix):
        for k, v in value.items():
            flatten(f"{prefix}.{k}" if prefix else k, v, out)
    else:
        out[prefix or "value"] = value


def official(path: pathlib.Path) -> Dict[str, Dict[str, List[Any]]]:
    """Every json topic as {field: [values]} plus log_time, by the official reader."""
    out: Dict[str, Dict[str, List[Any]]] = {}
    with open(path, "rb") as f:
        for _schema, channel, message in make_reader(f).iter_messages(log_time_order=True):
            assert channel.message_encoding == "json"
            topic = out.setdefault(channel.topic, {"log_time": []})
            n = len(topic["log_time"])
            flat: Dict[str, Any] = {}
            flatten("", json.loads(message.data), flat)
            for k, v in flat.items():
                topic.setdefault(k, [None] * n).append(v)
            topic["log_time"].append(message.log_time)
            for col in topic.values():
                if len(col) < n + 1:
                    col.append(None)
    return out


def as_float(values: List[Any]) -> np.ndarray:
    return np.array([math.nan if v is None else v for v in values], dtype=np.float64)


@pytest.fixture(scope="module")
def sim_log(tmp_path_factory, tracking_arc) -> pathlib.Path:
    path = tmp_path_factory.mktemp("log") / "tracking-arc.mcap"
    tracking_arc.to_mcap(path)
    return path


def test_project_log_equals_official_reader(sim_log) -> None:
    mine = arrc.read_mcap(sim_log)
    ref = official(sim_log)
    assert set(mine) == set(ref) == set(LOG_TOPICS)
    for topic, fields in LOG_TOPICS.items():
        assert set(mine[topic]) == {"log_time", *fields}
        assert mine[topic]["log_time"].dtype == np.int64
        np.testing.assert_array_equal(mine[topic]["log_time"], ref[topic]["log_time"])
        for f in fields:
            if f == "theta_hat":
                expect = np.array(ref[topic][f], dtype=np.float64)
                assert mine[topic][f].shape == expect.shape == (len(ref[topic]["log_time"]), 4)
            else:
                expect = as_float(ref[topic][f])
            assert mine[topic][f].dtype == np.float64
            np.testing.assert_array_equal(mine[topic][f], expect)


def test_project_log_equals_the_run(sim_log, tracking_arc) -> None:
    r = tracking_arc
    logs = arrc.read_mcap(sim_log)
    np.testing.assert_array_equal(logs["/reference"]["log_time"], np.round(r.t * 1e9).astype(np.int64))
    np.testing.assert_array_equal(logs["/control"]["u"], r.u)
    np.testing.assert_array_equal(logs["/error"]["e1"], r.e)
    np.testing.assert_array_equal(logs["/estimate"]["theta_hat"], r.theta_hat)
    np.testing.assert_array_equal(logs["/measurement"]["y"], r.y)


def test_topics_filter(sim_log) -> None:
    only = arrc.read_mcap(sim_log, topics=["/control", "/nope"])
    assert list(only) == ["/control"]
    with pytest.raises(TypeError, match="`topics`"):
        arrc.read_mcap(sim_log, topics=3)


def test_read_metadata(sim_log, tracking_arc) -> None:
    meta = arrc.read_metadata(sim_log)
    with open(sim_log, "rb") as f:
        ref = {m.name: dict(m.metadata) for m in make_reader(f).iter_metadata()}
    assert meta == ref
    a = meta["arrc"]
    assert a["controller"] == "arc" and a["seed"] == "0"
    assert a["scenario"] == tracking_arc.scenario
    assert a["controller_params"] == tracking_arc.controller_params
    assert a["version"] == arrc.__version__


def write_foreign(path: pathlib.Path, extra_channel: str | None = None) -> None:
    """A json MCAP from another producer: nested objects, bools, strings, arrays, nulls,
    a field that appears late, messages out of log-time order, a topic without messages."""
    with open(path, "wb") as f:
        w = Writer(f)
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
            w.add_message(channel_id=pose, log_time=t, publish_time=t, data=json.dumps(m).encode(), sequence=0)
        for t, m in [(5, {"state": "idle", "tags": ["x", "y"]}), (6, {"state": "run", "tags": []})]:
            w.add_message(channel_id=status, log_time=t, publish_time=t, data=json.dumps(m).encode(), sequence=0)
        if extra_channel:
            sid2 = w.register_schema(name="pb.Thing", encoding="protobuf", data=b"\x00")
            pb = w.register_channel(topic="/thing", message_encoding=extra_channel, schema_id=sid2)
            w.add_message(channel_id=pb, log_time=1, publish_time=1, data=b"\x08\x01", sequence=0)
        w.add_metadata(name="calibration", data={"gain": "2.5", "unit": "V"})
        w.finish()


def test_foreign_json_mcap(tmp_path) -> None:
    path = tmp_path / "foreign.mcap"
    write_foreign(path)
    got = arrc.read_mcap(str(path))
    assert set(got) == {"/pose", "/status", "/empty"}
    pose = got["/pose"]
    np.testing.assert_array_equal(pose["log_time"], [10, 20, 30])  # log-time order
    np.testing.assert_array_equal(pose["pos.x"], [1.0, 2.0, 3.0])
    np.testing.assert_array_equal(pose["pos.y"], [0.5, math.nan, -1.5])
    assert pose["ok"].dtype == np.bool_ and pose["ok"].tolist() == [False, True, True]
    assert pose["name"] == ["a", "b", "c"]
    np.testing.assert_array_equal(pose["cov"], [[4, 5, 6], [7, math.nan, 9], [1, 2, 3]])
    np.testing.assert_array_equal(pose["late"], [math.nan, 42.0, math.nan])
    assert got["/status"]["state"] == ["idle", "run"]
    assert got["/status"]["tags"] == [["x", "y"], []]
    assert list(got["/empty"]) == ["log_time"] and got["/empty"]["log_time"].shape == (0,)
    # Same values as the official reader.
    ref = official(path)
    for topic in ("/pose", "/status"):
        np.testing.assert_array_equal(got[topic]["log_time"], ref[topic]["log_time"])
    np.testing.assert_array_equal(pose["pos.x"], as_float(ref["/pose"]["pos.x"]))
    np.testing.assert_array_equal(pose["pos.y"], as_float(ref["/pose"]["pos.y"]))
    assert pose["ok"].tolist() == ref["/pose"]["ok"] and pose["name"] == ref["/pose"]["name"]
    assert arrc.read_metadata(path) == {"calibration": {"gain": "2.5", "unit": "V"}}


def test_non_json_channel_is_refused_or_skipped(tmp_path) -> None:
    path = tmp_path / "mixed.mcap"
    write_foreign(path, extra_channel="protobuf")
    with pytest.raises(ValueError) as info:
        arrc.read_mcap(path)
    msg = str(info.value)
    assert "/thing" in msg and "protobuf" in msg and "skip_unsupported" in msg
    got = arrc.read_mcap(path, skip_unsupported=True)
    assert "/thing" not in got and "/pose" in got
    # Not asked for: not refused.
    assert list(arrc.read_mcap(path, topics=["/pose"])) == ["/pose"]


def write_one_topic(path: pathlib.Path, messages: List[Any]) -> None:
    with open(path, "wb") as f:
        w = Writer(f)
        w.start()
        sid = w.register_schema(name="S", encoding="jsonschema", data=b"{}")
        ch = w.register_channel(topic="/t", message_encoding="json", schema_id=sid)
        for i, m in enumerate(messages):
            data = m if isinstance(m, bytes) else json.dumps(m).encode()
            w.add_message(channel_id=ch, log_time=i, publish_time=i, data=data, sequence=i)
        w.finish()


def test_ragged_arrays_are_an_error_naming_the_field(tmp_path) -> None:
    path = tmp_path / "ragged.mcap"
    write_one_topic(path, [{"a": [1, 2]}, {"a": [1, 2, 3]}])
    with pytest.raises(ValueError, match=r"/t.*`a`.*different lengths"):
        arrc.read_mcap(path)


def test_mixed_types_and_scalars(tmp_path) -> None:
    path = tmp_path / "mixed-types.mcap"
    write_one_topic(path, [{"a": 1, "b": True}, {"a": "two"}, 3.5])
    got = arrc.read_mcap(path)["/t"]
    assert got["a"] == [1, "two", None]  # a field whose type changes: Python objects
    np.testing.assert_array_equal(got["b"], [1.0, math.nan, math.nan])  # bool with gaps
    np.testing.assert_array_equal(got["value"], [math.nan, math.nan, 3.5])  # non-object message


def test_invalid_json_message(tmp_path) -> None:
    path = tmp_path / "bad-json.mcap"
    write_one_topic(path, [{"a": 1}, b"{not json"])
    with pytest.raises(ValueError, match=r"/t.*message 1.*not valid JSON"):
        arrc.read_mcap(path)


def test_not_mcap_truncated_missing(tmp_path, sim_log) -> None:
    text = tmp_path / "notes.txt"
    text.write_text("hello, not an mcap file\n")
    with pytest.raises(ValueError, match="notes.txt.*not a readable MCAP"):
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
