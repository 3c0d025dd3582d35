"""The MCAP log of an X-Y run (``arrc.simulate("circle", ...).to_mcap``): both axes under their
names and the contour, read by the official ``mcap`` package and its protobuf decoder, by
``arrc.read_mcap``, and the same bytes as ``arrc-sim run --out``."""

from __future__ import annotations

import pathlib
import shutil
import subprocess
from typing import Any, Dict, List

import numpy as np
import pytest

import arrc

mcap_reader = pytest.importorskip("mcap.reader")

EXAMPLE = pathlib.Path(__file__).resolve().parents[2] / "arrc-sim/examples/scenarios/circle-cw.toml"


@pytest.fixture(scope="module")
def circle() -> Any:
    return arrc.simulate("circle", "arrc-q", duration=0.5, seed=3)


@pytest.fixture(scope="module")
def circle_log(tmp_path_factory, circle) -> pathlib.Path:
    path = tmp_path_factory.mktemp("xy-log") / "circle.mcap"
    circle.to_mcap(path)
    return path


def decoded(path: pathlib.Path) -> Dict[str, Dict[str, List[Any]]]:
    """Every field of every message per topic, by mcap + mcap-protobuf-support (CRCs checked)."""
    decoder = pytest.importorskip("mcap_protobuf.decoder")
    out: Dict[str, Dict[str, List[Any]]] = {}
    with open(path, "rb") as f:
        reader = mcap_reader.make_reader(
            f, validate_crcs=True, decoder_factories=[decoder.DecoderFactory()]
        )
        for schema, channel, message, msg in reader.iter_decoded_messages(log_time_order=True):
            topic = out.setdefault(channel.topic, {"log_time": [], "schema": [schema.name]})
            topic["log_time"].append(message.log_time)
            for field in msg.DESCRIPTOR.fields:
                value = getattr(msg, field.name)
                topic.setdefault(field.name, []).append(
                    value if isinstance(value, float) else list(value)
                )
    return out


def test_the_official_reader_decodes_both_axes_and_the_contour(circle_log, circle) -> None:
    r = circle
    logs = decoded(circle_log)
    assert set(logs) == {"/x/loop", "/y/loop", "/contour"}
    assert logs["/x/loop"]["schema"] == ["arrc.x.Loop"]
    assert logs["/y/loop"]["schema"] == ["arrc.y.Loop"]
    assert logs["/contour"]["schema"] == ["arrc.Contour"]
    times = np.round(r.t * 1e9).astype(np.int64)
    for topic in logs.values():
        np.testing.assert_array_equal(topic["log_time"], times)
    # The arrays of simulate(), bit for bit (f64 is the default precision).
    for axis in ("x", "y"):
        loop = logs[f"/{axis}/loop"]
        np.testing.assert_array_equal(loop["x1"], getattr(r, axis), err_msg=axis)
        np.testing.assert_array_equal(loop["y_d"], getattr(r, f"{axis}_d"), err_msg=axis)
        np.testing.assert_array_equal(loop["u"], getattr(r, f"u_{axis}"), err_msg=axis)
        np.testing.assert_array_equal(loop["e1"], getattr(r, f"e_{axis}"), err_msg=axis)
        np.testing.assert_array_equal(loop["phi_hat"], r.axes[axis]["phi_hat"], err_msg=axis)
        for name, values in r.axes[axis].items():
            if name != "t":
                np.testing.assert_array_equal(loop[name], values, err_msg=f"{axis}.{name}")
    contour = logs["/contour"]
    for name in ("x_tool", "y_tool", "contour_error", "phase", "eps_hat"):
        np.testing.assert_array_equal(contour[name], getattr(r, name), err_msg=name)
    # Desired and true positions in one message: the path, x against y.
    np.testing.assert_array_equal(contour["x_d"], r.x_d)
    np.testing.assert_array_equal(contour["y_d"], r.y_d)
    assert np.allclose(np.hypot(contour["x_tool"], contour["y_tool"]), 0.01, atol=1e-4)


def test_read_mcap_gives_per_axis_arrays_and_the_contour_error(circle_log, circle) -> None:
    logs = arrc.read_mcap(circle_log)
    assert set(logs) == {"/x/loop", "/y/loop", "/contour"}
    np.testing.assert_array_equal(logs["/contour"]["contour_error"], circle.contour_error)
    np.testing.assert_array_equal(logs["/x/loop"]["x1"], circle.x)
    np.testing.assert_array_equal(logs["/y/loop"]["x1"], circle.y)
    np.testing.assert_array_equal(logs["/y/loop"]["u"], circle.u_y)
    assert logs["/x/loop"]["phi_hat"].shape == (len(circle.t), 1)
    meta = arrc.read_metadata(circle_log)["arrc"]
    assert meta["stage"] == "xy"
    assert meta["controller"] == meta["controller_x"] == meta["controller_y"] == "arrc-q"
    assert meta["cross_coupled"] == "false" and meta["seed"] == "3"
    assert "[contour]" in meta["scenario"]


def test_equal_seeds_give_equal_bytes_and_the_cli_writes_the_same(
    tmp_path, circle_log, arrc_sim_bin
) -> None:
    again = tmp_path / "again.mcap"
    arrc.simulate("circle", "arrc-q", duration=0.5, seed=3).to_mcap(again)
    assert again.read_bytes() == circle_log.read_bytes()
    cli = tmp_path / "cli.mcap"
    subprocess.run(
        [arrc_sim_bin, "run", "--scenario", "circle", "--controller", "arrc-q",
         "--duration", "0.5", "--seed", "3", "--out", str(cli)],
        check=True, capture_output=True, timeout=300,
    )
    assert cli.read_bytes() == circle_log.read_bytes()
    other = tmp_path / "other.mcap"
    arrc.simulate("circle", "arrc-q", duration=0.5, seed=4).to_mcap(other)
    assert other.read_bytes() != circle_log.read_bytes()


def test_cross_coupled_options_keep_every_and_a_fault_topic(tmp_path) -> None:
    r = arrc.simulate("circle", "pid-cc", duration=0.2, keep_every=10)
    path = tmp_path / "cc.mcap"
    r.to_mcap(path, compression="lz4", precision="f32")
    logs = arrc.read_mcap(path)
    assert len(logs["/contour"]["log_time"]) == len(r.t) == 200
    np.testing.assert_array_equal(logs["/contour"]["eps_hat"], r.eps_hat.astype(np.float32))
    assert arrc.read_metadata(path)["arrc"]["controller"] == "pid-cc"
    with pytest.raises(ValueError, match="compression"):
        r.to_mcap(tmp_path / "x.mcap", compression="gzip")
    with pytest.raises(TypeError, match="path"):
        r.to_mcap(3)
    assert not (tmp_path / "x.mcap").exists()
    # A fault on the Y axis of the example scenario: /y/fault, no /x/fault.
    f = arrc.simulate(str(EXAMPLE), "arc", duration=3.5)
    f.to_mcap(tmp_path / "faults.mcap")
    logs = arrc.read_mcap(tmp_path / "faults.mcap")
    assert set(logs) == {"/x/loop", "/y/loop", "/y/fault", "/contour"}
    np.testing.assert_array_equal(logs["/y/fault"]["encoder_glitch"], [0, 0, 1, 1, 0])


def test_to_mcap_never_replaces_the_runs_own_x_y_scenario(tmp_path) -> None:
    scenario = tmp_path / "mine.toml"
    shutil.copy(EXAMPLE, scenario)
    before = scenario.read_bytes()
    r = arrc.simulate(scenario, "pid", duration=0.05)
    with pytest.raises(arrc.LogError, match="protected"):
        r.to_mcap(scenario)
    with pytest.raises(arrc.LogError):
        r.to_mcap(tmp_path)
    assert scenario.read_bytes() == before
    assert sorted(p.name for p in tmp_path.iterdir()) == ["mine.toml"]
