#!/usr/bin/env bash
# Installs the Debian packages afada needs (only those missing), then configures and
# builds one CMake preset (default: release). Safe to run again: it does only what
# is left to do. Usage: scripts/setup.sh [PRESET]
set -euo pipefail
cd "$(dirname "$0")/.."
preset="${1:-release}"

packages=(g++ cmake ninja-build pkg-config
          sumo sumo-tools xvfb xauth imagemagick python3 python3-matplotlib
          libboost-graph-dev libfmt-dev nlohmann-json3-dev libcli11-dev libyaml-cpp-dev libexpat1-dev
          libgtest-dev libgmock-dev libbenchmark-dev
          slurm-wlm munge parallel)  # capacity studies on a cluster (docs/capacity.md) and their tests
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if ((${#missing[@]})); then
  echo "afada setup: installing ${missing[*]}"
  sudo=""
  if [ "$(id -u)" -ne 0 ]; then sudo="sudo"; fi
  $sudo apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
fi
export SUMO_HOME="${SUMO_HOME:-/usr/share/sumo}"

werror=OFF
if [ "${CI:-}" = "true" ]; then werror=ON; fi
cmake --preset "$preset" -DAFADA_WERROR="$werror" >/dev/null
cmake --build --preset "$preset" -j "$(nproc)"
