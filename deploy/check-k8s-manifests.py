#!/usr/bin/env python3
"""Checks the Kubernetes files of deploy/k8s/ without a cluster (none is needed, none is used).

Every YAML document must parse and be a Kubernetes object; then, folder by folder (each is
applied on its own with `kubectl apply -f FOLDER`):
  - every rayfarm or rayfarm-worker command line in a container uses only flags that the
    built program's --help lists (a renamed flag breaks this test before it breaks a pod),
  - every absolute path on those command lines lies under one of the container's mounts,
  - every mount names a volume of its pod; every claim is a PersistentVolumeClaim of the
    folder; every Secret and ConfigMap is one deploy/README.md says how to create,
  - every Service selects a pod template of the folder, on ports that pod declares,
  - every probe asks a declared port, and a worker's --connect names a Service and its port.
Then the probes' HTTP path is asked of a real `rayfarm serve` that has a token: the path must
answer 200 without the token (a probe carries none) while /api/jobs answers 401, and answer
it with the health check's JSON ({"status": "ok", "secondsSinceTick": ...}: the farm loop
ticks), not with a page the HTTP threads serve whatever the loop does.

Usage: check-k8s-manifests.py RAYFARM RAYFARM_WORKER [DEPLOY_DIR]   (exit 1 on a problem)
"""
import json
import os
import re
import shlex
import signal
import subprocess
import sys
import tempfile
import time
import urllib.error
import urllib.request

import yaml

from program_help import FlagBook, simple_commands

API_VERSIONS = {"Service": "v1", "PersistentVolumeClaim": "v1", "Deployment": "apps/v1",
                "Job": "batch/v1"}
PROGRAMS = ("rayfarm", "rayfarm-worker")

problems = []


def problem(where, message):
    problems.append(f"{where}: {message}")


def command_lines(container):
    """The container's command as shell words, one list per simple command: a `sh -c` script
    is split on && and ;, so that each program's words stand alone."""
    words = list(container.get("command") or []) + list(container.get("args") or [])
    if words[:2] in (["/bin/sh", "-c"], ["sh", "-c"]) and len(words) == 3:
        yield from simple_commands(shlex.split(words[2]))
    else:
        yield words


def check_container(where, container, volumes, book):
    mounts = {m["mountPath"].rstrip("/"): m["name"] for m in container.get("volumeMounts", [])}
    for name in mounts.values():
        if name not in volumes:
            problem(where, f"mount of volume '{name}', which the pod does not have")
    ports = {}
    for port in container.get("ports", []):
        ports[port["containerPort"]] = port["containerPort"]
        if "name" in port:
            ports[port["name"]] = port["containerPort"]
    found = {}
    for words in command_lines(container):
        if words and words[0] == "exec":
            words = words[1:]
        if not words:
            continue
        for word in words:
            value = word.split("=", 1)[-1]
            if value.startswith("/") and not value.startswith("/usr/local/bin/") and \
                    not any(value == m or value.startswith(m + "/") for m in mounts):
                problem(where, f"path {value} is on no mount of the container "
                               f"(mounts: {', '.join(sorted(mounts))})")
        program = os.path.basename(words[0])
        if program not in PROGRAMS:
            continue
        verb = words[1] if program == "rayfarm" and len(words) > 1 else ""
        if verb and not book.has_verb(verb):
            problem(where, f"`rayfarm {verb}`: no such verb in rayfarm --help")
            continue
        known = book.flags(program, verb)
        used = [w.split("=", 1)[0] for w in words[1:] if re.match(r"-[-a-zA-Z]", w)]
        shown = f"{program} {verb}" if verb else program
        for flag in used:
            if flag not in known:
                problem(where, f"`{shown}`: no flag {flag} in its --help")
        found[(program, verb)] = words
    for kind in ("startupProbe", "readinessProbe", "livenessProbe"):
        probe = container.get(kind)
        if probe and "httpGet" in probe and probe["httpGet"]["port"] not in ports:
            problem(where, f"{kind} asks port {probe['httpGet']['port']}, which is not declared")
    return ports, found


def flag_value(words, flag):
    for i, word in enumerate(words):
        if word == flag and i + 1 < len(words):
            return words[i + 1]
        if word.startswith(flag + "="):
            return word.split("=", 1)[1]
    return None


def check_folder(folder, documents, book, readme):
    by_kind = {}
    for where, doc in documents:
        by_kind.setdefault(doc["kind"], []).append((where, doc))
    claims = {doc["metadata"]["name"] for _, doc in by_kind.get("PersistentVolumeClaim", [])}
    pods = []  # (where, labels, ports, commands, probes)
    for kind in ("Deployment", "Job"):
        for where, doc in by_kind.get(kind, []):
            template = doc["spec"]["template"]
            spec = template["spec"]
            labels = template.get("metadata", {}).get("labels", {})
            if kind == "Deployment":
                selector = doc["spec"].get("selector", {}).get("matchLabels", {})
                if not selector or any(labels.get(k) != v for k, v in selector.items()):
                    problem(where, f"selector {selector} does not match its pods' labels {labels}")
            volumes = {}
            for volume in spec.get("volumes", []):
                volumes[volume["name"]] = volume
                if "persistentVolumeClaim" in volume:
                    claim = volume["persistentVolumeClaim"]["claimName"]
                    if claim not in claims:
                        problem(where, f"claim '{claim}' is no PersistentVolumeClaim of {folder}")
                for source, key in (("secret", "secretName"), ("configMap", "name")):
                    if source in volume:
                        name = volume[source][key]
                        if not re.search(rf"create (secret generic|configmap) {name}\b", readme):
                            problem(where, f"{source} '{name}': deploy/README.md does not say "
                                           f"how to create it")
            ports, commands, probes = {}, {}, []
            for container in spec["containers"]:
                at = f"{where} container {container['name']}"
                p, found = check_container(at, container, volumes, book)
                ports.update(p)
                commands.update(found)
                for probe in ("startupProbe", "readinessProbe", "livenessProbe"):
                    if container.get(probe, {}).get("httpGet"):
                        probes.append((at, probe, container[probe]["httpGet"], p))
            pods.append((where, labels, ports, commands, probes))
    services = {}
    for where, doc in by_kind.get("Service", []):
        selector = doc["spec"].get("selector", {})
        chosen = [pod for pod in pods if all(pod[1].get(k) == v for k, v in selector.items())]
        if not selector or not chosen:
            problem(where, f"selector {selector} selects no pod template of {folder}")
            continue
        for port in doc["spec"]["ports"]:
            target = port.get("targetPort", port["port"])
            if not any(target in pod[2] for pod in chosen):
                problem(where, f"targetPort {target} is no port of the pods it selects")
        services[doc["metadata"]["name"]] = {p["port"] for p in doc["spec"]["ports"]}
    probe_paths = set()
    for where, _, ports, commands, probes in pods:
        worker = commands.get(("rayfarm-worker", ""))
        if worker:
            endpoint = flag_value(worker, "--connect") or ""
            match = re.fullmatch(r"tcp://([^:]+):(\d+)", endpoint)
            if not match or int(match[2]) not in services.get(match[1], ()):
                problem(where, f"--connect {endpoint} names no Service port of {folder} "
                               f"({services})")
        serve = commands.get(("rayfarm", "serve"))
        http = flag_value(serve, "--http") if serve else None
        if serve and not flag_value(serve, "--http-token"):
            problem(where, "serve's API is reached from other pods, which needs --http-token")
        for at, kind, get, container_ports in probes:
            if http and container_ports.get(get["port"]) != int(http.rsplit(":", 1)[1]):
                problem(at, f"{kind} asks port {get['port']}, not serve's --http {http}")
            probe_paths.add(get.get("path", "/"))
    return probe_paths


def http_get(url, token=None):
    """(status, body bytes) of a GET."""
    request = urllib.request.Request(url)
    if token:
        request.add_header("Authorization", f"Bearer {token}")
    try:
        with urllib.request.urlopen(request, timeout=5) as answer:
            return answer.status, answer.read()
    except urllib.error.HTTPError as e:
        return e.code, e.read()


def http_status(url, token=None):
    return http_get(url, token)[0]


def is_health_answer(body):
    """Whether `body` is GET /api/health's 200: the loop ticked, the store read."""
    try:
        health = json.loads(body)
    except ValueError:
        return False
    return isinstance(health, dict) and health.get("status") == "ok" and \
        isinstance(health.get("secondsSinceTick"), (int, float))


def check_probe_paths(rayfarm, paths):
    """Asks each probe path of a real serve with a token, on loopback, without the token."""
    with tempfile.TemporaryDirectory() as work:
        token_file = os.path.join(work, "token")
        token = "k8s-probe-check-" + os.urandom(12).hex()
        with open(token_file, "w") as f:
            f.write(token + "\n")
        log_path = os.path.join(work, "serve.log")
        with open(log_path, "w") as log:
            serve = subprocess.Popen(
                [rayfarm, "serve", "--state", os.path.join(work, "state"),
                 "--listen", "ipc://" + os.path.join(work, "farm"), "--http", "127.0.0.1:0",
                 "--http-token", token_file], stderr=log, stdout=subprocess.DEVNULL)
        try:
            port = None
            deadline = time.time() + 20
            while port is None and time.time() < deadline and serve.poll() is None:
                with open(log_path) as log:
                    match = re.search(r"http://127\.0\.0\.1:(\d+)/", log.read())
                port = match and match[1]
                time.sleep(0.05)
            if port is None:
                with open(log_path) as log:
                    problem("rayfarm serve", f"printed no HTTP address: {log.read()[-2000:]}")
                return
            base = f"http://127.0.0.1:{port}"
            if http_status(base + "/api/jobs") != 401:
                problem("rayfarm serve", "answers /api/jobs without its token: the probe check "
                                         "below proves nothing")
            if http_status(base + "/api/jobs", token) != 200:
                problem("rayfarm serve", "does not answer /api/jobs with its token")
            for path in sorted(paths):
                # The loop ticks within its first poll; a probe's first asks may come before.
                deadline = time.time() + 10
                status, body = http_get(base + path)
                while status == 503 and time.time() < deadline:
                    time.sleep(0.05)
                    status, body = http_get(base + path)
                if status != 200:
                    problem("probe", f"GET {path} without the token answers {status}, not 200: "
                                     "the pod would never be ready")
                elif not is_health_answer(body):
                    problem("probe", f"GET {path} is not the health check (GET /api/health): "
                                     "it would pass while the farm loop is stuck")
        finally:
            serve.send_signal(signal.SIGTERM)
            try:
                serve.wait(timeout=10)
            except subprocess.TimeoutExpired:
                serve.kill()
                serve.wait()


def main():
    if len(sys.argv) not in (3, 4):
        sys.exit(__doc__)
    rayfarm, worker = os.path.abspath(sys.argv[1]), os.path.abspath(sys.argv[2])
    deploy = sys.argv[3] if len(sys.argv) == 4 else os.path.dirname(os.path.abspath(__file__))
    with open(os.path.join(deploy, "README.md")) as f:
        readme = f.read()
    book = FlagBook(rayfarm, worker)
    folders = {}
    for root, _, files in os.walk(os.path.join(deploy, "k8s")):
        for name in sorted(files):
            if not name.endswith((".yaml", ".yml")):
                continue
            path = os.path.join(root, name)
            shown = os.path.relpath(path, os.path.dirname(deploy))
            try:
                with open(path) as f:
                    documents = [d for d in yaml.safe_load_all(f) if d is not None]
            except yaml.YAMLError as e:
                problem(shown, f"not YAML: {e}")
                continue
            for i, doc in enumerate(documents):
                where = f"{shown} document {i + 1}"
                if not isinstance(doc, dict) or not all(k in doc for k in
                                                        ("apiVersion", "kind", "metadata")):
                    problem(where, "not a Kubernetes object (apiVersion, kind, metadata)")
                    continue
                where += f" ({doc['kind']} {doc['metadata'].get('name')})"
                expected = API_VERSIONS.get(doc["kind"])
                if expected is None:
                    problem(where, f"kind {doc['kind']} is not one this check knows")
                    continue
                if doc["apiVersion"] != expected:
                    problem(where, f"apiVersion {doc['apiVersion']}, not {expected}")
                    continue
                folders.setdefault(os.path.relpath(root, os.path.dirname(deploy)), []).append(
                    (where, doc))
    if not folders:
        problem(deploy, "no Kubernetes files found")
    probe_paths = set()
    checked = 0
    for folder, documents in sorted(folders.items()):
        try:
            probe_paths |= check_folder(folder, documents, book, readme)
        except (KeyError, TypeError) as e:
            problem(folder, f"an object lacks a field this check reads: {e!r}")
        checked += len(documents)
    if probe_paths:
        check_probe_paths(rayfarm, probe_paths)
    for line in problems:
        print(f"check-k8s-manifests: {line}", file=sys.stderr)
    if problems:
        sys.exit(1)
    print(f"check-k8s-manifests: {checked} objects in {len(folders)} folders; every flag, "
          f"mount, Service and probe checked (probe paths {sorted(probe_paths)} answer "
          f"the health check without the token)")


if __name__ == "__main__":
    main()
