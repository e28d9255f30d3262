#!/usr/bin/env bash
# Full tables against destination-restricted ones (docs/routing.md): whole routing
# runs from empty on open grids and on movingai's Berlin_1_256, with every cell a
# destination (where the full tables still fit) and with 8 to 64 destinations drawn
# from the seed. Prints a Markdown table: the tables' memory estimate, the peak
# resident memory of the process (/usr/bin/time), simulated convergence time and
# wall time, and whether the routing checker found every table correct. The first
# row, a 2x2 floor, is what the process takes with no floor to speak of (the
# binary's libraries, SUMO's among them).
# Usage: bench/routing_destinations.sh [BUILD_DIR] [--quick]
set -euo pipefail
cd "$(dirname "$0")/.."
build="${1:-build/release}"
quick="${2:-}"
afada="$build/bin/afada"
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT

# shellcheck source=bench/open_grid.sh
source bench/open_grid.sh

row() {  # label, map, destinations (all or N), afada routing options...
  local label=$1 map=$2 dest=$3; shift 3
  /usr/bin/time -f '%M' -o "$tmp/rss" "$afada" routing "$map" -q --json "$tmp/r.json" \
    --destinations "$dest" --max-memory 20G "$@"
  python3 - "$tmp/r.json" "$tmp/rss" "$label" "$dest" <<'PY'
import json, sys
r = json.load(open(sys.argv[1]))
rss_mb = int(open(sys.argv[2]).read().split()[-1]) / 1000
label, dest = sys.argv[3], sys.argv[4]
cells = r["cells"]
keys = cells if dest == "all" else int(dest)
# routing_memory_estimate (cells/cell_network.hpp): 4.5 tables of 2-byte words a
# cell, and with restricted tables 4 kB a cell besides.
if dest == "all":
    estimate_mb = cells * r["map"]["width"] * r["map"]["height"] * 2 * 4.5 / 1e6
else:
    estimate_mb = cells * ((keys + 1) * 2 * 4.5 + 4000) / 1e6
start = r["events"][0]
after = start["converged_after_s"]
conv = "not converged" if after is None else f'{after:.0f} s = {after / r["parameters"]["routing_period_s"]:.0f} rounds'
ok = "yes" if r["final"]["tables_correct"] else "NO"
print(f'| {label} | {cells:,} | {dest} | {r["parameters"]["max_diameter"]} | {estimate_mb:,.1f} | {rss_mb:,.1f} | '
      f'{conv} | {r["wall_clock"]["seconds"]:.1f} | {ok} |')
PY
}

berlin=networks/Berlin_1_256.map

echo "| floor | cells | destinations | D | tables estimate MB | peak RSS MB | converged from empty after | wall s | checker: all correct |"
echo "|---|---|---|---|---|---|---|---|---|"
row "open 2x2 (the process alone)" "$(open_grid 2 2)" 1
m64=$(open_grid 64 64)
for d in all 64 8; do row "open 64x64" "$m64" $d; done
if [ "$quick" != "--quick" ]; then
  m128=$(open_grid 128 128)
  for d in all 64 8; do row "open 128x128" "$m128" $d; done
fi
for d in 64 8; do row "Berlin_1_256" "$berlin" $d; done
