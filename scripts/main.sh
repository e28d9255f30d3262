#!/usr/bin/env bash
# The main job (until the parking lot lands): the cells of a shipped movingai map
# build their routing tables from nothing, then a cell crashes, recovers, and one is
# removed; afada reports how long the tables took to equal BFS distances each time.
# Then the same cells guide 100 map-less robots of the benchmark's .scen to their
# goals with multi-step reservation, on SUMO (libsumo). Outputs: out/main/routing.json, tables.csv,
# and out/main/mapf/ (metrics.json, moves.csv, SUMO outputs and a replay.sumocfg).
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/setup.sh release
mkdir -p out/main
build/release/bin/afada routing networks/random-32-32-10.map --seed 1 \
  --crash 16,16@300 --recover 16,16@900 --remove 5,5@1200 \
  --json out/main/routing.json --dump-tables out/main/tables.csv
echo "outputs: out/main/routing.json (report), out/main/tables.csv (final tables)"
echo
build/release/bin/afada run scenarios/mapf-random-32-32-10.yaml --out out/main/mapf
