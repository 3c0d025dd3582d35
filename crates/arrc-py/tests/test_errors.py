"""The exception hierarchy of ``arrc.errors``: each refusal raises its class, and every class is
still the built-in exception that callers caught before (``ValueError``, ``OSError``)."""

from __future__ import annotations

import pathlib

import pytest

import arrc


def test_the_hierarchy() -> None:
    assert issubclass(arrc.ArrcError, ValueError)
    for cls in (arrc.ParameterError, arrc.ScenarioError, arrc.LogError):
        assert issubclass(cls, arrc.ArrcError)
    assert issubclass(arrc.LogError, OSError)
    assert issubclass(arrc.CorruptLogError, arrc.LogError)
    assert arrc.errors.ParameterError is arrc.ParameterError


@pytest.mark.parametrize(
    "call, cls, words",
    [
        (lambda: arrc.ARC(k=-1.0), arrc.ParameterError, ["`k`"]),
        (lambda: arrc.simulate("tracking", "arc", duration=0.01, gamma=[1.0, 2.0]),
         arrc.ParameterError, ["controller.arc.gamma"]),
        (lambda: arrc.simulate("tracking", "arc", duration=0.01, plant__mass=-1.0),
         arrc.ScenarioError, ["plant.mass"]),
        (lambda: arrc.simulate("tracking", "arc", duration=0.01, nonsense=1.0),
         arrc.ScenarioError, ["nonsense"]),
        (lambda: arrc.simulate("tracking", "nope"), arrc.ParameterError, ["nope"]),
    ],
)
def test_refusals_raise_their_class(call, cls, words) -> None:
    with pytest.raises(cls) as e:
        call()
    assert all(w in str(e.value) for w in words), str(e.value)


def test_a_corrupt_log_is_a_corrupt_log_error(tmp_path: pathlib.Path) -> None:
    log = tmp_path / "r.mcap"
    arrc.simulate("tracking", "pid", duration=0.01).to_mcap(log)
    data = bytearray(log.read_bytes())
    data[len(data) // 2] ^= 0xFF
    bad = tmp_path / "bad.mcap"
    bad.write_bytes(bytes(data[: len(data) - 7]))
    with pytest.raises(arrc.CorruptLogError):
        arrc.read_mcap(bad)
    with pytest.raises(FileNotFoundError):
        arrc.read_mcap(tmp_path / "missing.mcap")
