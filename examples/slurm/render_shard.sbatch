#!/usr/bin/env bash
# One task of a Slurm job array: shard $SLURM_ARRAY_TASK_ID of $SHARDS of a sightline scene.
#
#   sbatch --array=0-$((N-1)) --export=ALL,SCENE=/path/scene.toml,SHARDS=$N render_shard.sbatch
#
# Each task renders the I-th of N equal, contiguous parts of the scene's (frame x camera) work
# into <output dir>.shard-I-of-N beside the run folder, and nothing else. Results do not depend
# on the thread count, so give each task the cores it asks for (--cpus-per-task).
# SIGHTLINE: the sightline command (default: `sightline` on PATH).
#SBATCH --job-name=sightline-shard
#SBATCH --cpus-per-task=1
#SBATCH --output=sightline-shard-%A_%a.out
set -euo pipefail
: "${SCENE:?set SCENE to the scene file (sbatch --export=ALL,SCENE=...)}"
SHARDS="${SHARDS:-${SLURM_ARRAY_TASK_COUNT:?run this script as a job array: sbatch --array=0-\$((N-1))}}"
exec "${SIGHTLINE:-sightline}" render "$SCENE" --quiet \
    --threads "${SLURM_CPUS_PER_TASK:-1}" \
    --shard "${SLURM_ARRAY_TASK_ID:?not a job array task}/${SHARDS}"
