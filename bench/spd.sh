#!/usr/bin/env bash
# End-to-end speed against POV-Ray on the SPD default scenes (bench/NOTES.md).
#
# Renders each scene at 512x512, 4x4 jittered samples, depth 5 with rayfarm on each thread count
# in THREADS and, when Debian's `povray` is installed, the same scene exported for POV-Ray with
# its closest setting (+A0.0 +AM1 +R4 +J: a 4x4 jittered grid per pixel) on 1 thread. The
# renderers alternate within each rep, so that load on the machine hits both alike; times are
# wall-clock seconds of the whole process (parse, build, render, write), medians over REPS.
#
# Usage: bench/spd.sh [BUILD_DIR]      (default: build)
# Environment: REPS (3), THREADS ("1 2"), SCENES ("balls teapot tetra mount"),
#              SPD (../shared/scenes/spd relative to the repository), KEEP=1 keeps the images.
set -euo pipefail

source "$(dirname "$0")/spd_common.sh"
reps="${REPS:-3}"
threads="${THREADS:-1 2}"

if [[ ! -x "$rayfarm" ]]; then
    echo "spd.sh: $rayfarm not found; build the rayfarm target first" >&2
    exit 1
fi
[[ -n "$povray" ]] || echo "spd.sh: povray not installed; timing rayfarm only" >&2

# Debian's povray.conf allows file I/O only in the current folder and /tmp.
work="$(mktemp -d /tmp/rayfarm-spd.XXXXXX)"
if [[ -z "${KEEP:-}" ]]; then trap 'rm -rf "$work"' EXIT; fi

printf "# SPD end to end: 512x512, 4x4 samples, depth 5; wall seconds, median of %s\n" "$reps"
machine_line
header="| scene |"
rule="|---|"
for t in $threads; do header+=" rayfarm ${t}T s | rays ${t}T | Mrays/s ${t}T |"; rule+="---:|---:|---:|"; done
[[ -n "$povray" ]] && { header+=" povray 1T s | povray rays | ratio 1T |"; rule+="---:|---:|---:|"; }
echo "$header"
echo "$rule"

ratios=""
for scene in $scenes; do
    nff="$spd/$scene-default.nff"
    pov="$spd/pov/$scene-default.pov"
    declare -A times=()
    declare -A rays=()
    povTimes=""
    povRays=""
    for ((rep = 0; rep < reps; ++rep)); do
        for t in $threads; do
            start=$(now)
            "$rayfarm" render "$nff" -o "$work/$scene-$t.png" --spp 4 --width 512 --height 512 \
                --max-depth 5 --threads "$t" --stats "$work/$scene-$t.json" >/dev/null 2>"$work/$scene-$t.log"
            end=$(now)
            times[$t]+=" $(echo "$end - $start" | bc -l)"
            rays[$t]=$(jq '.rays.total' "$work/$scene-$t.json")
        done
        if [[ -n "$povray" && -f "$pov" ]]; then
            cp "$pov" "$work/"
            start=$(now)
            (cd "$work" && "$povray" "+I$scene-default.pov" "+O$scene-pov.png" +FN +W512 +H512 -D \
                +A0.0 +AM1 +R4 +J +WT1 >/dev/null 2>"$scene-pov.log")
            end=$(now)
            povTimes+=" $(echo "$end - $start" | bc -l)"
            # Camera and secondary rays, then shadow rays, as POV-Ray counts them.
            povRays=$(awk '/^Rays:/ {r=$2} /^Shadow Ray Tests:/ {s=$4} END {print r + s}' "$work/$scene-pov.log")
        fi
    done
    row="| $scene |"
    for t in $threads; do
        m=$(echo "${times[$t]}" | median)
        mrays=$(echo "${rays[$t]} / $m / 1000000" | bc -l)
        row+=$(printf " %.2f | %s | %.2f |" "$m" "${rays[$t]}" "$mrays")
        [[ "$t" == 1 ]] && rayfarm1="$m"
    done
    if [[ -n "$povray" && -n "$povTimes" ]]; then
        p=$(echo "$povTimes" | median)
        if [[ -n "${rayfarm1:-}" ]]; then
            ratio=$(echo "$p / $rayfarm1" | bc -l)
            ratios+=" $ratio"
            row+=$(printf " %.2f | %s | %.2f |" "$p" "$povRays" "$ratio")
        else
            row+=$(printf " %.2f | %s | - |" "$p" "$povRays")
        fi
    fi
    echo "$row"
    unset times rays rayfarm1
done

[[ -n "$ratios" ]] && print_geometric_mean "$ratios"
[[ -n "${KEEP:-}" ]] && echo "images and logs kept in $work"
exit 0
