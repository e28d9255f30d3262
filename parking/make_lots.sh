#!/usr/bin/env bash
# Regenerates the generated parking lots parking/{lot,comb,single,two-way,mixed}-*.map
# with `afada parking generate` (the commands below are the lots' definitions;
# parking/README.md), then
# parking/sumo/<map>.net.xml for every map in parking/ (demo-4x4.map included) with
# `afada net` (8 m cells), as scripts/make_networks.sh does for networks/. All are
# pure functions of the commands and the exporter: running this changes nothing
# unless the generator or the exporter changed. test_parking_lot checks that.
# Usage: parking/make_lots.sh   (AFADA=path/to/afada to use another build)
set -euo pipefail
cd "$(dirname "$0")/.."
afada="${AFADA:-build/release/bin/afada}"
if [ -z "${AFADA:-}" ] && [ ! -x "$afada" ]; then bash scripts/setup.sh release >/dev/null; fi
"$afada" parking generate --bays 50 --out parking/lot-50.map -q
"$afada" parking generate --bays 200 --entries 2 --exits 2 --out parking/lot-200.map -q
"$afada" parking generate --bays 1000 --entries 4 --exits 4 --out parking/lot-1000.map -q
"$afada" parking generate --layout comb --aisles 4 --bays 48 --out parking/comb-48.map -q
"$afada" parking generate --layout comb --aisles 12 --bays 216 --out parking/comb-216.map -q
"$afada" parking generate --layout comb --access single --bays 30 --out parking/single-30.map -q
"$afada" parking generate --layout two-way --bays 200 --entries 2 --exits 2 --out parking/two-way-200.map -q
"$afada" parking generate --layout mixed --bays 200 --entries 2 --exits 2 --out parking/mixed-200.map -q
tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT
mkdir -p parking/sumo
for map in parking/*.map; do
  "$afada" net "$map" --out "$tmp" -q
  stem="$(basename "$map" .map)"
  mv "$tmp/$stem.net.xml" "parking/sumo/$stem.net.xml"
  echo "$map -> parking/sumo/$stem.net.xml"
done
