#!/usr/bin/env python3
"""The service's measures (issue 18), against a real `rayfarm serve` on this machine.

  submit   jobs a second the service accepts: the whole submission (POST /api/blobs/missing,
           PUT of each missing blob, POST /api/jobs) through one keep-alive HTTP client, for a
           first upload (every blob of the bundle new to the service) and for repeats (every
           blob already stored, so none is sent), and `rayfarm submit` as a whole process; a
           one-file scene and the showcase (whose mesh the service parses with each job).
  latency  submission to the first tile accepted and to done, the workers warm.
  restart  restart to resume with 100 jobs queued: a state folder left by `kill -9` of a
           service in the middle of its queue (some jobs with recorded tiles) is started again
           with 2 local workers; the time from the process's start to the HTTP API answering
           and to the first new tile accepted. Each run starts from a fresh copy of that folder
           and ends with kill -9.
  load     the farm loop's CPU to put a job on the board: repeats of the showcase (one bundle)
           submitted to a service with no worker and room on its board for all of them, so each
           is loaded (its blobs read, its scene parsed unless the loop has parsed that bundle
           before) and none rendered; only the service's main thread, which runs the loop, is
           counted (the API's threads parse every submission too, to refuse a broken one).
  cpu      the coordinator's CPU per tile with and without the database: one frame rendered by
           `rayfarm render --workers 2` (no store) and submitted to `rayfarm serve --workers 2`
           (every accepted tile recorded in SQLite before it counts). Only the coordinator's own
           CPU is counted (utime + stime of its process, never its workers'), at two tile sizes,
           so the slope between them is the CPU a tile adds, without start-up and image writing.

Runs alternate between the configurations compared, so a busy spell on a shared machine hits
each alike; medians of --runs. The state folders go to OUT (default out/bench-service: on the
disk the service would use; synchronous=NORMAL costs nothing on a tmpfs).

Usage: bench/service.py [submit|latency|restart|load|cpu ...] [--runs N]
       (make bench-service, or cmake --build build --target bench-service: builds first)
Environment: BUILD (default build), RAYFARM (default $BUILD/bin/rayfarm), OUT, RUNS.
"""

import argparse
import datetime
import hashlib
import http.client
import json
import os
import queue
import shutil
import signal
import socket
import statistics
import subprocess
import sys
import threading
import time

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
BUILD = os.environ.get("BUILD", os.path.join(ROOT, "build"))
RAYFARM = os.environ.get("RAYFARM", os.path.join(BUILD, "bin", "rayfarm"))
OUT = os.environ.get("OUT", os.path.join(ROOT, "out", "bench-service"))
SCENE = os.path.join(ROOT, "scenes", "showcase.sdl")
TICKS = os.sysconf("SC_CLK_TCK")


def load():
    with open("/proc/loadavg") as f:
        return " ".join(f.read().split()[:3])


def cpu_seconds(pid, thread=None):
    """The process's own user + system CPU, its threads included and its children not; or, given
    a thread's id, that thread's alone."""
    path = f"/proc/{pid}/stat" if thread is None else f"/proc/{pid}/task/{thread}/stat"
    with open(path) as f:
        text = f.read()
    fields = text[text.rindex(")") + 2:].split()  # the name may hold spaces
    return (int(fields[11]) + int(fields[12])) / TICKS


def free_port():
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


class Api:
    """One keep-alive connection to the service's HTTP API."""

    def __init__(self, port):
        self.port = port
        self.conn = http.client.HTTPConnection("127.0.0.1", port, timeout=30)
        self.sent = 0

    def call(self, method, path, body=None, content_type="application/json"):
        if isinstance(body, (dict, list)):
            body = json.dumps(body).encode()
        headers = {"Content-Type": content_type} if body is not None else {}
        self.conn.request(method, path, body=body, headers=headers)
        self.sent += len(body or b"")
        reply = self.conn.getresponse()
        data = reply.read()
        return reply.status, data

    def json(self, method, path, body=None, expect=(200,)):
        status, data = self.call(method, path, body)
        if status not in expect:
            raise RuntimeError(f"{method} {path}: {status} {data[:300]!r}")
        return json.loads(data)

    def submit(self, body, blobs):
        """The whole submission as `rayfarm submit` makes it; the new job's id."""
        missing = self.json("POST", "/api/blobs/missing", {"hashes": list(blobs)})["missing"]
        for h in missing:
            status, data = self.call("PUT", f"/api/blobs/{h}", blobs[h], "application/octet-stream")
            if status not in (200, 201):
                raise RuntimeError(f"PUT blob: {status} {data[:300]!r}")
        return self.json("POST", "/api/jobs", body, expect=(201,))["id"]


class Events:
    """GET /api/events from event `after` on, read in a thread: (time seen, kind, data)."""

    def __init__(self, port, after=0):
        self.seen = queue.Queue()
        self.conn = http.client.HTTPConnection("127.0.0.1", port, timeout=120)
        self.conn.request("GET", f"/api/events?after={after}")
        reply = self.conn.getresponse()
        if reply.status != 200:
            raise RuntimeError(f"GET /api/events: {reply.status}")
        threading.Thread(target=self._read, args=(reply,), daemon=True).start()

    def _read(self, reply):
        kind = None
        try:
            for raw in reply:
                line = raw.decode().rstrip("\n")
                if line.startswith("event: "):
                    kind = line[7:]
                elif line.startswith("data: "):
                    self.seen.put((time.monotonic(), kind, json.loads(line[6:])))
        except (OSError, ValueError, http.client.HTTPException):
            pass
        self.seen.put((time.monotonic(), "closed", {}))

    def wait_for(self, match, timeout):
        deadline = time.monotonic() + timeout
        while True:
            left = deadline - time.monotonic()
            if left <= 0:
                raise RuntimeError("no such event in time")
            seen, kind, data = self.seen.get(timeout=left)
            if kind == "closed":
                raise RuntimeError("the event stream closed")
            if match(kind, data):
                return seen


class Serve:
    """`rayfarm serve` on a state folder, its HTTP API on a free port of 127.0.0.1."""

    def __init__(self, state, args, log, before=()):
        self.port = free_port()
        self.log = open(log, "w")
        cmd = [RAYFARM, *before, "serve", "--state", state, "--http", f"127.0.0.1:{self.port}",
               *args]
        self.started = time.monotonic()
        self.proc = subprocess.Popen(cmd, stdout=self.log, stderr=self.log)

    def wait_http(self, timeout=60):
        """The moment GET /api/jobs first answers 200, polled every millisecond."""
        deadline = time.monotonic() + timeout
        while time.monotonic() < deadline:
            if self.proc.poll() is not None:
                raise RuntimeError(f"rayfarm serve exited ({self.proc.returncode}); see {self.log.name}")
            try:
                conn = http.client.HTTPConnection("127.0.0.1", self.port, timeout=5)
                conn.request("GET", "/api/jobs?limit=1")
                if conn.getresponse().status == 200:
                    conn.close()
                    return time.monotonic()
                conn.close()
            except OSError:
                pass
            time.sleep(0.001)
        raise RuntimeError("the HTTP API never answered")

    def kill9(self):
        self.proc.send_signal(signal.SIGKILL)
        self.proc.wait()
        self.log.close()

    def stop(self):
        self.proc.send_signal(signal.SIGTERM)
        try:
            self.proc.wait(timeout=30)
        except subprocess.TimeoutExpired:
            self.kill9()
        self.log.close()


def fresh(path):
    shutil.rmtree(path, ignore_errors=True)
    os.makedirs(os.path.dirname(path), exist_ok=True)
    return path


def rayfarm_submit(port, flags, scene=SCENE):
    """`rayfarm submit` as a process; its wall seconds and the job id it printed."""
    start = time.monotonic()
    out = subprocess.run([RAYFARM, "submit", scene, "--server", f"http://127.0.0.1:{port}"] + flags,
                         check=True, capture_output=True, text=True).stdout
    return time.monotonic() - start, int(out.split()[-1])


def submission_template(api, job_id, scene=SCENE):
    """A job's body and its blobs (hash -> bytes, read beside the scene), from the service's own
    description of a job `rayfarm submit` made, so the bench sends exactly what submit sends."""
    job = api.json("GET", f"/api/jobs/{job_id}")
    blobs, files = {}, {}
    for f in job["bundle"]["files"]:
        data = open(os.path.join(os.path.dirname(scene), f["name"]), "rb").read()
        if hashlib.sha256(data).hexdigest() != f["hash"]:
            raise RuntimeError(f"{f['name']}: not the bytes the job holds")
        blobs[f["hash"]] = data
        files[f["name"]] = data
    body = {"name": job["name"], "owner": "bench", "priority": 0, "settings": job["settings"],
            "bundle": {"mainFile": job["bundle"]["mainFile"], "format": job["bundle"]["format"],
                       "files": job["bundle"]["files"]}}
    return body, blobs, files


def unique_submission(body, files, tag):
    """The same bundle with every file made new bytes: a comment line at the end of the scene and
    the mesh, bytes after a PNG's last chunk (which readers stop at)."""
    blobs, listed = {}, []
    for name, data in files.items():
        extra = f"\n# {tag}\n".encode()
        changed = data + extra
        h = hashlib.sha256(changed).hexdigest()
        blobs[h] = changed
        listed.append({"name": name, "hash": h})
    return dict(body, bundle=dict(body["bundle"], files=listed)), blobs


def median(values):
    return statistics.median(values)


def spread(values):
    return f"min {min(values):.3g}, max {max(values):.3g}"


# ---------------------------------------------------------------------------------------------
def bench_submit(runs):
    first_n, repeat_n, process_n = 20, 100, 4
    flags = ["--width", "320", "--height", "240", "--spp", "2"]
    # A one-file scene beside the showcase (a 110 KB mesh and two textures): the service
    # parses each submitted scene from its blobs, so the scene's size is part of the rate.
    scenes = {"soft_shadows": os.path.join(ROOT, "scenes", "features", "soft_shadows.sdl"),
              "showcase": SCENE}
    state = fresh(os.path.join(OUT, "submit", "state"))
    # No worker: the jobs queue (the board still loads the first 8), so only accepting is timed.
    serve = Serve(state, ["--listen", "ipc://" + os.path.join(OUT, "submit", "workers.ipc")],
                  os.path.join(OUT, "submit", "serve.log"))
    kinds = ("first", "repeat", "process")
    rates = {(name, kind): [] for name in scenes for kind in kinds}
    sizes = {}
    try:
        serve.wait_http()
        api = Api(serve.port)
        templates = {}
        for name, scene in scenes.items():
            first_process, job = rayfarm_submit(serve.port, flags, scene)
            templates[name] = submission_template(api, job, scene)
            blobs = templates[name][1]
            sizes[name] = (len(blobs), sum(len(b) for b in blobs.values()))
            print(f"  {name}: {sizes[name][0]} blobs, {sizes[name][1]} bytes; `rayfarm submit` "
                  f"of its very first upload {first_process:.3f} s")
        for r in range(runs):
            for name, scene in scenes.items():
                body, blobs, files = templates[name]
                unique = [unique_submission(body, files, f"run {r} job {i}")
                          for i in range(first_n)]
                start, sent = time.monotonic(), api.sent
                for b, bl in unique:
                    api.submit(b, bl)
                rates[(name, "first")].append(first_n / (time.monotonic() - start))
                first_bytes = (api.sent - sent) / first_n

                start, sent = time.monotonic(), api.sent
                for _ in range(repeat_n):
                    api.submit(body, blobs)
                rates[(name, "repeat")].append(repeat_n / (time.monotonic() - start))
                repeat_bytes = (api.sent - sent) / repeat_n

                seconds = [rayfarm_submit(serve.port, flags, scene)[0] for _ in range(process_n)]
                rates[(name, "process")].append(1 / median(seconds))
                print(f"  run {r + 1} {name:12s}: first upload "
                      f"{rates[(name, 'first')][-1]:6.1f} jobs/s ({first_bytes:.0f} bytes a job), "
                      f"repeat {rates[(name, 'repeat')][-1]:6.1f} jobs/s ({repeat_bytes:.0f} "
                      f"bytes a job), rayfarm submit {rates[(name, 'process')][-1]:5.2f} jobs/s"
                      f"   load {load()}")
        failed = api.json("GET", "/api/jobs?state=failed&limit=10")["jobs"]
        if failed:
            raise RuntimeError(f"{len(failed)} submitted jobs failed to load: see {serve.log.name}")
    finally:
        serve.stop()
    print(f"jobs/s accepted (medians of {runs}; POST /api/blobs/missing, PUT of each missing "
          "blob, POST /api/jobs, one keep-alive client; the store on disk):")
    for name in scenes:
        first, repeat = median(rates[(name, "first")]), median(rates[(name, "repeat")])
        print(f"  {name:12s}: first upload ({sizes[name][0]} blobs, {sizes[name][1]} bytes new) "
              f"{first:.1f} ({spread(rates[(name, 'first')])}); repeat (none sent) {repeat:.1f} "
              f"({spread(rates[(name, 'repeat')])}), {repeat / first:.2f}x; `rayfarm submit` "
              f"process {median(rates[(name, 'process')]):.2f}")


# ---------------------------------------------------------------------------------------------
def bench_latency(runs):
    """Submission to first tile and to done, the workers connected and warm (one job before)."""
    flags = ["--width", "160", "--height", "120", "--spp", "1"]
    scene = os.path.join(ROOT, "scenes", "features", "soft_shadows.sdl")
    state = fresh(os.path.join(OUT, "latency", "state"))
    serve = Serve(state, ["--workers", "2"], os.path.join(OUT, "latency", "serve.log"))
    first, done = [], []
    try:
        serve.wait_http()
        api = Api(serve.port)
        events = Events(serve.port)
        _, job = rayfarm_submit(serve.port, flags, scene)
        events.wait_for(lambda kind, data: kind == "job" and data.get("job") == job and
                        data.get("detail") == "done", 300)
        body, blobs, _ = submission_template(api, job, scene)
        for r in range(runs):
            start = time.monotonic()
            job = api.submit(body, blobs)
            first.append(events.wait_for(
                lambda kind, data: kind == "tile" and data.get("job") == job, 60) - start)
            done.append(events.wait_for(
                lambda kind, data: kind == "job" and data.get("job") == job and
                data.get("detail") == "done", 300) - start)
            print(f"  run {r + 1}: first tile {first[-1]:.3f} s, done {done[-1]:.3f} s "
                  f"({api.json('GET', f'/api/jobs/{job}')['tileCount']} tiles)   load {load()}")
    finally:
        serve.stop()
    print(f"submission to first tile (medians of {runs}; soft_shadows {' '.join(flags)}, the whole "
          f"submission, 2 warm local workers): {median(first):.3f} s ({spread(first)}); to done "
          f"{median(done):.3f} s ({spread(done)})")


# ---------------------------------------------------------------------------------------------
def prepare_restart_state(scene, flags, name):
    """100 jobs queued, the service killed -9 once some of them have recorded tiles."""
    state = fresh(os.path.join(OUT, "restart", name, "prepared"))
    serve = Serve(state, ["--workers", "1", "--test-worker-delay-ms", "100"],
                  os.path.join(OUT, "restart", name, "prepare.log"))
    serve.wait_http()
    api = Api(serve.port)
    events = Events(serve.port)
    _, job = rayfarm_submit(serve.port, flags, scene)
    body, blobs, _ = submission_template(api, job, scene)
    for i in range(99):
        api.submit(dict(body, name=f"queued {i}"), blobs)
    for _ in range(40):
        events.wait_for(lambda kind, data: kind == "tile", 120)
    serve.kill9()
    return state


def log_seconds(log, started_wall, pattern):
    """Seconds from `started_wall` to the first line of the service's log holding `pattern`
    (its lines start [HH:MM:SS.mmm], local time), or None."""
    for line in open(log):
        if pattern in line and line.startswith("["):
            at = datetime.datetime.strptime(line[1:13], "%H:%M:%S.%f").time()
            moment = datetime.datetime.combine(started_wall.date(), at)
            return (moment - started_wall).total_seconds()
    return None


def bench_restart(runs):
    flags = ["--width", "320", "--height", "240", "--spp", "2"]
    scenes = {"soft_shadows": os.path.join(ROOT, "scenes", "features", "soft_shadows.sdl"),
              "showcase": SCENE}
    prepared = {name: prepare_restart_state(scene, flags, name) for name, scene in scenes.items()}
    steps = ("HTTP answering", "8 jobs on the board", "a worker joined", "first new tile")
    seconds = {(name, step): [] for name in scenes for step in steps}
    for r in range(runs):
        for name in scenes:
            state = fresh(os.path.join(OUT, "restart", name, "run"))
            shutil.copytree(prepared[name], state)
            log = os.path.join(OUT, "restart", name, f"run{r + 1}.log")
            started_wall = datetime.datetime.now()
            serve = Serve(state, ["--workers", "2"], log, ["--log-level", "info"])
            try:
                answered = serve.wait_http()
                events = Events(serve.port, after=0)  # the first tile, even if it came already
                tile = events.wait_for(lambda kind, data: kind == "tile", 120)
                if r == 0:
                    jobs = Api(serve.port).json("GET", "/api/jobs?limit=1000")["jobs"]
                    with_tiles = [j for j in jobs if j["tilesDone"] > 0]
                    print(f"  {name}: {len(jobs)} jobs, {len(with_tiles)} with recorded tiles "
                          f"({sum(j['tilesDone'] for j in with_tiles)} tiles), each "
                          f"{jobs[0]['tileCount']} tiles; {' '.join(flags)}")
            finally:
                serve.kill9()
            seconds[(name, steps[0])].append(answered - serve.started)
            seconds[(name, steps[1])].append(log_seconds(log, started_wall, '"queued 6" on the board'))
            seconds[(name, steps[2])].append(log_seconds(log, started_wall, "joined from"))
            seconds[(name, steps[3])].append(tile - serve.started)
            print(f"  run {r + 1} {name:12s}: " + ", ".join(
                f"{step} {seconds[(name, step)][-1]:.3f} s" for step in steps) + f"   load {load()}")
    print(f"restart to resume, 100 jobs queued (medians of {runs}; seconds after the process "
          "started, 2 local workers; each run from a copy of the state kill -9 left, ended by "
          "kill -9):")
    for name in scenes:
        print(f"  {name:12s}: " + ", ".join(
            f"{step} {median(seconds[(name, step)]):.3f}" for step in steps))


# ---------------------------------------------------------------------------------------------
def bench_load(runs):
    n = 50
    flags = ["--width", "320", "--height", "240", "--spp", "1"]
    state = fresh(os.path.join(OUT, "load", "state"))
    serve = Serve(state, ["--listen", "ipc://" + os.path.join(OUT, "load", "workers.ipc"),
                          "--max-active-jobs", "1024"], os.path.join(OUT, "load", "serve.log"))
    per_job, wall = [], []
    try:
        serve.wait_http()
        api = Api(serve.port)

        def on_board(ids, timeout=300):
            deadline = time.monotonic() + timeout
            for i in ids:
                while api.json("GET", f"/api/jobs/{i}")["state"] != "running":
                    if time.monotonic() > deadline:
                        raise RuntimeError(f"job {i} never came on the board; see {serve.log.name}")
                    time.sleep(0.01)

        _, job = rayfarm_submit(serve.port, flags)
        body, blobs, _ = submission_template(api, job)
        on_board([job])
        for r in range(runs):
            before = cpu_seconds(serve.proc.pid, serve.proc.pid)
            start = time.monotonic()
            ids = [api.submit(dict(body, name=f"run {r} job {i}"), blobs) for i in range(n)]
            on_board(ids)
            wall.append(time.monotonic() - start)
            per_job.append((cpu_seconds(serve.proc.pid, serve.proc.pid) - before) / n)
            print(f"  run {r + 1}: {n} jobs on the board in {wall[-1]:.2f} s, the loop's CPU "
                  f"{1e3 * per_job[-1]:.1f} ms a job   load {load()}")
    finally:
        serve.stop()
    print(f"the loop's CPU to put a showcase job on the board (medians of {runs}; {n} repeats a "
          f"run, {' '.join(flags)}, no worker): {1e3 * median(per_job):.1f} ms a job "
          f"({spread([1e3 * c for c in per_job])} ms); all {n} on the board {median(wall):.2f} s "
          "after the first submission")


# ---------------------------------------------------------------------------------------------
def render_cpu(flags, out):
    """`rayfarm render --workers 2`: the coordinator's own CPU, read from its process once it
    has exited but before it is reaped (its workers' CPU is then in its children's fields)."""
    proc = subprocess.Popen([RAYFARM, "render", SCENE] + flags +
                            ["--workers", "2", "--worker-threads", "1", "-q", "-o", out],
                            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    os.waitid(os.P_PID, proc.pid, os.WEXITED | os.WNOWAIT)
    cpu = cpu_seconds(proc.pid)
    if proc.wait() != 0:
        raise RuntimeError(f"rayfarm render exited {proc.returncode}")
    return cpu


def serve_cpu(serve, flags):
    """One job through the running service: its coordinator's CPU from just before the
    submission to the job done, and the job's tiles. Polled 10 times a second rather than
    followed on /api/events, whose event per tile would be the stream's cost, not the store's."""
    before = cpu_seconds(serve.proc.pid)
    _, job = rayfarm_submit(serve.port, flags)
    api = Api(serve.port)
    while (state := api.json("GET", f"/api/jobs/{job}"))["state"] != "done":
        if state["state"] in ("failed", "canceled"):
            raise RuntimeError(f"job {job} {state['state']}")
        time.sleep(0.1)
    return cpu_seconds(serve.proc.pid) - before, state["tileCount"]


def bench_cpu(runs):
    size = ["--width", "320", "--height", "240", "--spp", "1"]
    tiles = {16: 300, 4: 4800}
    state = fresh(os.path.join(OUT, "cpu", "state"))
    serve = Serve(state, ["--workers", "2", "--worker-threads", "1"],
                  os.path.join(OUT, "cpu", "serve.log"))
    cpu = {(kind, t): [] for kind in ("render", "serve") for t in tiles}
    try:
        serve.wait_http()
        idle_before = cpu_seconds(serve.proc.pid)
        time.sleep(3)
        idle = (cpu_seconds(serve.proc.pid) - idle_before) / 3
        serve_cpu(serve, size + ["--tile", "16"])  # the workers warm, as in service
        for r in range(runs):
            for t, n in tiles.items():
                flags = size + ["--tile", str(t)]
                cpu[("render", t)].append(render_cpu(flags, os.path.join(OUT, "cpu", "a.exr")))
                seconds, count = serve_cpu(serve, flags)
                if count != n:
                    raise RuntimeError(f"--tile {t}: {count} tiles, not {n}")
                cpu[("serve", t)].append(seconds)
            print(f"  run {r + 1}: " + ", ".join(
                f"{k} --tile {t} {v[-1]:.2f} s" for (k, t), v in cpu.items()) + f"   load {load()}")
    finally:
        serve.stop()
    print(f"coordinator CPU per tile (medians of {runs}; {' '.join(size)}, showcase, 2 workers x 1 "
          f"thread; the coordinator process only):")
    per_tile = {}
    for kind in ("render", "serve"):
        m = {t: median(cpu[(kind, t)]) for t in tiles}
        slope = (m[4] - m[16]) / (tiles[4] - tiles[16])
        per_tile[kind] = slope
        print(f"  {kind:6s}: --tile 16 {m[16]:.3f} s / 300 = {1e6 * m[16] / 300:.0f} us, "
              f"--tile 4 {m[4]:.3f} s / 4800 = {1e6 * m[4] / 4800:.0f} us; "
              f"a tile adds {1e6 * slope:.0f} us")
    print(f"  the database's share: {1e6 * (per_tile['serve'] - per_tile['render']):.0f} us a tile "
          f"(serve / render {per_tile['serve'] / per_tile['render']:.2f}x); serve idle "
          f"{1e3 * idle:.1f} ms of CPU a second")


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("parts", nargs="*", metavar="submit|latency|restart|load|cpu",
                        help="what to measure (default: all five)")
    parser.add_argument("--runs", type=int, default=int(os.environ.get("RUNS", "5")),
                        help="runs of each measure, whose medians are given (default: $RUNS, "
                             "else 5)")
    args = parser.parse_args()
    parts = {"submit": bench_submit, "latency": bench_latency, "restart": bench_restart,
             "load": bench_load, "cpu": bench_cpu}
    for part in args.parts:
        if part not in parts:
            parser.error(f"{part}: not one of {', '.join(parts)}")
    if not os.access(RAYFARM, os.X_OK) or not os.access(
            os.path.join(os.path.dirname(RAYFARM), "rayfarm-worker"), os.X_OK):
        sys.exit(f"bench/service.py: no {RAYFARM} and rayfarm-worker beside it; build first "
                 "(make bench-service)")
    cpu = open("/proc/cpuinfo").read().split("model name")[1].split("\n")[0].strip(": \t")
    print(f"machine: {os.cpu_count()} cores, {cpu}, {os.uname().sysname} {os.uname().release}")
    print(f"binary:  {RAYFARM}; state in {OUT}")
    print(f"load:    {load()} before")
    for part in args.parts or list(parts):
        parts[part](args.runs)
    print(f"load:    {load()} after")


if __name__ == "__main__":
    main()
