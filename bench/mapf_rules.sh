#!/usr/bin/env bash
# The README's one-shot multi-robot table of the two traffic rules: the movingai
# benchmark maps shipped in networks/ with the first 100 tasks of their random-1
# .scen files, single-step reservation, `tie_break: priority` against `inherit`,
# seeds 1-3 (the seed draws the cells' phases and the protocol's random choices;
# the tasks are the .scen file's), on the grid backend with an hour's limit.
# Prints a Markdown table: agents at their goals, makespan when all are, sum of
# steps, collisions, wall time. Maps whose .scen has fewer tasks than AGENTS are
# skipped.
# Usage: bench/mapf_rules.sh [AGENTS] [SEEDS...]   (AFADA_BIN=path to use another build)
#        MAPS=random-32-32-10 RULES=inherit bench/mapf_rules.sh 400 1 2 3   (some maps, one rule)
set -euo pipefail
cd "$(dirname "$0")/.."
agents="${1:-100}"
shift || true
seeds=("$@")
((${#seeds[@]})) || seeds=(1 2 3)
afada="${AFADA_BIN:-build/release/bin/afada}"
[ -x "$afada" ] || bash scripts/setup.sh release >/dev/null
tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT
echo "| map | seed | rule | done | makespan (s) | sum of steps | collisions | wall (s) |"
echo "|---|---|---|---|---|---|---|---|"
read -r -a maps <<<"${MAPS:-random-32-32-10 room-32-32-4 maze-32-32-2 den312d warehouse-10-20-10-2-1}"
read -r -a rules <<<"${RULES:-priority inherit}"
for map in "${maps[@]}"; do
  (($(wc -l <"networks/$map-random-1.scen") - 1 >= agents)) || continue
  for seed in "${seeds[@]}"; do
    for rule in "${rules[@]}"; do
      f="$tmp/$map-$seed-$rule.yaml"
      cat >"$f" <<YAML
name: $map-$agents-$rule
map: $PWD/networks/$map.map
seed: $seed
backend: grid
duration_s: 3600
protocol: {reservation: single, tie_break: $rule}
scen: {file: $PWD/networks/$map-random-1.scen, agents: $agents}
YAML
      start=$(date +%s.%N)
      "$afada" run "$f" --out "$tmp/$map-$seed-$rule" -q
      wall=$(python3 -c "import sys; print(f'{float(sys.argv[2]) - float(sys.argv[1]):.1f}')" "$start" "$(date +%s.%N)")
      python3 - "$tmp/$map-$seed-$rule/metrics.json" "$map" "$seed" "$rule" "$wall" <<'PY'
import json, sys
m = json.load(open(sys.argv[1]))
span = f"{m['makespan_s']:.0f}" if m.get("makespan_s") is not None else "-"
print(f"| {sys.argv[2]} | {sys.argv[3]} | {sys.argv[4]} | {m['done']}/{m['vehicle_count']} | {span} | {m['sum_of_steps']} | {m['collisions']} | {sys.argv[5]} |")
PY
    done
  done
done
