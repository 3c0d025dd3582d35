"""One parameter surface: for every controller class, the keywords of its stub signature,
``defaults()`` (+ ``loop_defaults()``), the class and ``simulate(**overrides)`` are the same set."""

from __future__ import annotations

import ast
import pathlib

import numpy as np
import pytest

import arrc

# class -> (simulate controller name, a scenario running that form, duration)
CLASSES = {
    "ARC": ("arc", "tracking"),
    "ARRC": ("arrc", "tracking"),
    "DTRC": ("dtrc", "regulation"),
    "PID": ("pid", "tracking"),
    "FirstOrderARC": ("arc", "first-order"),
    "FirstOrderARRC": ("arrc", "first-order"),
}
DURATION = 0.002


def stub_keywords() -> dict[str, set[str]]:
    """The keyword-only parameters of each class's ``__init__`` in the installed _arrc.pyi."""
    stub = pathlib.Path(arrc.__file__).parent / "_arrc.pyi"
    # compile(), not only ast.parse(): it refuses a keyword listed twice.
    compile(stub.read_text(), str(stub), "exec")
    tree = ast.parse(stub.read_text())
    out = {}
    for node in tree.body:
        if isinstance(node, ast.ClassDef) and node.name in CLASSES:
            init = next(f for f in node.body if isinstance(f, ast.FunctionDef) and f.name == "__init__")
            assert not init.args.args[1:] and init.args.vararg is None, node.name
            names = [a.arg for a in init.args.kwonlyargs]
            assert len(names) == len(set(names)), (node.name, names)
            out[node.name] = set(names)
    return out


STUBS = stub_keywords()


@pytest.mark.parametrize("name", CLASSES)
def test_stub_defaults_and_loop_arguments_agree(name) -> None:
    cls = getattr(arrc, name)
    settings, loop = set(cls.defaults()), set(cls.loop_defaults())
    assert settings and not (settings & loop), (settings & loop)
    assert STUBS[name] == settings | loop
    c = cls()
    assert set(c.params) == settings | loop
    assert {k: v for k, v in c.params.items() if k in settings} == cls.defaults()
    assert c.params == cls(**c.params).params


def without_controller_tables(scenario: str, controller: str, tmp_path) -> pathlib.Path:
    """The preset as a file without its [controller.*] tables (the first-order preset sets its
    own), so that the controllers run on their defaults."""
    text = arrc.simulate(scenario, controller, duration=DURATION).scenario
    cut = text.find("[controller.")
    path = tmp_path / f"{scenario}.toml"
    path.write_text(text if cut < 0 else text[:cut])
    return path


@pytest.mark.parametrize("name", CLASSES)
def test_every_default_is_accepted_by_the_class_and_simulate(name, tmp_path) -> None:
    cls = getattr(arrc, name)
    controller, scenario = CLASSES[name]
    scenario = without_controller_tables(scenario, controller, tmp_path)
    base = arrc.simulate(scenario, controller, duration=DURATION)
    for key, value in cls.defaults().items():
        c = cls(**{key: value})
        assert c.params[key] == value, key
        r = arrc.simulate(scenario, controller, duration=DURATION, **{key: value})
        np.testing.assert_array_equal(r.u, base.u, err_msg=key)
    for key, value in cls.loop_defaults().items():
        cls(**{key: value})


@pytest.mark.parametrize("name", CLASSES)
def test_a_key_not_in_defaults_is_refused_by_both(name) -> None:
    cls = getattr(arrc, name)
    controller, scenario = CLASSES[name]
    known = set(cls.defaults()) | set(cls.loop_defaults())
    others = {k for other in CLASSES for k in getattr(arrc, other).defaults()} - known
    for key in sorted(others | {"bogus_key"}):
        with pytest.raises(TypeError, match=key):
            cls(**{key: 1.0})
        with pytest.raises(ValueError, match=key):
            arrc.simulate(scenario, controller, duration=DURATION, **{key: 1.0})


def test_simulate_runs_the_class() -> None:
    """simulate's controller and the class built with the same keywords step alike."""
    r = arrc.simulate("tracking", "arc", duration=0.05, k=30.0, gamma=[10.0, 10.0, 10.0, 0.0])
    c = arrc.ARC(k=30.0, gamma=[10.0, 10.0, 10.0, 0.0])
    out = c.step_array(r.t, r.y, r.v, r.y_d, r.v_d, r.a_d)
    np.testing.assert_array_equal(out["u"], r.u)
    np.testing.assert_array_equal(out["theta_hat"], r.theta_hat)
