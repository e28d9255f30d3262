#!/usr/bin/env bash
# Wall time of the paper's evaluation on the grid backend (docs/paper-evaluation.md):
# `afada experiment paper` (360 trials; the target is well under a minute), the same
# with both detections side by side (720), and the sensitivity map over move time x
# heartbeat timeout x q with both detections on today's and the revisited fields
# (14,400 trials). Prints one Markdown row per command: trials, wall seconds (the
# process, /usr/bin/time) and trials per second.
# Usage: bench/paper_experiment.sh [JOBS]   (default 2; AFADA_BIN=path for another build)
set -euo pipefail
cd "$(dirname "$0")/.."
jobs="${1:-2}"
afada="${AFADA_BIN:-build/release/bin/afada}"
[ -x "$afada" ] || bash scripts/setup.sh release >/dev/null
tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT
echo "| command | trials | wall s | trials per s |"
echo "|---|---|---|---|"
run() {
  local name="$1"
  shift
  local start end trials
  start="$(date +%s.%N)"
  "$afada" experiment "$@" --jobs "$jobs" -q --out "$tmp/$name"
  end="$(date +%s.%N)"
  trials="$(($(wc -l <"$tmp/$name/trials.csv") - 1))"
  awk -v c="afada experiment $*" -v n="$trials" -v s="$start" -v e="$end" \
    'BEGIN { printf "| `%s` | %d | %.2f | %.0f |\n", c, n, e - s, n / (e - s) }'
}
run paper paper
run both paper --suspect-after 0,2.5
run sensitivity sensitivity --fields simple-loop,two-bridge,two-loop,simple-loop-revisited,two-bridge-revisited \
  --suspect-after 0,2.5
