#!/usr/bin/env bash
# Peak memory of long logged CLI runs: the run streams every sample to its MCAP log and keeps no
# trace, so the peak RSS must not grow with the duration (issue: <= 150 MB for 600 s).
#
# Usage: bash benches/scripts/log_rss.sh [DURATIONS...]   (default: 10 60 600 s)
# Prints: duration, wall time, peak RSS, log size and bytes per sample, for each duration.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
cd "$root"
cargo build --release -q -p arrc-sim --bin arrc-sim
bin="$root/target/release/arrc-sim"
dir="$(mktemp -d)"
trap 'rm -rf "$dir"' EXIT
printf "%10s %10s %14s %14s %12s\n" "duration_s" "wall_s" "peak_rss_MB" "log_MB" "B/sample"
for d in "${@:-10 60 600}"; do
  for dur in $d; do
    log="$dir/run-$dur.mcap"
    /usr/bin/time -f "%e %M" -o "$dir/time" "$bin" run --scenario tracking --controller arc \
      --duration "$dur" --out "$log" > /dev/null
    read -r wall rss_kb < "$dir/time"
    size=$(stat -c %s "$log")
    samples=$(( dur * 10000 ))
    awk -v d="$dur" -v w="$wall" -v r="$rss_kb" -v s="$size" -v n="$samples" \
      'BEGIN { printf "%10s %10.2f %14.1f %14.1f %12.1f\n", d, w, r / 1024, s / 1e6, s / n }'
    rm -f "$log"
  done
done
