"""A small W3C WebDriver client over chromedriver, on Python's standard library alone.

Just what the dashboard's browser test needs: a session of headless Chromium, navigation,
finding elements by CSS, clicks, text, script, screenshots, and waits with a deadline. Every
request has a timeout, so a browser that hangs fails the test instead of stalling it.
"""

import base64
import json
import os
import shutil
import signal
import socket
import subprocess
import time
import urllib.error
import urllib.request

# The W3C key an element reference is returned under.
ELEMENT_KEY = "element-6066-11e4-a52e-4f735466cecf"


class WebDriverError(Exception):
    pass


def free_port():
    """A TCP port on 127.0.0.1 nobody listens on now (the usual small race is accepted)."""
    with socket.socket(socket.AF_INET, socket.SOCK_STREAM) as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def find_browser():
    """(chromium, chromedriver) paths, or None when either is missing."""
    chromium = shutil.which("chromium") or shutil.which("chromium-browser")
    driver = shutil.which("chromedriver")
    if not chromium or not driver:
        return None
    return chromium, driver


class Chromium:
    """chromedriver and the headless Chromium it starts, stopped together by close()."""

    def __init__(self, driver_path, chromium_path, profile_dir, started, width=1440,
                 height=1000, timeout=30):
        self.port = free_port()
        self.base = f"http://127.0.0.1:{self.port}"
        self.session = None
        self.timeout = timeout
        # Its own process group, so close() stops chromedriver and every browser process it
        # started, whatever happens to the session.
        self.process = subprocess.Popen(
            [driver_path, f"--port={self.port}", "--allowed-ips=127.0.0.1"],
            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, start_new_session=True,
            preexec_fn=started.die_with_parent)
        started.add(self.process)
        deadline = time.monotonic() + 20
        while True:
            try:
                if self._call("GET", "/status", timeout=2).get("ready"):
                    break
            except (OSError, WebDriverError):
                pass
            if time.monotonic() > deadline:
                raise WebDriverError("chromedriver did not answer /status within 20 s")
            time.sleep(0.1)
        args = ["--headless=new", "--disable-gpu", "--disable-dev-shm-usage",
                "--no-first-run", "--no-default-browser-check", "--disable-extensions",
                "--disable-background-networking", f"--window-size={width},{height}",
                f"--user-data-dir={profile_dir}"]
        if os.geteuid() == 0:
            args.append("--no-sandbox")  # Chromium refuses to run as root with its sandbox
        capabilities = {
            "browserName": "chrome",
            "pageLoadStrategy": "normal",
            "goog:chromeOptions": {"binary": chromium_path, "args": args},
            "goog:loggingPrefs": {"browser": "ALL"},
        }
        answer = self._call("POST", "/session",
                            {"capabilities": {"alwaysMatch": capabilities}}, timeout=60)
        self.session = answer["sessionId"]
        self._call("POST", self._s("/timeouts"),
                   {"pageLoad": timeout * 1000, "script": timeout * 1000, "implicit": 0})

    def _s(self, path):
        return f"/session/{self.session}{path}"

    def _call(self, method, path, body=None, timeout=None):
        data = None if body is None else json.dumps(body).encode()
        request = urllib.request.Request(self.base + path, data=data, method=method,
                                         headers={"Content-Type": "application/json"})
        try:
            with urllib.request.urlopen(request, timeout=timeout or self.timeout) as response:
                answer = json.load(response)
        except urllib.error.HTTPError as error:
            try:
                value = json.load(error).get("value", {})
                message = f"{value.get('error')}: {value.get('message', '')[:300]}"
            except ValueError:
                message = str(error)
            raise WebDriverError(f"{method} {path}: {message}") from None
        return answer.get("value")

    def get(self, url):
        self._call("POST", self._s("/url"), {"url": url})

    def find(self, css):
        """The element CSS names, or None when none matches now."""
        found = self._call("POST", self._s("/elements"), {"using": "css selector", "value": css})
        return found[0][ELEMENT_KEY] if found else None

    def click(self, element):
        self._call("POST", self._s(f"/element/{element}/click"), {})

    def type_into(self, element, text):
        """Empties a field and types `text` into it, as a user's keys would."""
        self._call("POST", self._s(f"/element/{element}/clear"), {})
        self._call("POST", self._s(f"/element/{element}/value"), {"text": text})

    def text(self, element):
        return self._call("GET", self._s(f"/element/{element}/text"))

    def enabled(self, element):
        return self._call("GET", self._s(f"/element/{element}/enabled"))

    def script(self, source, *args):
        """Runs `source` as a function body in the page; returns what it returns."""
        return self._call("POST", self._s("/execute/sync"), {"script": source, "args": list(args)})

    def screenshot(self):
        return base64.b64decode(self._call("GET", self._s("/screenshot")))

    def browser_log(self):
        """The page's console messages and errors so far (chromedriver's log extension)."""
        try:
            return self._call("POST", self._s("/se/log"), {"type": "browser"}) or []
        except WebDriverError:
            return []

    def close(self):
        if self.session:
            try:
                self._call("DELETE", self._s(""), timeout=10)
            except (OSError, WebDriverError):
                pass
            self.session = None


def wait_until(condition, timeout, what, every=0.1):
    """condition()'s first truthy value within `timeout` seconds; fails naming `what`."""
    deadline = time.monotonic() + timeout
    last_error = None
    while True:
        try:
            value = condition()
            if value:
                return value
        except (OSError, WebDriverError, ValueError, KeyError) as error:
            last_error = error
        if time.monotonic() > deadline:
            detail = f" (last error: {last_error})" if last_error else ""
            raise TimeoutError(f"timed out after {timeout} s waiting for {what}{detail}")
        time.sleep(every)


class Processes:
    """Every process the test starts, each in its own group, stopped by stop_all() (and, for a
    test killed outright, by the kernel: each dies with the test through PR_SET_PDEATHSIG)."""

    def __init__(self):
        self.processes = []
        try:
            import ctypes
            self._libc = ctypes.CDLL("libc.so.6", use_errno=True)
        except OSError:
            self._libc = None

    def die_with_parent(self):
        if self._libc is not None:
            self._libc.prctl(1, signal.SIGKILL)  # PR_SET_PDEATHSIG

    def add(self, process):
        self.processes.append(process)
        return process

    def start(self, argv, log_path, env=None):
        log = open(log_path, "wb")
        process = subprocess.Popen(argv, stdout=log, stderr=subprocess.STDOUT, env=env,
                                   start_new_session=True, preexec_fn=self.die_with_parent)
        log.close()
        return self.add(process)

    def stop(self, process, grace=5):
        """SIGTERM to its group, SIGKILL after `grace` seconds; returns its exit code."""
        if process.poll() is None:
            try:
                os.killpg(process.pid, signal.SIGTERM)
            except ProcessLookupError:
                pass
            try:
                process.wait(timeout=grace)
            except subprocess.TimeoutExpired:
                pass
        # The group's other members (a browser's helpers) go too, even after the leader exited.
        try:
            os.killpg(process.pid, signal.SIGKILL)
        except (ProcessLookupError, PermissionError):
            pass
        try:
            return process.wait(timeout=grace)
        except subprocess.TimeoutExpired:
            return None

    def stop_all(self):
        for process in reversed(self.processes):
            self.stop(process)
        self.processes.clear()
