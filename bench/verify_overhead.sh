#!/usr/bin/env bash
# What --verify costs: the showcase on a farm of 2 local workers x 1 thread, without and with
# --verify F, in alternating runs (plain verify plain verify ...: a slow spell on a shared
# machine hits both alike). Prints each run, then the median wall seconds and the median CPU
# seconds of the whole process tree (coordinator and workers, user + system) of each, and
# their ratios. Fails (exit 1) unless every image is the same bytes.
#
# Usage: bench/verify_overhead.sh
# Environment: BUILD (default build), SCENE (default scenes/showcase.sdl), SIZE (default
# "--width 384 --height 288 --spp 4", as bench/farm.sh), VERIFY (the fraction; default 0.1),
# REPEATS (default 5), OUT (default out/bench-verify).
set -euo pipefail

root=$(cd "$(dirname "$0")/.." && pwd)
build=${BUILD:-$root/build}
rayfarm=$build/bin/rayfarm
scene=${SCENE:-$root/scenes/showcase.sdl}
size=${SIZE:---width 384 --height 288 --spp 4}
verify=${VERIFY:-0.1}
repeats=${REPEATS:-5}
out=${OUT:-$root/out/bench-verify}
[[ -x $rayfarm ]] || { echo "bench/verify_overhead.sh: no $rayfarm; build first" >&2; exit 2; }
mkdir -p "$out"

# shellcheck disable=SC2086
python3 - "$rayfarm" "$scene" "$verify" "$repeats" "$out" $size <<'PY'
import os, resource, statistics, subprocess, sys, time
rayfarm, scene, verify, repeats, out = sys.argv[1:6]
size = sys.argv[6:]
runs = {"plain": [], "verify": []}
for rep in range(int(repeats)):
    for name in ("plain", "verify"):
        extra = ["--verify", verify] if name == "verify" else []
        before = resource.getrusage(resource.RUSAGE_CHILDREN)
        start = time.monotonic()
        subprocess.run([rayfarm, "render", scene, "-o", f"{out}/{name}.exr", *size,
                        "--workers", "2", "--worker-threads", "1", "-q", *extra], check=True)
        wall = time.monotonic() - start
        after = resource.getrusage(resource.RUSAGE_CHILDREN)
        cpu = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
        runs[name].append((wall, cpu))
        print(f"{name:6s} run {rep + 1}: wall {wall:6.2f} s, cpu {cpu:6.2f} s", flush=True)
    same = subprocess.run([rayfarm, "compare", f"{out}/plain.exr", f"{out}/verify.exr"])
    if same.returncode != 0:
        sys.exit("the images differ")
wall = {n: statistics.median(w for w, _ in r) for n, r in runs.items()}
cpu = {n: statistics.median(c for _, c in r) for n, r in runs.items()}
load = os.getloadavg()[0]
print(f"medians of {repeats}: plain wall {wall['plain']:.2f} s cpu {cpu['plain']:.2f} s; "
      f"--verify {verify} wall {wall['verify']:.2f} s cpu {cpu['verify']:.2f} s")
print(f"--verify {verify} / plain: wall x{wall['verify'] / wall['plain']:.3f}, "
      f"cpu x{cpu['verify'] / cpu['plain']:.3f} (load average {load:.1f} at the end)")
PY
