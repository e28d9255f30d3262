#!/usr/bin/env bash
# Macro benchmark of the scale run (issue 6): scenarios/parking-lot-1000.yaml, the
# 1,006-bay lot with four hours of Poisson demand (750 vehicles an hour, seed 1,
# exponential dwell of mean 75 minutes) on libsumo, FCD every 60 s, SUMO step
# 0.1 s (the scenario's); then SUMO's own parking search on the same lot and the
# same demand (`afada parking native`, SUMO's 1 s step) for the same 4.5 h
# (`--until 16200`; afada's run has its routing warm-up before that), in the same
# benchmark run. Prints a Markdown table: simulated seconds per wall
# second, afada's share of wall time outside Simulation::step() (whole run, and
# from the end of the routing warm-up on), peak memory, and the outcome, and the
# wall-time ratio afada / SUMO native.
# Usage: bench/parking_scale.sh [--sumo-step S]   (another step length for afada)
set -euo pipefail
cd "$(dirname "$0")/.."
[ -x build/release/bin/afada ] || bash scripts/setup.sh release >/dev/null
extra=("$@")
tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT
afada=build/release/bin/afada
/usr/bin/time -f "%e %M" -o "$tmp/afada.time" \
  "$afada" run scenarios/parking-lot-1000.yaml --fcd-every 60 --out "$tmp/afada" -q "${extra[@]}"
/usr/bin/time -f "%e %M" -o "$tmp/native.time" \
  "$afada" parking native parking/lot-1000.map --rate 750 --hours 4 --dwell exp:4500 --seed 1 --until 16200 \
  --out "$tmp/native" -q
python3 - "$tmp" <<'PY'
import json, sys
d = sys.argv[1]
a = json.load(open(f"{d}/afada/metrics.json"))
n = json.load(open(f"{d}/native/metrics.json"))
wall, rss = {}, {}
for k in ("afada", "native"):  # /usr/bin/time: elapsed seconds, peak resident kB
    e, m = open(f"{d}/{k}.time").read().split()[-2:]
    wall[k], rss[k] = float(e), int(m) / 1024
aw, p = a["wall_clock"], a["parking"]
sim_a, sim_n = a["warmup_s"] + a["end_s"], n["sumo"]["end_s"]
print("| run | SUMO step | simulated s | wall s | × real time | outside step() | after warm-up | memory | arrivals | served | peak occupancy | collisions (ours / SUMO) | deadlocks or teleports |")
print("|---|---|---|---|---|---|---|---|---|---|---|---|---|")
print(f'| afada (gradient search) | {a["backend"]["step_s"]} s | {sim_a:,.0f} | {wall["afada"]:.1f} | {sim_a / wall["afada"]:.0f}× | '
      f'{100 * aw["share_outside_sumo_step"]:.0f}% | {100 * aw["share_outside_sumo_step_after_warmup"]:.0f}% | '
      f'{rss["afada"]:.0f} MB | {p["arrivals"]} | {p["served"]} | {p["occupancy"]["peak"]} ({100 * p["occupancy"]["peak_share"]:.0f}%) | '
      f'{a["backend"]["collisions_our_oracle"]} / {a["backend"]["collisions_sumo"]} | {a["deadlocks"]["detected"]} deadlocks |')
print(f'| SUMO native | {n["params"]["step_s"]} s | {sim_n:,.0f} | {wall["native"]:.1f} | {sim_n / wall["native"]:.0f}× | - | - | '
      f'{rss["native"]:.0f} MB | {n["counts"]["arrivals"]} | {n["counts"]["served"]} | '
      f'{n["occupancy"]["max_parked"]} ({100 * n["occupancy"]["max_parked"] / n["lot"]["bays"]:.0f}%) | '
      f'- / {n["sumo"]["collisions"]} | {n["sumo"]["teleports"]} teleports |')
print()
print(f'afada / SUMO native wall time: {wall["afada"] / wall["native"]:.2f} (same machine, same run)')
PY
