#!/bin/sh
# Instructions per simulated second of the X-Y loop (`circle`) against the single-axis loop on
# its X axis's motion (benches/scenarios/circle-x.toml), per plant integrator and controller,
# counted by callgrind through the CLI (benches/README.md § The X-Y loop).
#
#   sh benches/xy_instructions.sh [path/to/arrc-sim]       (default target/release/arrc-sim)
#   LOG=1 sh benches/xy_instructions.sh [path/to/arrc-sim]  (the runs with their MCAP log)
#
# Prints, per case: the first simulated second (a 1 s run less a 1 ms run: what one criterion
# iteration runs, smooth start included) and, without LOG, the steady state (a 6 s run less a
# 1 s run, per second), each as single, circle and circle / single. With LOG=1 every run also
# writes its log (`--out`, both threads counted) and only the first second is printed. Counts
# do not move with machine load.
set -eu
B=${1:-target/release/arrc-sim}
LOG=${LOG:-}
OUT=$(mktemp -d)
trap 'rm -rf "$OUT"' EXIT
ir() {
    if [ -n "$LOG" ]; then set -- "$@" --out "$OUT/run.mcap"; fi
    valgrind --tool=callgrind --callgrind-out-file=/dev/null "$B" run "$@" 2>&1 >/dev/null |
        sed -n 's/.*I *refs: *//p' | tr -d ,
}
ratio() { awk -v a="$1" -v b="$2" 'BEGIN { printf "%.3f", a / b }'; }
if [ -n "$LOG" ]; then
    echo "integrator controller first:single+log first:circle+log first:ratio"
else
    echo "integrator controller first:single first:circle first:ratio steady:single steady:circle steady:ratio"
fi
for I in rk4x4 adaptive; do
    for C in arc arrc-q pid; do
        S="--scenario benches/scenarios/circle-x.toml --controller $C --set plant.integrator=$I"
        X="--scenario circle --controller $C --set x.plant.integrator=$I --set y.plant.integrator=$I"
        # shellcheck disable=SC2086 # the option lists split on purpose
        s0=$(ir $S --duration 0.001); s1=$(ir $S --duration 1)
        # shellcheck disable=SC2086
        c0=$(ir $X --duration 0.001); c1=$(ir $X --duration 1)
        a=$((s1 - s0)); b=$((c1 - c0))
        if [ -n "$LOG" ]; then
            echo "$I $C $a $b $(ratio $b $a)"
            continue
        fi
        # shellcheck disable=SC2086
        s6=$(ir $S --duration 6); c6=$(ir $X --duration 6)
        c=$(((s6 - s1) / 5)); d=$(((c6 - c1) / 5))
        echo "$I $C $a $b $(ratio $b $a) $c $d $(ratio $d $c)"
    done
done
