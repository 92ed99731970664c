#!/usr/bin/python3
"""Loads one HTML file in headless Chromium and reports, as JSON, what a person or CI would want to
know of a self-contained page (the page `mwarp plot` will write: one HTML file with inline SVG).

Usage:
  scripts/browser/check_page.py PAGE.html [--screenshot OUT.png [--element CSS]] [--width 1280]
      [--height 720] [--labels] [--pose-original POSE.json --pose-edited POSE.json]... [--play-check]
      [--count CSS]... [--expect 'CSS>=N' | 'CSS=N' | 'CSS<=N']... [--min-ink 0.005]
      [--allow-console-errors] [--allow-network] [--settle-ms 250] [--timeout 30] [--json OUT.json]

Reports (one JSON object on stdout, or in --json FILE):
  ok, failures[]   the verdict: what failed, one sentence each
  console[]        console API calls: type (log, info, warning, error, assert, ...), text, url, line
  exceptions[]     uncaught exceptions and unhandled promise rejections: text, url, line, column
  log[]            browser log entries (source, level, text), e.g. a resource that failed to load
  network[]        every request the page attempted other than its own document (and data:/blob:
                   URLs): url, type (Image, Script, Fetch, WebSocket, ...), blocked. All of them are
                   blocked before they leave the browser; a self-contained page makes none.
  counts{}         CSS selector -> number of matching elements, for every --count and --expect
  timing{}         ms: chromium_start (launch to DevTools ready), navigate_to_load (Page.navigate to
                   the load event), dom_content_loaded / load_event / first_paint /
                   first_contentful_paint (from the page's Performance API, relative to navigation
                   start), rendered (navigate to two animation frames after load), wall (whole run)
  screenshot{}     path, width, height, background (RGBA of the most common pixel), ink (share of
                   pixels that differ from it, 0..1), blank (ink < --min-ink)
  browser          Chromium's version string
  interactive      (in timing{}) ms from Page.navigate until the page's player says it is ready
                   (<html data-player="ready">), when the page has a player (section#player)
  labels{}         --labels: text boxes measured on every <svg> (their client rectangles): count,
                   overlaps[] (figure, the two texts, the overlap in px)
  player{}         --pose-original/--pose-edited: per frame checked, the largest distance (px)
                   between a joint the page drew and the projection of the given FK through the
                   page's camera, both clips; the label and data-frame after scrubbing there;
                   ink_share: of the edited joints' projections, the share whose screenshot pixel
                   (within 1 px) has the edited figure's colour; --play-check: frames advanced per
                   second of playing against the clip's rate
Player checks (--pose-original FILE --pose-edited FILE: `mwarp pose --json --frames A:B` or
--frame F outputs of the original and the edited clip; the frames in both are checked): the frame is
set by the scrub bar (its value and an input event, as a user's drag does), then the label must name
that frame and its time, and every joint drawn must lie within --player-px (1) of the projection
of the FK. --play-check presses play for --play-ms and requires the frame rate within 15 % of
the clip's.
Checks (each failure is listed in failures[] and makes the exit status 1): no console error or
assert, no uncaught exception, no log entry of level error except those caused by a blocked request,
no network request, every --expect, the screenshot not blank. Exit 2: the checker itself could not
run (Chromium missing or crashed, file missing, timeout).

Why Python's standard library over the DevTools pipe (and not Playwright or Puppeteer from npm):
nothing to download or lock at test time, no node_modules, no browser download (which this
closed network refuses), no version coupling between a test library and Debian's Chromium (the
DevTools methods used here are the stable core: Target, Page, Runtime, Log, Network, Fetch,
Emulation), and one process tree that the checker owns and always kills (its own session, killed by
process group on any error or timeout). Needs only /usr/bin/python3 (>= 3.9) and Debian's chromium.
Chromium talks over --remote-debugging-pipe: it reads commands on fd 3 and writes replies and events
on fd 4, each message a JSON text ended by NUL; no TCP port is opened.

Network: a self-contained page must make no request, and on this closed network one must not leave
the machine either. Every subresource request is paused by the Fetch domain and failed
(BlockedByClient) before any DNS lookup or connection; as a second fence, the host resolver maps
every name to NOTFOUND and all proxied traffic goes to a closed loopback port. Chromium's own
background traffic is off (the flags below are those the machine's notes give for a closed network).
As root, Chromium needs --no-sandbox (its setuid/user-namespace sandbox cannot start in a
container); the page is a local file of ours, so that is acceptable here.
Environment: MWARP_CHROMIUM overrides the browser binary (default /usr/lib/chromium/chromium, the
real binary behind Debian's /usr/bin/chromium wrapper script, which sources /etc/chromium.d and adds
flags of its own; else /usr/bin/chromium).
"""

import argparse
import base64
import collections
import fcntl
import json
import os
import re
import select
import shutil
import signal
import struct
import sys
import tempfile
import time
import urllib.parse
import zlib

CHROMIUM_FLAGS = [
    # The machine's notes: without the background-networking flags Chromium keeps trying hosts that
    # this closed network refuses.
    "--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
    "--disable-background-networking", "--disable-component-update", "--disable-sync",
    # Quiet, deterministic rendering.
    "--no-default-browser-check", "--disable-extensions", "--disable-default-apps",
    "--disable-features=Translate,MediaRouter,OptimizationHints,AutofillServerCommunication",
    "--disable-breakpad", "--disable-crash-reporter", "--metrics-recording-only",
    "--password-store=basic", "--use-mock-keychain", "--mute-audio", "--hide-scrollbars",
    "--force-device-scale-factor=1", "--force-color-profile=srgb", "--disable-dev-shm-usage",
    # Second fence for the network (the first is the Fetch domain): no name resolves, and anything
    # that would go through a proxy goes to a closed port on loopback.
    "--host-resolver-rules=MAP * ~NOTFOUND",
    "--proxy-server=http://127.0.0.1:9", "--proxy-bypass-list=<-loopback>",
]


class CheckerError(Exception):
    """The checker could not do its job (exit 2), as opposed to the page failing a check."""


def default_chromium():
    env = os.environ.get("MWARP_CHROMIUM")
    if env:
        return env
    for path in ("/usr/lib/chromium/chromium", "/usr/bin/chromium"):
        if os.access(path, os.X_OK):
            return path
    raise CheckerError("Chromium not found: install Debian's chromium (apt-get install chromium) "
                       "or set MWARP_CHROMIUM")


class Browser:
    """One Chromium process driven over --remote-debugging-pipe."""

    def __init__(self, exe, width, height, deadline):
        self.deadline = deadline
        self.profile = tempfile.mkdtemp(prefix="mwarp-chromium-")
        self.log_path = os.path.join(self.profile, "chromium-stderr.log")
        self.next_id = 0
        self.replies = {}
        self.buffer = b""
        self.on_event = lambda message: None
        self.pid = None
        # Pipes moved to fds >= 10 (close-on-exec), then dup2'ed to 3 and 4 in the child only.
        cmd_r, cmd_w = (self._high(fd) for fd in os.pipe())
        evt_r, evt_w = (self._high(fd) for fd in os.pipe())
        log_fd = os.open(self.log_path, os.O_WRONLY | os.O_CREAT | os.O_TRUNC | os.O_CLOEXEC, 0o600)
        argv = [exe] + CHROMIUM_FLAGS + [
            "--remote-debugging-pipe", f"--user-data-dir={self.profile}",
            f"--window-size={width},{height}", "about:blank"]
        try:
            self.pid = os.posix_spawn(exe, argv, os.environ, setsid=True, file_actions=[
                (os.POSIX_SPAWN_OPEN, 0, os.devnull, os.O_RDONLY, 0),
                (os.POSIX_SPAWN_DUP2, log_fd, 1), (os.POSIX_SPAWN_DUP2, log_fd, 2),
                (os.POSIX_SPAWN_DUP2, cmd_r, 3), (os.POSIX_SPAWN_DUP2, evt_w, 4)])
        except OSError as e:
            raise CheckerError(f"cannot start {exe}: {e}") from e
        finally:
            for fd in (cmd_r, evt_w, log_fd):
                os.close(fd)
        self.cmd_w, self.evt_r = cmd_w, evt_r

    @staticmethod
    def _high(fd):
        high = fcntl.fcntl(fd, fcntl.F_DUPFD_CLOEXEC, 10)
        os.close(fd)
        return high

    def stderr_tail(self, lines=15):
        try:
            with open(self.log_path, errors="replace") as f:
                return "".join(f.readlines()[-lines:])
        except OSError:
            return ""

    def send(self, method, params=None, session=None):
        self.next_id += 1
        message = {"id": self.next_id, "method": method, "params": params or {}}
        if session:
            message["sessionId"] = session
        data = json.dumps(message).encode() + b"\0"
        while data:
            try:
                data = data[os.write(self.cmd_w, data):]
            except BrokenPipeError as e:
                raise CheckerError("Chromium closed its DevTools pipe:\n" + self.stderr_tail()) from e
        return self.next_id

    def pump(self, until):
        """Waits until `until` (at most) for data, then dispatches every complete message: events
        to on_event, replies to self.replies. Returns after one read, or at `until`."""
        ready, _, _ = select.select([self.evt_r], [], [], max(0.0, until - time.monotonic()))
        if ready:
            chunk = os.read(self.evt_r, 1 << 20)
            if not chunk:
                raise CheckerError("Chromium exited (DevTools pipe closed):\n" + self.stderr_tail())
            self.buffer += chunk
        while b"\0" in self.buffer:
            raw, self.buffer = self.buffer.split(b"\0", 1)
            message = json.loads(raw)
            if "id" in message:
                self.replies[message["id"]] = message
            else:
                self.on_event(message)

    def drain(self, until):
        """Dispatches everything that arrives until `until`."""
        while time.monotonic() < until:
            self.pump(until)

    def call(self, method, params=None, session=None, timeout=None):
        call_id = self.send(method, params, session)
        until = self.deadline if timeout is None else min(self.deadline, time.monotonic() + timeout)
        while call_id not in self.replies:
            if time.monotonic() >= until:
                raise CheckerError(f"no answer to {method} in time")
            self.pump(until)
        reply = self.replies.pop(call_id)
        if "error" in reply:
            raise CheckerError(f"{method} failed: {reply['error'].get('message')}")
        return reply.get("result", {})

    def wait(self, condition, until):
        """Pumps until condition() is true; returns whether it became true before `until`."""
        until = min(until, self.deadline)
        while not condition():
            if time.monotonic() >= until:
                return False
            self.pump(until)
        return True

    def close(self):
        if self.pid is None:
            return
        try:
            self.send("Browser.close")
        except CheckerError:
            pass
        end = time.monotonic() + 5
        while time.monotonic() < end:
            pid, _ = os.waitpid(self.pid, os.WNOHANG)
            if pid:
                break
            time.sleep(0.05)
        else:
            # Chromium and its children (zygote, renderer, GPU/utility processes) share the session
            # and process group created at spawn: end exactly that group.
            try:
                os.killpg(self.pid, signal.SIGKILL)
            except ProcessLookupError:
                pass
            os.waitpid(self.pid, 0)
        try:
            os.killpg(self.pid, signal.SIGKILL)  # helpers still alive after the browser exited
        except ProcessLookupError:
            pass
        self.pid = None
        for fd in (self.cmd_w, self.evt_r):
            os.close(fd)
        shutil.rmtree(self.profile, ignore_errors=True)


# --- PNG decoding (8-bit RGB/RGBA, as Chromium writes screenshots), standard library only ---------

def _png_rows(data):
    if data[:8] != b"\x89PNG\r\n\x1a\n":
        raise CheckerError("screenshot is not a PNG")
    pos, idat, header = 8, [], None
    while pos < len(data):
        length, kind = struct.unpack(">I4s", data[pos:pos + 8])
        body = data[pos + 8:pos + 8 + length]
        pos += 12 + length
        if kind == b"IHDR":
            header = struct.unpack(">IIBBBBB", body)
        elif kind == b"IDAT":
            idat.append(body)
        elif kind == b"IEND":
            break
    width, height, depth, color, _, _, interlace = header
    if depth != 8 or color not in (2, 6) or interlace:
        raise CheckerError(f"unsupported PNG (bit depth {depth}, colour type {color}, "
                           f"interlace {interlace})")
    bpp = 3 if color == 2 else 4
    raw = zlib.decompress(b"".join(idat))
    stride = width * bpp
    # Byte-wise addition mod 256 on whole rows as big integers (SWAR): cheap None/Sub/Up filters.
    low = int.from_bytes(b"\x7f" * stride, "little")
    high = int.from_bytes(b"\x80" * stride, "little")
    full = (1 << (8 * stride)) - 1

    def add(a, b):
        return ((a & low) + (b & low)) ^ ((a ^ b) & high)

    prev = bytes(stride)
    for y in range(height):
        start = y * (stride + 1)
        kind, row = raw[start], raw[start + 1:start + 1 + stride]
        if kind == 0:
            out = row
        elif kind == 1:  # Sub: prefix sum over pixels, by doubling shifts
            x, shift = int.from_bytes(row, "little"), bpp
            while shift < stride:
                x = add(x, (x << (8 * shift)) & full)
                shift *= 2
            out = x.to_bytes(stride, "little")
        elif kind == 2:  # Up
            out = add(int.from_bytes(row, "little"),
                      int.from_bytes(prev, "little")).to_bytes(stride, "little")
        elif kind in (3, 4):  # Average, Paeth: byte by byte
            out = bytearray(row)
            for i in range(stride):
                a = out[i - bpp] if i >= bpp else 0
                b = prev[i]
                if kind == 3:
                    out[i] = (out[i] + ((a + b) >> 1)) & 255
                else:
                    c = prev[i - bpp] if i >= bpp else 0
                    p = a + b - c
                    pa, pb, pc = abs(p - a), abs(p - b), abs(p - c)
                    pred = a if pa <= pb and pa <= pc else (b if pb <= pc else c)
                    out[i] = (out[i] + pred) & 255
            out = bytes(out)
        else:
            raise CheckerError(f"bad PNG filter type {kind}")
        prev = out
        yield width, height, bpp, out


def analyse_png(data):
    """Returns width, height, the most common pixel (RGBA) and the share of pixels that differ."""
    rows = list(_png_rows(data))
    width, height, bpp = rows[0][:3]
    samples = collections.Counter()
    step = max(1, min(width, height) // 64)
    for y in range(0, height, step):
        row = rows[y][3]
        for x in range(0, width, step):
            samples[row[x * bpp:(x + 1) * bpp]] += 1
    background = samples.most_common(1)[0][0]
    bg_row = int.from_bytes(background * width, "little")
    # One bit per pixel: OR of the bytes of (row XOR background row), folded into the pixel's lowest
    # byte, then that byte folded into its lowest bit.
    lane = int.from_bytes((b"\xff" + b"\0" * (bpp - 1)) * width, "little")
    bit = int.from_bytes((b"\x01" + b"\0" * (bpp - 1)) * width, "little")
    ink = 0
    for _, _, _, row in rows:
        x = int.from_bytes(row, "little") ^ bg_row
        if not x:
            continue
        t = x
        for k in range(1, bpp):
            t |= x >> (8 * k)
        t &= lane
        t |= t >> 4
        t |= t >> 2
        t |= t >> 1
        ink += (t & bit).bit_count()
    rgba = list(background) + ([255] if bpp == 3 else [])
    return width, height, rgba, ink / (width * height)


# --- The check -------------------------------------------------------------------------------------

LABELS_JS = """(() => {
    const out = {count: 0, overlaps: []};
    for (const svg of document.querySelectorAll('svg')) {
        const boxes = [];
        for (const t of svg.querySelectorAll('text')) {
            const r = t.getBoundingClientRect();
            if (r.width > 0 && r.height > 0 && t.textContent.trim()) boxes.push([r, t.textContent]);
        }
        out.count += boxes.length;
        for (let i = 0; i < boxes.length; i++) for (let j = i + 1; j < boxes.length; j++) {
            const a = boxes[i][0], b = boxes[j][0];
            const w = Math.min(a.right, b.right) - Math.max(a.left, b.left);
            const h = Math.min(a.bottom, b.bottom) - Math.max(a.top, b.top);
            // Glyph boxes include line spacing: an overlap of a pixel or less is no collision.
            if (w > 1 && h > 1 && out.overlaps.length < 50)
                out.overlaps.push({figure: svg.getAttribute('aria-label') || svg.getAttribute('class'),
                                   a: boxes[i][1], b: boxes[j][1], w: Math.round(w * 10) / 10,
                                   h: Math.round(h * 10) / 10});
        }
    }
    return out;
})()"""


def load_pose(paths):
    """Frame -> [(joint name, world position)], from `mwarp pose --json` outputs."""
    out = {}
    for path in paths:
        with open(path) as f:
            data = json.load(f)
        out.update({fr["frame"]: [(j["joint"], j["position"]) for j in fr["joints"]]
                    for fr in data["frames"]})
    return out


def main_eval(browser, session, expression):
    """Evaluates in the page's own world (the player's API lives there)."""
    result = browser.call("Runtime.evaluate", {"expression": expression, "returnByValue": True,
                                               "awaitPromise": True}, session)
    if "exceptionDetails" in result:
        raise CheckerError(f"checker script failed: {result['exceptionDetails'].get('text')}")
    return result["result"].get("value")


EDITED_RGB = (0x0b, 0x2e, 0x6b)


def check_player(args, browser, session, evaluate, failures):
    out = {"frames": [], "max_px": 0.0}
    if not (args.pose_original and args.pose_edited):
        raise CheckerError("--pose-original and --pose-edited go together")
    po, pe = load_pose(args.pose_original), load_pose(args.pose_edited)
    info = main_eval(browser, session, """(() => { const p = window.mwarpPlayer;
        return p ? {frames: p.frames, dt: p.frameTime,
                    joints: JSON.parse(document.getElementById('mwarp-player-data').textContent).joints}
                 : null; })()""")
    if not info:
        failures.append("no player (window.mwarpPlayer) on the page")
        return out
    frames = sorted(set(po) & set(pe))
    if not frames:
        raise CheckerError("the pose files share no frame")
    worst_ink = 1.0
    for f in frames:
        # A user's scrub: the range input's value, then its input event.
        state = evaluate(f"""new Promise(r => {{
            const s = document.getElementById('mw-scrub');
            s.value = '{f}'; s.dispatchEvent(new Event('input', {{bubbles: true}}));
            requestAnimationFrame(() => r({{label: document.getElementById('mw-time').textContent,
                frame: document.getElementById('player').getAttribute('data-frame')}}));
        }})""")
        drawn = main_eval(browser, session, """(() => { const p = window.mwarpPlayer;
            return {camera: p.camera, drawn: p.drawn, frame: p.frame}; })()""")
        want_label = f"frame {f} / {info['frames'] - 1} \u00b7 {f * info['dt']:.3f} s"
        row = {"frame": f, "label": state["label"], "data_frame": state["frame"]}
        if state["label"] != want_label or state["frame"] != str(f) or drawn["frame"] != f:
            failures.append(f"scrubbed to frame {f}: label '{state['label']}', data-frame "
                            f"{state['frame']}, player frame {drawn['frame']} (want '{want_label}')")
        cam = drawn["camera"]

        def project(p):
            d = [p[i] - cam["t"][i] for i in range(3)]
            return (cam["cx"] + cam["zoom"] * sum(d[i] * cam["r"][i] for i in range(3)),
                    cam["cy"] - cam["zoom"] * sum(d[i] * cam["s"][i] for i in range(3)))

        worst = 0.0
        for clip, pose in (("original", po[f]), ("edited", pe[f])):
            shown = drawn["drawn"][clip]
            if len(pose) != info["joints"]:
                raise CheckerError(f"frame {f}: the pose file has {len(pose)} joints, the page "
                                   f"{info['joints']}")
            for k, (name, p) in enumerate(pose):
                x, y = project(p)
                err = ((x - shown[k][0]) ** 2 + (y - shown[k][1]) ** 2) ** 0.5
                if err > worst:
                    worst = err
                if err > args.player_px:
                    failures.append(f"frame {f}: {clip} {name} drawn at ({shown[k][0]:.2f}, "
                                    f"{shown[k][1]:.2f}), FK projects to ({x:.2f}, {y:.2f}): "
                                    f"{err:.2f} px")
        row["max_px"] = round(worst, 4)
        # The pixels: the edited joints' projections on a screenshot of the canvas.
        box = evaluate("""(() => { const r = document.getElementById('mw-canvas').getBoundingClientRect();
            return {x: r.left + window.scrollX, y: r.top + window.scrollY, w: r.width, h: r.height}; })()""")
        shot = browser.call("Page.captureScreenshot", {
            "format": "png", "captureBeyondViewport": True,
            "clip": {"x": box["x"], "y": box["y"], "width": box["w"], "height": box["h"],
                     "scale": 1}}, session)
        rows = list(_png_rows(base64.b64decode(shot["data"])))
        width, height, bpp = rows[0][:3]
        hits = total = 0
        for name, p in pe[f]:
            x, y = project(p)
            if not (1 <= x < width - 1 and 1 <= y < height - 1):
                continue
            total += 1
            near = False
            for dy in (-1, 0, 1):
                for dx in (-1, 0, 1):
                    px = rows[int(y) + dy][3][(int(x) + dx) * bpp:(int(x) + dx) * bpp + 3]
                    if sum(abs(px[i] - EDITED_RGB[i]) for i in range(3)) < 60:
                        near = True
            hits += near
        row["ink_share"] = round(hits / total, 3) if total else None
        if total:
            worst_ink = min(worst_ink, hits / total)
        out["frames"].append(row)
        out["max_px"] = max(out["max_px"], row["max_px"])
    if worst_ink < 0.9:
        failures.append(f"the screenshot shows the edited colour at only {worst_ink:.0%} of the "
                        f"edited joints' projections (want >= 90 %)")
    if args.play_check:
        ms = min(args.play_ms, 0.8 * (info["frames"] - 1) * info["dt"] * 1000)
        rate = main_eval(browser, session, f"""new Promise(r => {{
            const p = window.mwarpPlayer; p.setFrame(0);
            document.getElementById('mw-play').click();
            const t0 = performance.now(), f0 = p.frame;
            setTimeout(() => {{ const f1 = p.frame, t1 = performance.now();
                document.getElementById('mw-play').click();
                r({{frames: f1 - f0, seconds: (t1 - t0) / 1000, playing: p.playing}}); }}, {ms});
        }})""")
        want = 1.0 / info["dt"]
        got = rate["frames"] / rate["seconds"] if rate["seconds"] > 0 else 0
        out["play"] = {"frames_per_s": round(got, 2), "clip_rate": round(want, 2),
                       "seconds": round(rate["seconds"], 3)}
        if abs(got - want) > 0.15 * want + 1.0 / rate["seconds"]:
            failures.append(f"play advanced {rate['frames']} frames in {rate['seconds']:.3f} s: "
                            f"{got:.1f} frames/s, the clip's rate is {want:.1f}")
        if rate["playing"]:
            failures.append("pressing play a second time did not pause")
    return out


EXPECT = re.compile(r"^(?P<sel>.+?)\s*(?P<op>>=|<=|=)\s*(?P<n>\d+)$")


def remote_text(arg):
    if "value" in arg:
        value = arg["value"]
        return value if isinstance(value, str) else json.dumps(value)
    return arg.get("description") or arg.get("unserializableValue") or arg.get("type", "")


def check(args):
    t_start = time.monotonic()
    deadline = t_start + args.timeout
    path = os.path.abspath(args.page)
    if not os.path.isfile(path):
        raise CheckerError(f"{args.page}: no such file")
    url = "file://" + urllib.parse.quote(path)
    expects = []
    for text in args.expect:
        m = EXPECT.match(text)
        if not m:
            raise CheckerError(f"--expect '{text}': want 'CSS=N', 'CSS>=N' or 'CSS<=N'")
        expects.append((m["sel"], m["op"], int(m["n"])))
    selectors = list(dict.fromkeys(args.count + [sel for sel, _, _ in expects]))

    report = {"page": args.page, "url": url, "ok": False, "failures": [], "console": [],
              "exceptions": [], "log": [], "network": [], "counts": {}, "timing": {},
              "screenshot": None, "browser": None}
    network = {}  # requestId -> entry
    blocked_urls = set()
    state = {"session": None, "loaded": False}

    browser = Browser(args.chromium or default_chromium(), args.width, args.height, deadline)
    try:
        def on_event(message):
            method, params = message.get("method"), message.get("params", {})
            if message.get("sessionId") != state["session"]:
                return
            if method == "Runtime.consoleAPICalled":
                frame = (params.get("stackTrace", {}).get("callFrames") or [{}])[0]
                report["console"].append({
                    "type": params.get("type"),
                    "text": " ".join(remote_text(a) for a in params.get("args", [])),
                    "url": frame.get("url"), "line": frame.get("lineNumber", -1) + 1})
            elif method == "Runtime.exceptionThrown":
                d = params.get("exceptionDetails", {})
                description = d.get("exception", {}).get("description") or ""
                report["exceptions"].append({
                    "text": description.split("\n")[0] or d.get("text"),
                    "url": d.get("url"), "line": d.get("lineNumber", -1) + 1,
                    "column": d.get("columnNumber", -1) + 1})
            elif method == "Log.entryAdded":
                e = params.get("entry", {})
                report["log"].append({"source": e.get("source"), "level": e.get("level"),
                                      "text": e.get("text"), "url": e.get("url")})
            elif method == "Network.requestWillBeSent":
                req = params.get("request", {})
                u = req.get("url", "")
                if (params.get("type") == "Document" and u.split("#")[0] == url) or \
                        u.startswith(("data:", "blob:", "about:")):
                    return
                network.setdefault(params["requestId"], {
                    "url": u, "type": params.get("type"), "blocked": False})
            elif method == "Network.webSocketCreated":
                network.setdefault(params["requestId"], {
                    "url": params.get("url"), "type": "WebSocket", "blocked": False})
            elif method == "Fetch.requestPaused":
                req = params.get("request", {})
                if req.get("url", "").split("#")[0] == url and params.get("resourceType") == "Document":
                    browser.send("Fetch.continueRequest", {"requestId": params["requestId"]},
                                 state["session"])
                else:
                    blocked_urls.add(req.get("url"))
                    browser.send("Fetch.failRequest", {"requestId": params["requestId"],
                                                       "errorReason": "BlockedByClient"},
                                 state["session"])
            elif method == "Page.loadEventFired":
                state["loaded"] = True

        browser.on_event = on_event
        report["browser"] = browser.call("Browser.getVersion", timeout=20).get("product")
        report["timing"]["chromium_start"] = round((time.monotonic() - t_start) * 1000, 1)
        target = browser.call("Target.createTarget", {"url": "about:blank"})["targetId"]
        session = browser.call("Target.attachToTarget",
                               {"targetId": target, "flatten": True})["sessionId"]
        state["session"] = session
        for method, params in (
                ("Page.enable", {}), ("Runtime.enable", {}), ("Log.enable", {}),
                ("Network.enable", {}),
                ("Fetch.enable", {"patterns": [{"urlPattern": "*", "requestStage": "Request"}]}),
                ("Emulation.setDeviceMetricsOverride",
                 {"width": args.width, "height": args.height, "deviceScaleFactor": 1,
                  "mobile": False})):
            browser.call(method, params, session)

        if args.no_script:
            browser.call("Emulation.setScriptExecutionDisabled", {"value": True}, session)
        t_nav = time.monotonic()
        nav = browser.call("Page.navigate", {"url": url}, session)
        if nav.get("errorText"):
            raise CheckerError(f"navigation to {url} failed: {nav['errorText']}")
        if not browser.wait(lambda: state["loaded"], deadline):
            raise CheckerError(f"no load event within {args.timeout} s")
        report["timing"]["navigate_to_load"] = round((time.monotonic() - t_nav) * 1000, 1)

        # Our own evaluations run in an isolated world: the page's scripts cannot change what they
        # see of the DOM, and their errors are not the page's.
        frame_id = browser.call("Page.getFrameTree", {}, session)["frameTree"]["frame"]["id"]
        context = browser.call("Page.createIsolatedWorld",
                               {"frameId": frame_id, "worldName": "mwarp-check"},
                               session)["executionContextId"]

        def evaluate(expression):
            result = browser.call("Runtime.evaluate", {
                "expression": expression, "contextId": context, "returnByValue": True,
                "awaitPromise": True}, session)
            if "exceptionDetails" in result:
                raise CheckerError(f"checker script failed: {result['exceptionDetails'].get('text')}")
            return result["result"].get("value")

        evaluate("new Promise(r => requestAnimationFrame(() => requestAnimationFrame(() => r(0))))")
        report["timing"]["rendered"] = round((time.monotonic() - t_nav) * 1000, 1)
        has_player = evaluate("!!document.querySelector('section#player')")
        if has_player and args.no_script:
            # The static page: the player stays hidden (its script never ran).
            if not evaluate("document.querySelector('section#player').hidden"):
                report["failures"].append("with scripts disabled the player is not hidden")
        elif has_player:
            ready = evaluate("""new Promise(r => { const t = performance.now();
                (function poll() {
                    if (document.documentElement.getAttribute('data-player') === 'ready') r(true);
                    else if (performance.now() - t > 5000) r(false);
                    else requestAnimationFrame(poll);
                })(); })""")
            report["timing"]["interactive"] = round((time.monotonic() - t_nav) * 1000, 1)
            if not ready:
                report["failures"].append("the player never became ready (data-player)")
        # Late errors (timers, rejected promises) get a moment to arrive.
        browser.drain(min(deadline, time.monotonic() + args.settle_ms / 1000))

        perf = evaluate("""(() => {
            const n = performance.getEntriesByType('navigation')[0] || {};
            const p = Object.fromEntries(performance.getEntriesByType('paint')
                                         .map(e => [e.name, e.startTime]));
            return {dom_content_loaded: n.domContentLoadedEventEnd, load_event: n.loadEventEnd,
                    first_paint: p['first-paint'], first_contentful_paint: p['first-contentful-paint']};
        })()""")
        for key, value in perf.items():
            report["timing"][key] = round(value, 1) if isinstance(value, (int, float)) else None
        counts = evaluate(f"""({json.dumps(selectors)}).map(s => {{
            try {{ return document.querySelectorAll(s).length; }} catch (e) {{ return null; }}
        }})""")
        report["counts"] = dict(zip(selectors, counts))
        report["counts"]["*"] = evaluate("document.getElementsByTagName('*').length")

        if args.labels:
            report["labels"] = evaluate(LABELS_JS)
            for o in report["labels"]["overlaps"]:
                report["failures"].append(
                    f"labels overlap in '{o['figure']}': '{o['a']}' and '{o['b']}' "
                    f"({o['w']} x {o['h']} px)")
        if args.pose_original or args.pose_edited:
            report["player"] = check_player(args, browser, session, evaluate, report["failures"])

        params = {"format": "png", "optimizeForSpeed": True}
        if args.element:
            # The first element matching --element, whole (beyond the viewport if need be).
            box = evaluate(f"""(() => {{ const e = document.querySelector({json.dumps(args.element)});
                if (!e) return null; const r = e.getBoundingClientRect();
                return {{x: r.left + window.scrollX, y: r.top + window.scrollY, w: r.width, h: r.height}};
            }})()""")
            if not box:
                raise CheckerError(f"--element '{args.element}': no such element")
            params.update({"captureBeyondViewport": True,
                           "clip": {"x": box["x"], "y": box["y"], "width": box["w"],
                                    "height": box["h"], "scale": 1}})
        shot = browser.call("Page.captureScreenshot", params, session)
        png = base64.b64decode(shot["data"])
        if args.screenshot:
            tmp = args.screenshot + ".tmp"
            with open(tmp, "wb") as f:
                f.write(png)
            os.replace(tmp, args.screenshot)
        width, height, background, ink = analyse_png(png)
        report["screenshot"] = {"path": args.screenshot, "width": width, "height": height,
                                "background": background, "ink": round(ink, 6),
                                "blank": ink < args.min_ink}
        browser.drain(time.monotonic() + 0.05)  # anything already on its way
    finally:
        browser.close()

    for entry in network.values():
        entry["blocked"] = entry["url"] in blocked_urls
    report["network"] = list(network.values())
    report["timing"]["wall"] = round((time.monotonic() - t_start) * 1000, 1)

    failures = report["failures"]
    if not args.allow_console_errors:
        for c in report["console"]:
            if c["type"] in ("error", "assert"):
                failures.append(f"console.{c['type']}: {c['text']}")
    for e in report["exceptions"]:
        failures.append(f"uncaught exception: {e['text']} ({e['url']}:{e['line']}:{e['column']})")
    for entry in report["log"]:
        # A request we blocked logs "Failed to load resource: net::ERR_BLOCKED_BY_CLIENT"; the
        # request itself is the failure, reported once below.
        if entry["level"] == "error" and not (entry["source"] == "network" and
                                              "ERR_BLOCKED_BY_CLIENT" in (entry["text"] or "")):
            failures.append(f"browser log error ({entry['source']}): {entry['text']}")
    if not args.allow_network:
        for entry in report["network"]:
            failures.append(f"network request ({entry['type']}): {entry['url']}")
    for sel, op, n in expects:
        got = report["counts"].get(sel)
        if got is None:
            failures.append(f"selector '{sel}' is not valid CSS")
        elif not {"=": got == n, ">=": got >= n, "<=": got <= n}[op]:
            failures.append(f"expected {sel} {op} {n}, found {got}")
    if report["screenshot"]["blank"]:
        failures.append(f"screenshot is blank: {report['screenshot']['ink']:.4%} of pixels differ "
                        f"from the background, below --min-ink {args.min_ink:.4%}")
    report["ok"] = not failures
    return report


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0],
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("page", help="the HTML file to load")
    parser.add_argument("--screenshot", help="write the viewport's PNG here")
    parser.add_argument("--width", type=int, default=1280, help="viewport width, CSS px (1280)")
    parser.add_argument("--height", type=int, default=720, help="viewport height, CSS px (720)")
    parser.add_argument("--count", action="append", default=[], metavar="CSS",
                        help="report how many elements match CSS (repeatable)")
    parser.add_argument("--expect", action="append", default=[], metavar="'CSS>=N'",
                        help="fail unless the count of CSS is =N, >=N or <=N (repeatable)")
    parser.add_argument("--min-ink", type=float, default=0.005,
                        help="blank if fewer than this share of pixels differ from the "
                             "background (0.005)")
    parser.add_argument("--allow-console-errors", action="store_true",
                        help="report console errors without failing")
    parser.add_argument("--allow-network", action="store_true",
                        help="report network requests without failing (they stay blocked)")
    parser.add_argument("--settle-ms", type=float, default=250,
                        help="wait this long after the first rendered frame for late errors (250)")
    parser.add_argument("--timeout", type=float, default=30, help="whole run, seconds (30)")
    parser.add_argument("--chromium", help="browser binary (default $MWARP_CHROMIUM or Debian's)")
    parser.add_argument("--json", help="write the report here instead of stdout")
    parser.add_argument("--element", metavar="CSS",
                        help="screenshot the first element matching CSS instead of the viewport")
    parser.add_argument("--no-script", action="store_true",
                        help="load the page with scripts disabled (the static page)")
    parser.add_argument("--labels", action="store_true",
                        help="fail when two text boxes of one <svg> overlap")
    parser.add_argument("--pose-original", action="append", default=[],
                        help="`mwarp pose --json` of the original clip (repeatable: frames merge)")
    parser.add_argument("--pose-edited", action="append", default=[],
                        help="`mwarp pose --json` of the edited clip (repeatable)")
    parser.add_argument("--player-px", type=float, default=1.0,
                        help="largest distance of a drawn joint from FK's projection (1 px)")
    parser.add_argument("--play-check", action="store_true",
                        help="press play and check the frame rate against the clip's")
    parser.add_argument("--play-ms", type=float, default=800, help="how long to play (800 ms)")
    args = parser.parse_args()
    # SIGTERM (a CI timeout) unwinds like an error, so Chromium is still closed and its profile removed.
    signal.signal(signal.SIGTERM, lambda *_: sys.exit(143))
    try:
        report = check(args)
        status = 0 if report["ok"] else 1
    except CheckerError as e:
        report = {"page": args.page, "ok": False, "error": str(e)}
        status = 2
    text = json.dumps(report, indent=2) + "\n"
    if args.json:
        with open(args.json, "w") as f:
            f.write(text)
    else:
        sys.stdout.write(text)
    if status == 2:
        print(f"check_page: error: {report['error']}", file=sys.stderr)
    sys.exit(status)


if __name__ == "__main__":
    main()
