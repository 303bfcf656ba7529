#!/usr/bin/env bash
# The merge job of a split sightline run: puts the N shard folders together into the run
# folder, byte for byte what an unsplit run writes (run.json also names the shards). Submit it
# to start after every task of the array succeeded:
#
#   sbatch --dependency=afterok:$ARRAY_JOB_ID --export=ALL,OUT=/path/run,SHARDS=$N merge.sbatch
#
# OUT: the scene's output folder (the shards lie beside it as OUT.shard-I-of-N).
# SIGHTLINE: the sightline command (default: `sightline` on PATH).
#SBATCH --job-name=sightline-merge
#SBATCH --cpus-per-task=1
#SBATCH --output=sightline-merge-%j.out
set -euo pipefail
: "${OUT:?set OUT to the run folder (sbatch --export=ALL,OUT=...)}"
: "${SHARDS:?set SHARDS to the number of shards}"
shards=()
for ((i = 0; i < SHARDS; i++)); do
    shards+=("${OUT}.shard-${i}-of-${SHARDS}")
done
"${SIGHTLINE:-sightline}" merge "$OUT" "${shards[@]}" --threads "${SLURM_CPUS_PER_TASK:-1}"
# The shards are no longer needed once the run folder is published.
if [ "${KEEP_SHARDS:-0}" != 1 ]; then
    rm -rf -- "${shards[@]}"
fi
