#!/usr/bin/env bash
# Peak memory of long logged CLI runs: the run streams every sample to its MCAP log and keeps no
# trace, so the peak RSS must not grow with the duration (issue: <= 150 MB for 600 s).
#
# Usage: bash benches/scripts/log_rss.sh [--write] [DURATIONS...]   (default: 10 60 600 s)
#   --write: also write the table to docs/measured/rss.md (the figure the README cites).
# Prints: duration, wall time, peak RSS, log size and bytes per sample, for each duration.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
cd "$root"
write=0
if [ "${1:-}" = --write ]; then write=1; shift; fi
cargo build --release -q -p arrc-sim --bin arrc-sim
bin="$root/target/release/arrc-sim"
dir="$(mktemp -d)"
trap 'rm -rf "$dir"' EXIT
md="$dir/table.md"
load="$(cut -d' ' -f1-3 /proc/loadavg)"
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
    awk -v d="$dur" -v w="$wall" -v r="$rss_kb" -v s="$size" -v n="$samples" \
      'BEGIN { printf "| %s | %.2f | %.1f | %.1f | %.1f |\n", d, w, r / 1024, s / 1e6, s / n }' >> "$md"
    rm -f "$log"
  done
done
if [ "$write" = 1 ]; then
  out="$root/docs/measured/rss.md"
  {
    echo "# Memory of long logged runs"
    echo
    echo "Written by \`bash benches/scripts/log_rss.sh --write\`: \`arrc-sim run --scenario tracking"
    echo "--controller arc --duration D --out run.mcap\` (release build), peak RSS and wall time from"
    echo "\`/usr/bin/time\`. The run streams its samples to the metrics and the log and keeps no trace,"
    echo "so the peak RSS does not grow with D. Load average before the runs: $load"
    echo "(the wall times depend on it, the log sizes do not)."
    echo
    echo "| duration (s) | wall (s) | peak RSS (MB) | log (MB) | B/sample |"
    echo "|---:|---:|---:|---:|---:|"
    cat "$md"
  } > "$out"
  echo "wrote $out"
fi
