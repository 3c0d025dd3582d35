#!/bin/sh
# The sweeps and figures of docs/sweeps.md: 42 + 300 runs, about 6 s of CPU once built
# (docs/sweeps.md has the times of each).
# Needs python3 with matplotlib (e.g. python3 -m venv .venv && .venv/bin/pip install matplotlib,
# then PYTHON=.venv/bin/python sh docs/sweeps/make.sh).
set -eu
cd "$(dirname "$0")/../.."
if ! "${PYTHON:-python3}" -c 'import matplotlib' 2>/dev/null; then
    echo "docs/sweeps/make.sh: ${PYTHON:-python3} has no matplotlib; install it (see above) and" \
        "run PYTHON=.venv/bin/python sh docs/sweeps/make.sh" >&2
    exit 1
fi
mkdir -p out/sweeps
for s in gain_study mc_arc mc_arrc mc_arrc_q; do
    cargo run -q --release -p arrc-sim -- sweep "docs/sweeps/$s.toml" --out "out/sweeps/$s.csv"
done
"${PYTHON:-python3}" docs/sweeps/plot.py out/sweeps docs/figures
