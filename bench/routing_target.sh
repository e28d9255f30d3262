#!/usr/bin/env bash
# The routing targets (64×64 converges from empty in under 1 s, 100×100 in under
# 10 s, with two threads), measured the way the README's figures are: each run
# in a fresh process (an `afada routing` run starts from fresh memory too), one
# after another, the floors alternating so that both meet the same phases of a
# noisy machine, and each run's figures written to a file. (Do not pipe the
# benchmark into a reader such as python: a process starting beside it takes a
# core from the two threads: 18–25% on 64×64 in four alternated pairs.) Prints every run, then
# per floor the median, the range, how many runs met the target, the yardstick
# (an all-pairs BFS timed in the same run) and the convergence as a multiple of
# it; the target counts as met when the median is under it.
# Usage: bench/routing_target.sh [--repeat N] [--threads 1|2]   (default 9 runs, two threads)
set -euo pipefail
cd "$(dirname "$0")/.."
repeat=9
threads=2
while (($#)); do
  case "$1" in
    --repeat)
      [[ "${2:-}" =~ ^[1-9][0-9]*$ ]] || { echo "bench/routing_target.sh: --repeat expects a positive whole number, got '${2:-}'" >&2; exit 2; }
      repeat="$2"; shift 2 ;;
    --threads)
      [[ "${2:-}" =~ ^[12]$ ]] || { echo "bench/routing_target.sh: --threads expects 1 or 2, got '${2:-}'" >&2; exit 2; }
      threads="$2"; shift 2 ;;
    -h|--help) sed -n '2,12s/^# \{0,1\}//p' "$0"; exit 0 ;;
    *) echo "bench/routing_target.sh: unknown argument '$1' (see --help)" >&2; exit 2 ;;
  esac
done
[ -x build/release/bin/bench_routing ] || bash scripts/setup.sh release >/dev/null
tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT
for ((i = 1; i <= repeat; ++i)); do
  echo "run $i of $repeat" >&2
  for side in 64 100; do
    build/release/bin/bench_routing --benchmark_filter="ConvergeFromEmpty/side:$side/threads:$threads/" \
      --benchmark_out_format=json --benchmark_out="$tmp/$side-$i.json" >/dev/null 2>"$tmp/log" &&
      [ -s "$tmp/$side-$i.json" ] ||
      { cat "$tmp/log" >&2; echo "bench/routing_target.sh: no figures from bench_routing for side $side" >&2; exit 1; }
  done
done
python3 - "$tmp" "$repeat" "$threads" <<'PY'
import json, statistics, sys
d, repeat, threads = sys.argv[1], int(sys.argv[2]), sys.argv[3]
targets = {64: 1.0, 100: 10.0}  # seconds
print(f"| floor | threads | runs | each run (s) | median (s) | range (s) | under the target | yardstick median (s) | × the yardstick | target |")
print("|---|---|---|---|---|---|---|---|---|---|")
for side, target in targets.items():
    runs = []
    for i in range(1, repeat + 1):
        found = json.load(open(f"{d}/{side}-{i}.json"))["benchmarks"]
        if not found or found[0].get("error_occurred"):  # e.g. the checker found wrong tables
            sys.exit(f"bench/routing_target.sh: {side}x{side} run {i}: "
                     f"{found[0].get('error_message', 'failed') if found else 'no benchmark ran'}")
        runs.append(found[0])
    unit = {"ms": 1e-3, "s": 1.0, "us": 1e-6}
    wall = [b["real_time"] * unit[b["time_unit"]] for b in runs]
    bfs = [b["all_pairs_bfs_s"] for b in runs]
    x = [b["x_all_pairs_bfs"] for b in runs]
    med = statistics.median(wall)
    under = sum(w < target for w in wall)
    verdict = f"{target:g} s: {'met' if med < target else 'missed'}"
    print(f"| {side}×{side} | {threads} | {repeat} | {', '.join(f'{w:.3f}' for w in wall)} | **{med:.3f}** | "
          f"{min(wall):.3f}–{max(wall):.3f} | {under} of {repeat} | {statistics.median(bfs):.3f} | "
          f"{statistics.median(x):.2f} | {verdict} |")
PY
