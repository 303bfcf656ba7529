#!/usr/bin/env bash
# CI: the Slurm example on a real single-node Slurm. Installs Debian's slurm-wlm and munge when
# missing, starts munged, slurmctld and slurmd on localhost from a minimal slurm.conf in a
# temporary folder (own ports, own munge socket, no accounting, no cgroups), submits
# examples/slurm/submit.sh (a job array of 3 shards and a merge job with
# --dependency=afterok), waits, and compares the merged folder with an unsplit run of the same
# scene: `diff -r` on every file but run.json and the unsplit run's frames cache (shards keep no
# decoded frames, so a merged folder has none), and run.json equal but for `merged_from` and
# that cache's entry. The
# daemons are stopped on every exit path. Needs root (as CI runs) and the release binary.
#
#   bash .ci/slurm.sh [path/to/sightline]
set -euo pipefail
cd "$(dirname "$0")/.."
root=$PWD
bin=$(realpath "${1:-${CARGO_TARGET_DIR:-$root/target}/release/sightline}")
[ -x "$bin" ] || { echo "slurm.sh: no sightline binary at $bin (build it with cargo build --release)" >&2; exit 1; }

if ! command -v slurmctld >/dev/null || ! command -v munged >/dev/null; then
    echo "-- installing slurm-wlm and munge"
    apt-get update -qq
    DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends slurm-wlm munge >/dev/null
fi

t=$(mktemp -d /tmp/sightline-slurm.XXXXXX)
chmod 755 "$t"
host=$(hostname -s)
export SLURM_CONF="$t/slurm.conf"
pids=()
stop() {
    local rc=$?
    set +e
    for f in "$t/slurmd.pid" "$t/slurmctld.pid" "$t/munged.pid"; do
        [ -s "$f" ] && kill "$(cat "$f" 2>/dev/null)" 2>/dev/null
    done
    # Wait for them to go, then make sure.
    for _ in $(seq 50); do
        alive=0
        for f in "$t/slurmd.pid" "$t/slurmctld.pid" "$t/munged.pid"; do
            [ -s "$f" ] && kill -0 "$(cat "$f" 2>/dev/null)" 2>/dev/null && alive=1
        done
        [ $alive = 0 ] && break
        sleep 0.1
    done
    for f in "$t/slurmd.pid" "$t/slurmctld.pid" "$t/munged.pid"; do
        [ -s "$f" ] && kill -9 "$(cat "$f" 2>/dev/null)" 2>/dev/null
    done
    if [ $rc != 0 ]; then
        echo "-- slurm.sh failed ($rc); logs:" >&2
        tail -n 30 "$t"/*.log "$t"/work/*.out 2>/dev/null >&2
    fi
    rm -rf "$t"
    exit $rc
}
trap stop EXIT

echo "-- munge"
mkdir -p "$t/munge"
dd if=/dev/urandom of="$t/munge/munge.key" bs=1024 count=1 status=none
chmod 700 "$t/munge"
chmod 400 "$t/munge/munge.key"
munged --force --key-file="$t/munge/munge.key" --socket="$t/munge/munge.socket" \
    --pid-file="$t/munged.pid" --log-file="$t/munged.log" --seed-file="$t/munge/seed"

echo "-- slurmctld and slurmd on $host"
mkdir -p "$t/state" "$t/spool" "$t/work"
cpus=$(nproc)
cat >"$SLURM_CONF" <<EOF
ClusterName=sightline-ci
SlurmctldHost=$host(127.0.0.1)
SlurmctldPort=16817
SlurmdPort=16818
AuthType=auth/munge
CredType=cred/munge
AuthInfo=socket=$t/munge/munge.socket
SlurmUser=root
SlurmdUser=root
StateSaveLocation=$t/state
SlurmdSpoolDir=$t/spool
SlurmctldPidFile=$t/slurmctld.pid
SlurmdPidFile=$t/slurmd.pid
SlurmctldLogFile=$t/slurmctld.log
SlurmdLogFile=$t/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
SchedulerType=sched/builtin
SelectType=select/cons_tres
SelectTypeParameters=CR_CPU
ReturnToService=2
MpiDefault=none
MinJobAge=600
NodeName=$host NodeAddr=127.0.0.1 CPUs=$cpus State=UNKNOWN
PartitionName=ci Nodes=$host Default=YES MaxTime=INFINITE State=UP
EOF
slurmctld -f "$SLURM_CONF"
slurmd -f "$SLURM_CONF"
for i in $(seq 120); do
    state=$(sinfo -h -o %T 2>/dev/null || true)
    [ "$state" = idle ] && break
    [ "$i" = 120 ] && { echo "slurm.sh: the node did not come up (state '$state')" >&2; exit 1; }
    sleep 0.5
done
echo "   node $host idle, $cpus CPU(s)"

echo "-- the scene, unsplit"
scene="$t/work/scene.toml"
cat >"$scene" <<EOF
[data]
path = "$root/examples/room_fire/data"
[optics]
preset = "polystyrene"
[[camera]]
name = "door"
eye = [0.5, 15.0, 2.0]
look_at = [30.0, 15.0, 2.0]
resolution = [48, 32]
[[camera]]
name = "side"
eye = [15.0, 0.5, 2.0]
look_at = [15.0, 30.0, 2.0]
resolution = [40, 24]
[frames]
start_s = 120.0
end_s = 300.0
stride = 4
[output]
dir = "run"
[figures]
contour_times_s = [240.0]
[[sign]]
name = "exit"
centre = [15.0, 0.0, 2.5]
width_m = 1.2
height_m = 0.4
width_direction = [1.0, 0.0, 0.0]
[[map]]
name = "exit"
target = "exit"
z_m = 1.8
spacing_m = 3.0
EOF
"$bin" render "$scene" --quiet --threads 1
mv "$t/work/run" "$t/work/whole"

echo "-- sbatch: array of 3 shards, then the merge (afterok)"
cd "$t/work"
read -r array merge < <(SIGHTLINE="$bin" bash "$root/examples/slurm/submit.sh" "$scene" 3 "$t/work/run")
echo "   array job $array, merge job $merge"
for i in $(seq 360); do
    left=$(squeue -h -j "$array,$merge" 2>/dev/null | wc -l)
    [ "$left" = 0 ] && break
    [ "$i" = 360 ] && { echo "slurm.sh: jobs still queued after 180 s" >&2; squeue >&2; exit 1; }
    sleep 0.5
done
for job in "$array" "$merge"; do
    states=$(scontrol -o show job "$job" | grep -o 'JobState=[A-Z_]*' | sort -u | tr '\n' ' ')
    echo "   job $job: $states"
    [ "$states" = "JobState=COMPLETED " ] || { echo "slurm.sh: job $job did not complete" >&2; exit 1; }
done
ls -d "$t"/work/run.shard-* 2>/dev/null && { echo "slurm.sh: the merge job left the shards" >&2; exit 1; }

echo "-- merged = unsplit"
for cache in frames_cache.bin lines_cache.bin; do
    [ ! -e "$t/work/run/$cache" ] || { echo "slurm.sh: a merged run holds $cache" >&2; exit 1; }
done
diff -r -x run.json -x frames_cache.bin -x lines_cache.bin "$t/work/whole" "$t/work/run"
python3 - "$t/work/whole/run.json" "$t/work/run/run.json" <<'EOF'
import json, sys
whole, merged = (json.load(open(p)) for p in sys.argv[1:3])
whole["files"] = [f for f in whole["files"] if f["path"] not in ("frames_cache.bin", "lines_cache.bin")]
shards = merged.pop("merged_from")
assert shards == [f"run.shard-{i}-of-3" for i in range(3)], shards
assert whole == merged, "run.json differs beyond merged_from"
print(f"   {len(merged['files'])} files equal; run.json equal but merged_from {shards}")
EOF
echo "slurm: 1 passed, 0 failed"
