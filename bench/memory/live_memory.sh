#!/usr/bin/env bash
# The resident memory of a `dynzone live` session over time: the session runs for DURATION seconds
# on an in-process LCM bus where nobody publishes skeletons (the robot is held for "human unknown",
# the supervisor, plant and recorder run at the full rate), and its VmRSS is read every STEP
# seconds. Prints "t_s rss_kB" rows and the growth per minute between the first and the last third
# of the run. Not part of the test suite (it takes DURATION seconds); bench/README.md has figures.
#   bench/memory/live_memory.sh [DYNZONE_BINARY] [DURATION_S] [STEP_S]
set -euo pipefail
binary=${1:-build/dynzone}
duration=${2:-300}
step=${3:-10}
out=$(mktemp -d /tmp/dynzone_live_memory.XXXXXX)
trap 'rm -rf "$out"' EXIT
"$binary" live --lcm-url memq:// --telemetry off --duration "$duration" --no-plots --out "$out/out" \
  >"$out/live.out" 2>"$out/live.err" &
pid=$!
echo "# $binary live, ${duration} s, VmRSS every ${step} s"
echo "t_s rss_kB"
rows=()
t=0
while kill -0 "$pid" 2>/dev/null; do
  rss=$(awk '/^VmRSS:/ {print $2}' "/proc/$pid/status" 2>/dev/null || true)
  if [ -n "$rss" ]; then
    echo "$t $rss"
    rows+=("$t $rss")
  fi
  sleep "$step"
  t=$((t + step))
done
wait "$pid" || { echo "dynzone live failed:" >&2; cat "$out/live.err" >&2; exit 1; }
n=${#rows[@]}
if [ "$n" -ge 6 ]; then
  first=${rows[$((n / 3))]}
  last=${rows[$((n - 1))]}
  awk -v a="$first" -v b="$last" 'BEGIN { split(a, x, " "); split(b, y, " ");
    printf "growth from t = %d s to %d s: %.1f kB per minute (%.1f MB per hour)\n", x[1], y[1],
           60 * (y[2] - x[2]) / (y[1] - x[1]), 3.6 * (y[2] - x[2]) / (y[1] - x[1]) }'
fi
grep -E "^cycles:|series|control.csv" "$out/live.out" | head -3 || true
