#!/usr/bin/env bash
# Benchmark of a capacity study's parallel runs (docs/capacity.md): the 10-rate x
# 3-seed x 2-method study of parking/lot-200.map on SUMO (rates 100 to 1000 an
# hour, afada single-step and SUMO native, an hour of demand each) run
#   1. with --jobs 1: every run alone, one after the other (their walls summed),
#   2. with --jobs 2 (worker processes),
#   3. through GNU parallel, SHARDS shards 2 at a time (scripts/capacity_parallel.sh),
#   4. as a Slurm array of SHARDS shards and a dependent merge on a single-node Slurm
#      of 2 CPUs (tests/slurm_single_node.sh, scripts/capacity_slurm.sh), if installed.
# Prints a Markdown table: wall time of each, the parallel efficiency of --jobs 2
# (sum of the runs alone / (2 x its wall)), and the overhead of GNU parallel and
# Slurm over --jobs 2; checks that all four give the same runs.csv.
# Usage: bench/capacity.sh [OUT_DIR] [SHARDS]   (default: a temporary folder, 6 shards;
# AFADA: the afada program, default build/release/bin/afada)
set -euo pipefail
cd "$(dirname "$0")/.."
case "${1:-}" in -h|--help) sed -n '2,15s/^# \{0,1\}//p' "$0"; exit 0 ;; esac
out="${1:-$(mktemp -d /tmp/afada-capacity-bench.XXXXXX)}"
shards="${2:-6}"
afada="${AFADA:-$PWD/build/release/bin/afada}"
[ -x "$afada" ] || { echo "bench/capacity.sh: build the release preset first (scripts/setup.sh)" >&2; exit 2; }
export SUMO_HOME="${SUMO_HOME:-/usr/share/sumo}"
study=(parking/lot-200.map --rates 100:1000:100 --seeds 3 --methods afada,native --hours 1)
mkdir -p "$out"
rm -rf "$out"/{jobs1,jobs2,parallel,parallel.shards,slurm,slurm.shards,cluster}

now() { date +%s.%N; }
elapsed() { echo "$2 - $1" | bc -l; }

t0=$(now); "$afada" parking capacity "${study[@]}" --jobs 1 -q --out "$out/jobs1"; t1=$(now)
"$afada" parking capacity "${study[@]}" --jobs 2 -q --out "$out/jobs2"; t2=$(now)
AFADA="$afada" bash scripts/capacity_parallel.sh "$shards" "$out/parallel" --jobs 2 -- "${study[@]}" >/dev/null
t3=$(now)
slurm="skipped"
if AFADA="$afada" bash tests/slurm_single_node.sh "$out/cluster" -- \
  bash scripts/capacity_slurm.sh submit "$shards" "$out/slurm" --wait -- "${study[@]}" >"$out/slurm.log" 2>&1; then
  slurm="done"
fi
t4=$(now)

wall1=$(elapsed "$t0" "$t1")
wall2=$(elapsed "$t1" "$t2")
wallp=$(elapsed "$t2" "$t3")
walls=$(elapsed "$t3" "$t4")
alone=$(python3 -c "import json,sys; print(json.load(open(sys.argv[1]))['sum_of_runs_s'])" "$out/jobs1/wall_clock.json")
same() { cmp -s "$out/jobs1/runs.csv" "$1/runs.csv" && echo yes || echo NO; }

echo "| what | wall, s | against --jobs 2 | same runs.csv as --jobs 1 |"
echo "|---|---|---|---|"
printf '| 60 runs alone, one after the other (--jobs 1; sum of the runs %.1f s) | %.1f | | |\n' "$alone" "$wall1"
printf '| --jobs 2 | %.1f | parallel efficiency %.0f%% (runs alone / (2 x wall)) | %s |\n' "$wall2" \
  "$(echo "100 * $alone / (2 * $wall2)" | bc -l)" "$(same "$out/jobs2")"
printf '| GNU parallel, %d shards, 2 at a time, + merge | %.1f | overhead %+.1f s (%+.0f%%) | %s |\n' "$shards" "$wallp" \
  "$(elapsed "$wall2" "$wallp")" "$(echo "100 * ($wallp - $wall2) / $wall2" | bc -l)" "$(same "$out/parallel")"
if [ "$slurm" = "done" ]; then
  printf '| Slurm array of %d shards on 2 CPUs + dependent merge (start and stop of the daemons included) | %.1f | overhead %+.1f s (%+.0f%%) | %s |\n' \
    "$shards" "$walls" "$(elapsed "$wall2" "$walls")" "$(echo "100 * ($walls - $wall2) / $wall2" | bc -l)" "$(same "$out/slurm")"
else
  echo "| Slurm array | skipped: $(tail -n 1 "$out/slurm.log") | | |"
fi
echo
echo "outputs in $out"
