#!/usr/bin/env bash
# Checks that deploy/README.md's list of runtime packages for worker machines (the apt-get
# block after "need the runtime libraries only") and the container image (deploy/Dockerfile)
# name the package of every library that the programs and the image module load directly.
#   deploy/check-runtime-packages.sh BINARY_OR_LIBRARY...
# Exit 1 naming each library whose package a list omits.
set -euo pipefail
cd "$(dirname "$0")/.."

# libc6, libgcc-s1, libstdc++6 and zlib1g are in every Debian image: apt and dpkg link them.
base=" libc6 libgcc-s1 libstdc++6 zlib1g "
readme=$(sed -n '/need the runtime libraries only/,/^```$/p' deploy/README.md |
         sed -n '/apt-get install/,/^```$/p' | tr -d '\\' | tr -s ' \n' '\n\n')
docker=$(sed -n '/apt-get install/,/rm -rf/p' deploy/Dockerfile | tr -d '\\&' | tr -s ' \n' '\n\n')
[ -n "$readme" ] || { echo "check-runtime-packages: no runtime list in deploy/README.md" >&2; exit 1; }

gaps=0
for file in "$@"; do
    # ldd resolves each NEEDED name to the file this machine would load.
    while read -r name path; do
        package=$(dpkg -S "$path" 2>/dev/null || dpkg -S "$(readlink -f "$path")" 2>/dev/null |
                  head -n 1)
        package=${package%%:*}
        [ -n "$package" ] || { echo "check-runtime-packages: $name ($path): no package" >&2;
                               gaps=$((gaps + 1)); continue; }
        [[ "$base" == *" $package "* ]] && continue
        if ! grep -qx "$package" <<< "$readme"; then
            echo "check-runtime-packages: $(basename "$file") loads $name from $package," \
                 "which deploy/README.md's runtime list omits" >&2
            gaps=$((gaps + 1))
        fi
        if ! grep -qx "$package" <<< "$docker"; then
            echo "check-runtime-packages: $(basename "$file") loads $name from $package," \
                 "which deploy/Dockerfile omits" >&2
            gaps=$((gaps + 1))
        fi
    done < <(for needed in $(readelf -d "$file" | sed -n 's/.*NEEDED.*\[\(.*\)\]/\1/p'); do
                 ldd "$file" | awk -v n="$needed" '$1 == n && $3 ~ /^\// {print $1, $3}'
             done)
done
[ $gaps -eq 0 ] || exit 1
echo "check-runtime-packages: deploy/README.md and deploy/Dockerfile list every runtime package"
