#!/usr/bin/env bash
# Submits a sightline scene as a Slurm job array of N shards and a merge job that starts after
# all of them succeeded; prints the two job ids.
#
#   examples/slurm/submit.sh SCENE N OUT [extra sbatch options...]
#
# OUT must be the scene's [output] dir (where the merged run goes; the shards lie beside it).
# Environment: SIGHTLINE (the command, default `sightline`), KEEP_SHARDS=1 to keep the shards.
set -euo pipefail
if [ $# -lt 3 ]; then
    echo "usage: $0 SCENE N OUT [sbatch options...]" >&2
    exit 2
fi
scene=$(realpath "$1") n=$2 out=$(realpath -m "$3")
shift 3
here=$(cd "$(dirname "$0")" && pwd)
array=$(sbatch --parsable "$@" --array=0-$((n - 1)) \
    --export=ALL,SCENE="$scene",SHARDS="$n" "$here/render_shard.sbatch")
array=${array%%;*}
merge=$(sbatch --parsable "$@" --dependency=afterok:"$array" \
    --export=ALL,OUT="$out",SHARDS="$n" "$here/merge.sbatch")
merge=${merge%%;*}
echo "$array $merge"
