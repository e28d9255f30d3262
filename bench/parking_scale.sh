#!/usr/bin/env bash
# Macro benchmark of the scale run: scenarios/parking-lot-1000.yaml, the
# 1,006-bay lot with four hours of Poisson demand (750 vehicles an hour, seed 1,
# exponential dwell of mean 75 minutes) on libsumo, FCD every 60 s, SUMO step
# 0.1 s (the scenario's); then SUMO's own parking search on the same lot and the
# same demand (`afada parking native`, SUMO's 1 s step) for the same 4.5 h
# (`--until 16200`; afada's run has its routing warm-up before that), with the
# same SUMO outputs (FCD every 60 s, tripinfo, summary, statistics, collisions),
# in the same benchmark run. Prints a Markdown table: simulated seconds per wall
# second, afada's share of wall time outside Simulation::step() (whole run, and
# from the end of the routing warm-up on), peak memory, and the outcome, and the
# wall-time ratio afada / SUMO native.
# With --repeat N the pair is run N times, afada and native alternating, so that
# both meet the same phases of a noisy machine; a row per pair, then the median
# of the N ratios (each pair's own) and the ratio of the fastest runs. Last, each
# of the three targets against the median of the runs, and afada's time in
# and outside SUMO's step over native's wall time (why the last two targets pull
# against each other).
# Usage: bench/parking_scale.sh [--repeat N] [--sumo-step S]   (another step length for afada)
set -euo pipefail
cd "$(dirname "$0")/.."
repeat=1
extra=()
while (($#)); do
  case "$1" in
    --repeat)
      [[ "${2:-}" =~ ^[1-9][0-9]*$ ]] || { echo "bench/parking_scale.sh: --repeat expects a positive whole number, got '${2:-}'" >&2; exit 2; }
      repeat="$2"; shift 2 ;;
    -h|--help) sed -n '2,19s/^# \{0,1\}//p' "$0"; exit 0 ;;
    *) extra+=("$1"); shift ;;
  esac
done
[ -x build/release/bin/afada ] || bash scripts/setup.sh release >/dev/null
tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT
afada=build/release/bin/afada
for ((i = 1; i <= repeat; ++i)); do
  ((repeat == 1)) || echo "pair $i of $repeat" >&2
  /usr/bin/time -f "%e %M" -o "$tmp/afada$i.time" \
    "$afada" run scenarios/parking-lot-1000.yaml --fcd-every 60 --out "$tmp/afada$i" -q "${extra[@]}"
  /usr/bin/time -f "%e %M" -o "$tmp/native$i.time" \
    "$afada" parking native parking/lot-1000.map --rate 750 --hours 4 --dwell exp:4500 --seed 1 --until 16200 --fcd-every 60 \
    --out "$tmp/native$i" -q
done
python3 - "$tmp" "$repeat" <<'PY'
import json, statistics, sys
d, repeat = sys.argv[1], int(sys.argv[2])


def load(i):
    a = json.load(open(f"{d}/afada{i}/metrics.json"))
    n = json.load(open(f"{d}/native{i}/metrics.json"))
    wall, rss = {}, {}
    for k in ("afada", "native"):  # /usr/bin/time: elapsed seconds, peak resident kB
        e, m = open(f"{d}/{k}{i}.time").read().split()[-2:]
        wall[k], rss[k] = float(e), int(m) / 1024
    return a, n, wall, rss


def print_pair(a, n, wall, rss):
    aw, p = a["wall_clock"], a["parking"]
    sim_a, sim_n = a["warmup_s"] + a["end_s"], n["sumo"]["end_s"]
    print(f'| afada (gradient search) | {a["backend"]["step_s"]} s | {sim_a:,.0f} | {wall["afada"]:.1f} | {sim_a / wall["afada"]:.0f}× | '
          f'{100 * aw["share_outside_sumo_step"]:.0f}% | {100 * aw["share_outside_sumo_step_after_warmup"]:.0f}% | '
          f'{rss["afada"]:.0f} MB | {p["arrivals"]} | {p["served"]} | {p["occupancy"]["peak"]} ({100 * p["occupancy"]["peak_share"]:.0f}%) | '
          f'{a["backend"]["collisions_our_oracle"]} / {a["backend"]["collisions_sumo"]} | {a["deadlocks"]["detected"]} deadlocks |')
    print(f'| SUMO native | {n["params"]["step_s"]} s | {sim_n:,.0f} | {wall["native"]:.1f} | {sim_n / wall["native"]:.0f}× | - | - | '
          f'{rss["native"]:.0f} MB | {n["counts"]["arrivals"]} | {n["counts"]["served"]} | '
          f'{n["occupancy"]["max_parked"]} ({100 * n["occupancy"]["max_parked"] / n["lot"]["bays"]:.0f}%) | '
          f'- / {n["sumo"]["collisions"]} | {n["sumo"]["teleports"]} teleports |')


print("| run | SUMO step | simulated s | wall s | × real time | outside step() | after warm-up | memory | arrivals | served | peak occupancy | collisions (ours / SUMO) | deadlocks or teleports |")
print("|---|---|---|---|---|---|---|---|---|---|---|---|---|")
ratios, shares, speeds, walls = [], [], [], {"afada": [], "native": []}
steps, outs = [], []  # afada's time in and outside SUMO's step, over native's wall time
for i in range(1, repeat + 1):
    a, n, wall, rss = load(i)
    print_pair(a, n, wall, rss)
    ratios.append(wall["afada"] / wall["native"])
    in_step = a["wall_clock"]["in_sumo_step_s"]
    steps.append(in_step / wall["native"])
    outs.append((wall["afada"] - in_step) / wall["native"])
    shares.append(a["wall_clock"]["share_outside_sumo_step"])
    speeds.append((a["warmup_s"] + a["end_s"]) / wall["afada"])
    for k in walls:
        walls[k].append(wall[k])
print()
if repeat == 1:
    print(f'afada / SUMO native wall time: {ratios[0]:.2f} (same machine, same run)')
else:
    fastest = min(walls["afada"]) / min(walls["native"])
    print(f'afada / SUMO native wall time, {repeat} alternated pairs: {", ".join(f"{r:.2f}" for r in ratios)}; '
          f'median {statistics.median(ratios):.2f}; fastest runs {min(walls["afada"]):.1f} s / {min(walls["native"]):.1f} s = {fastest:.2f}')
# The targets, judged by the median of the runs (a single run on this class
# of machine swings by a fifth or more), with how many runs met each.
def judge(name, values, target, at_least, shown):
    med = statistics.median(values)
    meets = (lambda v: v >= target) if at_least else (lambda v: v < target)
    print(f'{name}: median {shown(med)} (range {shown(min(values))} to {shown(max(values))}), target '
          f'{"at least" if at_least else "under"} {shown(target)}: {"met" if meets(med) else "missed"}; '
          f'{sum(map(meets, values))} of {len(values)} runs met it')


judge("simulated s per wall s", speeds, 50.0, True, lambda v: f"{v:.0f}x")
judge("afada's share of wall time outside SUMO's step", shares, 0.25, False, lambda v: f"{100 * v:.1f}%")
judge("afada's wall time / SUMO native's", ratios, 1.5, False, lambda v: f"{v:.2f}")
# The share is under 25% only if afada's wall time is over 4 times its time outside
# the step, and the ratio under 1.5 only if it is under 1.5 times native's: both
# hold only if the time outside the step is under 0.375 times native's wall time.
print(f"afada's time in SUMO's step / SUMO native's wall time: median {statistics.median(steps):.2f}; "
      f"outside the step / native's: median {statistics.median(outs):.3f} "
      f"(range {min(outs):.3f} to {max(outs):.3f}; the share and the ratio can both be met only under 0.375)")
PY
