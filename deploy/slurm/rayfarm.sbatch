#!/bin/bash
# One farm render on a Slurm allocation: the coordinator runs in the batch step (on the first
# node), one rayfarm-worker per node uses every CPU Slurm gives it.
#   rayfarm bundle scenes/showcase.sdl -o showcase.rfb
#   sbatch --nodes=8 deploy/slurm/rayfarm.sbatch showcase.rfb out/showcase.png
# SCENE is a scene bundle (one file, the same wherever the job's first node finds it) or a
# scene file whose assets are readable from that node. Every argument after OUTPUT goes to
# rayfarm render (e.g. --width 1920 --height 1080 --spp 8).
# Keys: $RAYFARM_KEYS (default ~/.rayfarm, on the shared file system, mode 0700) holds
# coordinator.key, coordinator.pub, worker.key and authorized-workers/worker.pub, made once
# with rayfarm keygen (deploy/README.md, "Keys"); every node runs as you and reads them there.
# RAYFARM_LISTEN_HOST: the address the coordinator listens on (default every interface of the
# first node; 127.0.0.1 keeps a one-node job's farm off the network).
#SBATCH --job-name=rayfarm
#SBATCH --nodes=4
#SBATCH --ntasks-per-node=1
#SBATCH --cpus-per-task=16
#SBATCH --time=01:00:00
#SBATCH --output=rayfarm-%j.log
set -euo pipefail

scene=${1:?usage: sbatch rayfarm.sbatch SCENE.rfb OUTPUT [RENDER FLAGS...]}
output=${2:?usage: sbatch rayfarm.sbatch SCENE.rfb OUTPUT [RENDER FLAGS...]}
shift 2
bin=${RAYFARM_BIN:-$(dirname "$(command -v rayfarm)")}
port=${RAYFARM_PORT:-5555}
listen_host=${RAYFARM_LISTEN_HOST:-*}
keys=${RAYFARM_KEYS:-$HOME/.rayfarm}
coordinator=$(scontrol show hostnames "$SLURM_JOB_NODELIST" | head -n 1)

# --once: each worker exits when the render is over, so the step (and the job) ends.
srun --ntasks="$SLURM_JOB_NUM_NODES" --ntasks-per-node=1 --cpus-per-task="$SLURM_CPUS_PER_TASK" \
    "$bin/rayfarm-worker" --connect "tcp://$coordinator:$port" \
    --key "$keys/worker.key" --coordinator-key "$keys/coordinator.pub" \
    --threads "$SLURM_CPUS_PER_TASK" --once &
workers=$!

status=0
"$bin/rayfarm" render "$scene" -o "$output" --listen "tcp://$listen_host:$port" \
    --key "$keys/coordinator.key" --authorized-workers "$keys/authorized-workers" \
    --worker-timeout 300 --stats "${output%.*}.stats.json" "$@" || status=$?
# On failure the workers were not released: stop them.
[ "$status" -eq 0 ] || kill "$workers" 2>/dev/null || true
wait "$workers" || true
exit "$status"
