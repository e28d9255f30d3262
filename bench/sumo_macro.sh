#!/usr/bin/env bash
# Macro benchmark of the SUMO backend: 100, 500 and 1,000 vehicles on an open 50x50
# floor (8 m cells), random distinct starts and goals (seed 1), single-step
# reservation, 300 simulated seconds after the routing warm-up, libsumo in process
# with SUMO's outputs on. Prints a Markdown table: SUMO vehicle-steps per wall
# second, the share of wall time spent outside Simulation::step() (our cells,
# vehicles, monitors and I/O), over the whole run (netconvert, SUMO's start and the
# routing warm-up included) and from the end of the warm-up on, and the outcome;
# then the same run driven through libtraci (`afada run --traci`: sumo as a child
# process over a TraCI socket), its wall time as a ratio to libsumo's, measured in
# the same benchmark run, and whether both gave the same moves.
# Usage: bench/sumo_macro.sh [COUNTS...]   (default: 100 500 1000)
set -euo pipefail
cd "$(dirname "$0")/.."
[ -x build/release/bin/afada ] || bash scripts/setup.sh release >/dev/null
counts=("$@")
[ ${#counts[@]} -gt 0 ] || counts=(100 500 1000)
tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT
python3 - "$tmp" <<'PY'
import sys
d = sys.argv[1]
with open(f"{d}/open-50.map", "w") as f:
    f.write("type octile\nheight 50\nwidth 50\nmap\n" + ("." * 50 + "\n") * 50)
PY
echo "| vehicles | simulated s | wall s | vehicle-steps / wall s | outside step() | outside step() after warm-up | done | collisions (ours / SUMO) | libtraci wall s | libtraci / libsumo | same moves |"
echo "|---|---|---|---|---|---|---|---|---|---|---|"
for n in "${counts[@]}"; do
  python3 - "$tmp" "$n" <<'PY'
import random, sys
d, n = sys.argv[1], int(sys.argv[2])
rng = random.Random(1)
cells = [(x, y) for y in range(50) for x in range(50)]
starts = rng.sample(cells, n)
goals = rng.sample(cells, n)
with open(f"{d}/s{n}.yaml", "w") as f:
    f.write(f"name: open-50-{n}\nmap: open-50.map\nseed: 1\nduration_s: 300\nbackend: sumo\nvehicles:\n")
    for (sx, sy), (gx, gy) in zip(starts, goals):
        f.write(f"  - {{start: [{sx}, {sy}], destinations: [[{gx}, {gy}]]}}\n")
PY
  build/release/bin/afada run "$tmp/s$n.yaml" --out "$tmp/o$n" -q
  build/release/bin/afada run "$tmp/s$n.yaml" --out "$tmp/t$n" -q --traci
  python3 - "$tmp/o$n" "$tmp/t$n" "$n" <<'PY'
import json, sys
m = json.load(open(f"{sys.argv[1]}/metrics.json"))
t = json.load(open(f"{sys.argv[2]}/metrics.json"))
w, b, tw = m["wall_clock"], m["backend"], t["wall_clock"]
same = open(f"{sys.argv[1]}/moves.csv").read() == open(f"{sys.argv[2]}/moves.csv").read()
print(f'| {sys.argv[3]} | {m["warmup_s"] + m["end_s"]:.0f} | {w["seconds"]:.1f} | {w["vehicle_steps_per_s"]:,.0f} | '
      f'{100 * w["share_outside_sumo_step"]:.0f}% | {100 * w["share_outside_sumo_step_after_warmup"]:.0f}% | '
      f'{m["done"]}/{m["vehicle_count"]} | '
      f'{b["collisions_our_oracle"]} / {b["collisions_sumo"]} | {tw["seconds"]:.1f} | '
      f'{tw["seconds"] / w["seconds"]:.2f} | {"yes" if same else "NO"} |')
PY
done
