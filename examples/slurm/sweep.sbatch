#!/usr/bin/env bash
# `auger slurm FILE --shards N` writes and submits the equivalent of this script for you. By hand,
# one shard of a sweep per array task. Submit the array, then the merge after it:
#   jid=$(sbatch --parsable --array=0-7 examples/slurm/sweep.sbatch sweeps/spacing.toml 8 shards)
#   sbatch --dependency=afterok:$jid --wrap "auger merge shards/* --out results"
# Site options (partition, account, time, --gres=gpu:1) go on the sbatch command line.
#SBATCH --job-name=auger-shard
#SBATCH --cpus-per-task=2
set -euo pipefail
file=$1; shards=$2; out=$3
auger sweep "$file" --shard "${SLURM_ARRAY_TASK_ID}/${shards}" --threads "${SLURM_CPUS_PER_TASK:-0}" \
  --out "$out/${SLURM_ARRAY_TASK_ID}"
