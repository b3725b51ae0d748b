#!/usr/bin/env bash
# A real single-node Slurm on localhost (Debian's slurm-wlm and munge), a 4-task job array of a
# small sweep (`mammoth sweep ... --shard $SLURM_ARRAY_TASK_ID/4`) and a dependent merge job, as
# docs/cluster.md describes; the merged cases.csv and summary.md must equal `mammoth sweep --jobs
# 1` of the same sweep, merged. Needs root and apt (it installs the packages when sbatch is
# missing); without them it says why and exits 0, so that CI runs it where it can.
# Usage: ci/slurm_sweep.sh TARGET/release/mammoth
set -euo pipefail
cd "$(dirname "$0")/.."
mammoth="$(realpath "${1:?usage: ci/slurm_sweep.sh PATH/TO/mammoth}")"

if ! command -v sbatch >/dev/null; then
    if [ "$(id -u)" != 0 ] || ! command -v apt-get >/dev/null; then
        echo "slurm_sweep: skipped: Slurm is not installed and this is not root with apt-get"
        exit 0
    fi
    if ! { DEBIAN_FRONTEND=noninteractive apt-get install -y -q slurm-wlm munge >/dev/null 2>&1 ||
        { apt-get update -q >/dev/null 2>&1 &&
            DEBIAN_FRONTEND=noninteractive apt-get install -y -q slurm-wlm munge >/dev/null 2>&1; }; }; then
        echo "slurm_sweep: skipped: apt-get could not install slurm-wlm and munge here"
        exit 0
    fi
fi

work="$(mktemp -d /tmp/mammoth-slurm.XXXXXX)"
chmod 755 "$work"
node="$(hostname -s)"
cpus="$(nproc)"
conf="$work/slurm.conf"
cat >"$conf" <<CONF
ClusterName=mammoth-ci
SlurmctldHost=$node(127.0.0.1)
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
JobAcctGatherType=jobacct_gather/none
SwitchType=switch/none
MpiDefault=none
ReturnToService=2
SlurmctldPidFile=$work/slurmctld.pid
SlurmdPidFile=$work/slurmd.pid
SlurmdSpoolDir=$work/slurmd
StateSaveLocation=$work/state
SlurmctldLogFile=$work/slurmctld.log
SlurmdLogFile=$work/slurmd.log
SchedulerType=sched/backfill
SelectType=select/cons_tres
SelectTypeParameters=CR_CPU
NodeName=$node NodeAddr=127.0.0.1 CPUs=$cpus State=UNKNOWN
PartitionName=ci Nodes=$node Default=YES MaxTime=INFINITE State=UP
CONF
mkdir -p "$work/slurmd" "$work/state"
export SLURM_CONF="$conf"

cleanup() {
    [ -f "$work/slurmd.pid" ] && kill "$(cat "$work/slurmd.pid")" 2>/dev/null || true
    [ -f "$work/slurmctld.pid" ] && kill "$(cat "$work/slurmctld.pid")" 2>/dev/null || true
    [ -f "$work/munged.pid" ] && kill "$(cat "$work/munged.pid")" 2>/dev/null || true
}
trap cleanup EXIT

# munge: a key of our own and a daemon on its own socket.
mkdir -p "$work/munge"
chmod 700 "$work/munge"
mungekey --create --keyfile="$work/munge/munge.key" --force >/dev/null 2>&1 ||
    dd if=/dev/urandom of="$work/munge/munge.key" bs=1 count=1024 2>/dev/null
chmod 400 "$work/munge/munge.key"
socket="$work/munge/munge.socket"
munged --force --key-file="$work/munge/munge.key" --socket="$socket" \
    --pid-file="$work/munged.pid" --log-file="$work/munge/munged.log" --seed-file="$work/munge/seed"
echo "AuthInfo=socket=$socket" >>"$conf"

slurmctld -f "$conf"
slurmd -f "$conf" -N "$node"
for _ in $(seq 60); do
    sinfo -h -o %T 2>/dev/null | grep -qE '^(idle|mixed|allocated)' && break
    sleep 1
done
if ! sinfo -h -o %T | grep -qE '^(idle|mixed|allocated)'; then
    echo "slurm_sweep: the node did not come up:"
    sinfo || true
    tail -20 "$work/slurmctld.log" "$work/slurmd.log" || true
    exit 1
fi

# The sweep: 2 speeds x 2 seeds of a short drive.
cp scenarios/driving_trial1.toml "$work/drive.toml"
sed -i 's/^duration_s = .*/duration_s = 6.0/' "$work/drive.toml"
cat >"$work/sweep.toml" <<SWEEP
description = "CI: a short drive at two speeds"
scenarios = ["drive.toml"]
seeds = [1, 2]
summary = ["distance_m"]

[[grid]]
field = "task.max_speed_mps"
values = [0.05, 0.1]
SWEEP

cat >"$work/array.sh" <<ARRAY
#!/bin/sh
exec "$mammoth" sweep "$work/sweep.toml" --out "$work/slurm" --shard "\$SLURM_ARRAY_TASK_ID/4" --jobs 1
ARRAY
chmod +x "$work/array.sh"
array=$(sbatch --parsable --array=1-4 --chdir="$work" --output="$work/array-%a.log" "$work/array.sh")
merge=$(sbatch --parsable --dependency="afterok:$array" --chdir="$work" --output="$work/merge.log" \
    --wrap "\"$mammoth\" sweep merge \"$work/slurm\"")
# What the jobs printed, and what slurmd saw, when something went wrong.
report() {
    echo "slurm_sweep: $1"
    squeue || true
    for f in "$work"/array-*.log "$work/merge.log"; do
        [ -f "$f" ] && { echo "--- $f"; cat "$f"; }
    done
    echo "--- slurmd.log"
    tail -30 "$work/slurmd.log" || true
    exit 1
}
for _ in $(seq 300); do
    [ -z "$(squeue -h -j "$array,$merge" 2>/dev/null)" ] && break
    # A failed array task leaves the merge job waiting on afterok for ever.
    if squeue -h -j "$merge" -o %r 2>/dev/null | grep -q DependencyNeverSatisfied; then
        scancel "$merge" || true
        report "an array task failed, so the merge job cannot run"
    fi
    sleep 1
done
[ -n "$(squeue -h -j "$array,$merge" 2>/dev/null)" ] && report "the jobs did not finish in 300 s"
[ -f "$work/slurm/cases.csv" ] || report "the merge job wrote no cases.csv"
cat "$work"/array-*.log "$work/merge.log"

"$mammoth" sweep "$work/sweep.toml" --out "$work/local" --jobs 1
"$mammoth" sweep merge "$work/local"
for f in cases.csv summary.md; do
    if ! cmp -s "$work/slurm/$f" "$work/local/$f"; then
        echo "slurm_sweep: $f differs between the Slurm array and --jobs 1"
        diff "$work/slurm/$f" "$work/local/$f" || true
        exit 1
    fi
done
echo "slurm_sweep: the 4-task array and its merge job equal --jobs 1 ($(($(wc -l <"$work/local/cases.csv") - 1)) cases)"
