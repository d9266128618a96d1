#!/usr/bin/env bash
# Two rayfarm binaries timed at the same moment, one pinned to each core (bench/NOTES.md,
# third and fourth rounds). On a shared, noisy host a slow spell then hits both alike; the
# cores are swapped every round so that neither binary keeps the better one. Prints each
# binary's median render seconds (1 thread, from --stats), B/A, and whether the images are
# identical.
#
# Usage: bench/side_by_side.sh BIN_A BIN_B SCENE [ROUNDS] [SIZE]
#   SCENE: a scene file, or an SPD name (balls, teapot, tetra, mount) for
#          ../shared/scenes/spd/NAME-default.nff rendered with --spp 4 --max-depth 5.
#   ROUNDS (6), SIZE (512: SPD scenes only; others keep their own size).
# Needs two cores, taskset and jq. Copy a build's bin/ and lib/ together to keep a binary.
set -euo pipefail

if [[ $# -lt 3 ]]; then
    sed -n '2,12p' "$0" >&2
    exit 2
fi
a="$1"
b="$2"
scene="$3"
rounds="${4:-6}"
size="${5:-512}"
root="$(cd "$(dirname "$0")/.." && pwd)"

args=()
if [[ -f "$scene" ]]; then
    file="$scene"
else
    file="${SPD:-$root/../shared/scenes/spd}/$scene-default.nff"
    args=(--spp 4 --max-depth 5 --width "$size" --height "$size")
fi
[[ -f "$file" ]] || { echo "side_by_side.sh: no scene $file" >&2; exit 2; }

work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT

run() {  # core binary name
    taskset -c "$1" "$2" render "$file" -o "$work/$3.png" "${args[@]}" --threads 1 \
        --stats "$work/$3.json" >/dev/null 2>&1
    jq .seconds "$work/$3.json" >>"$work/$3.times"
}
median() { sort -g "$1" | awk '{v[NR]=$1} END {print (NR%2) ? v[(NR+1)/2] : (v[NR/2]+v[NR/2+1])/2}'; }

for ((r = 0; r < rounds; ++r)); do
    run $((r % 2)) "$a" A &
    run $((1 - r % 2)) "$b" B &
    wait
done
ma=$(median "$work/A.times")
mb=$(median "$work/B.times")
same=$("$b" compare "$work/A.png" "$work/B.png" >/dev/null 2>&1 && echo identical || echo DIFFERENT)
printf "%s: A %.3f s  B %.3f s  B/A %.3f  images %s\n" "$(basename "$file")" "$ma" "$mb" \
    "$(echo "$mb / $ma" | bc -l)" "$same"
