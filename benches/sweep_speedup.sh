#!/bin/sh
# The 32-run sweep of benches/sweep.rs (group sweep32) through the CLI: --jobs 1 and --jobs 2
# alternately, ROUNDS times each (default 7), and the ratio of the fastest wall times (the
# minimum is the least disturbed by other load on a shared machine). Prints `uptime` before and
# after. Usage: sh benches/sweep_speedup.sh [ROUNDS]
set -eu
cd "$(dirname "$0")/.."
cargo build -q --release -p arrc-sim
B=target/release/arrc-sim
SWEEP=$(mktemp --suffix=.toml)
trap 'rm -f "$SWEEP"' EXIT
cat > "$SWEEP" <<'TOML'
scenario = "noise"
controller = "arc"
duration_s = 0.5
seeds = 8
[grid]
k = [10.0, 25.0, 40.0, 55.0]
TOML
uptime
best1=999; best2=999
for _ in $(seq "${1:-7}"); do
    for j in 1 2; do
        t0=$(date +%s.%N)
        "$B" sweep "$SWEEP" --jobs "$j" --out /dev/null 2>/dev/null
        t=$(echo "$(date +%s.%N) - $t0" | bc)
        if [ "$j" = 1 ]; then
            best1=$(echo "if ($t < $best1) $t else $best1" | bc)
        else
            best2=$(echo "if ($t < $best2) $t else $best2" | bc)
        fi
    done
done
echo "32 runs of 0.5 s: jobs 1 ${best1} s, jobs 2 ${best2} s (fastest of ${1:-7}), speed-up $(echo "scale=2; $best1 / $best2" | bc)x"
uptime
