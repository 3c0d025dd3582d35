#!/bin/sh
# The plant integrators side by side through the CLI (benches/README.md § Plant integrators):
# the `tracking` loop under `plant.integrator = rk4x4` and `adaptive`, run alternately ROUNDS
# times each (default 9, the order swapped every round), for ARC and PID, without a log
# (SECONDS_UNLOGGED simulated, default 50) and with the MCAP log (`--out`, SECONDS_LOGGED,
# default 10). Prints, per case, the fastest wall time of each (the minimum is the least
# disturbed by other load on a shared machine), their ratio, and the median of the rounds'
# ratios; `uptime` before and after. Wall times include the process's start (a few ms).
#
#   sh benches/integrator_speedup.sh [ROUNDS]
set -eu
cd "$(dirname "$0")/.."
cargo build -q --release -p arrc-sim
B=target/release/arrc-sim
OUT=$(mktemp -d)
trap 'rm -rf "$OUT"' EXIT
ROUNDS=${1:-9}
SECONDS_UNLOGGED=${SECONDS_UNLOGGED:-50}
SECONDS_LOGGED=${SECONDS_LOGGED:-10}

# Wall time in ms of one run: `wall INTEGRATOR CONTROLLER SECONDS [--out FILE]`.
wall() {
    i=$1 c=$2 d=$3
    shift 3
    t0=$(date +%s%N)
    "$B" run --scenario tracking --controller "$c" --duration "$d" \
        --set plant.integrator="$i" "$@" >/dev/null
    echo $((($(date +%s%N) - t0) / 1000000))
}

uptime
echo "case rounds rk4x4:best_ms adaptive:best_ms best_ratio median_ratio"
for log in no-log log; do
    for c in arc pid; do
        : >"$OUT/ratios"
        best_r=999999 best_a=999999
        for k in $(seq "$ROUNDS"); do
            if [ "$log" = log ]; then
                set -- "$SECONDS_LOGGED" --out "$OUT/run.mcap"
            else
                set -- "$SECONDS_UNLOGGED"
            fi
            if [ $((k % 2)) = 1 ]; then
                r=$(wall rk4x4 "$c" "$@"); a=$(wall adaptive "$c" "$@")
            else
                a=$(wall adaptive "$c" "$@"); r=$(wall rk4x4 "$c" "$@")
            fi
            [ "$r" -lt "$best_r" ] && best_r=$r
            [ "$a" -lt "$best_a" ] && best_a=$a
            awk -v r="$r" -v a="$a" 'BEGIN { printf "%.4f\n", r / a }' >>"$OUT/ratios"
        done
        median=$(sort -n "$OUT/ratios" | awk '{ v[NR] = $1 } END { print v[int((NR + 1) / 2)] }')
        best=$(awk -v r="$best_r" -v a="$best_a" 'BEGIN { printf "%.2f", r / a }')
        echo "$c/$log $ROUNDS $best_r $best_a $best ${median%??}"
    done
done
uptime
