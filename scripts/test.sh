#!/usr/bin/env bash
# Builds (installing what is missing) and runs the whole test suite with CTest.
# Usage: scripts/test.sh [PRESET]   (release by default; asan for the sanitizers)
set -euo pipefail
cd "$(dirname "$0")/.."
preset="${1:-release}"
scripts/setup.sh "$preset"
export SUMO_HOME="${SUMO_HOME:-/usr/share/sumo}"
ctest --preset "$preset" -j "$(nproc)"
