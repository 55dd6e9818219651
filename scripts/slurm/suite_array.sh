#!/bin/bash
# A crease benchmark suite as a Slurm job array: one shard per array task, then one merge job.
#   SUITE=graspability TRIALS=100 SHARDS=32 sbatch --array=0-31 scripts/slurm/suite_array.sh
#   sbatch --dependency=afterok:<array job id> --wrap \
#     "build/bin/crease bench merge out/graspability/shard_* --output out/graspability/all"
# Every shard regenerates its own scenes from the seeds, so shards need no shared state; the
# merge refuses overlapping, missing or mismatched shards.
#SBATCH --job-name=crease-suite
#SBATCH --cpus-per-task=2
#SBATCH --mem=4G
#SBATCH --time=04:00:00
#SBATCH --output=slurm-%A_%a.out
set -euo pipefail
: "${SUITE:=graspability}" "${TRIALS:=10}" "${OUT:=out/$SUITE}"
: "${SLURM_ARRAY_TASK_ID:?run me with sbatch --array}" "${SLURM_ARRAY_TASK_COUNT:?run me with sbatch --array}"
exec build/bin/crease bench --suite "$SUITE" --trials "$TRIALS" --jobs "${SLURM_CPUS_PER_TASK:-1}" --quiet \
  --shard "${SLURM_ARRAY_TASK_ID}/${SLURM_ARRAY_TASK_COUNT}" --output "$OUT/shard_${SLURM_ARRAY_TASK_ID}"
