#!/bin/bash
# Workers as a Slurm job array, for a coordinator that runs outside the allocation (a
# `rayfarm serve`, or a one-shot `rayfarm render --listen`, on a login or service node): one
# rayfarm-worker per array task, on the CPUs Slurm gives that task. The array can start before
# the coordinator or after it.
#   sbatch --array=0-15 --cpus-per-task=8 deploy/slurm/rayfarm-workers.sbatch tcp://render-host:5555
#   RAYFARM_ONCE=0 sbatch --array=0-15 ... rayfarm-workers.sbatch tcp://farm-host:5555  (for serve)
# Every argument after the endpoint goes to each worker (e.g. --max-spp 16).
# Keys: $RAYFARM_KEYS (default ~/.rayfarm, on the shared file system, mode 0700) holds worker.key
# and coordinator.pub, made once with rayfarm keygen (deploy/README.md, "Keys").
# RAYFARM_ONCE=0 keeps each worker for the coordinator's next render too (until the array is
# cancelled or its time runs out): the mode for `rayfarm serve`, whose workers take job after
# job. By default a worker exits when its render is over, so the array ends with it.
#SBATCH --job-name=rayfarm-workers
#SBATCH --ntasks=1
#SBATCH --cpus-per-task=4
#SBATCH --time=01:00:00
#SBATCH --output=rayfarm-workers-%A_%a.log
set -euo pipefail

endpoint=${1:?usage: sbatch --array=0-N rayfarm-workers.sbatch tcp://HOST:PORT [WORKER FLAGS...]}
shift
bin=${RAYFARM_BIN:-$(dirname "$(command -v rayfarm-worker)")}
keys=${RAYFARM_KEYS:-$HOME/.rayfarm}
once=()
[ "${RAYFARM_ONCE:-1}" = 0 ] || once=(--once)

# The worker replaces this shell, so this pid is the one the coordinator's log names, and a
# scancel's SIGTERM reaches the worker itself (which then hands its tiles back).
echo "rayfarm-workers: array task ${SLURM_ARRAY_TASK_ID:-none} of job" \
     "${SLURM_ARRAY_JOB_ID:-${SLURM_JOB_ID:-none}} on $(hostname), worker pid $$"
exec "$bin/rayfarm-worker" --connect "$endpoint" \
    --key "$keys/worker.key" --coordinator-key "$keys/coordinator.pub" \
    --threads "${SLURM_CPUS_PER_TASK:-1}" "${once[@]}" "$@"
