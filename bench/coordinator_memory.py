#!/usr/bin/env python3
"""The coordinator's peak memory on a big frame (issue 16: an 8K frame on a farm, at most twice
the float RGB frame).

Runs `rayfarm render SCENE -o OUT/frame.EXT --width W --height H --spp N --workers 2 -q` and
reads the coordinator's VmHWM (its peak resident set) from /proc/PID/status every few
milliseconds until it exits. Only the coordinator's own pages count: its local workers are
other processes with their own /proc entries. The last reading comes at most one poll before
the process ends; a peak in its final milliseconds could be missed, so the wait4() figure is
printed beside it: the kernel's own peak of the coordinator, but the largest of its waited-for
workers' peaks too, so it is an upper bound (the two agree when the coordinator is the larger).

The float RGB frame is W * H * 3 * 4 bytes; the ratio is the peak over that. The scene should
be cheap (the default has two shapes): the memory does not depend on the scene's cost, only on
the frame, the tile size and the spp (with 1x1 sample per pixel no pixel needs its neighbours'
samples, so use 2 or more). The first line of output says the machine and the load.

Usage: bench/coordinator_memory.py [--width 7680] [--height 4320] [--spp 4] [--tile 32]
           [--workers 2] [--format png|exr] [--runs 1] [--scene FILE] [-- EXTRA RENDER FLAGS]
       (make bench-memory builds first)
Environment: BUILD (default build), RAYFARM (default $BUILD/bin/rayfarm), OUT (default
out/bench-memory, where the last run's image stays).
"""

import argparse
import os
import subprocess
import sys
import time

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
BUILD = os.environ.get("BUILD", os.path.join(ROOT, "build"))
RAYFARM = os.environ.get("RAYFARM", os.path.join(BUILD, "bin", "rayfarm"))
OUT = os.environ.get("OUT", os.path.join(ROOT, "out", "bench-memory"))
POLL_SECONDS = 0.005
MIB = 1024 * 1024


def status_kib(pid, field):
    """A `field:` line of /proc/PID/status in KiB, or None once the process is gone."""
    try:
        with open(f"/proc/{pid}/status") as status:
            for line in status:
                if line.startswith(field + ":"):
                    return int(line.split()[1])
    except (FileNotFoundError, ProcessLookupError):
        pass
    return None


def measure(command):
    """Runs `command`; returns (polled peak bytes, wait4 peak bytes, seconds, seconds at peak)."""
    start = time.monotonic()
    process = subprocess.Popen(command)
    peak, peakAt = 0, 0.0
    while True:
        hwm = status_kib(process.pid, "VmHWM")
        if hwm is not None and hwm * 1024 > peak:
            peak, peakAt = hwm * 1024, time.monotonic() - start
        # WNOWAIT: the process stays a zombie, to be reaped by wait4 below with its rusage.
        if os.waitid(os.P_PID, process.pid, os.WEXITED | os.WNOHANG | os.WNOWAIT) is not None:
            break
        time.sleep(POLL_SECONDS)
    _, status, usage = os.wait4(process.pid, 0)
    # Reaped here, so Popen must not wait again.
    code = process.returncode = os.waitstatus_to_exitcode(status)
    if code != 0:
        sys.exit(f"bench/coordinator_memory.py: {' '.join(command)} exited {code}")
    return peak, usage.ru_maxrss * 1024, time.monotonic() - start, peakAt


def main():
    parser = argparse.ArgumentParser(
        description="The coordinator's peak memory on a big frame, over the float RGB frame.")
    parser.add_argument("--scene", default=os.path.join(ROOT, "scenes/features/point_light.sdl"))
    parser.add_argument("--width", type=int, default=7680)
    parser.add_argument("--height", type=int, default=4320)
    parser.add_argument("--spp", type=int, default=4, help="N for NxN samples per pixel")
    parser.add_argument("--tile", type=int, default=32)
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--format", choices=["png", "exr"], default="png")
    parser.add_argument("--runs", type=int, default=1)
    parser.add_argument("extra", nargs="*", help="further `rayfarm render` flags, after --")
    args = parser.parse_args()
    if not os.access(RAYFARM, os.X_OK):
        sys.exit(f"bench/coordinator_memory.py: no {RAYFARM}; build first (make bench-memory)")
    os.makedirs(OUT, exist_ok=True)

    frame = args.width * args.height * 3 * 4
    cpu = next((l.split(":", 1)[1].strip() for l in open("/proc/cpuinfo")
                if l.startswith("model name")), "unknown CPU")
    load = " ".join(open("/proc/loadavg").read().split()[:3])
    print(f"machine: {os.cpu_count()} cores, {cpu}; load {load} before")
    output = os.path.join(OUT, f"frame.{args.format}")
    command = [RAYFARM, "render", args.scene, "-o", output, "--width", str(args.width),
               "--height", str(args.height), "--spp", str(args.spp), "--tile", str(args.tile),
               "--workers", str(args.workers), "-q"] + args.extra
    print("command: " + " ".join(os.path.relpath(c, ROOT) if c.startswith(ROOT) else c
                                 for c in command))
    print(f"float RGB frame: {args.width} x {args.height} x 3 x 4 B = {frame / 1e6:.1f} MB")
    for run in range(1, args.runs + 1):
        peak, waited, seconds, peakAt = measure(command)
        print(f"  run {run}: coordinator peak {peak / 1e6:7.1f} MB ({peak / MIB:.1f} MiB) = "
              f"{peak / frame:.2f}x the float frame, reached at {peakAt:.1f} of {seconds:.1f} s; "
              f"wait4 peak {waited / 1e6:.1f} MB")


if __name__ == "__main__":
    main()
