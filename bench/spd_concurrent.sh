#!/usr/bin/env bash
# rayfarm against POV-Ray on the SPD default scenes, both running at the same moment
# (bench/NOTES.md, fifth round). spd.sh alternates the two, which is fair while the host's load
# changes slowly; on a host with slow spells of several seconds one renderer can take a spell
# the other misses. Here POV-Ray renders pinned to one core while rayfarm renders again and
# again, 1 thread, pinned to the other, and only rayfarm runs that end before POV-Ray does
# count; the cores are swapped every rep. Same settings and timing as spd.sh: 512x512, 4x4
# jittered samples, depth 5, wall-clock seconds of whole processes, medians.
#
# Usage: bench/spd_concurrent.sh [BUILD_DIR]      (default: build)
# Environment: REPS (4), SCENES ("balls teapot tetra mount"), SPD (as for spd.sh).
# Needs two cores, taskset, /usr/bin/time (Debian's time) and Debian's povray.
set -euo pipefail

source "$(dirname "$0")/spd_common.sh"
reps="${REPS:-4}"
[[ -x "$rayfarm" ]] || { echo "spd_concurrent.sh: $rayfarm not found" >&2; exit 1; }
[[ -n "$povray" ]] || { echo "spd_concurrent.sh: povray not installed" >&2; exit 1; }
[[ -x /usr/bin/time ]] || { echo "spd_concurrent.sh: /usr/bin/time not installed" >&2; exit 1; }

# Debian's povray.conf allows file I/O only in the current folder and /tmp.
work="$(mktemp -d /tmp/rayfarm-spd.XXXXXX)"
pid=""
trap '[[ -n "$pid" ]] && kill "$pid" 2>/dev/null; rm -rf "$work"' EXIT

printf "# SPD, rayfarm (1 thread) and POV-Ray (+WT1) at the same time, one per core; %s reps\n" "$reps"
machine_line
echo "| scene | rayfarm 1T s | rayfarm runs | povray 1T s | ratio 1T |"
echo "|---|---:|---:|---:|---:|"
ratios=""
for scene in $scenes; do
    nff="$spd/$scene-default.nff"
    cp "$spd/pov/$scene-default.pov" "$work/"
    ours=""
    theirs=""
    for ((rep = 0; rep < reps; ++rep)); do
        povCore=$((rep % 2))
        ourCore=$((1 - povCore))
        # POV-Ray's own wall clock: the loop below may end a rayfarm run after it.
        (cd "$work" && exec /usr/bin/time -f %e -o "$scene-pov.time" taskset -c "$povCore" \
            "$povray" "+I$scene-default.pov" "+O$scene-pov.png" +FN +W512 +H512 -D +A0.0 +AM1 \
            +R4 +J +WT1 >/dev/null 2>"$scene-pov.log") &
        pid=$!
        while kill -0 "$pid" 2>/dev/null; do
            s=$(now)
            taskset -c "$ourCore" "$rayfarm" render "$nff" -o "$work/$scene.png" --spp 4 \
                --width 512 --height 512 --max-depth 5 --threads 1 >/dev/null 2>&1
            e=$(now)
            # A run that outlasted POV-Ray's ran partly alone: it does not count.
            kill -0 "$pid" 2>/dev/null && ours+=" $(echo "$e - $s" | bc -l)"
        done
        wait "$pid"
        pid=""
        theirs+=" $(tail -1 "$work/$scene-pov.time")"
    done
    runs=$(echo "$ours" | wc -w)
    [[ "$runs" -gt 0 ]] || { echo "spd_concurrent.sh: no rayfarm run ended within POV-Ray's on $scene" >&2; exit 1; }
    m=$(echo "$ours" | median)
    p=$(echo "$theirs" | median)
    ratio=$(echo "$p / $m" | bc -l)
    ratios+=" $ratio"
    printf "| %s | %.2f | %s | %.2f | %.2f |\n" "$scene" "$m" "$runs" "$p" "$ratio"
done
print_geometric_mean "$ratios"
