// rayfarm's dashboard: the jobs (a page at a time, from the API's keyset pagination), the
// selected job's preview, contribution and history, its controls, and the workers. Live through
// the service's Server-Sent Events; every event only marks what to read again, and the reads
// are throttled, so a farm accepting hundreds of tiles a second costs the page a few requests.
// Plain JavaScript, no framework and no build step: the service embeds this file as it is.
"use strict";

(() => {
    const kTokenKey = "rayfarm.token";
    const kTokenCookie = "rayfarm_token";
    const kFinalStates = new Set(["done", "failed", "canceled"]);
    const kLiveWorkerStates = new Set(["working", "idle"]);
    // At most one read of each kind in this many milliseconds, however many events arrive.
    const kJobsEveryMs = 500;
    const kDetailEveryMs = 700;
    const kPreviewEveryMs = 1000;
    const kWorkersEveryMs = 1000;
    // Rates, ETA and "last heard" change without an event: read them again this often.
    const kPollMs = 2000;

    const $ = (id) => document.getElementById(id);

    const view = {
        order: "newest",
        stateFilter: "",
        pageSize: 50,
        // The cursor ("after") of every page from the first to the one shown: the API's pages
        // are keyset pages, so going back is going to the cursor before.
        cursors: [null],
        next: null,
        rowsById: new Map(),
        jobsById: new Map(),
        selectedId: null,
        selectedJob: null,
        previewUrl: null,
        lastEventId: 0,
        events: null,
        reconnectDelayMs: 1000,
        failing: false,  // the last request failed: the header says so
        // Time from navigation start to the first jobs table on screen (performance.now):
        // what the 5,000-job measurement reads.
        firstJobsRenderMs: null,
    };
    // The browser test and the curious read these.
    window.rayfarmDashboard = view;

    // ---- Talking to the API ------------------------------------------------------------------

    class ApiError extends Error {
        constructor(status, message) {
            super(message);
            this.status = status;
        }
    }

    function storedToken() {
        try {
            return sessionStorage.getItem(kTokenKey) || "";
        } catch {
            return "";  // storage disabled: ask again next time
        }
    }

    function keepToken(token) {
        try {
            sessionStorage.setItem(kTokenKey, token);
        } catch {
            // Storage disabled: the token lasts as long as the cookie, this tab's session.
        }
        // EventSource cannot send a header: the cookie carries the token for /api/events. Strict
        // so that no other site's page sends it along; no Max-Age, so it ends with the session.
        // The service compares the cookie's value as it is: sent raw when every character may
        // stand in a cookie (RFC 6265's cookie-octet; tokens are hex or base64), else encoded,
        // and then only the header (every request but the event stream) carries it.
        const cookieSafe = /^[\x21\x23-\x2B\x2D-\x3A\x3C-\x5B\x5D-\x7E]+$/.test(token);
        const value = cookieSafe ? token : encodeURIComponent(token);
        document.cookie = `${kTokenCookie}=${value}; path=/; SameSite=Strict`;
    }

    // One question at a time: the requests that meet a 401 together wait for the same answer.
    let tokenQuestion = null;
    function askForToken(refused) {
        if (tokenQuestion) return tokenQuestion;
        tokenQuestion = new Promise((resolve) => {
            const dialog = $("token-dialog");
            $("token-refused").hidden = !refused;
            $("token-input").value = "";
            dialog.addEventListener("close", function answered() {
                const token = $("token-input").value.trim();
                dialog.removeEventListener("close", answered);
                tokenQuestion = null;
                if (token) keepToken(token);
                resolve(token);
            });
            dialog.showModal();
        });
        return tokenQuestion;
    }

    // fetch with the token, the API's JSON errors as ApiError, and a 401 answered by asking
    // for the token (again, when the stored one was refused) and trying once more.
    async function api(path, options = {}, as = "json") {
        for (let attempt = 0; attempt < 3; ++attempt) {
            const headers = new Headers(options.headers || {});
            const token = storedToken();
            if (token) headers.set("Authorization", `Bearer ${token}`);
            const response = await fetch(path, { cache: "no-store", ...options, headers });
            if (response.status === 401) {
                await askForToken(Boolean(token));
                continue;
            }
            if (!response.ok) {
                let message = `${response.status} ${response.statusText}`;
                try {
                    const body = await response.json();
                    if (body && body.error) message = body.error;
                } catch {
                    // Not JSON: the status line says enough.
                }
                throw new ApiError(response.status, message);
            }
            if (view.failing) {
                view.failing = false;
                showEventsState();
            }
            return as === "blob" ? response.blob() : response.json();
        }
        throw new ApiError(401, "the service refused the token");
    }

    // Runs `work` at most once every `everyMs`, never twice at once; a call while it runs or
    // waits makes one more run afterwards, so the last change is always read.
    function throttled(work, everyMs) {
        let running = false;
        let again = false;
        let timer = null;
        let lastStart = -Infinity;
        const run = async () => {
            timer = null;
            running = true;
            again = false;
            lastStart = performance.now();
            try {
                await work();
            } catch (error) {
                report(error);
            } finally {
                running = false;
                if (again) trigger();
            }
        };
        const trigger = () => {
            if (running) {
                again = true;
                return;
            }
            if (timer !== null) return;
            const wait = Math.max(0, lastStart + everyMs - performance.now());
            timer = setTimeout(run, wait);
        };
        return trigger;
    }

    // Shown in the header until a request succeeds again. A warning, not an error, in the
    // console: a service restarting is not the page's fault.
    function report(error) {
        console.warn("rayfarm dashboard:", error);
        view.failing = true;
        setConnection(`The service answered: ${error.message}`, "lost");
    }

    function showEventsState() {
        const source = view.events;
        if (source && source.readyState === EventSource.OPEN) setConnection("Live", "live");
        else setConnection("Reconnecting…", "lost");
    }

    // ---- Formatting --------------------------------------------------------------------------

    const integer = new Intl.NumberFormat(undefined, { maximumFractionDigits: 0 });

    function formatRate(perSecond) {
        if (perSecond === null || perSecond === undefined || !Number.isFinite(perSecond)) return "—";
        const units = [[1e9, "G"], [1e6, "M"], [1e3, "k"]];
        for (const [scale, unit] of units) {
            if (Math.abs(perSecond) >= scale) return `${(perSecond / scale).toFixed(2)} ${unit}`;
        }
        return perSecond >= 10 ? perSecond.toFixed(0) : perSecond.toFixed(1);
    }

    function formatDuration(seconds) {
        if (seconds === null || seconds === undefined || !Number.isFinite(seconds)) return "—";
        const total = Math.max(0, Math.round(seconds));
        const h = Math.floor(total / 3600);
        const m = Math.floor((total % 3600) / 60);
        const s = total % 60;
        if (h > 0) return `${h}h ${String(m).padStart(2, "0")}m`;
        if (m > 0) return `${m}m ${String(s).padStart(2, "0")}s`;
        return `${s}s`;
    }

    function formatAgo(seconds) {
        if (seconds === null || seconds === undefined || !Number.isFinite(seconds)) return "—";
        return seconds < 10 ? `${seconds.toFixed(1)} s ago` : `${formatDuration(seconds)} ago`;
    }

    function formatTime(ms) {
        if (!ms) return "—";
        return new Date(ms).toLocaleString(undefined, { dateStyle: "short", timeStyle: "medium" });
    }

    // Text only through textContent: names and reasons come from users and workers.
    function setText(element, text) {
        const value = String(text);
        if (element.textContent !== value) element.textContent = value;
    }

    function cell(row, className) {
        const td = document.createElement("td");
        if (className) td.className = className;
        row.append(td);
        return td;
    }

    function stateBadge(element, state) {
        setText(element, state);
        element.className = `state state-${state}`;
    }

    function setConnection(text, mood) {
        const element = $("connection");
        setText(element, text);
        element.className = `connection ${mood || ""}`;
    }

    // ---- The jobs table ----------------------------------------------------------------------

    function jobsQuery() {
        const params = new URLSearchParams();
        params.set("limit", String(view.pageSize));
        params.set("order", view.order);
        if (view.stateFilter) params.set("state", view.stateFilter);
        const after = view.cursors[view.cursors.length - 1];
        if (after !== null) params.set("after", String(after));
        return `/api/jobs?${params}`;
    }

    function makeJobRow(id) {
        const row = document.createElement("tr");
        row.dataset.jobId = String(id);
        const parts = { row };
        parts.id = cell(row, "num job-id");
        setText(parts.id, id);
        // The name is the row's button: a keyboard or a screen reader selects a job with it.
        parts.name = document.createElement("button");
        parts.name.type = "button";
        parts.name.className = "link job-select";
        parts.name.addEventListener("click", () => selectJob(id));
        cell(row, "job-name").append(parts.name);
        parts.owner = cell(row, "job-owner");
        parts.state = document.createElement("span");
        cell(row, "job-state").append(parts.state);
        parts.priority = cell(row, "num job-priority");
        parts.progress = document.createElement("progress");
        parts.progress.setAttribute("aria-label", `Progress of job ${id}`);
        cell(row, "job-progress").append(parts.progress);
        parts.tiles = cell(row, "num job-tiles");
        parts.rays = cell(row, "num job-rays");
        parts.elapsed = cell(row, "num job-elapsed");
        parts.eta = cell(row, "num job-eta");
        return parts;
    }

    function fillJobRow(parts, job) {
        const activity = job.activity || null;
        setText(parts.name, job.name || `job ${job.id}`);
        parts.name.title = job.name || "";
        setText(parts.owner, job.owner || "—");
        stateBadge(parts.state, job.state);
        setText(parts.priority, job.priority);
        const total = job.tileCount > 0 ? job.tileCount : 1;
        parts.progress.max = total;
        parts.progress.value = Math.min(job.tilesDone, total);
        setText(parts.tiles, job.tileCount > 0 ? `${job.tilesDone}/${job.tileCount}` : `${job.tilesDone}`);
        setText(parts.rays, activity ? formatRate(activity.raysPerSecond) : "—");
        setText(parts.elapsed, activity ? formatDuration(activity.elapsedSeconds) : "—");
        const eta = activity && !kFinalStates.has(job.state) ? activity.etaSeconds : null;
        setText(parts.eta, formatDuration(eta));
        const selected = job.id === view.selectedId;
        if (selected) parts.row.setAttribute("aria-current", "true");
        else parts.row.removeAttribute("aria-current");
    }

    // Updates the rows in place (a row keeps its DOM, so a focused button keeps its focus) and
    // puts them in the page's order.
    function renderJobs(jobs) {
        const body = $("jobs-body");
        const seen = new Set();
        const rows = [];
        for (const job of jobs) {
            seen.add(job.id);
            let parts = view.rowsById.get(job.id);
            if (!parts) {
                parts = makeJobRow(job.id);
                view.rowsById.set(job.id, parts);
            }
            view.jobsById.set(job.id, job);
            fillJobRow(parts, job);
            rows.push(parts.row);
        }
        for (const id of [...view.rowsById.keys()]) {
            if (!seen.has(id)) {
                view.rowsById.get(id).row.remove();
                view.rowsById.delete(id);
                view.jobsById.delete(id);
            }
        }
        const inOrder = rows.every((row, i) => body.children[i] === row) &&
                        body.children.length === rows.length;
        if (!inOrder) body.replaceChildren(...rows);
        $("jobs-empty").hidden = jobs.length > 0;
        const page = view.cursors.length;
        setText($("page-label"), `Page ${page} · ${jobs.length} job${jobs.length === 1 ? "" : "s"}`);
        $("first-page").disabled = page === 1;
        $("previous-page").disabled = page === 1;
        $("next-page").disabled = view.next === null;
        if (view.firstJobsRenderMs === null) {
            view.firstJobsRenderMs = performance.now();
            document.body.dataset.firstJobsRenderMs = view.firstJobsRenderMs.toFixed(1);
        }
    }

    async function loadJobs() {
        const page = await api(jobsQuery());
        view.next = page.next === undefined ? null : page.next;
        renderJobs(page.jobs || []);
    }
    const refreshJobs = throttled(loadJobs, kJobsEveryMs);

    function goToPage(cursors) {
        view.cursors = cursors;
        view.next = null;
        refreshJobs();
    }

    // ---- The selected job --------------------------------------------------------------------

    function selectJob(id) {
        view.selectedId = id;
        view.selectedJob = null;
        history.replaceState(null, "", `#job=${id}`);
        for (const [rowId, parts] of view.rowsById) {
            if (rowId === id) parts.row.setAttribute("aria-current", "true");
            else parts.row.removeAttribute("aria-current");
        }
        $("job-detail").hidden = false;
        setText($("detail-id"), id);
        setText($("detail-name"), view.jobsById.get(id)?.name || "");
        setText($("action-message"), "");
        delete $("priority-input").dataset.shown;
        clearPreview();
        refreshDetail();
        refreshPreview();
    }

    function closeDetail() {
        view.selectedId = null;
        view.selectedJob = null;
        history.replaceState(null, "", location.pathname);
        $("job-detail").hidden = true;
        clearPreview();
        for (const parts of view.rowsById.values()) parts.row.removeAttribute("aria-current");
    }

    function fact(list, term, value) {
        const dt = document.createElement("dt");
        const dd = document.createElement("dd");
        dt.textContent = term;
        dd.textContent = value;
        list.append(dt, dd);
        return dd;
    }

    function settingsLine(settings) {
        if (!settings || typeof settings !== "object") return "—";
        const parts = [];
        if (settings.width && settings.height) parts.push(`${settings.width}×${settings.height}`);
        if (settings.spp) parts.push(`${settings.spp} spp`);
        const tile = settings.tile || settings["tile-size"];
        if (tile) parts.push(`tiles of ${tile}`);
        if (settings.seed !== undefined) parts.push(`seed ${settings.seed}`);
        return parts.length ? parts.join(", ") : "—";
    }

    function renderDetail(job) {
        view.selectedJob = job;
        const activity = job.activity || null;
        setText($("detail-id"), job.id);
        setText($("detail-name"), job.name || "");
        const facts = $("detail-facts");
        const list = document.createDocumentFragment();
        const state = document.createElement("span");
        stateBadge(state, job.state);
        fact(list, "State", "").append(state);
        fact(list, "Owner", job.owner || "—");
        fact(list, "Priority", job.priority);
        fact(list, "Tiles", job.tileCount > 0 ? `${job.tilesDone} of ${job.tileCount}` : job.tilesDone);
        fact(list, "Settings", settingsLine(job.settings));
        fact(list, "Submitted", formatTime(job.createdMs));
        if (activity) {
            fact(list, "Workers", activity.workers);
            fact(list, "Rate", `${formatRate(activity.tilesPerSecond)} tiles/s, ` +
                                   `${formatRate(activity.raysPerSecond)} rays/s`);
            fact(list, "Elapsed", formatDuration(activity.elapsedSeconds));
            fact(list, "ETA", kFinalStates.has(job.state) ? "—" : formatDuration(activity.etaSeconds));
        }
        facts.replaceChildren(list);

        $("pause-job").disabled = !(job.state === "queued" || job.state === "running");
        $("resume-job").disabled = job.state !== "paused";
        $("cancel-job").disabled = kFinalStates.has(job.state);
        const priorityInput = $("priority-input");
        priorityInput.disabled = kFinalStates.has(job.state);
        $("set-priority").disabled = kFinalStates.has(job.state);
        // A value the user has typed stays until they set it or pick another job; otherwise
        // the field follows the job's priority.
        const edited = priorityInput.dataset.shown !== undefined &&
                       priorityInput.value !== priorityInput.dataset.shown;
        if (!edited) {
            priorityInput.value = String(job.priority);
            priorityInput.dataset.shown = priorityInput.value;
        }

        renderContribution(job);
        renderHistory(job.history || []);
        // The table row shows the same job: keep the two in step.
        const parts = view.rowsById.get(job.id);
        if (parts) fillJobRow(parts, job);
    }

    function renderContribution(job) {
        const body = $("contribution-body");
        const byWorker = job.activity && job.activity.tilesByWorker ? job.activity.tilesByWorker : {};
        const entries = Object.entries(byWorker).sort((a, b) => b[1] - a[1] || a[0].localeCompare(b[0]));
        const total = entries.reduce((sum, [, tiles]) => sum + tiles, 0);
        const rows = entries.map(([worker, tiles]) => {
            const row = document.createElement("tr");
            setText(cell(row), worker);
            setText(cell(row, "num"), integer.format(tiles));
            const share = total > 0 ? tiles / total : 0;
            const bar = document.createElement("span");
            bar.className = "bar";
            bar.style.width = `${Math.max(2, Math.round(share * 120))}px`;
            const shareCell = cell(row);
            shareCell.append(bar, ` ${(share * 100).toFixed(0)}%`);
            return row;
        });
        body.replaceChildren(...rows);
        const empty = $("contribution-empty");
        empty.hidden = rows.length > 0;
        setText(empty, job.activity ? "No tile accepted yet in this run of the service."
                                    : "Shown while the job is on the farm's board.");
    }

    function renderHistory(history) {
        const items = history.map((change) => {
            const item = document.createElement("li");
            const move = change.from ? `${change.from} → ${change.to}` : `created ${change.to}`;
            item.append(`${formatTime(change.atMs)}: ${move}`);
            if (change.reason) {
                const reason = document.createElement("span");
                reason.className = "reason";
                reason.textContent = ` (${change.reason})`;
                item.append(reason);
            }
            return item;
        });
        $("history").replaceChildren(...items);
    }

    async function loadDetail() {
        const id = view.selectedId;
        if (id === null) return;
        try {
            const job = await api(`/api/jobs/${id}`);
            if (view.selectedId === id) renderDetail(job);
        } catch (error) {
            if (error.status === 404 && view.selectedId === id) {
                setText($("action-message"), `No job ${id} on this service.`);
                return;
            }
            throw error;
        }
    }
    const refreshDetail = throttled(loadDetail, kDetailEveryMs);

    function clearPreview() {
        const image = $("preview");
        image.removeAttribute("src");
        delete image.dataset.jobId;
        if (view.previewUrl) URL.revokeObjectURL(view.previewUrl);
        view.previewUrl = null;
        setText($("preview-caption"), "No preview yet.");
    }

    // Fetched (not an <img src> to the API) so that the token goes in its header, and swapped
    // in only once decoded, so the image never flickers empty between two tiles.
    async function loadPreview() {
        const id = view.selectedId;
        if (id === null) return;
        const blob = await api(`/api/jobs/${id}/preview.png`, {}, "blob");
        if (view.selectedId !== id) return;
        const url = URL.createObjectURL(blob);
        const next = new Image();
        next.src = url;
        try {
            await next.decode();
        } catch {
            URL.revokeObjectURL(url);
            setText($("preview-caption"), "The preview could not be decoded.");
            return;
        }
        if (view.selectedId !== id) {
            URL.revokeObjectURL(url);
            return;
        }
        const image = $("preview");
        const old = view.previewUrl;
        image.src = url;
        image.dataset.jobId = String(id);
        view.previewUrl = url;
        if (old) URL.revokeObjectURL(old);
        const job = view.selectedJob || view.jobsById.get(id);
        const tiles = job && job.tileCount > 0 ? `, ${job.tilesDone} of ${job.tileCount} tiles` : "";
        setText($("preview-caption"), `${next.naturalWidth}×${next.naturalHeight}${tiles}, ` +
                                          `at ${new Date().toLocaleTimeString()}`);
    }
    const refreshPreview = throttled(loadPreview, kPreviewEveryMs);

    async function control(action, request) {
        const id = view.selectedId;
        if (id === null) return;
        const message = $("action-message");
        message.classList.remove("error");
        try {
            const job = await api(`/api/jobs/${id}/${action}`, request);
            setText(message, `Job ${id}: ${action === "priority" ? `priority ${job.priority}` : job.state}.`);
            if (action === "priority") delete $("priority-input").dataset.shown;
            // The answer is the job without its settings and history: keep those until the
            // next read.
            if (view.selectedId === id) renderDetail({ ...view.selectedJob, ...job });
            refreshDetail();
            refreshJobs();
        } catch (error) {
            message.classList.add("error");
            setText(message, `Could not ${action} job ${id}: ${error.message}`);
        }
    }

    function askToCancel() {
        const id = view.selectedId;
        if (id === null) return;
        const dialog = $("cancel-dialog");
        setText($("cancel-job-name"), `${id} (${view.selectedJob?.name || view.jobsById.get(id)?.name || ""})`);
        dialog.returnValue = "";
        dialog.addEventListener("close", function answered() {
            dialog.removeEventListener("close", answered);
            if (dialog.returnValue === "cancel" && view.selectedId === id) {
                control("cancel", { method: "POST" });
            }
        });
        dialog.showModal();
    }

    function setPriority(event) {
        event.preventDefault();
        const value = Number($("priority-input").value);
        if (!Number.isSafeInteger(value)) {
            $("action-message").classList.add("error");
            setText($("action-message"), "A priority is a whole number.");
            return;
        }
        control("priority", {
            method: "PUT",
            headers: { "Content-Type": "application/json" },
            body: JSON.stringify({ priority: value }),
        });
    }

    // ---- Workers -----------------------------------------------------------------------------

    function workerRow(worker, columns) {
        const row = document.createElement("tr");
        row.dataset.workerId = worker.id;
        for (const column of columns) {
            const td = cell(row, column.className);
            const value = column.value(worker);
            if (value instanceof Node) td.append(value);
            else td.textContent = value;
        }
        return row;
    }

    const badge = (state) => {
        const span = document.createElement("span");
        stateBadge(span, state || "—");
        return span;
    };

    const liveColumns = [
        { value: (w) => w.id },
        { value: (w) => w.keyName || "—" },
        { value: (w) => (w.host ? (w.pid ? `${w.host} (pid ${w.pid})` : w.host) : "—") },
        { className: "num", value: (w) => w.threads || "—" },
        { value: (w) => badge(w.state) },
        { value: (w) => (w.job !== null && w.job !== undefined ? `job ${w.job}` : "—") },
        { className: "num", value: (w) => integer.format(w.tiles || 0) },
        { className: "num", value: (w) => formatRate(w.tilesPerSecond) },
        { className: "num", value: (w) => formatRate(w.raysPerSecond) },
        { className: "num", value: (w) => formatAgo(w.secondsSinceHeard) },
    ];
    const goneColumns = [
        { value: (w) => w.id },
        { value: (w) => w.keyName || "—" },
        { value: (w) => w.host || "—" },
        { value: (w) => badge(w.state) },
        { className: "reason", value: (w) => w.reason || "—" },
        { className: "num", value: (w) => formatAgo(w.secondsSinceHeard) },
    ];

    async function loadWorkers() {
        const answer = await api("/api/workers");
        const workers = answer.workers || [];
        const live = workers.filter((w) => kLiveWorkerStates.has(w.state));
        const gone = workers.filter((w) => !kLiveWorkerStates.has(w.state));
        $("workers-body").replaceChildren(...live.map((w) => workerRow(w, liveColumns)));
        $("gone-body").replaceChildren(...gone.map((w) => workerRow(w, goneColumns)));
        $("workers-empty").hidden = live.length > 0;
        $("gone-empty").hidden = gone.length > 0;
        const rays = live.reduce((sum, w) => sum + (w.raysPerSecond || 0), 0);
        const threads = live.reduce((sum, w) => sum + (w.threads || 0), 0);
        setText($("farm-summary"), `${live.length} worker${live.length === 1 ? "" : "s"}, ` +
                                       `${threads} thread${threads === 1 ? "" : "s"}, ${formatRate(rays)} rays/s`);
    }
    const refreshWorkers = throttled(loadWorkers, kWorkersEveryMs);

    function refreshEverything() {
        refreshJobs();
        refreshWorkers();
        refreshDetail();
        refreshPreview();
    }

    // ---- Live events -------------------------------------------------------------------------

    function onFarmEvent(event) {
        if (event.lastEventId) view.lastEventId = Number(event.lastEventId) || view.lastEventId;
        let data = {};
        try {
            data = JSON.parse(event.data);
        } catch {
            // A malformed event still tells that something changed.
        }
        const job = data.job === undefined ? null : data.job;
        switch (event.type) {
            case "job":
                // A new job shows on the first page (newest first) or the last (oldest first):
                // read the page shown whatever the job.
                refreshJobs();
                if (job === view.selectedId) refreshDetail();
                break;
            case "tile":
                if (job === null || view.rowsById.has(job)) refreshJobs();
                if (job === view.selectedId) {
                    refreshDetail();
                    refreshPreview();
                }
                break;
            case "worker":
                refreshWorkers();
                break;
            default:
                refreshEverything();
        }
    }

    // The browser reconnects an EventSource by itself (sending Last-Event-ID) after a dropped
    // connection, but gives up for good on an HTTP error (a 401, a restarting service): then
    // this opens a new one, from the last event seen, backing off to 10 s.
    function connectEvents() {
        const query = view.lastEventId > 0 ? `?after=${view.lastEventId}` : "";
        const source = new EventSource(`/api/events${query}`);
        view.events = source;
        let hadError = false;
        source.addEventListener("open", () => {
            if (!view.failing) setConnection("Live", "live");
            view.reconnectDelayMs = 1000;
            // What happened while the connection was down is read again, not trusted to the
            // events: the service keeps only so many.
            if (hadError) refreshEverything();
            hadError = false;
        });
        for (const kind of ["job", "tile", "worker"]) source.addEventListener(kind, onFarmEvent);
        source.addEventListener("resync", (event) => {
            if (event.lastEventId) view.lastEventId = Number(event.lastEventId) || view.lastEventId;
            refreshEverything();
        });
        source.addEventListener("error", () => {
            hadError = true;
            if (source.readyState === EventSource.CLOSED) {
                setConnection("Disconnected: trying again…", "lost");
                const delay = view.reconnectDelayMs;
                view.reconnectDelayMs = Math.min(10000, delay * 2);
                setTimeout(() => {
                    if (view.events === source) connectEvents();
                }, delay);
            } else {
                setConnection("Reconnecting…", "lost");
            }
        });
    }

    // ---- Start -------------------------------------------------------------------------------

    function start() {
        $("state-filter").addEventListener("change", (event) => {
            view.stateFilter = event.target.value;
            goToPage([null]);
        });
        $("order").addEventListener("change", (event) => {
            view.order = event.target.value;
            goToPage([null]);
        });
        $("page-size").addEventListener("change", (event) => {
            view.pageSize = Number(event.target.value) || 50;
            goToPage([null]);
        });
        $("job-filters").addEventListener("submit", (event) => event.preventDefault());
        $("first-page").addEventListener("click", () => goToPage([null]));
        $("previous-page").addEventListener("click", () => {
            if (view.cursors.length > 1) goToPage(view.cursors.slice(0, -1));
        });
        $("next-page").addEventListener("click", () => {
            if (view.next !== null) goToPage([...view.cursors, view.next]);
        });
        $("close-detail").addEventListener("click", closeDetail);
        $("pause-job").addEventListener("click", () => control("pause", { method: "POST" }));
        $("resume-job").addEventListener("click", () => control("resume", { method: "POST" }));
        $("cancel-job").addEventListener("click", askToCancel);
        $("priority-form").addEventListener("submit", setPriority);

        // A link to a job (#job=ID) opens with it selected.
        const linked = /^#job=(\d+)$/.exec(location.hash);
        refreshJobs();
        refreshWorkers();
        if (linked) selectJob(Number(linked[1]));
        connectEvents();
        setInterval(() => {
            if (document.hidden) return;
            refreshWorkers();
            const anyActive = [...view.jobsById.values()].some((job) => !kFinalStates.has(job.state));
            if (anyActive) refreshJobs();
            if (view.selectedJob && !kFinalStates.has(view.selectedJob.state)) {
                refreshDetail();
                // Without events the preview has no tile to wait for: read it on the clock.
                if (!view.events || view.events.readyState !== EventSource.OPEN) refreshPreview();
            }
        }, kPollMs);
    }

    start();
})();
