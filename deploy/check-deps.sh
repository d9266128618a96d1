#!/usr/bin/env bash
# Checks the one package list (deploy/install-deps.sh) against what a bare Debian 12 lacks:
# every command that `make demo` and `make test` run must come from a package that is either
# of priority "required" (in every Debian base image) or installed by the list, directly or as
# a dependency. A command whose package the list forgets fails here, before it fails a user
# whose machine did not happen to have it (make is the classic: a base image has none).
# Needs the commands installed (run after install-deps.sh) and dpkg/apt-cache. Exit 1 on a gap.
set -euo pipefail
cd "$(dirname "$0")/.."

# The Slurm test (tests/slurm/) starts the daemons and drives them with the client commands; the
# dashboard's browser test (tests/web/) drives Chromium through chromedriver from Python; the
# network-namespace tests (tests/netns/) build their network with ip and tc and drop packets with nft.
commands=(bash sh make cmake ninja c++ clang++-14 clang-format-14 pkg-config protoc readelf gnuplot idiff sqlite3
          munged slurmctld slurmd sbatch srun sinfo squeue scontrol scancel chromium chromedriver python3
          ip tc nft
          "$@")

mapfile -t listed < <(bash deploy/install-deps.sh --list)
# The list and everything it pulls in (Depends and Pre-Depends, recursively).
closure=$(apt-cache depends --recurse --installed --no-recommends --no-suggests --no-conflicts --no-breaks \
              --no-replaces --no-enhances "${listed[@]}" 2>/dev/null | grep -v '^ ' | sort -u)

gaps=0
for c in "${commands[@]}"; do
    path=$(command -v "$c" || true)
    if [ -z "$path" ]; then
        echo "check-deps: '$c' is not installed here (run deploy/install-deps.sh first)" >&2
        gaps=$((gaps + 1))
        continue
    fi
    # dpkg knows a file by the path its package installed: with /bin merged into /usr/bin, or
    # through an alternatives link, that is not always the path found on PATH.
    owner=""
    for candidate in "$path" "$(readlink -f "$path")" "/bin/$c" "/usr/bin/$c" "/sbin/$c" "/usr/sbin/$c"; do
        owner=$(dpkg -S "$candidate" 2>/dev/null | grep -v "^diversion" | head -n 1) && [ -n "$owner" ] && break
    done
    package=${owner%%:*}
    if [ -z "$package" ]; then
        echo "check-deps: '$c' ($path) belongs to no Debian package" >&2
        gaps=$((gaps + 1))
        continue
    fi
    priority=$(dpkg-query -W -f='${Priority}' "$package" 2>/dev/null || true)
    if [ "$priority" = "required" ] || grep -qx "$package" <<< "$closure"; then
        continue
    fi
    echo "check-deps: '$c' comes from $package (priority $priority), which" \
         "deploy/install-deps.sh does not install: a bare Debian 12 lacks it" >&2
    gaps=$((gaps + 1))
done
if [ $gaps -gt 0 ]; then
    exit 1
fi
echo "check-deps: every command of make demo and make test is in a base image or in the list"
