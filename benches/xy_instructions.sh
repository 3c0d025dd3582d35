#!/bin/sh
# Instructions per simulated second of the X-Y loop (`circle`) against the single-axis loop on
# its X axis's motion (benches/scenarios/circle-x.toml), per plant integrator and controller,
# counted by callgrind through the CLI (benches/README.md § The X-Y loop).
#
#   sh benches/xy_instructions.sh [path/to/arrc-sim]     (default target/release/arrc-sim)
#
# Prints, per case: the first simulated second (a 1 s run less a 1 ms run: what one criterion
# iteration runs, smooth start included) and the steady state (a 6 s run less a 1 s run, per
# second), each as single, circle and circle / single. Counts do not move with machine load.
set -eu
B=${1:-target/release/arrc-sim}
ir() {
    valgrind --tool=callgrind --callgrind-out-file=/dev/null "$B" run "$@" 2>&1 >/dev/null |
        sed -n 's/.*I *refs: *//p' | tr -d ,
}
ratio() { awk -v a="$1" -v b="$2" 'BEGIN { printf "%.3f", a / b }'; }
echo "integrator controller first:single first:circle first:ratio steady:single steady:circle steady:ratio"
for I in rk4x4 adaptive; do
    for C in arc arrc-q pid; do
        s0=$(ir --scenario benches/scenarios/circle-x.toml --controller $C --set plant.integrator=$I --duration 0.001)
        s1=$(ir --scenario benches/scenarios/circle-x.toml --controller $C --set plant.integrator=$I --duration 1)
        s6=$(ir --scenario benches/scenarios/circle-x.toml --controller $C --set plant.integrator=$I --duration 6)
        c0=$(ir --scenario circle --controller $C --set x.plant.integrator=$I --set y.plant.integrator=$I --duration 0.001)
        c1=$(ir --scenario circle --controller $C --set x.plant.integrator=$I --set y.plant.integrator=$I --duration 1)
        c6=$(ir --scenario circle --controller $C --set x.plant.integrator=$I --set y.plant.integrator=$I --duration 6)
        a=$((s1 - s0)); b=$((c1 - c0)); c=$(((s6 - s1) / 5)); d=$(((c6 - c1) / 5))
        echo "$I $C $a $b $(ratio $b $a) $c $d $(ratio $d $c)"
    done
done
