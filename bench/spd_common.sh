# Shared by spd.sh and spd_concurrent.sh (sourced, not run): where things are, and the
# arithmetic both print with. Expects $1 (the build folder) and sets root, build, rayfarm,
# spd, scenes and povray.
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="${1:-build}"
[[ "$build" = /* ]] || build="$root/$build"
rayfarm="$build/bin/rayfarm"
spd="${SPD:-$root/../shared/scenes/spd}"
scenes="${SCENES:-balls teapot tetra mount}"
povray="$(command -v povray || true)"

now() { date +%s.%N; }
median() { tr ' ' '\n' | grep . | sort -g | awk '{v[NR]=$1} END {print (NR%2) ? v[(NR+1)/2] : (v[NR/2]+v[NR/2+1])/2}'; }
# The geometric mean of the ratios given as words, as the goal line.
print_geometric_mean() {
    echo "$1" | tr ' ' '\n' | grep . | awk '{s += log($1); n++} END {printf "\nrayfarm/POV-Ray speed per thread (1T), geometric mean: %.2f (goal >= 4)\n", exp(s / n)}'
}
machine_line() {
    printf "# %s; %s\n" "$(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | sed 's/^ //')" "nproc $(nproc)"
}
