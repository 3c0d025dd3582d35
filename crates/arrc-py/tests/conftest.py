"""Shared fixtures. The suite tests the INSTALLED module: run it from outside the source tree,
e.g. ``cd /tmp && python -m pytest /path/to/crates/arrc-py/tests``."""

from __future__ import annotations

import os
import pathlib
import sysconfig

import pytest

import arrc

HERE = pathlib.Path(__file__).resolve().parent
SOURCE = HERE.parent  # crates/arrc-py


def pytest_report_header(config: pytest.Config) -> str:
    return f"arrc {arrc.__version__} from {arrc.__file__}"


def assert_installed() -> None:
    """`import arrc` must resolve to the installed package (site-packages), not python/arrc."""
    path = pathlib.Path(arrc.__file__).resolve()
    assert SOURCE not in path.parents, f"arrc imported from the source tree: {path}"
    site = {pathlib.Path(sysconfig.get_paths()[k]).resolve() for k in ("purelib", "platlib")}
    assert any(s in path.parents for s in site), f"arrc not in site-packages: {path} ({site})"


@pytest.fixture(scope="session", autouse=True)
def _check_installed() -> None:
    assert_installed()


@pytest.fixture(scope="session")
def arrc_sim_bin() -> str:
    """The lead's CLI binary, from ARRC_SIM_BIN. Missing is a failure, not a skip: the
    comparison with the CLI is part of what this suite must show."""
    path = os.environ.get("ARRC_SIM_BIN")
    if not path:
        pytest.fail("ARRC_SIM_BIN is not set: point it at the arrc-sim binary (target/release/arrc-sim)")
    if not os.access(path, os.X_OK):
        pytest.fail(f"ARRC_SIM_BIN={path!r} is not an executable file")
    return path


@pytest.fixture(scope="session")
def tracking_arc() -> arrc.SimResult:
    """A short ARC tracking run shared by several tests."""
    return arrc.simulate("tracking", "arc", seed=0, duration=0.5)
