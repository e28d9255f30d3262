#!/usr/bin/env bash
# A capacity study (`afada parking capacity`, docs/capacity.md) on a Slurm cluster:
# one array task per shard, then a merge job that runs once every task has ended
# well. The same script is the submitter, the array task and the merge job.
#
#   scripts/capacity_slurm.sh submit N OUT [--wait] -- STUDY...
#       submits the array (tasks 1..N: shard SLURM_ARRAY_TASK_ID/N into OUT.shards/I)
#       and the merge (afada parking capacity-merge OUT.shards/* --out OUT) with
#       --dependency=afterok on the array; prints both job ids. --wait: returns when
#       the merge has ended, with its exit status.
#   STUDY: the options of `afada parking capacity` but --out, --shard and --jobs,
#       e.g. parking/lot-200.map --rates 100:700:100 --seeds 3 --methods afada,native
#
# Paths are relative to the folder sbatch is called from, which every node must see
# (a shared file system). sbatch's own settings come from its environment
# (SBATCH_PARTITION, SBATCH_ACCOUNT, SBATCH_TIMELIMIT, ...). AFADA names the afada program (default: afada in PATH).
# Logs: OUT.shards/logs/. A task that fails leaves the merge pending (afterok): fix,
# resubmit that task's shard alone (its --shard I/N with the same study) and merge.
#SBATCH --job-name=afada-capacity
#SBATCH --ntasks=1
#SBATCH --cpus-per-task=1
set -euo pipefail

afada="${AFADA:-afada}"
mode="${1:?usage: capacity_slurm.sh submit N OUT [--wait] -- STUDY...}"
shift

case "$mode" in
  submit)
    n="${1:?N, the number of shards}"
    out="${2:?OUT, the folder of the merged study}"
    shift 2
    wait_flag=()
    if [ "${1:-}" = "--wait" ]; then wait_flag=(--wait); shift; fi
    [ "${1:-}" = "--" ] || { echo "capacity_slurm.sh: expected -- before the study's options" >&2; exit 2; }
    shift
    [[ "$n" =~ ^[1-9][0-9]*$ ]] || { echo "capacity_slurm.sh: N must be a positive whole number, not '$n'" >&2; exit 2; }
    mkdir -p "$out.shards/logs"
    array=$(sbatch --parsable --array="1-$n" --output="$out.shards/logs/shard-%a.log" \
      "$0" shard "$n" "$out" -- "$@")
    array="${array%%;*}"
    echo "capacity_slurm.sh: shards: job $array (tasks 1-$n)"
    merge=$(sbatch --parsable "${wait_flag[@]}" --dependency="afterok:$array" --kill-on-invalid-dep=yes \
      --output="$out.shards/logs/merge.log" "$0" merge "$n" "$out")
    merge="${merge%%;*}"
    echo "capacity_slurm.sh: merge: job $merge (after $array)"
    ;;
  shard)
    n="$1"
    out="$2"
    shift 3  # N OUT --
    i="${SLURM_ARRAY_TASK_ID:?not a Slurm array task}"
    exec "$afada" parking capacity "$@" --shard "$i/$n" --out "$out.shards/$i" -q
    ;;
  merge)
    n="$1"
    out="$2"
    shards=()
    for i in $(seq 1 "$n"); do shards+=("$out.shards/$i"); done
    exec "$afada" parking capacity-merge "${shards[@]}" --out "$out"
    ;;
  *)
    echo "capacity_slurm.sh: the first argument is submit (or shard, merge: what the jobs run)" >&2
    exit 2
    ;;
esac
