#!/usr/bin/env bash
# The scenario fuzzer's long run, for before a release: thousands of generated
# scenarios on the grid and a larger SUMO sample (tests/test_fuzz.cpp), where the
# test suite runs a bounded number on every CI run.
# Usage: scripts/soak.sh [GRID_CASES] [FIRST_SEED] [SUMO_CASES] [PRESET]
#   defaults: 5000 grid cases from seed 1, 200 SUMO cases, the release preset
#   (asan: the same cases under AddressSanitizer and UBSan, some five times slower).
# A failing case prints its seed and keeps its map and scenario under
# $AFADA_FUZZ_KEEP (default: the temp folder's afada-fuzz-failures/); `afada run`
# on that scenario reproduces it alone.
set -euo pipefail
cd "$(dirname "$0")/.."
cases="${1:-5000}"
seed="${2:-1}"
sumo_cases="${3:-200}"
preset="${4:-release}"
export SUMO_HOME="${SUMO_HOME:-/usr/share/sumo}"
if [ ! -d "build/$preset" ]; then scripts/setup.sh "$preset"; fi
cmake --build --preset "$preset" -j "$(nproc)" --target test_fuzz afada
# What the asan test preset sets (CMakePresets.json), for the binary run alone.
if [ "$preset" = asan ]; then
  export ASAN_OPTIONS=detect_leaks=1 LSAN_OPTIONS="suppressions=$PWD/tests/lsan.supp" UBSAN_OPTIONS=print_stacktrace=1
fi
AFADA_FUZZ_CASES="$cases" AFADA_FUZZ_SEED="$seed" AFADA_FUZZ_SUMO_CASES="$sumo_cases" \
  "build/$preset/bin/test_fuzz"
