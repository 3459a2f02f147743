#!/usr/bin/env bash
# A one-node Slurm on this machine (no systemd): munge, slurmctld and slurmd on localhost,
# then the shipped array job (examples/slurm/capture-array.sbatch) and its dependent merge job
# (merge.sbatch, --dependency=afterok), and the merged tables compared byte for byte with the
# run on one machine. Needs root and the Debian packages slurm-wlm and munge; BIN is the
# overturn binary. Stops the daemons it started, whatever happens.
set -euo pipefail
BIN=${1:?usage: slurm.sh OVERTURN_BINARY}
BIN=$(readlink -f "$BIN")
cd "$(dirname "$0")/.."
scratch=$(mktemp -d /tmp/overturn-slurm.XXXXXX)
pids=()
cleanup() {
  for p in "${pids[@]}"; do kill "$p" 2>/dev/null || true; done
  pkill -x munged 2>/dev/null || true
}
trap cleanup EXIT

host=$(hostname -s)
cpus=$(nproc)
mkdir -p /run/munge "$scratch"/{state,spool,log}
chown munge:munge /run/munge
chmod 0755 /run/munge
test -s /etc/munge/munge.key || { /usr/sbin/mungekey --create 2>/dev/null || /usr/sbin/create-munge-key -f; }
chown munge:munge /etc/munge/munge.key
runuser -u munge -- /usr/sbin/munged
munge -n | unmunge | grep -q 'STATUS: *Success'

conf="$scratch/slurm.conf"
cat > "$conf" <<CONF
ClusterName=overturn-ci
SlurmctldHost=${host}(127.0.0.1)
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
CredType=cred/munge
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
JobCompType=jobcomp/none
MpiDefault=pmix
ReturnToService=2
MailProg=/bin/true
StateSaveLocation=$scratch/state
SlurmdSpoolDir=$scratch/spool
SlurmctldPidFile=$scratch/slurmctld.pid
SlurmdPidFile=$scratch/slurmd.pid
SlurmctldLogFile=$scratch/log/slurmctld.log
SlurmdLogFile=$scratch/log/slurmd.log
NodeName=${host} NodeAddr=127.0.0.1 CPUs=${cpus} State=UNKNOWN
PartitionName=ci Nodes=${host} Default=YES MaxTime=INFINITE State=UP
CONF
export SLURM_CONF="$conf"
slurmctld -D -f "$conf" > "$scratch/log/ctld.out" 2>&1 &
pids+=($!)
slurmd -D -f "$conf" > "$scratch/log/d.out" 2>&1 &
pids+=($!)
for _ in $(seq 100); do
  state=$(sinfo -h -o %t 2>/dev/null | head -1 || true)
  [ "$state" = idle ] && break
  sleep 0.2
done
[ "$state" = idle ] || { echo "slurm did not come up (state '$state')"; tail -20 "$scratch"/log/*; exit 1; }
echo "slurm up: $(sinfo -h -o '%P %t %c')"

# The shipped scripts, small: 3 array tasks of one CPU each.
out="$scratch/cluster"
export OVERTURN="$BIN" SAMPLES=6000 EPS=4e-3 ENGINE=batch OUT="$out"
array=$(sbatch --parsable --array=0-2 --cpus-per-task=1 \
  --output="$scratch/log/array-%a.log" examples/slurm/capture-array.sbatch)
merge=$(sbatch --parsable --dependency="afterok:$array" \
  --output="$scratch/log/merge.log" examples/slurm/merge.sbatch)
echo "array job $array, merge job $merge"
for _ in $(seq 600); do
  [ -z "$(squeue -h -j "$array,$merge" 2>/dev/null)" ] && break
  sleep 0.5
done
test -z "$(squeue -h -j "$array,$merge" 2>/dev/null)" || { echo "jobs still queued after 5 min"; squeue; exit 1; }
cat "$scratch"/log/array-*.log "$scratch"/log/merge.log
ls "$out"

serial="$scratch/serial"
"$BIN" capture bodies/rotor_case1.toml -q --engine batch --samples 6000 --eps 4e-3 --seed 1 --out "$serial"
for f in rotor_case1_capture.csv rotor_case1_capture_samples.csv; do
  cmp "$serial/$f" "$out/$f"
  echo "same bytes: $f (3 Slurm array tasks + merge job against one machine)"
done
rm -rf "$scratch"
