"""The examples of docs/python-sweeps.md: every ```python block, in order, in one namespace
(the ```py blocks need Ray or a real cluster and are not run)."""

from __future__ import annotations

import pathlib
import re

import pytest

DOC = pathlib.Path(__file__).resolve().parents[3] / "docs" / "python-sweeps.md"


def blocks() -> list[str]:
    return re.findall(r"^```python\n(.*?)^```", DOC.read_text(), flags=re.M | re.S)


def test_the_page_has_examples() -> None:
    assert len(blocks()) >= 5


def test_sweep_docs_run() -> None:
    pytest.importorskip("pandas")
    pytest.importorskip("distributed")
    namespace: dict = {"__name__": "docs_python_sweeps"}
    for i, code in enumerate(blocks()):
        exec(compile(code, f"{DOC.name} block {i}", "exec"), namespace)  # noqa: S102
    assert len(namespace["gains"]) == 8 and len(namespace["mc"]) == 8
