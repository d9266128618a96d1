#!/usr/bin/env python3
"""The dashboard in a real browser (headless Chromium through chromedriver), against the real
service: `rayfarm serve`, one `rayfarm-worker`, and `rayfarm submit`.

  dashboard_browser_test.py render RAYFARM RAYFARM_WORKER SCENE [--screenshot PNG]
      Submits a job, opens the page, sees its progress move and its preview load, pauses it
      from the page and sees the state change through the API, resumes it from the page, and
      reads the final image through the API: its bytes must be those `rayfarm render` writes.
  dashboard_browser_test.py many-jobs RAYFARM RAYFARM_WORKER SCENE [--jobs 5000]
      Fills the service with that many jobs (no worker runs them) and measures the page's load:
      navigation start to the first jobs table on screen: the median of five loads, reported
      against the goal of a second, fails only past a generous bound (FAIL_MS).

Exit 0 on success, 1 on a failure (saying what and showing the service's last log lines), 77
(ctest's SKIP_RETURN_CODE) only when the browser is not installed and cannot be. Every process
it starts is stopped on every path, and the whole test has a deadline.
"""

import argparse
import hashlib
import http.client
import json
import os
import re
import shutil
import signal
import subprocess
import sys
import tempfile
import threading
import time
import urllib.request

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import webdriver  # noqa: E402  (beside this file)

SKIP = 77
# The scene's image: 96x72 in 8-pixel tiles, 108 tiles, each held back by the worker long
# enough that the page sees the job run, and pauses it, well before it is done.
WIDTH, HEIGHT, TILE = 96, 72, 8
IMAGE_FLAGS = ["--width", str(WIDTH), "--height", str(HEIGHT), "--spp", "2", "--tile", str(TILE)]
TILE_COUNT = (WIDTH // TILE) * (HEIGHT // TILE)
TILE_DELAY_MS = 120


def say(message):
    print(f"dashboard test: {message}", flush=True)


class Failure(Exception):
    pass


class Service:
    """`rayfarm serve` on free ports in a fresh state folder, with CURVE keys made for the run,
    and the workers started against it."""

    def __init__(self, rayfarm, worker_bin, work, processes):
        self.rayfarm = rayfarm
        self.worker_bin = worker_bin
        self.work = work
        self.processes = processes
        # The farm's port is picked here (the small race of a free port is accepted); the
        # HTTP one the service picks itself (:0) and says on stderr.
        self.farm_port = webdriver.free_port()
        keys = os.path.join(work, "keys")
        authorized = os.path.join(work, "authorized")
        os.makedirs(keys)
        os.makedirs(authorized)
        for name in ("coordinator", "w1"):
            run([rayfarm, "keygen", "-o", os.path.join(keys, name)], timeout=30)
        shutil.copy(os.path.join(keys, "w1.pub"), authorized)
        self.keys = keys
        self.log = os.path.join(work, "serve.log")
        self.process = processes.start(
            [rayfarm, "serve", "--listen", f"tcp://127.0.0.1:{self.farm_port}",
             "--key", os.path.join(keys, "coordinator.key"), "--authorized-workers", authorized,
             "--http", "127.0.0.1:0", "--state", os.path.join(work, "state")],
            self.log)
        self.http_port = webdriver.wait_until(self._http_port, 30,
                                              "rayfarm serve to say its HTTP port")
        self.url = f"http://127.0.0.1:{self.http_port}"
        webdriver.wait_until(self._answers, 30, f"rayfarm serve to answer on {self.url}")

    def _http_port(self):
        if self.process.poll() is not None:
            raise Failure(f"rayfarm serve exited with {self.process.returncode}")
        with open(self.log, errors="replace") as f:
            found = re.search(r"HTTP API and dashboard on http://127\.0\.0\.1:(\d+)/", f.read())
        return int(found.group(1)) if found else None

    def _answers(self):
        if self.process.poll() is not None:
            raise Failure(f"rayfarm serve exited with {self.process.returncode}")
        try:
            self.get_json("/api/workers", timeout=2)
            return True
        except OSError:
            return False

    def start_worker(self, name="w1", tile_delay_ms=TILE_DELAY_MS):
        return self.processes.start(
            [self.worker_bin, "--connect", f"tcp://127.0.0.1:{self.farm_port}", "--threads", "1",
             "--test-tile-delay-ms", str(tile_delay_ms),
             "--key", os.path.join(self.keys, f"{name}.key"),
             "--coordinator-key", os.path.join(self.keys, "coordinator.pub")],
            os.path.join(self.work, f"{name}.log"))

    def request(self, method, path, body=None, timeout=10):
        data = None
        headers = {}
        if body is not None:
            data = body if isinstance(body, bytes) else json.dumps(body).encode()
            headers["Content-Type"] = ("application/octet-stream" if isinstance(body, bytes)
                                       else "application/json")
        request = urllib.request.Request(self.url + path, data=data, method=method,
                                         headers=headers)
        with urllib.request.urlopen(request, timeout=timeout) as response:
            return response.status, response.read()

    def get_json(self, path, timeout=10):
        return json.loads(self.request("GET", path, timeout=timeout)[1])

    def job(self, job_id):
        return self.get_json(f"/api/jobs/{job_id}")



def log_tails(work, lines=25):
    """The last lines of every log the test's processes wrote: what a failure needs shown."""
    out = []
    for name in sorted(os.listdir(work)) if os.path.isdir(work) else []:
        if name.endswith(".log"):
            with open(os.path.join(work, name), errors="replace") as f:
                text = f.read().splitlines()[-lines:]
            out.append(f"---- last lines of {name}\n" + "\n".join(text))
    return "\n".join(out)


def run(argv, timeout, **kwargs):
    result = subprocess.run(argv, capture_output=True, text=True, timeout=timeout, **kwargs)
    if result.returncode != 0:
        raise Failure(f"{' '.join(argv)} exited with {result.returncode}:\n{result.stderr}")
    return result.stdout


def open_browser(work, processes):
    found = webdriver.find_browser()
    if not found:
        return None
    chromium, driver = found
    profile = os.path.join(work, "chromium-profile")
    os.makedirs(profile)
    return webdriver.Chromium(driver, chromium, profile, processes)


def page_state(browser, job_id):
    """What the page shows of a job: its row's state and tiles, and the preview's size."""
    return browser.script(
        """
        const row = document.querySelector(`#jobs-body tr[data-job-id="${arguments[0]}"]`);
        const preview = document.getElementById("preview");
        const state = document.querySelector("#detail-facts .state");
        return {
            row: row ? {
                state: row.querySelector(".job-state").textContent,
                tiles: row.querySelector(".job-tiles").textContent,
            } : null,
            detailState: state ? state.textContent : null,
            previewJob: preview.dataset.jobId || null,
            previewWidth: preview.complete && preview.getAttribute("src") ?
                preview.naturalWidth : 0,
            previewShownWidth: preview.getBoundingClientRect().width,
            connection: document.getElementById("connection").textContent,
        };
        """, job_id)


def tiles_done(page):
    if not page or not page["row"]:
        return -1
    return int(page["row"]["tiles"].split("/")[0])


def click_when_enabled(browser, css, what):
    element = webdriver.wait_until(lambda: browser.find(css), 10, f"the {what} button")
    webdriver.wait_until(lambda: browser.enabled(element), 10, f"the {what} button enabled")
    browser.click(element)


def scenario_render(args, work, processes):
    service = Service(args.rayfarm, args.worker, work, processes)
    say(f"rayfarm serve at {service.url}")
    # Submitted and rendered from the scene's folder by its bare name: the bundle names its
    # main file so, and the final image's metadata records that name.
    scene_dir, scene_name = os.path.split(os.path.abspath(args.scene))
    job_id = int(run([args.rayfarm, "submit", scene_name, *IMAGE_FLAGS, "--name", "browser test",
                      "--server", service.url], timeout=60, cwd=scene_dir).strip().split()[-1])
    say(f"submitted job {job_id}; no worker yet")
    browser = open_browser(work, processes)
    if browser is None:
        return SKIP
    try:
        browser.get(f"{service.url}/#job={job_id}")
        webdriver.wait_until(lambda: tiles_done(page_state(browser, job_id)) == 0, 30,
                             f"job {job_id}'s row with no tile done")
        service.start_worker()
        say("worker started; watching the page")
        first = webdriver.wait_until(
            lambda: max(0, tiles_done(page_state(browser, job_id))), 60,
            "the page to show a first tile")
        webdriver.wait_until(
            lambda: tiles_done(page_state(browser, job_id)) > first, 60,
            f"the page's tiles to move past {first}")
        webdriver.wait_until(
            lambda: (lambda p: p["previewJob"] == str(job_id) and p["previewWidth"] == WIDTH)(
                page_state(browser, job_id)), 30, f"the preview image, {WIDTH} pixels wide")
        shown = page_state(browser, job_id)["previewShownWidth"]
        if shown < 2 * WIDTH:
            raise Failure(f"the {WIDTH}-pixel preview is shown {shown:.0f} pixels wide: a small "
                          "render should be enlarged to the panel")
        say(f"the page showed {first}, then more tiles, and the preview ({shown:.0f} px wide)")
        if args.screenshot:
            # A third of the image in, so that the picture shows a preview filling in.
            third = TILE_COUNT // 3
            webdriver.wait_until(
                lambda: (lambda p: tiles_done(p) >= third and p["previewWidth"] == WIDTH)(
                    page_state(browser, job_id)), 60, f"{third} tiles on the page")
            webdriver.wait_until(lambda: browser.script(
                "return document.getElementById('preview-caption').textContent"
                f".includes(' of {TILE_COUNT} tiles')"), 10, "the preview's caption")
            with open(args.screenshot, "wb") as f:
                f.write(browser.screenshot())
            say(f"screenshot: {args.screenshot}")

        click_when_enabled(browser, "#pause-job", "pause")
        webdriver.wait_until(lambda: service.job(job_id)["state"] == "paused", 20,
                             "the API to show the job paused")
        # Tiles in flight at the pause are kept; once they are back the job leaves the
        # service's board (activity null), and from then on nothing can add to it.
        webdriver.wait_until(lambda: service.job(job_id)["activity"] is None, 30,
                             "the paused job's tiles in flight to come back")
        paused = service.job(job_id)
        paused_at = paused["tilesDone"]
        if paused_at >= paused["tileCount"]:
            raise Failure("the job finished before the page could pause it")
        webdriver.wait_until(
            lambda: (lambda p: p["detailState"] == "paused" and tiles_done(p) == paused_at)(
                page_state(browser, job_id)), 20,
            f"the page to show the job paused at {paused_at} tiles")
        later = service.job(job_id)
        if later["tilesDone"] != paused_at or later["state"] != "paused":
            raise Failure(f"the paused job moved: {paused_at} tiles, then {later['tilesDone']} "
                          f"({later['state']})")
        say(f"paused from the page at {paused_at} of {paused['tileCount']} tiles; "
            "the API and the page say paused")

        click_when_enabled(browser, "#resume-job", "resume")
        webdriver.wait_until(lambda: service.job(job_id)["state"] in ("queued", "running", "done"),
                             20, "the API to show the job resumed")
        say("resumed from the page")
        webdriver.wait_until(lambda: service.job(job_id)["state"] == "done", 180,
                             "the job to be done", every=0.5)
        webdriver.wait_until(
            lambda: page_state(browser, job_id)["detailState"] == "done", 30,
            "the page to show the job done")
        errors = [entry for entry in browser.browser_log() if entry.get("level") == "SEVERE"]
        if errors:
            raise Failure(f"the page logged errors: {errors}")
    finally:
        browser.close()

    status, farm_bytes = service.request("GET", f"/api/jobs/{job_id}/image?format=png")
    run([args.rayfarm, "render", scene_name, "-o", os.path.join(work, "single.png"), *IMAGE_FLAGS,
         "--quiet"], timeout=120, cwd=scene_dir)
    with open(os.path.join(work, "single.png"), "rb") as f:
        single_bytes = f.read()
    if farm_bytes != single_bytes:
        raise Failure(f"the job's image ({len(farm_bytes)} bytes, sha256 "
                      f"{hashlib.sha256(farm_bytes).hexdigest()[:16]}) is not rayfarm "
                      f"render's ({len(single_bytes)} bytes, sha256 "
                      f"{hashlib.sha256(single_bytes).hexdigest()[:16]})")
    say(f"the final image through the API is rayfarm render's, {len(farm_bytes)} bytes")
    return 0


# The many jobs' scene: one file, no asset, so that each submission is one request.
SMALL_SCENE = b"""camera { eye 0 1 4  look_at 0 0.5 0  up 0 1 0  fov 40 }
image  { width 32  height 24  samples 1 }
material red { kd 0.8 0.1 0.1 }
light  { center 2 4 3  radius 0.5  color 1 1 1  intensity 1 }
sphere { center 0 0.5 0  radius 0.5  material red }
"""


def submit_many(service, count):
    """`count` jobs of a small scene through the API on one kept-alive connection."""
    scene_bytes = SMALL_SCENE
    scene = "small.sdl"
    blob = hashlib.sha256(scene_bytes).hexdigest()
    service.request("PUT", f"/api/blobs/{blob}", scene_bytes)
    connection = http.client.HTTPConnection("127.0.0.1", service.http_port, timeout=30)
    body = {"name": "", "owner": "load", "priority": 0,
            "settings": {"width": 32, "height": 24, "spp": 1, "tile": 8},
            "bundle": {"mainFile": os.path.basename(scene), "format": "sdl",
                       "files": [{"name": os.path.basename(scene), "hash": blob}]}}
    started = time.monotonic()
    for i in range(count):
        body["name"] = f"load {i}"
        body["priority"] = i % 7
        connection.request("POST", "/api/jobs", json.dumps(body),
                           {"Content-Type": "application/json"})
        response = connection.getresponse()
        answer = response.read()
        if response.status != 201:
            raise Failure(f"POST /api/jobs answered {response.status}: {answer[:300]!r}")
    connection.close()
    return time.monotonic() - started


def check_controls(browser, service, job_id):
    """Every control of the page on a queued job, each seen through the API and on the page."""
    select = webdriver.wait_until(
        lambda: browser.find(f'#jobs-body tr[data-job-id="{job_id}"] .job-select'), 10,
        f"job {job_id}'s row")
    browser.click(select)
    webdriver.wait_until(lambda: browser.script(
        "const p = document.getElementById('preview');"
        "return p.getAttribute('src') && p.complete && p.naturalWidth") == 32, 10,
        "the queued job's preview, 32 pixels wide")
    row_cell = ("return document.querySelector("
                f"'#jobs-body tr[data-job-id=\"{job_id}\"] .job-' + arguments[0]).textContent")
    click_when_enabled(browser, "#pause-job", "pause")
    webdriver.wait_until(lambda: service.job(job_id)["state"] == "paused", 10, "paused (API)")
    webdriver.wait_until(lambda: browser.script(row_cell, "state") == "paused", 10,
                         "paused (the page's row)")
    click_when_enabled(browser, "#resume-job", "resume")
    webdriver.wait_until(lambda: service.job(job_id)["state"] == "queued", 10, "queued (API)")
    field = browser.find("#priority-input")
    browser.type_into(field, "42")
    browser.click(browser.find("#set-priority"))
    webdriver.wait_until(lambda: service.job(job_id)["priority"] == 42, 10, "priority 42 (API)")
    webdriver.wait_until(lambda: browser.script(row_cell, "priority") == "42", 10,
                         "priority 42 (the page's row)")
    click_when_enabled(browser, "#cancel-job", "cancel")
    webdriver.wait_until(lambda: browser.script(
        "return document.getElementById('cancel-dialog').open"), 5, "the confirmation")
    browser.click(browser.find("#confirm-cancel"))
    webdriver.wait_until(lambda: service.job(job_id)["state"] == "canceled", 10, "canceled (API)")
    webdriver.wait_until(lambda: not browser.enabled(browser.find("#pause-job")), 10,
                         "pause disabled for a canceled job")
    say(f"pause, resume, priority and cancel of job {job_id} from the page, seen by the API")


# The goal for listing among 5,000 jobs, reported; and the bound the test fails at,
# generous because load averages of 6-10 on two cores are normal where it runs.
GOAL_MS = 1000
FAIL_MS = 4000


def scenario_many_jobs(args, work, processes):
    service = Service(args.rayfarm, args.worker, work, processes)
    seconds = submit_many(service, args.jobs)
    say(f"{args.jobs} jobs submitted in {seconds:.1f} s ({args.jobs / seconds:.0f} jobs/s)")
    api_ms = []
    for attempt in range(5):
        started = time.monotonic()
        service.get_json("/api/jobs?limit=50&order=newest")
        api_ms.append((time.monotonic() - started) * 1000)
    say(f"GET /api/jobs?limit=50&order=newest among {args.jobs}: median "
        f"{sorted(api_ms)[len(api_ms) // 2]:.0f} ms of the page's load")
    browser = open_browser(work, processes)
    if browser is None:
        return SKIP
    try:
        loads = []
        for attempt in range(5):
            # A fresh navigation each time; the first also pays the browser's warm-up.
            browser.get("about:blank")
            browser.get(f"{service.url}/")
            rendered = webdriver.wait_until(
                lambda: browser.script(
                    "return window.rayfarmDashboard && "
                    "window.rayfarmDashboard.firstJobsRenderMs"), 20,
                "the first jobs table")
            rows = browser.script("return document.querySelectorAll('#jobs-body tr').length")
            newest = browser.script(
                "return document.querySelector('#jobs-body tr .job-name').textContent")
            if rows != 50 or newest != f"load {args.jobs - 1}":
                raise Failure(f"the first page shows {rows} rows, newest {newest!r}")
            # What keeps the page quick whatever the queue: it asks for one page, never all.
            asked = browser.script(
                "return performance.getEntriesByType('resource').map((e) => e.name)"
                ".filter((name) => new URL(name).pathname === '/api/jobs')")
            too_many = [url for url in asked if "limit=50" not in url]
            if not asked or too_many:
                raise Failure(f"the page's reads of /api/jobs are not one page of 50: {asked}")
            loads.append(rendered)
        median = sorted(loads)[len(loads) // 2]
        say("navigation to the first jobs table, 50 rows of " +
            f"{args.jobs} jobs: " + ", ".join(f"{ms:.0f}" for ms in loads) +
            f" ms; median {median:.0f} ms (the goal: under {GOAL_MS} ms: " +
            ("met" if median < GOAL_MS else "MISSED") + ")")
        # The last page is as quick: keyset pages cost the same wherever they are.
        browser.script("document.getElementById('order').value = 'oldest';"
                       "document.getElementById('order').dispatchEvent(new Event('change'))")
        webdriver.wait_until(lambda: browser.script(
            "return document.querySelector('#jobs-body tr .job-name').textContent") ==
            "load 0", 20, "the oldest job first")
        # A measurement on a shared machine: the goal is reported above, and only a page far
        # past it (one that reads or draws the whole queue) fails the test.
        if median >= FAIL_MS:
            raise Failure(f"the page took {median:.0f} ms to list jobs among {args.jobs} "
                          f"(the goal is {GOAL_MS} ms; the test fails at {FAIL_MS} ms)")
        check_controls(browser, service, browser.script(
            "return Number(document.querySelector('#jobs-body tr').dataset.jobId)"))
    finally:
        browser.close()
    return 0


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("scenario", choices=["render", "many-jobs"])
    parser.add_argument("rayfarm")
    parser.add_argument("worker")
    parser.add_argument("scene")
    parser.add_argument("--screenshot", help="write a PNG of the page during the render")
    parser.add_argument("--jobs", type=int, default=5000)
    parser.add_argument("--deadline", type=int,
                        help="seconds before the test stops everything and fails (default: "
                             "280 for render; 540 for many-jobs, whose submissions took 150 s "
                             "on a busy two-core machine)")
    args = parser.parse_args()
    # The scenarios run some commands from the scene's folder.
    args.rayfarm, args.worker, args.scene = map(os.path.abspath,
                                                (args.rayfarm, args.worker, args.scene))
    if args.deadline is None:
        args.deadline = 280 if args.scenario == "render" else 540

    if webdriver.find_browser() is None:
        print("dashboard test: SKIPPED: chromium and chromedriver are not installed "
              "(deploy/install-deps.sh installs them: packages chromium, chromium-driver)",
              flush=True)
        return SKIP

    processes = webdriver.Processes()
    work = tempfile.mkdtemp(prefix="rayfarm-web-test-")

    def stop_everything(signum=None, frame=None):
        processes.stop_all()
        shutil.rmtree(work, ignore_errors=True)
        if signum is not None:
            print(f"dashboard test: stopped by signal {signum}", file=sys.stderr, flush=True)
            os._exit(1)

    signal.signal(signal.SIGTERM, stop_everything)
    signal.signal(signal.SIGINT, stop_everything)

    # A test that hangs past its deadline stops everything and fails, before ctest's timeout
    # kills only this process.
    def watchdog():
        print(f"dashboard test: FAILED: past its {args.deadline} s deadline", file=sys.stderr,
              flush=True)
        stop_everything()
        os._exit(1)

    timer = threading.Timer(args.deadline, watchdog)
    timer.daemon = True
    timer.start()
    try:
        scenario = scenario_render if args.scenario == "render" else scenario_many_jobs
        code = scenario(args, work, processes)
        if code == 0:
            say("PASSED")
        return code
    except (Failure, TimeoutError, webdriver.WebDriverError, OSError,
            subprocess.TimeoutExpired) as error:
        print(log_tails(work), file=sys.stderr)
        print(f"dashboard test: FAILED: {error}", file=sys.stderr, flush=True)
        return 1
    finally:
        timer.cancel()
        stop_everything()


if __name__ == "__main__":
    sys.exit(main())
