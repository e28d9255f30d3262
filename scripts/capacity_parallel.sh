#!/usr/bin/env bash
# A capacity study (`afada parking capacity`, docs/capacity.md) split into N shards
# run by GNU parallel, on this machine or over several hosts, then merged.
#
#   scripts/capacity_parallel.sh N OUT [--jobs J] [--hosts H1,H2,...] -- STUDY...
#
# runs shard I/N of the study into OUT.shards/I for I = 1..N, J at a time (default:
# one per core), then `afada parking capacity-merge OUT.shards/* --out OUT`. With
# --hosts, parallel runs the shards over ssh on those hosts (":" is this machine),
# each in the same folder as here (--workdir .), so the folder must be shared (NFS)
# and afada installed on every host. STUDY: the options of `afada parking capacity`
# but --out, --shard and --jobs. AFADA names the afada program (default: afada).
set -euo pipefail

afada="${AFADA:-afada}"
n="${1:?usage: capacity_parallel.sh N OUT [--jobs J] [--hosts H1,H2] -- STUDY...}"
out="${2:?OUT, the folder of the merged study}"
shift 2
jobs=()
hosts=()
while [ "$#" -gt 0 ] && [ "$1" != "--" ]; do
  case "$1" in
    --jobs) jobs=(--jobs "$2"); shift 2 ;;
    --hosts) hosts=(--sshlogin "$2" --workdir .); shift 2 ;;
    *) echo "capacity_parallel.sh: unknown option $1" >&2; exit 2 ;;
  esac
done
[ "${1:-}" = "--" ] || { echo "capacity_parallel.sh: expected -- before the study's options" >&2; exit 2; }
shift
[[ "$n" =~ ^[1-9][0-9]*$ ]] || { echo "capacity_parallel.sh: N must be a positive whole number, not '$n'" >&2; exit 2; }
command -v parallel >/dev/null || { echo "capacity_parallel.sh: GNU parallel is missing (Debian package parallel)" >&2; exit 2; }

mkdir -p "$out.shards"
# -q: every argument passed as it is (no shell word splitting); --halt: stop at the
# first failed shard, the finished ones stay for a rerun.
seq 1 "$n" | parallel -q --will-cite --halt now,fail=1 "${jobs[@]}" "${hosts[@]}" \
  "$afada" parking capacity "$@" --shard "{}/$n" --out "$out.shards/{}" -q
shards=()
for i in $(seq 1 "$n"); do shards+=("$out.shards/$i"); done
"$afada" parking capacity-merge "${shards[@]}" --out "$out"
