#!/usr/bin/env bash
# Regenerates networks/sumo/<map>.net.xml for every map in networks/ with
# `afada net` (8 m cells): the SUMO networks shipped with afada. The files are a
# pure function of the maps, so running this changes nothing unless a map or the
# exporter changed. Usage: scripts/make_networks.sh
set -euo pipefail
cd "$(dirname "$0")/.."
[ -x build/release/bin/afada ] || bash scripts/setup.sh release >/dev/null
tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT
mkdir -p networks/sumo
for map in networks/*.map; do
  # 47,540 cells that only destination-restricted routing runs use (networks/SOURCES.md).
  [ "$(basename "$map")" = Berlin_1_256.map ] && continue
  build/release/bin/afada net "$map" --out "$tmp" -q
  stem="$(basename "$map" .map)"
  mv "$tmp/$stem.net.xml" "networks/sumo/$stem.net.xml"
  echo "networks/sumo/$stem.net.xml"
done
