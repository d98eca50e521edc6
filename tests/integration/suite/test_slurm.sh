#!/usr/bin/env bash
# A sweep run as a Slurm job array (tools/slurm_shards.sh, one shard a
# task) on a single-node Slurm started here — munged, slurmctld and slurmd
# with a throw-away configuration — and merged: the same sweep.json as a
# local run. Registered only where slurm-wlm and munge are installed; there
# a Slurm that does not start is a failure (a broken install, not a skip).
#   test_slurm.sh TRAILBED WORK_DIR SOURCE_DIR
set -euo pipefail
trailbed="$1"
work="$2"
source_dir="$3"
fail() { echo "FAIL: $*" >&2; exit 1; }
[[ $(id -u) -eq 0 ]] || fail "starting slurmctld and slurmd needs root"
for tool in munged slurmctld slurmd sbatch scontrol sinfo; do
  command -v "$tool" >/dev/null || fail "no $tool (Debian packages slurm-wlm and munge)"
done
rm -rf "$work"
mkdir -p "$work/state" "$work/spool" "$work/log"
host="$(hostname -s)"
export SLURM_CONF="$work/slurm.conf"
cat >"$SLURM_CONF" <<CONF
ClusterName=trailbed_test
SlurmctldHost=$host
SlurmctldPort=6917
SlurmdPort=6918
SlurmUser=root
SlurmdUser=root
StateSaveLocation=$work/state
SlurmdSpoolDir=$work/spool
SlurmctldPidFile=$work/slurmctld.pid
SlurmdPidFile=$work/slurmd.pid
SlurmctldLogFile=$work/log/slurmctld.log
SlurmdLogFile=$work/log/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
ReturnToService=2
AuthType=auth/munge
NodeName=$host CPUs=$(nproc) State=UNKNOWN
PartitionName=test Nodes=$host Default=YES MaxTime=INFINITE State=UP
CONF
started_munge=0
if ! pgrep -x munged >/dev/null; then
  mkdir -p /run/munge
  chown munge:munge /run/munge 2>/dev/null || true
  munged --force >/dev/null 2>&1 || fail "munged does not start"
  started_munge=1
fi
stop() {
  scontrol shutdown >/dev/null 2>&1 || true
  sleep 1
  [[ -f "$work/slurmd.pid" ]] && kill "$(cat "$work/slurmd.pid")" 2>/dev/null || true
  [[ -f "$work/slurmctld.pid" ]] && kill "$(cat "$work/slurmctld.pid")" 2>/dev/null || true
  [[ $started_munge -eq 1 ]] && pkill -x munged || true
}
trap stop EXIT
slurmctld -f "$SLURM_CONF" || fail "slurmctld does not start"
slurmd -f "$SLURM_CONF" || fail "slurmd does not start"
for _ in $(seq 1 30); do
  sinfo -h -o %T 2>/dev/null | grep -q idle && break
  sleep 1
done
sinfo -h -o %T | grep -q idle || fail "the Slurm node did not come up: $(sinfo 2>&1 | tail -1)"

cat >"$work/tiny.yaml" <<'YAML'
world:
  sections: [{type: field, length_m: 30}]
  trail: {length_m: 30}
camera: {width: 160, height: 120, rate_hz: 10}
tracker: {processing_size: [80, 60], particles: 60}
run: {max_time_s: 8, overlay_every_s: 0}
YAML
cat >"$work/speed.yaml" <<'YAML'
scenario: tiny.yaml
seeds: [1, 2]
parameters:
  - {key: planner.speed_mps, values: [0.5, 0.8]}
YAML
TRAILBED="$trailbed" sbatch --wait --array=1-2 --cpus-per-task=1 --chdir="$work" --output="$work/log/task-%A_%a.log" \
  "$source_dir/tools/slurm_shards.sh" sweep "$work/speed.yaml" "$work/out" >/dev/null ||
  { cat "$work"/log/task-*.log; fail "the job array failed"; }
"$trailbed" merge "$work/out/shard_1" "$work/out/shard_2" --out "$work/out/merged" >/dev/null
"$trailbed" sweep "$work/speed.yaml" -j 2 --out "$work/local" >/dev/null 2>&1 || fail "local sweep"
cmp "$work/out/merged/sweep.json" "$work/local/sweep.json" || fail "the Slurm shards merged differ from a local run"
echo "slurm: a job array's shards merged equal the local sweep"
