#!/usr/bin/env bash
# The README's table of the two traffic rules on the shipped lots: every parking
# scenario run on the grid backend with `tie_break: priority` and with `inherit`
# (the scenario's own protocol section otherwise kept), one seed. Prints a
# Markdown table: served of arrived, knots (deadlocks) open at the end, vehicles
# without progress at the end.
# Usage: bench/liveness_table.sh [SEED]   (AFADA_BIN=path to use another build)
set -euo pipefail
cd "$(dirname "$0")/.."
seed="${1:-1}"
afada="${AFADA_BIN:-build/release/bin/afada}"
[ -x "$afada" ] || bash scripts/setup.sh release >/dev/null
tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT
echo "| scenario | rule | served of arrived | knots open at end | no progress at end |"
echo "|---|---|---|---|---|"
for scenario in scenarios/parking-lot-200.yaml scenarios/parking-comb-48.yaml scenarios/parking-comb-216.yaml \
                scenarios/parking-single-30.yaml scenarios/parking-two-way-200.yaml scenarios/parking-mixed-200.yaml; do
  name="$(basename "$scenario" .yaml)"
  for rule in priority inherit; do
    f="$tmp/$name-$rule.yaml"
    # The scenario with its relative paths made absolute and the rule set.
    sed -e "s|\.\./|$PWD/|" -e '/^protocol:/,$d' "$scenario" >"$f"
    printf 'protocol:\n  tie_break: %s\n' "$rule" >>"$f"
    "$afada" run "$f" --backend grid --seed "$seed" --out "$tmp/$name-$rule" -q
    python3 - "$tmp/$name-$rule/metrics.json" "$name" "$rule" <<'PY'
import json, sys
m = json.load(open(sys.argv[1]))
p = m["parking"]
print(f"| {sys.argv[2]} | {sys.argv[3]} | {p['served']} of {p['arrivals']} | {m['deadlocks']['open_at_end']} | {m['no_progress']} |")
PY
  done
done
