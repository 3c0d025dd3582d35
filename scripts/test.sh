#!/usr/bin/env bash
# Every test of the project: the Rust workspace (unit, integration and doc tests), then the Python
# module built by maturin, installed into a fresh virtual environment and tested by pytest
# against the installed copy (not the source folder).
#
# Usage: bash scripts/test.sh        (from anywhere; needs cargo and python3 >= 3.9)
# Env:   ARRC_VENV  virtual environment to (re)use, default target/test-venv
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$root"

echo "== Rust: cargo test --workspace"
cargo test --workspace

echo "== Python: build and install crates/arrc-py into a fresh venv"
venv="${ARRC_VENV:-$root/target/test-venv}"
rm -rf "$venv"
python3 -m venv "$venv"
"$venv/bin/python" -m pip install --quiet --disable-pip-version-check "$root/crates/arrc-py[test,plot]"

echo "== Python: pytest against the installed module"
cargo build --release -p arrc-sim --bin arrc-sim
export ARRC_SIM_BIN="$root/target/release/arrc-sim"
# Run from a neutral folder so that `import arrc` resolves to site-packages.
cd "$(mktemp -d)"
"$venv/bin/python" -m pytest -q -p no:cacheprovider "$root/crates/arrc-py/tests"
