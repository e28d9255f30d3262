#!/usr/bin/env bash
# The main job: a parking lot on SUMO. 368 vehicles arrive over half an hour at
# the two entries of a generated 202-bay lot with one-way aisles
# (scenarios/parking-lot-200.yaml); the cells guide each, map-less, to a vacant
# bay, it parks, and leaves by an exit, all driven through libsumo. Prints the
# headline metrics; writes out/main/lot/ (metrics.json with the parking section,
# occupancy.csv and .svg, SUMO's outputs, a replay.sumocfg for sumo-gui). Then the
# paper's 4x4 demo with pictures: out/main/demo/frames/*.png and run.gif, cells
# coloured by state (vacant bays apart from free aisle cells).
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/setup.sh release
mkdir -p out/main
build/release/bin/afada run scenarios/parking-lot-200.yaml --out out/main/lot
echo
build/release/bin/afada run scenarios/parking-demo-4x4.yaml --out out/main/demo --screenshots 2
