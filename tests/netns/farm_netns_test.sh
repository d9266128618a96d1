#!/usr/bin/env bash
# The farm across a real network stack: a coordinator and two workers, each in a network
# namespace of its own, plugged by veth pairs into a bridge in a fourth "switch" namespace.
# One scenario a run; each must end with the single-process image, byte for byte (all but the
# EXR header's capture date):
#   plain         nothing goes wrong
#   netem         tc netem delay, jitter and loss on one worker's link (skipped, saying why,
#                 where the kernel has no sch_netem)
#   slow_link     one worker's link rate-limited by tbf (a third of what its results need):
#                 the slow link a kernel without netem can still make
#   lossy_link    5% of the packets on one worker's link dropped at random, both ways, by an
#                 nftables rule in its namespace: the loss a kernel without netem can still make
#   cut_link      one worker's link unplugged at the switch mid-render, plugged back 6 s later
#   stuck_worker  SIGSTOP of one worker mid-render, SIGCONT 7 s later
# The recovery times (from the fault to the coordinator dealing the worker's tiles elsewhere,
# and to the finished image) are read from the coordinator's log and printed.
#
# When the programs know CURVE (--key, --authorized-workers) every connection uses keys made
# here, so these runs also prove CURVE across a network; older programs run in plaintext.
# Needs root, ip and tc (iproute2), and nft (nftables) for lossy_link; exits 77 (ctest's skip) with the reason when it cannot
# build the network. Every namespace and process it makes is gone on every exit path, and no
# run outlives its own budget (below ctest's timeout, so the trap always gets to run).
#
# Usage: farm_netns_test.sh SCENARIO RAYFARM RAYFARM_WORKER SCENE
set -u -o pipefail
export LC_ALL=C  # a dot in $EPOCHREALTIME and in every number we print

readonly kSkip=77
readonly kBudgetSeconds=100
if [ $# -ne 4 ]; then
    echo "usage: $0 plain|netem|slow_link|lossy_link|cut_link|stuck_worker RAYFARM RAYFARM_WORKER SCENE" >&2
    exit 2
fi
readonly scenario=$1 rayfarm=$2 worker_bin=$3 scene=$4
case $scenario in
    plain | netem | slow_link | lossy_link | cut_link | stuck_worker) ;;
    *) echo "$0: unknown scenario '$scenario'" >&2; exit 2 ;;
esac

# The network lives only inside the namespaces made here, so any private range serves.
readonly kSubnet=10.77.0
readonly kCoordinator=$kSubnet.1
readonly kPort=5555
# 96x72 in 8-pixel tiles: 108 tiles. A worker renders one tile at a time and sleeps this long
# on each, so a render lasts long enough to hurt it mid-way (the sleep changes no pixel).
readonly kImage=(--width 96 --height 72 --spp 2 --tile 8)
readonly kCutSeconds=6   # past the 5 s liveness window: the coordinator gives the worker up
readonly kStopSeconds=7

say() { printf 'netns %s: %s\n' "$scenario" "$*"; }
skip() {
    say "SKIPPED: $*"
    exit $kSkip
}
work=$(mktemp -d) || exit 1
dump_logs() {
    local log
    for log in "$work"/*.log; do
        [ -f "$log" ] || continue
        echo "---- last lines of $(basename "$log")"
        tail -n 25 "$log"
    done
}
fail() {
    say "FAILED: $*"
    dump_logs
    exit 1
}

# ---- what to stop and remove, on every exit path
readonly tag=rfnetns$$
readonly ns_sw=$tag-sw ns_co=$tag-co ns_w1=$tag-w1
pids=()
namespaces=()
cleanup() {
    local rc=$? pid waited=0
    trap - EXIT INT TERM
    for pid in "${pids[@]}"; do
        kill -CONT "$pid" 2>/dev/null  # a stopped process cannot act on SIGTERM
        kill -TERM "$pid" 2>/dev/null
    done
    # Three seconds to go quietly (the coordinator removes its private folder), then SIGKILL.
    for pid in "${pids[@]}"; do
        while kill -0 "$pid" 2>/dev/null && [ $waited -lt 30 ]; do
            sleep 0.1
            waited=$((waited + 1))
        done
        kill -KILL "$pid" 2>/dev/null
        wait "$pid" 2>/dev/null
    done
    # The veths and the bridge go with their namespaces.
    for ns in "${namespaces[@]}"; do ip netns del "$ns" 2>/dev/null; done
    rm -rf "$work"
    exit $rc
}
trap cleanup EXIT
trap 'exit 130' INT
trap 'exit 143' TERM

readonly deadline=$((SECONDS + kBudgetSeconds))
seconds_left() { echo $((deadline - SECONDS)); }

# Waits for process $1 to exit, at most $2 seconds and never past the budget. True if it did.
wait_exit() {
    local pid=$1 until=$((SECONDS + $2))
    [ $until -gt $deadline ] && until=$deadline
    while kill -0 "$pid" 2>/dev/null; do
        [ $SECONDS -ge $until ] && return 1
        sleep 0.1
    done
}

# Seconds since midnight UTC now, in the same clock as the log's [HH:MM:SS.mmm] (TZ=UTC).
now_of_day() { awk -v t="$EPOCHREALTIME" 'BEGIN { printf "%.3f", t - int(t / 86400) * 86400 }'; }

# True if two EXR files are the same bytes but for the capture date in their headers (when
# each was written): the same header, compression and every pixel's 32-bit float.
same_bytes_but_the_date() {
    local size_a size_b at_a at_b
    size_a=$(stat -c %s "$1") && size_b=$(stat -c %s "$2") && [ "$size_a" = "$size_b" ] || return 1
    at_a=$(grep -boa -m 1 capDate "$1" | cut -d: -f1)
    at_b=$(grep -boa -m 1 capDate "$2" | cut -d: -f1)
    [ "$at_a" = "$at_b" ] || return 1
    [ -n "$at_a" ] || { cmp -s "$1" "$2"; return; }
    # "capDate\0string\0", a 4-byte length, then the 19 characters "YYYY:MM:DD HH:MM:SS";
    # cmp -l lists every differing byte, counted from 1 (and fails the pipe when there is one).
    { cmp -l "$1" "$2" || true; } | awk -v first=$((at_a + 20)) -v last=$((at_a + 38)) '
        $1 < first || $1 > last { other = 1 } END { exit other }'
}

# ---- preconditions
[ "$(id -u)" = 0 ] || skip "needs root to create network namespaces (running as uid $(id -u))"
for tool in ip tc; do
    command -v $tool >/dev/null || skip "needs '$tool' (Debian package iproute2) to build the network"
done
for program in "$rayfarm" "$worker_bin"; do
    [ -x "$program" ] || fail "no program $program (build it first)"
done

# Namespaces of earlier runs killed before their trap ran (their process is gone).
for ns in $(ip netns list 2>/dev/null | awk '{print $1}' | grep -E '^rfnetns[0-9]+-' || true); do
    owner=${ns#rfnetns}
    owner=${owner%%-*}
    kill -0 "$owner" 2>/dev/null || ip netns del "$ns" 2>/dev/null
done

# ---- the network: three hosts on one switch
if ! error=$(ip netns add "$ns_sw" 2>&1); then
    skip "'ip netns add' failed ($error): needs CAP_SYS_ADMIN and a kernel with network namespaces"
fi
namespaces+=("$ns_sw")
# Any failure from here on is the kernel lacking a feature (veth, bridge): skip, saying which.
net() {
    local error
    error=$(ip "$@" 2>&1) || skip "'ip $*' failed: $error"
}
net -n "$ns_sw" link add br0 type bridge
net -n "$ns_sw" link set br0 up
host_number=1
for host in co w1 w2; do
    ns=$tag-$host
    net netns add "$ns"
    namespaces+=("$ns")
    # The switch side of each cable is named after its host; the host side is eth0.
    net -n "$ns_sw" link add "$host" type veth peer name eth0 netns "$ns"
    net -n "$ns_sw" link set "$host" master br0 up
    net -n "$ns" addr add "$kSubnet.$host_number/24" dev eth0
    net -n "$ns" link set eth0 up
    net -n "$ns" link set lo up
    host_number=$((host_number + 1))
done

# ---- the faulty link's shaping, before any process starts (so a skip costs nothing)
# Both directions of worker 1's cable: the switch's port toward it, and its own eth0.
shape_w1() {
    local error
    error=$(ip netns exec "$ns_sw" tc qdisc add dev w1 root "$@" 2>&1) &&
        error=$(ip netns exec "$ns_w1" tc qdisc add dev eth0 root "$@" 2>&1) && return 0
    echo "$error"
    return 1
}
case $scenario in
    netem)
        if ! error=$(shape_w1 netem delay 80ms 20ms loss 5%); then
            case $error in
                *"qdisc kind is unknown"*)
                    skip "this kernel has no sch_netem (tc: $error), so it cannot add delay and" \
                         "loss; the slow_link scenario shapes a link with tbf instead" ;;
                *) fail "tc qdisc add ... netem: $error" ;;
            esac
        fi
        say "worker 1's link: netem delay 80 ms +-20 ms, 5% loss, each direction" ;;
    slow_link)
        # 64 kbit/s, a third of what the worker's results need, through an 8 KB queue: its
        # results wait in the queue (TCP keeps it from overflowing, so few or none drop).
        if ! error=$(shape_w1 tbf rate 64kbit burst 4kb limit 8kb); then
            case $error in
                *"qdisc kind is unknown"*)
                    skip "this kernel has no sch_tbf (tc: $error): no way here to slow a link" ;;
                *) fail "tc qdisc add ... tbf: $error" ;;
            esac
        fi
        say "worker 1's link: tbf 64 kbit/s, 8 KB queue, each direction" ;;
    lossy_link)
        # A counter on each rule, so that the end can show packets were really dropped.
        command -v nft >/dev/null || skip "needs 'nft' (Debian package nftables) to drop packets"
        rules="table inet loss {
            chain in { type filter hook input priority 0; iifname eth0 numgen random mod 100 < 5 counter drop; }
            chain out { type filter hook output priority 0; oifname eth0 numgen random mod 100 < 5 counter drop; }
        }"
        error=$(ip netns exec "$ns_w1" nft -f - <<<"$rules" 2>&1) ||
            skip "this kernel refuses the nftables rules ($error): no random loss here"
        say "worker 1's link: 5% of packets dropped at random, each direction (nftables)" ;;
esac

# ---- keys, when the programs know them
coordinator_security=()
declare -A worker_security
# The help texts are read whole first: `grep -q` stops at its match, and under pipefail the
# writer's SIGPIPE would otherwise read as "no CURVE flags" once a help text outgrows a pipe.
render_help=$("$rayfarm" render --help 2>&1 || true)
worker_help=$("$worker_bin" --help 2>&1 || true)
if grep -q -- '--authorized-workers' <<< "$render_help" &&
    grep -q -- '--coordinator-key' <<< "$worker_help"; then
    mkdir "$work/keys" "$work/authorized"
    # "stranger" is a key the coordinator does not list.
    for name in coordinator w1 w2 stranger; do
        "$rayfarm" keygen -o "$work/keys/$name" >/dev/null || fail "rayfarm keygen -o $name"
    done
    cp "$work/keys/w1.pub" "$work/keys/w2.pub" "$work/authorized/"
    coordinator_security=(--key "$work/keys/coordinator.key" --authorized-workers "$work/authorized")
    for name in w1 w2 stranger; do
        worker_security[$name]="--key $work/keys/$name.key --coordinator-key $work/keys/coordinator.pub"
    done
    security="CURVE (keys made for this run)"
else
    worker_security=([w1]="" [w2]="")
    security="plaintext (these programs have no CURVE flags)"
fi

# ---- the single-process image
timeout 60 "$rayfarm" render "$scene" -o "$work/single.exr" "${kImage[@]}" --threads 2 --quiet ||
    fail "the single-process render failed"

# ---- the farm: workers first, so both are there when the coordinator starts dealing
case $scenario in
    plain | netem) tile_delay_ms=20 ;;
    *) tile_delay_ms=100 ;;  # two workers need 5 s for the tiles: time to hurt the render
esac
declare -A worker_pid
for name in w1 w2; do
    # shellcheck disable=SC2086  # the key flags are words, and no path here has a space
    ip netns exec "$tag-$name" env TZ=UTC "$worker_bin" --connect "tcp://$kCoordinator:$kPort" \
        --threads 1 --test-tile-delay-ms "$tile_delay_ms" ${worker_security[$name]} \
        >"$work/$name.log" 2>&1 &
    worker_pid[$name]=$!
    pids+=("$!")
done
started=$(now_of_day)
ip netns exec "$ns_co" env TZ=UTC "$rayfarm" --log-level info render "$scene" -o "$work/farm.exr" "${kImage[@]}" \
    --listen "tcp://$kCoordinator:$kPort" --worker-timeout 30 --stats "$work/stats.json" \
    "${coordinator_security[@]}" >"$work/coordinator.log" 2>&1 &
coordinator_pid=$!
pids+=("$coordinator_pid")
say "coordinator on $kCoordinator:$kPort, workers on $kSubnet.2 and $kSubnet.3; $security"

# With CURVE, two intruders beside worker 2 during the plain render: a worker whose key is not
# on the list, and one that speaks plaintext. Neither may join; the first is refused by name.
if [ "$scenario" = plain ] && [ -n "${worker_security[stranger]:-}" ]; then
    worker_security[plaintext]=--insecure
    for name in stranger plaintext; do
        # shellcheck disable=SC2086
        ip netns exec "$tag-w2" env TZ=UTC "$worker_bin" --connect "tcp://$kCoordinator:$kPort" \
            --threads 1 ${worker_security[$name]} >"$work/$name.log" 2>&1 &
        worker_pid[$name]=$!
        pids+=("$!")
    done
fi

# The coordinator's names for a worker, one a connection (a worker that reconnects gets a new
# one), from its "worker ID joined from HOST pid PID" lines; worker_id is the first.
worker_ids() {
    awk -v pid="${worker_pid[$1]}" '/ joined from / && index($0, " pid " pid " (") {
        for (i = 1; i < NF; i++) if ($i == "worker") { print $(i + 1); next } }' \
        "$work/coordinator.log"
}
worker_id() { worker_ids "$1" | head -n 1; }
join_deadline=$((SECONDS + 20))
until [ -n "$(worker_id w1)" ] && [ -n "$(worker_id w2)" ]; do
    kill -0 $coordinator_pid 2>/dev/null || fail "the coordinator exited before both workers joined"
    [ $SECONDS -lt $join_deadline ] || fail "both workers did not join within 20 s"
    sleep 0.1
done
w1_id=$(worker_id w1)
# A CURVE coordinator names a worker after the key it was admitted under.
if [ -n "${worker_security[stranger]:-}" ] && [[ $w1_id != w1/* ]]; then
    fail "worker 1 was not admitted under its key w1: the coordinator calls it $w1_id"
fi
say "joined: worker 1 as $w1_id, worker 2 as $(worker_id w2)"

# Seconds from $1 (seconds of day) to the first coordinator log line at or after it that
# matches the regular expression $2, or "none"; the line itself goes to $work/matched.
first_line_after() {
    awk -v since="$1" -v re="$2" -v out="$work/matched" '
        substr($1, 1, 1) == "[" {
            split(substr($1, 2, 12), hms, ":")
            d = hms[1] * 3600 + hms[2] * 60 + hms[3] - since
            if (d < -43200) d += 86400  # across midnight
            if (d >= -0.002 && $0 ~ re) { printf "%.2f", d < 0 ? 0 : d; print > out; found = 1; exit }
        }
        END { if (!found) print "none" }' "$work/coordinator.log"
}
# The coordinator dealing worker $1's tiles elsewhere: it is declared dead (its tiles requeued),
# a backup copy of its straggler goes out, or its tile passes the deadline.
readonly takeover_of='worker W silent for .*: dead|out on worker W for .*backup copy|worker W: tile [0-9]+ attempt [0-9]+: no result'
takeover_regex() { echo "${takeover_of//W/$1}"; }

# Returns once both workers have built the scene and rendered for a second.
mid_render() {
    local until=$((SECONDS + 30))
    until grep -q ' ready in ' "$work/w1.log" && grep -q ' ready in ' "$work/w2.log"; do
        [ $SECONDS -lt $until ] || fail "the workers did not build the scene within 30 s"
        sleep 0.1
    done
    sleep 1
    kill -0 $coordinator_pid 2>/dev/null || fail "the render ended before the fault: make it slower"
}

# ---- the fault
case $scenario in
    cut_link)
        mid_render
        cut=$(now_of_day)
        net -n "$ns_sw" link set w1 down
        say "worker 1's link cut at the switch"
        sleep $kCutSeconds
        restored=$(now_of_day)
        net -n "$ns_sw" link set w1 up
        kill -0 $coordinator_pid 2>/dev/null && running="still running" || running="already done"
        say "worker 1's link restored after $kCutSeconds s (the render is $running)" ;;
    stuck_worker)
        mid_render
        stopped=$(now_of_day)
        kill -STOP "${worker_pid[w1]}"
        say "worker 1 stopped (SIGSTOP)"
        sleep $kStopSeconds
        kill -CONT "${worker_pid[w1]}"
        say "worker 1 continued (SIGCONT) after $kStopSeconds s" ;;
esac

# ---- the image
wait_exit $coordinator_pid $(($(seconds_left) - 5)) || fail "the render did not finish in time"
finished=$(now_of_day)
wait $coordinator_pid
status=$?
[ $status -eq 0 ] || fail "the farm render exited with status $status"
same_bytes_but_the_date "$work/single.exr" "$work/farm.exr" ||
    fail "the farm image differs from the single-process image:" \
         "$("$rayfarm" compare "$work/single.exr" "$work/farm.exr" | tr '\n' ' ')"

if [ -n "${worker_pid[stranger]:-}" ]; then
    for name in stranger plaintext; do
        [ -z "$(worker_ids $name)" ] || fail "the $name intruder joined the render as $(worker_ids $name)"
    done
    grep -q "refused .*$kSubnet\.3" "$work/coordinator.log" ||
        fail "the coordinator's log does not say it refused the stranger's key from $kSubnet.3"
    say "intruders on $kSubnet.3: the stranger's key refused" \
        "($(grep -m 1 "refused .*$kSubnet\.3" "$work/coordinator.log" | cut -c 16-)), the plaintext" \
        "worker never joined"
fi

# ---- what happened
seconds_between() { awk -v a="$1" -v b="$2" 'BEGIN { d = b - a; if (d < 0) d += 86400; printf "%.2f", d }'; }
# From the --stats summary: counter $1 of the farm, and the tiles worker $1 rendered over all
# its connections (its records hold the id, then the tiles).
stats=$(tr -d ' \n' <"$work/stats.json")
counter() { grep -o "\"$1\":[0-9]*" <<<"$stats" | head -n 1 | cut -d: -f2; }
tiles_of() {
    local id sum=0 tiles
    for id in $(worker_ids "$1"); do
        tiles=$(grep -o "\"id\":\"$id\"[^}]*" <<<"$stats" | grep -o '"tiles":[0-9]*' | cut -d: -f2)
        sum=$((sum + ${tiles:-0}))
    done
    echo $sum
}
say "render: $(seconds_between "$started" "$finished") s; tiles: worker 1 $(tiles_of w1)" \
    "($(worker_ids w1 | paste -sd ' ')), worker 2 $(tiles_of w2); requeued $(counter tiles_requeued)," \
    "backup copies $(counter backup_copies), timed out $(counter tiles_timed_out)"
case $scenario in
    lossy_link)
        dropped=$(ip netns exec "$ns_w1" nft list table inet loss |
                      grep -o 'packets [0-9]*' | awk '{ n += $2 } END { print n + 0 }')
        [ "$dropped" -gt 0 ] || fail "the nftables rules dropped no packet: the link was not lossy"
        say "packets dropped on worker 1's link: $dropped" ;;
    netem | slow_link)
        say "qdisc at the switch: $(ip netns exec "$ns_sw" tc -s qdisc show dev w1 | tr -s ' \n' ' ')"
        say "qdisc at worker 1: $(ip netns exec "$ns_w1" tc -s qdisc show dev eth0 | tr -s ' \n' ' ')" ;;
    cut_link)
        takeover=$(first_line_after "$cut" "$(takeover_regex "$w1_id")")
        say "RECOVERY cut link: worker 1's tiles dealt elsewhere ${takeover} s after the cut" \
            "($(cat "$work/matched" 2>/dev/null))"
        rejoined=$(first_line_after "$restored" " joined from .* pid ${worker_pid[w1]} \\(")
        say "RECOVERY cut link: worker 1 joined again ${rejoined} s after the link came back"
        say "RECOVERY cut link: image finished $(seconds_between "$cut" "$finished") s after the cut" ;;
    stuck_worker)
        takeover=$(first_line_after "$stopped" "$(takeover_regex "$w1_id")")
        say "RECOVERY stuck worker: its tiles dealt elsewhere ${takeover} s after SIGSTOP" \
            "($(cat "$work/matched" 2>/dev/null))"
        say "RECOVERY stuck worker: image finished $(seconds_between "$stopped" "$finished") s" \
            "after SIGSTOP" ;;
esac
say "PASSED: the image is the single-process image, byte for byte but its capture date ($security)"
