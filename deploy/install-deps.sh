#!/usr/bin/env bash
# The one list of Debian 12 packages rayfarm needs to build, test and run, and the first step
# on a bare Debian 12 machine (which has no make): `bash deploy/install-deps.sh`.
# Idempotent: installs only what is missing. Uses sudo when not run as root.
#   --list   print the packages, one a line, and install nothing (deploy/check-deps.sh)
set -euo pipefail

packages=(
    build-essential cmake pkg-config ninja-build
    libzmq3-dev cppzmq-dev                 # transport for the farm
    libprotobuf-dev protobuf-compiler      # farm messages
    libglm-dev                             # vector maths
    libopenimageio-dev openimageio-tools   # image read/write, textures; idiff for checks
    libpng-dev                             # PNG output without loading OpenImageIO
    zlib1g-dev                             # the farm journal's checksums (CRC-32)
    libsqlite3-dev sqlite3                 # the service's state (service/); the tool checks it in a test
    libsodium-dev                          # SHA-256 names of the service's blobs
    libcpp-httplib-dev                     # the service's HTTP API and the client verbs (api/)
    libgtest-dev libgmock-dev              # unit and integration tests
    libbenchmark-dev                       # bench/
    libcli11-dev                           # argument parsing
    libspdlog-dev                          # logging
    libtinyobjloader-dev                   # Wavefront OBJ meshes
    nlohmann-json3-dev                     # --stats JSON
    gnuplot-nox                            # trade plots
    clang-14 libclang-rt-14-dev            # make fuzz, make tsan: libFuzzer, ASan, UBSan, TSan
    clang-format-14 clang-tidy-14          # the format check (a test) and make tidy
    llvm-14                                # llvm-symbolizer: sanitizer reports name the lines
    slurmctld slurmd slurm-client munge    # a one-node Slurm the deploy test starts (deploy/slurm/)
    chromium chromium-driver python3       # the dashboard's browser test (web/, ctest -L web)
    python3-yaml                           # the deploy/k8s/ check (clang-tidy-14 pulls it in too)
    iproute2 nftables                      # the network-namespace tests (tests/netns/): links, loss
)

if [ "${1:-}" = "--list" ]; then
    printf '%s\n' "${packages[@]}"
    exit 0
fi

missing=()
for p in "${packages[@]}"; do
    if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
        missing+=("$p")
    fi
done
[ ${#missing[@]} -eq 0 ] && exit 0

sudo=""
if [ "$(id -u)" -ne 0 ]; then
    if ! command -v sudo > /dev/null; then
        echo "install-deps: missing ${missing[*]}; not root and no sudo here:" \
             "run it as root (su -c 'bash deploy/install-deps.sh')" >&2
        exit 1
    fi
    sudo="sudo"
fi
echo "install-deps: installing ${missing[*]}" >&2
export DEBIAN_FRONTEND=noninteractive
$sudo apt-get update -q
$sudo apt-get install -y -q --no-install-recommends "${missing[@]}"
