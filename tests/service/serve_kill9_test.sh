#!/usr/bin/env bash
# rayfarm serve killed with SIGKILL in the middle of a job, then started again on the same
# --state: the job continues from the tiles the store kept and its image, read through the HTTP
# API, is the bytes rayfarm render writes. Binds 127.0.0.1 only; every process started here is
# killed on the way out.
#   tests/service/serve_kill9_test.sh RAYFARM SCENE
set -euo pipefail
rayfarm=$(realpath "$1")
scene=$2
work=$(mktemp -d)
serve_pid=
cleanup() {
    [ -n "$serve_pid" ] && kill -KILL "$serve_pid" 2>/dev/null || true
    # The local workers of a killed service die with it (PR_SET_PDEATHSIG); give them a moment.
    sleep 0.2
    [ -n "${KEEP:-}" ] || rm -rf "$work"
}
trap cleanup EXIT

start_serve() {  # LOG
    # 100 ms a tile: the 80 tiles take 4 s or more, so the kill after the 12th comes in the
    # middle even when a busy machine holds this script back a second or two.
    "$rayfarm" serve --state "$work/state" --workers 2 --http 127.0.0.1:0 \
        --test-worker-delay-ms 100 2> "$1" &
    serve_pid=$!
    for _ in $(seq 100); do
        port=$(sed -n 's|.*http://127.0.0.1:\([0-9]*\)/.*|\1|p' "$1")
        [ -n "$port" ] && return 0
        sleep 0.1
    done
    echo "serve did not start:"; cat "$1"; exit 1
}

# The client's side, on the standard library: upload the scene, submit, poll, fetch.
api() {  # COMMAND ARGS...
    python3 - "$port" "$@" <<'PY'
import hashlib, json, sys, time, urllib.request, urllib.error
port, command, args = sys.argv[1], sys.argv[2], sys.argv[3:]
base = f"http://127.0.0.1:{port}"
def call(method, path, body=None, ctype="application/json"):
    request = urllib.request.Request(base + path, data=body, method=method,
                                     headers={"Content-Type": ctype})
    try:
        with urllib.request.urlopen(request, timeout=10) as answer:
            return answer.status, answer.read()
    except urllib.error.HTTPError as e:
        return e.code, e.read()
if command == "submit":
    scene = open(args[0], "rb").read()
    digest = hashlib.sha256(scene).hexdigest()
    assert call("PUT", "/api/blobs/" + digest, scene, "application/octet-stream")[0] in (200, 201)
    job = {"name": "kill9", "owner": "test", "priority": 0,
           "settings": {"width": 160, "height": 120, "spp": 2, "tile": 16},
           "bundle": {"mainFile": "scene.sdl", "format": "sdl",
                      "files": [{"name": "scene.sdl", "hash": digest}]}}
    status, body = call("POST", "/api/jobs", json.dumps(job).encode())
    assert status == 201, body
    print(json.loads(body)["id"])
elif command == "wait-tiles":  # JOB N SECONDS: until N tiles are recorded
    deadline = time.time() + float(args[2])
    while time.time() < deadline:
        job = json.loads(call("GET", "/api/jobs/" + args[0])[1])
        if job["tilesDone"] >= int(args[1]) or job["state"] in ("done", "failed"):
            print(job["state"], job["tilesDone"], job["tileCount"])
            sys.exit(0)
        time.sleep(0.02)
    sys.exit("timed out")
elif command == "image":  # JOB FILE
    status, body = call("GET", f"/api/jobs/{args[0]}/image?format=png")
    assert status == 200, body
    open(args[1], "wb").write(body)
PY
}

# The running children of a process (from /proc, so no tool beyond bash is needed).
children_of() {  # PID
    local target=$1 stat line rest pid
    for stat in /proc/[0-9]*/stat; do
        read -r line 2> /dev/null < "$stat" || continue
        rest=${line##*) }  # after the command's name: state, parent pid, ...
        # shellcheck disable=SC2086
        set -- $rest
        pid=${stat#/proc/}
        if [ "$2" = "$target" ] && [ "$1" != Z ]; then echo "${pid%/stat}"; fi
    done
}
# Whether every pid given has stopped running (gone, or a zombie left to its new parent).
all_gone() {  # PID...
    local pid state
    for pid in "$@"; do
        [ -r "/proc/$pid/stat" ] || continue
        state=$(sed 's/.*) //' "/proc/$pid/stat" 2> /dev/null | cut -d' ' -f1)
        case "$state" in Z | X | "") ;; *) return 1 ;; esac
    done
}

cp "$scene" "$work/scene.sdl"
# From the folder, as the bundle names the scene: the image's metadata records the name.
(cd "$work" && "$rayfarm" render scene.sdl -o local.png --width 160 --height 120 --spp 2 -q)

start_serve "$work/serve1.log"
job=$(api submit "$work/scene.sdl")
read -r state before total < <(api wait-tiles "$job" 12 60)
workers=$(children_of "$serve_pid")
[ "$(echo "$workers" | wc -w)" -eq 2 ] || { echo "expected 2 local workers, saw: $workers"; exit 1; }
kill -KILL "$serve_pid"
wait "$serve_pid" 2>/dev/null || true
serve_pid=
echo "killed with $before of $total tiles recorded (job $state)"
# Its local workers die with it (PR_SET_PDEATHSIG, or their liveness window): within 10 s.
for _ in $(seq 100); do all_gone $workers && break; sleep 0.1; done
# shellcheck disable=SC2086
all_gone $workers || { echo "local workers outlived the killed service: $workers"; kill -KILL $workers; exit 1; }
echo "its local workers ($(echo $workers)) are gone"
[ "$before" -lt "$total" ] || { echo "the job finished before the kill: nothing tested"; exit 1; }

start_serve "$work/serve2.log"
read -r state after total < <(api wait-tiles "$job" "$total" 90)
[ "$state" = done ] || { echo "after the restart the job is $state"; cat "$work/serve2.log"; exit 1; }
api image "$job" "$work/farm.png"
cmp "$work/local.png" "$work/farm.png"
echo "continued from $before of $total tiles; image equal to rayfarm render's"
