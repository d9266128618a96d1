#!/usr/bin/env bash
# The Slurm files of deploy/slurm/ run for real, on a one-node Slurm cluster this test starts
# and stops: munged, slurmctld and slurmd from Debian, with a slurm.conf, a munge key, state,
# spool and logs in a temporary folder of their own (SLURM_CONF points there; no system-wide
# Slurm or munge file is read or touched), on ports free at run time, on loopback only.
# One scenario a run; each must end with the single-process image, byte for byte:
#   array       deploy/slurm/rayfarm-workers.sbatch as `sbatch --array=0-1`, one 1-thread
#               worker per array task, for a coordinator that this test runs outside Slurm;
#               both array tasks must have rendered tiles
#   allocation  deploy/slurm/rayfarm.sbatch as a one-node `sbatch --nodes=1` job on a scene
#               bundle (rayfarm bundle): the coordinator in the batch step and one worker
#               beside it, started by srun
#   serve       a long-lived `rayfarm serve` outside Slurm (CURVE keys of the run, the HTTP
#               API on loopback) and rayfarm-workers.sbatch as a long-lived array
#               (RAYFARM_ONCE=0); two jobs submitted with `rayfarm submit` one after the
#               other, each read with `rayfarm wait -o`: the same workers render both, and
#               stay until `scancel` of the array; then serve is stopped with SIGTERM
# The times from the test's start to the node idle, and to the end, are printed.
#
# Needs root (slurmd starts jobs as their owner) and Slurm and munge (deploy/install-deps.sh
# installs them); exits 77 (ctest's skip) saying why without them. A daemon that does not start
# fails the test with the tail of its log. Every daemon, job step and task it starts is gone on
# every exit path, and no run outlives its own budget (below ctest's timeout, so the trap runs).
#
# Usage: farm_slurm_test.sh array|allocation|serve RAYFARM RAYFARM_WORKER SCENE
set -u -o pipefail
export LC_ALL=C  # a dot in every number we print

readonly kSkip=77
readonly kBudgetSeconds=150
if [ $# -ne 4 ]; then
    echo "usage: $0 array|allocation|serve RAYFARM RAYFARM_WORKER SCENE" >&2
    exit 2
fi
readonly scenario=$1
case $scenario in
    array | allocation | serve) ;;
    *) echo "$0: unknown scenario '$scenario'" >&2; exit 2 ;;
esac
rayfarm=$(readlink -f "$2")
worker_bin=$(readlink -f "$3")
scene=$(readlink -f "$4")
readonly rayfarm worker_bin scene
readonly deploy=$(cd "$(dirname "$0")/../../deploy/slurm" && pwd)
# Small enough for seconds, in tiles enough that two workers both get some.
readonly kImage=(--width 64 --height 48 --spp 2 --tile 8)
readonly kTiles=$(((64 / 8) * (48 / 8)))
# Each worker sleeps this long on a tile (no pixel changes), so that neither takes them all.
readonly kTileDelayMs=40

readonly started=$EPOCHREALTIME
elapsed() { awk -v a="$started" -v b="$EPOCHREALTIME" 'BEGIN { printf "%.2f", b - a }'; }
say() { printf 'slurm %s: %s\n' "$scenario" "$*"; }
skip() {
    say "SKIPPED: $*"
    exit $kSkip
}

# ---- preconditions, before anything is made
[ "$(id -u)" = 0 ] || skip "needs root: slurmd starts every job as its owner (running as uid $(id -u))"
for tool in munged slurmctld slurmd sbatch sinfo squeue scontrol scancel; do
    command -v $tool >/dev/null ||
        skip "Slurm is not installed here: no '$tool' (deploy/install-deps.sh installs" \
             "slurmctld, slurmd, slurm-client and munge)"
done
for program in "$rayfarm" "$worker_bin"; do
    [ -x "$program" ] || { say "FAILED: no program $program (build it first)"; exit 1; }
done

# munged refuses a socket in a folder others cannot enter, so the folder is 0755; what is
# secret (the munge key, the farm's keys) lives in 0700 folders inside it.
work=$(mktemp -d /tmp/rayfarm-slurm.XXXXXX) || exit 1
chmod 755 "$work"
mkdir -m 700 "$work/munge-key" "$work/keys"
mkdir -m 755 "$work/munge" "$work/state" "$work/spool" "$work/log" "$work/pids" "$work/out"
readonly conf=$work/slurm.conf
# Every Slurm command of this test, and through sbatch every job, reads this file only.
slurm() { SLURM_CONF=$conf timeout 20 "$@"; }

dump_logs() {
    local log
    for log in "$work"/log/* "$work"/out/*; do
        [ -s "$log" ] || continue
        # A Slurm daemon says the same on stderr as in its log file, and on stderr only what
        # comes before the file is open.
        [[ $log == *.stderr && -s ${log%.stderr}.log ]] && continue
        echo "---- last lines of ${log#"$work"/}"
        tail -n 25 "$log"
    done
}
fail() {
    say "FAILED: $*"
    dump_logs
    exit 1
}

# ---- what to stop and remove, on every exit path
# Each process started here writes its pid into pids/NAME.pid. Slurm's own children
# (slurmstepd, and the jobs' scripts and tasks under it) are not ours: they are found by the
# SLURM_CONF in their environment, which slurmd and sbatch hand down and which names this run's
# folder only.
ours_by_environment() {
    local environ pid
    # One grep over every environment: NUL-separated variables, each compared whole.
    for environ in $(grep -lzxF "SLURM_CONF=$conf" /proc/[0-9]*/environ 2>/dev/null); do
        pid=${environ#/proc/}
        pid=${pid%/environ}
        [ "$pid" = $$ ] || echo "$pid"
    done
}
stop_pids() {  # SIGTERM, three seconds to go quietly, then SIGKILL
    local pid waited=0
    [ $# -gt 0 ] || return 0
    kill -TERM "$@" 2>/dev/null
    for pid in "$@"; do
        while kill -0 "$pid" 2>/dev/null && [ $waited -lt 30 ]; do
            sleep 0.1
            waited=$((waited + 1))
        done
        kill -KILL "$pid" 2>/dev/null
    done
}
cleanup() {
    local rc=$? file pids=() since=$EPOCHREALTIME
    trap - EXIT INT TERM HUP
    # A reader gone (a closed pipe) must not end the cleanup half way: writes then just fail.
    trap '' PIPE
    # The jobs first, while slurmctld can still end them in order.
    if [ -s "$conf" ] && [ -f "$work/pids/slurmctld.pid" ]; then
        slurm scancel --full --quiet --user root >/dev/null 2>&1
    fi
    for file in "$work"/pids/*.pid; do
        [ -f "$file" ] && pids+=("$(cat "$file")")
    done
    stop_pids "${pids[@]}"
    for pid in "${pids[@]}"; do wait "$pid" 2>/dev/null; done
    mapfile -t pids < <(ours_by_environment)
    stop_pids "${pids[@]}"
    rm -rf "$work"
    say "stopped every daemon and job in $(awk -v a="$since" -v b="$EPOCHREALTIME" \
        'BEGIN { printf "%.2f", b - a }') s"
    exit $rc
}
trap cleanup EXIT
trap 'exit 130' INT
trap 'exit 143' TERM
trap 'exit 129' HUP
trap 'exit 141' PIPE

readonly deadline=$((SECONDS + kBudgetSeconds))
# Runs "$@" (a command) until it succeeds, every 0.1 s, for at most $1 seconds and never past
# the budget. True if it did.
wait_until() {
    local until=$((SECONDS + $1))
    shift
    [ $until -gt $deadline ] && until=$deadline
    until "$@"; do
        [ $SECONDS -ge $until ] && return 1
        sleep 0.1
    done
}
exited() { ! kill -0 "$1" 2>/dev/null; }

# Starts "$@" in the background as NAME ($1), its output in log/NAME.stderr, its pid recorded.
start() {
    local name=$1
    shift
    "$@" >"$work/log/$name.stderr" 2>&1 &
    echo $! >"$work/pids/$name.pid"
}
pid_of() { cat "$work/pids/$1.pid"; }

# Sets the variable named $1 to a TCP port that nothing on this machine uses, in any state,
# and that no earlier call chose: above Slurm's defaults (6817-6819), below the ephemeral range
# (so no outgoing connection takes it meanwhile). The moment between choosing and binding is a
# race with other programs that we accept.
used_ports=" "
free_port() {
    local port line hex in_use=" "
    while read -r _ line _; do
        hex=${line##*:}
        [[ $hex =~ ^[0-9A-Fa-f]{4}$ ]] && in_use+="$((16#$hex)) "
    done < <(cat /proc/net/tcp /proc/net/tcp6 2>/dev/null)
    for _ in $(seq 200); do
        port=$((20000 + RANDOM % 12000))
        [[ $in_use$used_ports == *" $port "* ]] && continue
        used_ports+="$port "
        printf -v "$1" %s "$port"
        return 0
    done
    return 1
}

# ---- munge: its own key, socket, pid and log files
host=$(hostname -s)
dd if=/dev/urandom of="$work/munge-key/munge.key" bs=1024 count=1 status=none
chmod 400 "$work/munge-key/munge.key"
readonly munge_socket=$work/munge/munge.socket
start munged munged --foreground --force --socket="$munge_socket" \
    --key-file="$work/munge-key/munge.key" --pid-file="$work/munge/munged.pid" \
    --log-file="$work/log/munged.log" --seed-file="$work/munge/munged.seed"
wait_until 10 test -S "$munge_socket" || {
    exited "$(pid_of munged)" && fail "munged exited at start"
    fail "munged made no socket within 10 s"
}

# ---- Slurm: one node, this host, two CPUs, one partition, no cgroups
free_port ctld_port && free_port slurmd_port || fail "no free TCP port found"
cat >"$conf" <<EOF
# A one-node cluster for farm_slurm_test.sh, deleted with its folder.
ClusterName=rayfarmtest
SlurmctldHost=$host(127.0.0.1)
SlurmctldPort=$ctld_port
SlurmdPort=$slurmd_port
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
CredType=cred/munge
AuthInfo=socket=$munge_socket
# Bind to the address this host resolves to, not to every interface.
CommunicationParameters=NoCtldInAddrAny,NoInAddrAny
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SelectType=select/cons_tres
SelectTypeParameters=CR_CPU
SchedulerType=sched/builtin
MpiDefault=none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
MailProg=/bin/true
ReturnToService=2
# The CPUs below whatever this machine has: the same cluster on every machine.
SlurmdParameters=config_overrides
StateSaveLocation=$work/state
SlurmdSpoolDir=$work/spool
SlurmctldPidFile=$work/state/slurmctld.pid
SlurmdPidFile=$work/spool/slurmd.pid
SlurmctldLogFile=$work/log/slurmctld.log
SlurmdLogFile=$work/log/slurmd.log
SlurmctldDebug=info
SlurmdDebug=info
NodeName=$host NodeAddr=127.0.0.1 CPUs=2 State=UNKNOWN
PartitionName=rayfarm Nodes=$host Default=YES MaxTime=10 State=UP
EOF
start slurmctld env SLURM_CONF="$conf" slurmctld -D -i
start slurmd env SLURM_CONF="$conf" slurmd -D -N "$host"

node_state() { slurm sinfo --noheader --nodes "$host" --format %t 2>/dev/null; }
node_idle() {
    exited "$(pid_of slurmctld)" && fail "slurmctld exited at start"
    exited "$(pid_of slurmd)" && fail "slurmd exited at start"
    [ "$(node_state)" = idle ]
}
wait_until 30 node_idle || fail "node $host is not idle 30 s after the start (state '$(node_state)')"
idle_after=$(elapsed)
say "node $host idle ${idle_after} s after the test started (slurmctld :$ctld_port, slurmd :$slurmd_port)"

# Fails unless each port given listens, on 127.0.0.1 only (local address 0100007F in
# /proc/net/tcp, and nothing in /proc/net/tcp6).
listen_addresses() {  # PORT: the local addresses listening on it, in /proc/net's hex
    local hex
    hex=$(printf '%04X' "$1")
    { awk '$4 == "0A" { print $2 }' /proc/net/tcp; awk '$4 == "0A" { print $2 }' /proc/net/tcp6; } |
        grep ":$hex$" | cut -d: -f1 | sort -u
}
listening_on() { [ -n "$(listen_addresses "$1")" ]; }
expect_loopback_only() {
    local port addresses
    for port in "$@"; do
        addresses=$(listen_addresses "$port")
        [ -n "$addresses" ] || fail "nothing listens on port $port"
        [ "$addresses" = 0100007F ] || fail "port $port listens on $addresses, not on 127.0.0.1 only"
    done
}
expect_loopback_only "$ctld_port" "$slurmd_port"

# ---- keys (deploy/README.md, "Keys"): the layout both batch scripts expect in $RAYFARM_KEYS
keys=$work/keys
mkdir -m 700 "$keys/authorized-workers"
for name in coordinator worker; do
    "$rayfarm" keygen -o "$keys/$name" >/dev/null || fail "rayfarm keygen -o $name"
done
mv "$keys/worker.pub" "$keys/authorized-workers/"
free_port farm_port || fail "no free TCP port found"

# ---- the single-process image
timeout 60 "$rayfarm" render "$scene" -o "$work/single.png" "${kImage[@]}" --threads 2 --quiet ||
    fail "the single-process render failed"

# Waits (bounded) for every job of $1 to leave the queue; then each must have COMPLETED with
# exit code 0:0 (scontrol keeps a finished job for MinJobAge, 300 s by default).
job_gone() { [ -z "$(slurm squeue --noheader --jobs "$1" 2>/dev/null)" ]; }
expect_completed() {
    local job=$1 states
    wait_until 30 job_gone "$job" || fail "job $job still queued or running: $(slurm squeue --jobs "$job")"
    states=$(slurm scontrol --oneliner show job "$job" | grep -o 'JobState=[A-Z_]* .* ExitCode=[0-9:]*' |
             sed 's/ .* / /')
    [ -n "$states" ] || fail "scontrol knows no job $job"
    grep -qv 'JobState=COMPLETED ExitCode=0:0' <<<"$states" &&
        fail "job $job did not complete cleanly: $(tr '\n' ';' <<<"$states")"
    return 0
}
job_env=(RAYFARM_BIN="$(dirname "$worker_bin")" RAYFARM_KEYS="$keys" SLURM_CONF="$conf")

case $scenario in
array)
    # The coordinator first, outside Slurm, as on a login node; then the array.
    start coordinator env TZ=UTC "$rayfarm" --log-level info render "$scene" -o "$work/farm.png" \
        "${kImage[@]}" --listen "tcp://127.0.0.1:$farm_port" --key "$keys/coordinator.key" \
        --authorized-workers "$keys/authorized-workers" --worker-timeout 60 \
        --stats "$work/stats.json"
    submitted=$(env "${job_env[@]}" timeout 20 sbatch --parsable --array=0-1 --cpus-per-task=1 \
                    --time=5 --chdir="$work" --output="$work/out/array-%A_%a.log" \
                    "$deploy/rayfarm-workers.sbatch" "tcp://127.0.0.1:$farm_port" \
                    --test-tile-delay-ms $kTileDelayMs) || fail "sbatch --array=0-1 failed"
    job=${submitted%%;*}
    say "array job $job submitted $(elapsed) s after the start"
    wait_until 90 exited "$(pid_of coordinator)" || fail "the farm render did not finish in time"
    wait "$(pid_of coordinator)"
    status=$?
    [ $status -eq 0 ] || fail "the farm render exited with status $status"
    rendered=$(elapsed)
    expect_completed "$job"
    # Each task's worker pid (its log's first line), then its name in the coordinator's log
    # ("worker ID joined from HOST pid PID"), then its tiles in --stats.
    stats=$(tr -d ' \n' <"$work/stats.json")
    summary=""
    for task in 0 1; do
        log=$work/out/array-${job}_$task.log
        pid=$(sed -n 's/^rayfarm-workers: array task .* worker pid \([0-9]*\)$/\1/p' "$log" 2>/dev/null)
        [ -n "$pid" ] || fail "array task $task wrote no worker pid into ${log#"$work"/}"
        id=$(awk -v pid="$pid" '/ joined from / && index($0, " pid " pid " (") {
                 for (i = 1; i < NF; i++) if ($i == "worker") { print $(i + 1); exit } }' \
                 "$work/log/coordinator.stderr")
        [ -n "$id" ] || fail "array task $task's worker (pid $pid) never joined the render"
        [[ $id == worker/* ]] || fail "array task $task's worker was not admitted under its key: '$id'"
        tiles=$(grep -o "\"id\":\"$id\"[^}]*" <<<"$stats" | grep -o '"tiles":[0-9]*' | cut -d: -f2)
        [ "${tiles:-0}" -gt 0 ] || fail "array task $task's worker $id rendered no tile"
        summary+=" task $task: $id (pid $pid) $tiles tiles;"
    done
    say "farm image after $rendered s;$summary" ;;
allocation)
    # The batch script runs the coordinator on a scene bundle, as its usage line shows: one file
    # the first node reads, whatever folders the scene's assets came from.
    timeout 60 "$rayfarm" bundle "$scene" -o "$work/scene.rfb" ||
        fail "rayfarm bundle of the scene failed"
    # The image's metadata names the scene it came from (scene.rfb), so the reference is made
    # from the bundle too; that a bundle renders its scene's pixels is the cli tests' to show.
    timeout 60 "$rayfarm" render "$work/scene.rfb" -o "$work/single.png" "${kImage[@]}" \
        --threads 2 --quiet || fail "the single-process render of the bundle failed"
    # Its output lands beside the log.
    submitted=$(env "${job_env[@]}" RAYFARM_PORT="$farm_port" RAYFARM_LISTEN_HOST=127.0.0.1 \
                    timeout 20 sbatch --parsable --nodes=1 --ntasks-per-node=1 --cpus-per-task=2 \
                    --time=5 --chdir="$work" --output="$work/out/allocation-%j.log" \
                    "$deploy/rayfarm.sbatch" "$work/scene.rfb" "$work/farm.png" "${kImage[@]}") ||
        fail "sbatch --nodes=1 failed"
    job=${submitted%%;*}
    say "job $job submitted $(elapsed) s after the start"
    wait_until 90 job_gone "$job" || fail "job $job did not finish in time"
    expect_completed "$job"
    rendered=$(elapsed)
    [ -s "$work/farm.stats.json" ] || fail "the batch script's coordinator wrote no --stats"
    # One worker, admitted under the key "worker" (so over CURVE), rendered every tile.
    stats=$(tr -d ' \n' <"$work/farm.stats.json")
    records=$(grep -o '"id":"[^"]*"[^}]*"tiles":[0-9]*' <<<"$stats")
    [ "$(wc -l <<<"$records")" = 1 ] || fail "not one worker in the job's --stats: $records"
    id=$(sed 's/^"id":"\([^"]*\)".*/\1/' <<<"$records")
    [[ $id == worker/* ]] || fail "the worker was not admitted under its key 'worker': it is '$id'"
    tiles=${records##*:}
    [ "$tiles" = $kTiles ] || fail "worker $id rendered $tiles tiles, not all $kTiles"
    say "farm image after $rendered s; worker $id rendered all $tiles tiles" ;;
serve)
    # A second job of another shape, so that each job's image is checked against its own.
    image_b=(--width 48 --height 64 --spp 1 --tile 8)
    timeout 60 "$rayfarm" render "$scene" -o "$work/single-b.png" "${image_b[@]}" --threads 2 \
        --quiet || fail "the single-process render of the second job failed"
    start serve env TZ=UTC "$rayfarm" --log-level info serve --state "$work/serve-state" \
        --listen "tcp://127.0.0.1:$farm_port" --key "$keys/coordinator.key" \
        --authorized-workers "$keys/authorized-workers" --http 127.0.0.1:0
    # serve prints the HTTP port it bound (":0" asks for any free one) on stderr.
    http_port_known() {
        exited "$(pid_of serve)" && fail "rayfarm serve exited at start"
        http_port=$(sed -n 's|^rayfarm serve: HTTP API and dashboard on http://127.0.0.1:\([0-9]*\)/$|\1|p' \
                        "$work/log/serve.stderr")
        [ -n "$http_port" ]
    }
    wait_until 20 http_port_known || fail "rayfarm serve printed no HTTP address within 20 s"
    server=http://127.0.0.1:$http_port
    # serve binds the farm's port after the HTTP one.
    wait_until 10 listening_on "$farm_port" || fail "rayfarm serve does not listen on :$farm_port"
    expect_loopback_only "$farm_port" "$http_port"
    say "rayfarm serve up $(elapsed) s after the start (farm :$farm_port, HTTP :$http_port)"
    # GET /api/workers as lines "PID ID STATE TILES", on the standard library.
    workers_table() {
        timeout 10 python3 -c '
import json, sys, urllib.request
with urllib.request.urlopen(sys.argv[1] + "/api/workers", timeout=5) as answer:
    for w in json.load(answer)["workers"]:
        print(w["pid"], w["id"], w["state"], w["tiles"])' "$server"
    }
    submitted=$(env "${job_env[@]}" RAYFARM_ONCE=0 timeout 20 sbatch --parsable --array=0-1 \
                    --cpus-per-task=1 --time=5 --chdir="$work" \
                    --output="$work/out/array-%A_%a.log" "$deploy/rayfarm-workers.sbatch" \
                    "tcp://127.0.0.1:$farm_port" --test-tile-delay-ms $kTileDelayMs) ||
        fail "sbatch --array=0-1 failed"
    job=${submitted%%;*}
    say "long-lived array job $job submitted $(elapsed) s after the start"
    # Each task's worker pid, from the first line of its log.
    task_pid() {
        sed -n 's/^rayfarm-workers: array task .* worker pid \([0-9]*\)$/\1/p' \
            "$work/out/array-${job}_$1.log" 2>/dev/null
    }
    # Both tasks' workers joined under the key "worker" (so over CURVE), as /api/workers says.
    both_are() {  # STATE: true when both tasks' workers are in it (one read of the API)
        local task pid table
        table=$(workers_table 2>/dev/null) || return 1
        for task in 0 1; do
            pid=$(task_pid $task)
            [ -n "$pid" ] || return 1
            grep -q "^$pid worker/w[0-9]* $1 " <<<"$table" || return 1
        done
    }
    both_joined() { both_are idle; }
    wait_until 40 both_joined ||
        fail "the array's two workers did not both join rayfarm serve within 40 s:" \
             "$(workers_table 2>&1 | tr '\n' ';')"
    say "both array tasks' workers joined $(elapsed) s after the start"
    tiles_of_array() {  # the tiles the two tasks' workers rendered, every job together
        local table
        table=$(workers_table) || return 1
        awk -v a="$(task_pid 0)" -v b="$(task_pid 1)" \
            '$1 == a || $1 == b { sum += $4 } END { print sum + 0 }' <<<"$table"
    }
    # Job by job: submit, then `rayfarm wait -o`, which returns when the image is written.
    render_job() {  # NAME OUTPUT FLAGS...
        local name=$1 output=$2 id since=$EPOCHREALTIME
        shift 2
        id=$(timeout 30 "$rayfarm" submit "$scene" "$@" --name "$name" --owner slurm-test \
                 --server "$server") || fail "rayfarm submit of $name failed"
        [[ $id =~ ^[0-9]+$ ]] || fail "rayfarm submit of $name printed '$id', not a job id"
        timeout 60 "$rayfarm" wait "$id" -o "$output" --quiet --server "$server" ||
            fail "rayfarm wait $id ($name) failed or took over 60 s"
        say "job $id ($name): submitted and its image written in" \
            "$(awk -v a="$since" -v b="$EPOCHREALTIME" 'BEGIN { printf "%.2f", b - a }') s"
    }
    # serve publishes its workers' counts every moment, not at each tile: read them until due.
    array_tiles_reach() {  # N: true once the array's workers have N tiles or more
        tiles=$(tiles_of_array 2>/dev/null) && [ "$tiles" -ge "$1" ]
    }
    render_job first "$work/farm.png" "${kImage[@]}"
    wait_until 10 array_tiles_reach $kTiles ||
        fail "the array's workers rendered ${tiles:-?} tiles of the first job's $kTiles"
    tiles_first=$tiles
    # Long-lived: both tasks still run, the same workers still connected, idle again.
    running=$(slurm squeue --noheader --jobs "$job" --states RUNNING --format %i | wc -l)
    [ "$running" = 2 ] || fail "after the first job $running array task(s) run, not 2"
    wait_until 10 both_joined ||
        fail "after the first job the array's workers are not both idle in serve:" \
             "$(workers_table 2>&1 | tr '\n' ';')"
    render_job second "$work/farm-b.png" "${image_b[@]}"
    tiles_b=$(((48 / 8) * (64 / 8)))
    wait_until 10 array_tiles_reach $((tiles_first + tiles_b)) ||
        fail "the array's workers rendered $((${tiles:-0} - tiles_first)) tiles of the second" \
             "job's $tiles_b"
    cmp -s "$work/single-b.png" "$work/farm-b.png" ||
        fail "the second job's image differs from the single-process image:" \
             "$("$rayfarm" compare "$work/single-b.png" "$work/farm-b.png" | tr '\n' ' ')"
    summary=$(workers_table | awk '{ printf " %s (pid %s) %s tiles;", $2, $1, $4 }')
    rendered=$(elapsed)
    # scancel: each worker gets SIGTERM, says goodbye (serve marks it "left"), and exits.
    cancelled=$EPOCHREALTIME
    slurm scancel "$job" || fail "scancel $job failed"
    wait_until 40 job_gone "$job" || fail "the array $job is still there 40 s after scancel"
    states=$(slurm scontrol --oneliner show job "$job" | grep -o 'JobState=[A-Z_]*' | sort -u)
    [ "$states" = JobState=CANCELLED ] ||
        fail "after scancel the array's tasks are $(tr '\n' ' ' <<<"$states"), not CANCELLED"
    gone_after=$(awk -v a="$cancelled" -v b="$EPOCHREALTIME" 'BEGIN { printf "%.2f", b - a }')
    wait_until 10 both_are left || fail "serve does not show both workers left after scancel:" \
                                    "$(workers_table 2>&1 | tr '\n' ';')"
    # serve stops on SIGTERM, with status 0.
    kill -TERM "$(pid_of serve)"
    wait_until 15 exited "$(pid_of serve)" || fail "rayfarm serve still runs 15 s after SIGTERM"
    wait "$(pid_of serve)"
    status=$?
    [ $status -eq 0 ] || fail "rayfarm serve exited with status $status after SIGTERM"
    say "two jobs done after $rendered s;$summary array cancelled in $gone_after s; serve stopped" ;;
esac

[ -s "$work/farm.png" ] || fail "the farm wrote no image"
cmp -s "$work/single.png" "$work/farm.png" ||
    fail "the farm image differs from the single-process image:" \
         "$("$rayfarm" compare "$work/single.png" "$work/farm.png" | tr '\n' ' ')"
say "PASSED: the image is the single-process image, byte for byte; node idle after" \
    "$idle_after s, test done after $(elapsed) s"
