#!/usr/bin/env bash
# The lifelong multi-robot benchmark (the League of Robot Runners' setting): the
# movingai maps shipped in networks/ with the first N tasks of their random-1 .scen
# files as starts and first goals; each agent gets a new random goal (a cell of the
# map, drawn from the seed) each time it reaches one, for a fixed simulated time
# after the warm-up. Single-step reservation, `tie_break: inherit`, grid backend,
# 1 s moves. Counts a map's .scen cannot hold are skipped (room-32-32-4 and
# maze-32-32-2 have fewer than 400 tasks).
#
# Prints a Markdown table: goals reached, goals per second, per second per agent,
# protocol messages per move (reservation, vehicle link: routing and heartbeats run
# without vehicles too), collisions and illegal moves, knots open at the end,
# vehicles without progress at the end, the run's wall time and its wall time per
# simulated second, and beside it the routing-only cost: the same cells with no
# agent for the same simulated time (`scen: {agents: 0}`), per simulated second.
# Both wall times include reading the map and the same warm-up.
# Usage: bench/lifelong.sh [DURATION_S] [SEEDS...]   (default 600 s, seeds 1 2 3)
#        MAPS="random-32-32-10 room-32-32-4" AGENTS="50 100" bench/lifelong.sh 60 1
#        (AFADA_BIN=path to use another build)
set -euo pipefail
cd "$(dirname "$0")/.."
duration="${1:-600}"
shift || true
seeds=("$@")
((${#seeds[@]})) || seeds=(1 2 3)
read -r -a maps <<<"${MAPS:-random-32-32-10 room-32-32-4 maze-32-32-2 den312d warehouse-10-20-10-2-1}"
read -r -a counts <<<"${AGENTS:-50 100 200 400}"
afada="${AFADA_BIN:-build/release/bin/afada}"
[ -x "$afada" ] || bash scripts/setup.sh release >/dev/null
tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT

run() {  # map agents seed -> the run's folder
  local map="$1" agents="$2" seed="$3" f="$tmp/$1-$2-$3.yaml"
  cat >"$f" <<YAML
name: $map-$agents-lifelong
map: $PWD/networks/$map.map
seed: $seed
backend: grid
duration_s: $duration
protocol: {reservation: single, tie_break: inherit}
scen: {file: $PWD/networks/$map-random-1.scen, agents: $agents, lifelong: true}
YAML
  "$afada" run "$f" --out "$tmp/$map-$agents-$seed" -q
}

echo "Lifelong, ${duration} s simulated after the warm-up, seeds ${seeds[*]}, grid backend, 1 s moves, tie_break: inherit."
echo
echo "| map | agents | seed | goals | goals/s | goals/s per agent | messages/move | collisions | illegal | knots open | no progress | wall (s) | wall per sim s (ms) | routing only per sim s (ms) |"
echo "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|"
for map in "${maps[@]}"; do
  tasks=$(($(wc -l <"networks/$map-random-1.scen") - 1))
  for seed in "${seeds[@]}"; do
    run "$map" 0 "$seed"
    for agents in "${counts[@]}"; do
      ((agents <= tasks)) || continue
      run "$map" "$agents" "$seed"
      python3 - "$tmp/$map-$agents-$seed/metrics.json" "$tmp/$map-0-$seed/metrics.json" "$map" "$seed" <<'PY'
import json, sys
m = json.load(open(sys.argv[1]))
base = json.load(open(sys.argv[2]))
l = m["lifelong"]
sim = l["duration_s"]
wall = m["wall_clock"]["seconds"]
alone = base["wall_clock"]["seconds"] / base["lifelong"]["duration_s"]
print(f'| {sys.argv[3]} | {l["agents"]} | {sys.argv[4]} | {l["goals_reached"]} | {l["goals_per_s"]:.2f} | '
      f'{l["goals_per_s_per_agent"]:.4f} | {l["messages_per_move"]:.1f} | {m["collisions"]} | {m["illegal_moves"]} | '
      f'{m["deadlocks"]["open_at_end"]} | {m["no_progress"]} | {wall:.1f} | {1000 * wall / sim:.1f} | {1000 * alone:.1f} |')
PY
    done
  done
done
