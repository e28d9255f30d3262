#!/usr/bin/env bash
# A single-node Slurm for tests: munged, slurmctld and slurmd started as root from a
# slurm.conf written into SCRATCH (state, spool, logs, the munge key and socket
# there too, ports of its own), COMMAND run with SLURM_CONF pointing at it, and every
# daemon this script started stopped again by its process id, also when COMMAND or
# a start fails. Exits with COMMAND's status, or 77 (with the reason) when Slurm or
# munge is not installed or this is not root.
#
#   tests/slurm_single_node.sh SCRATCH -- COMMAND...
set -euo pipefail

scratch="${1:?usage: slurm_single_node.sh SCRATCH -- COMMAND...}"
shift
[ "${1:-}" = "--" ] && shift

for p in munged slurmctld slurmd sbatch squeue; do
  command -v "$p" >/dev/null || [ -x "/usr/sbin/$p" ] || {
    echo "SKIP: $p is missing: install Debian's slurm-wlm and munge (scripts/setup.sh)"
    exit 77
  }
done
[ "$(id -u)" -eq 0 ] || { echo "SKIP: starting slurmd and munged needs root"; exit 77; }
export PATH="$PATH:/usr/sbin"

mkdir -p "$scratch"/{state,spool,log,munge}
scratch="$(cd "$scratch" && pwd)"
pids=()
stop() {
  local pid
  for pid in "${pids[@]}"; do kill "$pid" 2>/dev/null || true; done
  for pid in "${pids[@]}"; do
    for _ in $(seq 1 50); do kill -0 "$pid" 2>/dev/null || break; sleep 0.1; done
    kill -9 "$pid" 2>/dev/null || true
  done
}
trap stop EXIT

# munge: a key of its own, its socket in the scratch folder.
dd if=/dev/urandom of="$scratch/munge/munge.key" bs=1024 count=1 status=none
chmod 0755 "$scratch/munge"
chmod 0400 "$scratch/munge/munge.key"
munged --foreground --force --key-file="$scratch/munge/munge.key" --socket="$scratch/munge/munge.socket" \
  --pid-file="$scratch/munge/munged.pid" --log-file="$scratch/log/munged.log" \
  --seed-file="$scratch/munge/munge.seed" >"$scratch/log/munged.out" 2>&1 &
pids+=($!)
for _ in $(seq 1 100); do [ -S "$scratch/munge/munge.socket" ] && break; sleep 0.05; done

# Ports from this process's id, clear of Slurm's defaults (6817, 6818).
port=$((20000 + ($$ % 20000) * 2))
cat > "$scratch/slurm.conf" <<CONF
ClusterName=afadatest
SlurmctldHost=localhost
SlurmctldPort=$port
SlurmdPort=$((port + 1))
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
AuthInfo=socket=$scratch/munge/munge.socket
CredType=cred/munge
StateSaveLocation=$scratch/state
SlurmdSpoolDir=$scratch/spool
SlurmctldPidFile=$scratch/slurmctld.pid
SlurmdPidFile=$scratch/slurmd.pid
SlurmctldLogFile=$scratch/log/slurmctld.log
SlurmdLogFile=$scratch/log/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
SchedulerType=sched/builtin
MpiDefault=none
ReturnToService=2
JobCompType=jobcomp/none
AccountingStorageType=accounting_storage/none
NodeName=localhost NodeAddr=127.0.0.1 CPUs=2 State=UNKNOWN
PartitionName=test Nodes=localhost Default=YES MaxTime=INFINITE State=UP
CONF
export SLURM_CONF="$scratch/slurm.conf"
slurmctld -D -i -f "$SLURM_CONF" >"$scratch/log/slurmctld.out" 2>&1 &
pids+=($!)
slurmd -D -N localhost -f "$SLURM_CONF" >"$scratch/log/slurmd.out" 2>&1 &
pids+=($!)
# Ready when the node takes jobs.
ready=0
for _ in $(seq 1 200); do
  if sinfo -h -o %t 2>/dev/null | grep -Eq '^(idle|mix|alloc)'; then ready=1; break; fi
  sleep 0.1
done
if [ "$ready" -ne 1 ]; then
  echo "slurm_single_node.sh: the node did not come up; logs:" >&2
  tail -n 20 "$scratch"/log/*.log >&2 || true
  exit 1
fi
status=0
"$@" || status=$?
if [ "$status" -ne 0 ]; then tail -n 20 "$scratch"/log/slurm*.log >&2 || true; fi
exit "$status"
