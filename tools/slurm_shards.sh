#!/usr/bin/env bash
# Runs a trailbed suite or sweep as a Slurm job array, one shard per task;
# trailbed merge then combines the shards' folders into results equal to one
# local run's. Every task needs the same build and the same scenario files
# (a shared file system), and writes only its own shard folder.
#
#   sbatch --array=1-8 tools/slurm_shards.sh sweep scenarios/stress/tread_contrast.yaml /shared/out
#   sbatch --dependency=afterok:<job id> --wrap "trailbed merge /shared/out/shard_* --out /shared/out/merged"
#
# A task that is preempted or killed can simply be resubmitted: a shard
# resumes where it stopped (finished runs are kept).
#SBATCH --job-name=trailbed
#SBATCH --cpus-per-task=2
#SBATCH --output=trailbed-%A_%a.log
set -euo pipefail
if [[ $# -ne 3 || ( "$1" != suite && "$1" != sweep ) ]]; then
  echo "usage: sbatch --array=1-N $0 suite|sweep INPUT OUT_DIR" >&2
  exit 2
fi
command="$1" input="$2" out="$3"
trailbed="${TRAILBED:-trailbed}"
shard="${SLURM_ARRAY_TASK_ID:?not in a Slurm job array}/${SLURM_ARRAY_TASK_COUNT:?not in a Slurm job array}"
exec "$trailbed" "$command" "$input" --shard "$shard" -j "${SLURM_CPUS_PER_TASK:-1}" \
  --out "$out/shard_${SLURM_ARRAY_TASK_ID}"
