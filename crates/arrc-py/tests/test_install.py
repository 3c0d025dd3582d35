"""The package under test is the installed one, with its typing files and metadata."""

import importlib.metadata
import pathlib

import arrc
from conftest import assert_installed


def test_imported_from_site_packages() -> None:
    assert_installed()


def test_version_matches_distribution() -> None:
    assert arrc.__version__ == importlib.metadata.version("arrc")


def test_typing_files_installed() -> None:
    pkg = pathlib.Path(arrc.__file__).parent
    assert (pkg / "py.typed").is_file()
    assert (pkg / "_arrc.pyi").is_file()


def test_public_names() -> None:
    for name in arrc.__all__:
        assert hasattr(arrc, name), name
    assert "tracking" in arrc.presets() and "regulation" in arrc.presets()
