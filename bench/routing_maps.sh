#!/usr/bin/env bash
# Macro benchmark of whole routing runs: convergence from empty (and under faults,
# from corrupted state, after topology changes) on the shipped maps and open grids.
# Prints a Markdown table: simulated convergence time, rounds, rounds per hop of
# diameter, and wall time. Usage: bench/routing_maps.sh [BUILD_DIR] [--quick]
set -euo pipefail
cd "$(dirname "$0")/.."
build="${1:-build/release}"
quick="${2:-}"
afada="$build/bin/afada"
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT

# shellcheck source=bench/open_grid.sh
source bench/open_grid.sh

row() {  # label, map, afada routing options...
  local label=$1 map=$2; shift 2
  "$afada" routing "$map" -q --json "$tmp/r.json" "$@"
  python3 - "$tmp/r.json" "$label" <<'PY'
import json, sys
r = json.load(open(sys.argv[1]))
p = r["parameters"]
cells = []
for e in r["events"]:
    after = e["converged_after_s"]
    what = e["kind"] if e["cell"] is None else f'{e["kind"]} ({e["cell"][0]},{e["cell"][1]})'
    first = e["first_converged_after_s"]
    relapse = ""
    if e["relapses"]:
        window = (r["end_time_s"] - e["t_s"] - first) if e is r["events"][-1] else None
        share = f", {100 * e['wrong_after_first_s'] / window:.0f}% of the time" if window else ""
        relapse = f' (first correct after {first:.1f} s, then wrong again {e["relapses"]}x for {e["wrong_after_first_s"]:.0f} s{share})'
    if after is None:
        cells.append(f"{what}: not converged{relapse}")
    else:
        rounds = after / p["routing_period_s"]
        extra = f', {rounds / e["live_diameter"]:.2f}/hop' if e["kind"] == "start" and e["live_diameter"] else ""
        cells.append(f"{what}: {after:.1f} s = {rounds:.1f} rounds{extra}{relapse}")
print(f'| {sys.argv[2]} | {r["cells"]} | {r["diameter"]} | {p["max_diameter"]} | {"; ".join(cells)} | '
      f'{r["messages"]["total"]["sent"]:,} | {r["wall_clock"]["seconds"]:.2f} |')
PY
}

echo "| run | cells | diameter | D | convergence after each event | messages | wall s |"
echo "|---|---|---|---|---|---|---|"
row "open 32x32" "$(open_grid 32 32)"
row "open 64x64" "$(open_grid 64 64)"
for m in random-32-32-10 room-32-32-4 maze-32-32-2 den312d; do row "$m" "networks/$m.map"; done
r=networks/random-32-32-10.map
row "random-32-32-10, loss 0.1" $r --loss 0.1
for loss in 0.1 0.2 0.3; do row "random-32-32-10, loss $loss, 3000 s" $r --loss $loss --until 3000; done
row "random-32-32-10, loss 0.3, dup 0.1, jitter 1 s" $r --loss 0.3 --duplication 0.1 --latency-jitter 1
row "random-32-32-10, corrupted start" $r --corrupt
row "random-32-32-10, corrupted start, loss 0.3" $r --corrupt --loss 0.3
row "random-32-32-10, crash, recover (keep)" $r --crash 16,16@300 --recover 16,16@900
row "random-32-32-10, crash, recover (corrupt)" $r --crash 16,16@300 --recover 16,16@900 --recovery-state corrupt
row "random-32-32-10, remove, add back" $r --remove 16,16@300 --add 16,16@900
row "random-32-32-10, remove with D = 70" $r --remove 16,16@300 --max-diameter 70
if [ "$quick" != "--quick" ]; then
  row "open 100x100" "$(open_grid 100 100)"
  row "warehouse-10-20-10-2-1" networks/warehouse-10-20-10-2-1.map
fi
