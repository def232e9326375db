#!/bin/bash
# One shard of a chebrdf sweep per array task (slurm-sweep submits it):
#   sbatch --array=1-N sweep.sbatch N SWEEP-ARGS...
# Task K runs `chebrdf sweep SWEEP-ARGS... --shard K/N` and writes shard_K.json
# (atomically: a task killed at its time limit leaves none). SLURM_ARRAY_TASK_ID counts
# from 1, as --shard does; N is given, not taken from the array, so that one failed task
# can be rerun alone: sbatch --array=7 sweep.sbatch N SWEEP-ARGS...
#SBATCH --job-name=chebrdf-sweep
#SBATCH --output=sweep_%a.log
set -euo pipefail
N=$1
shift
K=$SLURM_ARRAY_TASK_ID
export RAYON_NUM_THREADS=${SLURM_CPUS_PER_TASK:-1}
chebrdf sweep "$@" --shard "$K/$N" --json --out "shard_$K.json"
