#!/usr/bin/env bash
# The multi-robot table of the README: random-32-32-10 and room-32-32-4 with 20, 50
# and 100 agents from their random-1 .scen files, single- and multi-step
# reservation, one seed. Prints a Markdown table (success, makespan, sum of steps,
# deadlocks, stalls, no-progress vehicles, collisions, messages per move, wall time).
# Usage: scripts/mapf_table.sh [SEED]   (builds the release preset if needed)
set -euo pipefail
cd "$(dirname "$0")/.."
seed="${1:-1}"
[ -x build/release/bin/afada ] || bash scripts/setup.sh release >/dev/null
tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT
echo "| map | agents | reservation | done | makespan (s) | sum of steps | deadlocks | stalled | no_progress | collisions | messages / move | wall (s) |"
echo "|---|---|---|---|---|---|---|---|---|---|---|---|"
for map in random-32-32-10 room-32-32-4; do
  for agents in 20 50 100; do
    for style in single multi; do
      f="$tmp/$map-$agents-$style.yaml"
      cat >"$f" <<YAML
name: $map-$agents-$style
map: $PWD/networks/$map.map
seed: $seed
backend: grid
duration_s: 1800
protocol: {reservation: $style}
scen: {file: $PWD/networks/$map-random-1.scen, agents: $agents}
YAML
      "${AFADA_BIN:-build/release/bin/afada}" run "$f" --out "$tmp/$map-$agents-$style" -q
      python3 - "$tmp/$map-$agents-$style/metrics.json" "$map" "$agents" "$style" <<'PY'
import json, sys
m = json.load(open(sys.argv[1]))
moves = max(1, m["sum_of_steps"])
# Messages of the reservation protocol and the vehicle link only (routing and
# heartbeats run whether vehicles move or not).
kinds = ["reserve_request", "reserve_reply", "release", "vehicle_ask", "instruction"]
msgs = sum(m["messages"][k]["sent"] for k in kinds)
mk = "-" if m["makespan_s"] is None else f'{m["makespan_s"]:.0f}'
print(f'| {sys.argv[2]} | {sys.argv[3]} | {sys.argv[4]} | {m["done"]}/{m["vehicle_count"]} | {mk} | '
      f'{m["sum_of_steps"]} | {m["deadlocks"]["detected"]} | {m["stalled"]["vehicles"]} | {m["no_progress"]} | '
      f'{m["collisions"]} | {msgs / moves:.1f} | {m["wall_clock"]["seconds"]:.2f} |')
PY
    done
  done
done
