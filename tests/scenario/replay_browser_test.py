#!/usr/bin/env python3
"""report.html's 3D replay in a real browser: headless Chromium driven through the
DevTools protocol over a pipe (--remote-debugging-pipe), no other package needed.

A headless screwing run writes its page; the test opens it from the file system and
checks that
  - it loads with no console error, no uncaught exception and no failed request;
  - after the time slider is moved to 2.0 s (as a user moves it: its value, then an input
    event), the object in the replay's scene is where log.csv has it at 2.0 s;
  - a screenshot of the replay then is not blank, shows the object's colour where the
    logged position projects through the scenario's camera (computed here, not by the
    page), and matches the reference image within a tolerance;
and it plays the replay at 1x and 0.25x for a few seconds each and prints the frame times
it measured (not asserted: the machine's speed varies). With --sweep-index, a sweep's
index.html (handsim.sweep.write_index, from PYTHONPATH) must then sort its rows by a
click on a column's head.

usage: replay_browser_test.py HANDSIM SOURCE_DIR [--write-reference] [--sweep-index]
Exits 77 (ctest's skip code) with a message when Chromium is not installed.
"""
import base64
import csv
import fcntl
import io
import json
import math
import os
import pathlib
import shutil
import subprocess
import sys
import tempfile
import time

SKIP = 77
SEEK_T = 2.0
VIEW = (960, 1600)  # the page's viewport, CSS pixels
REFERENCE = "tests/scenario/replay_reference.png"
# Mean absolute difference per channel (0..255) and share of pixels off by more than 48.
MEAN_TOLERANCE, FAR_TOLERANCE = 4.0, 0.02
PLAY_S = 2.5


def chromium():
    for name in ("chromium", "chromium-browser", "google-chrome"):
        path = shutil.which(name)
        if path:
            return path
    return None


class DevTools:
    """The DevTools protocol over Chromium's pipe: JSON messages ended by a NUL byte, the
    browser reading from its fd 3 and writing to its fd 4."""

    def __init__(self, exe, profile):
        to_browser_r, self._to_browser = os.pipe()
        self._from_browser, from_browser_w = os.pipe()

        def wire():
            # Out of the way first: either end may already be fd 3 or 4.
            reads, writes = (fcntl.fcntl(fd, fcntl.F_DUPFD, 10)
                             for fd in (to_browser_r, from_browser_w))
            os.dup2(reads, 3)
            os.dup2(writes, 4)

        self.process = subprocess.Popen(
            [exe, "--headless", "--no-sandbox", "--remote-debugging-pipe",
             "--use-angle=swiftshader", "--enable-unsafe-swiftshader",
             "--no-first-run", "--no-default-browser-check", "--disable-background-networking",
             "--disable-component-update", "--disable-sync", "--disable-quic",
             "--hide-scrollbars", f"--user-data-dir={profile}", "about:blank"],
            stdin=subprocess.DEVNULL, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE,
            preexec_fn=wire, close_fds=False)
        os.close(to_browser_r)
        os.close(from_browser_w)
        self._buffer = b""
        self._next_id = 0
        self.events = []
        self.session = None

    def close(self):
        try:
            self.send("Browser.close", session=False, timeout=10)
        except Exception:
            pass
        try:
            self.process.wait(timeout=10)
        except subprocess.TimeoutExpired:
            self.process.kill()
            self.process.wait()
        os.close(self._to_browser)
        os.close(self._from_browser)

    def _read_message(self, deadline):
        while b"\0" not in self._buffer:
            if time.monotonic() > deadline:
                raise TimeoutError("no answer from Chromium")
            chunk = os.read(self._from_browser, 1 << 20)
            if not chunk:
                err = self.process.stderr.read().decode(errors="replace")[-2000:]
                raise RuntimeError(f"Chromium closed its pipe:\n{err}")
            self._buffer += chunk
        message, self._buffer = self._buffer.split(b"\0", 1)
        return json.loads(message)

    def send(self, method, params=None, session=True, timeout=60):
        self._next_id += 1
        message = {"id": self._next_id, "method": method, "params": params or {}}
        if session and self.session:
            message["sessionId"] = self.session
        os.write(self._to_browser, json.dumps(message).encode() + b"\0")
        deadline = time.monotonic() + timeout
        while True:
            reply = self._read_message(deadline)
            if reply.get("id") == self._next_id:
                if "error" in reply:
                    raise RuntimeError(f"{method}: {reply['error']}")
                return reply.get("result", {})
            self.events.append(reply)

    def wait_for(self, method, timeout=60):
        deadline = time.monotonic() + timeout
        for i, e in enumerate(self.events):
            if e.get("method") == method:
                return self.events.pop(i)
        while True:
            e = self._read_message(deadline)
            if e.get("method") == method:
                return e
            self.events.append(e)

    def evaluate(self, expression, timeout=60):
        result = self.send("Runtime.evaluate", {"expression": expression, "awaitPromise": True,
                                                "returnByValue": True}, timeout=timeout)
        if "exceptionDetails" in result:
            raise RuntimeError(f"{expression[:80]}...: {result['exceptionDetails']}")
        return result["result"].get("value")


def problems(events):
    """Console errors, uncaught exceptions and failed requests among the events."""
    found = []
    for e in events:
        method, p = e.get("method"), e.get("params", {})
        if method == "Runtime.exceptionThrown":
            found.append(f"exception: {p['exceptionDetails'].get('text')} "
                         f"{p['exceptionDetails'].get('exception', {}).get('description', '')}")
        elif method == "Runtime.consoleAPICalled" and p.get("type") in ("error", "assert"):
            found.append(f"console.{p['type']}: {[a.get('value') for a in p.get('args', [])]}")
        elif method == "Log.entryAdded" and p["entry"].get("level") == "error":
            found.append(f"log: {p['entry'].get('text')} {p['entry'].get('url', '')}")
        elif method == "Network.loadingFailed":
            found.append(f"request failed: {p.get('errorText')}")
    return found


def logged_row(log_csv, t):
    """The last row of log.csv at or before t (the period the replay shows at t)."""
    with open(log_csv, newline="") as f:
        rows = list(csv.DictReader(f))
    best = None
    for r in rows:
        if float(r["t"]) <= t + 1e-9:
            best = r
    return best


def project(camera, point, width, height):
    """Pixel (x right, y down) of a world point through a look-at camera with z up, as
    render::Camera describes it."""
    eye, target = camera["position"], camera["target"]
    f = [target[i] - eye[i] for i in range(3)]
    n = math.sqrt(sum(v * v for v in f))
    f = [v / n for v in f]
    up = [0.0, 0.0, 1.0]
    s = [f[1] * up[2] - f[2] * up[1], f[2] * up[0] - f[0] * up[2], f[0] * up[1] - f[1] * up[0]]
    n = math.sqrt(sum(v * v for v in s))
    s = [v / n for v in s]
    u = [s[1] * f[2] - s[2] * f[1], s[2] * f[0] - s[0] * f[2], s[0] * f[1] - s[1] * f[0]]
    d = [point[i] - eye[i] for i in range(3)]
    x, y, z = (sum(a * b for a, b in zip(s, d)), sum(a * b for a, b in zip(u, d)),
               sum(a * b for a, b in zip(f, d)))
    half = math.tan(math.radians(camera["fov_deg"]) / 2)
    aspect = width / height
    return ((1 + x / (z * half * aspect)) / 2 * width, (1 - y / (z * half)) / 2 * height)


def orange_near(image, x, y, radius):
    """Share of pixels within radius of (x, y) in the object's orange (lit or shaded)."""
    hits = total = 0
    for py in range(int(y) - radius, int(y) + radius + 1):
        for px in range(int(x) - radius, int(x) + radius + 1):
            if 0 <= px < image.width and 0 <= py < image.height:
                r, g, b = image.getpixel((px, py))[:3]
                total += 1
                hits += r > 120 and r > g + 25 and g > b + 25
    return hits / max(total, 1)


def open_page(browser, url):
    browser.send("Page.navigate", {"url": url})
    browser.wait_for("Page.loadEventFired")


def click(browser, selector):
    """A real mouse click (pressed and released) at the middle of the element."""
    x, y = browser.evaluate(f"(() => {{ const e = document.querySelector({json.dumps(selector)}); "
                            "e.scrollIntoView(); const r = e.getBoundingClientRect(); "
                            "return [r.left + r.width / 2, r.top + r.height / 2]; })()")
    for kind in ("mousePressed", "mouseReleased"):
        browser.send("Input.dispatchMouseEvent", {"type": kind, "x": x, "y": y,
                                                  "button": "left", "clickCount": 1})


def screenshot(browser):
    """The replay's canvas as the screen shows it (scrolled into view first: what is
    outside the viewport is not drawn)."""
    from PIL import Image
    x, y, w, h = browser.evaluate("(() => { document.getElementById('replay').scrollIntoView(); "
                                  "return handsimReplay.canvasRect(); })()")
    shot = browser.send("Page.captureScreenshot",
                        {"format": "png", "clip": {"x": x, "y": y, "width": w, "height": h,
                                                   "scale": 1}})
    return Image.open(io.BytesIO(base64.b64decode(shot["data"]))).convert("RGB")


def check_sweep_index(browser, tmp):
    """A sweep's index.html (handsim.sweep.write_index) sorts its rows by a click on a
    column's head: numbers as numbers, then the other way round."""
    from handsim import sweep
    out = pathlib.Path(tmp) / "sweep"
    out.mkdir()
    masses = ["10", "9", "100", "0.5"]
    rows = [{"point": str(i), "object.mass": m, "status": "completed", "ok": "True",
             "message": "", "dir": f"points/{i:04d}"} for i, m in enumerate(masses)]
    sweep.write_index(str(out), {"keys": ["object.mass"], "scenario": "screwing.yaml"}, rows, None)
    open_page(browser, (out / "index.html").as_uri())
    column = "[...document.querySelectorAll('tbody tr')].map(r => r.cells[1].textContent)"
    orders = []
    for _ in range(2):
        click(browser, "th:nth-child(2)")
        orders.append(browser.evaluate(column))
    print(f"sweep index sorted by object.mass: {orders[0]}, then {orders[1]}")
    numeric = sorted(masses, key=float)
    assert orders == [numeric, numeric[::-1]], orders


def main():
    args = [a for a in sys.argv[1:] if not a.startswith("--")]
    write_reference = "--write-reference" in sys.argv or os.environ.get("HANDSIM_REGENERATE_DOCS")
    if len(args) != 2:
        print(__doc__)
        return 2
    handsim, source = pathlib.Path(args[0]).resolve(), pathlib.Path(args[1]).resolve()
    exe = chromium()
    if exe is None:
        print("SKIP: Chromium is not installed (tools/setup.sh installs Debian's chromium)")
        return SKIP
    from PIL import Image, ImageChops, ImageStat

    with tempfile.TemporaryDirectory() as tmp:
        run = pathlib.Path(tmp) / "screwing"
        subprocess.run([str(handsim), "run", str(source / "scenes/screwing.yaml"), "--out",
                        str(run), "--no-render"], check=True, stdout=subprocess.DEVNULL)
        replay = json.loads((run / "replay.json").read_text())
        page = (run / "report.html").as_uri()
        browser = DevTools(exe, pathlib.Path(tmp) / "profile")
        try:
            target = browser.send("Target.createTarget", {"url": "about:blank"}, session=False)
            attached = browser.send("Target.attachToTarget",
                                    {"targetId": target["targetId"], "flatten": True},
                                    session=False)
            browser.session = attached["sessionId"]
            for domain in ("Runtime", "Log", "Network", "Page"):
                browser.send(f"{domain}.enable")
            browser.send("Emulation.setDeviceMetricsOverride",
                         {"width": VIEW[0], "height": VIEW[1], "deviceScaleFactor": 1,
                          "mobile": False})
            open_page(browser, page)
            started = browser.evaluate("new Promise(done => { const t0 = Date.now(); "
                                       "(function poll() { if (window.handsimReplay) done(true); "
                                       "else if (Date.now() - t0 > 20000) done(false); "
                                       "else setTimeout(poll, 50); })(); })")
            replay_text = browser.evaluate("document.getElementById('replay').textContent")
            assert started, f"the replay did not start: {replay_text!r}"

            # Seek as a user does: the slider's value, then its input event.
            state = browser.evaluate(
                "(() => { document.getElementById('replay').scrollIntoView(); "
                "const s = document.getElementById('replay-time'); "
                f"s.value = '{SEEK_T}'; s.dispatchEvent(new Event('input')); "
                "return handsimReplay.state(); })()")
            row = logged_row(run / "log.csv", SEEK_T)
            logged = [float(row[k]) for k in ("obj_x", "obj_y", "obj_z")]
            shown = state["objectPosition"]
            error = max(abs(a - b) for a, b in zip(shown, logged))
            print(f"at t = {SEEK_T} s the replay shows period {state['index']} "
                  f"(t = {state['periodT']:.4f} s, log t = {float(row['t']):.4f} s): object at "
                  f"{[round(v, 6) for v in shown]}, logged {logged}, max error {error:.2e} m")
            assert abs(state["periodT"] - float(row["t"])) < 1e-9, "not the logged period"
            assert error < 1e-6, "the replay's object is not at the logged position"
            q = [float(row[k]) for k in ("obj_qx", "obj_qy", "obj_qz", "obj_qw")]
            dot = abs(sum(a * b for a, b in zip(state["objectQuaternion"], q)))
            assert dot > 1 - 1e-6, f"the replay's object is not at the logged orientation ({dot})"
            assert state["events"] >= 4, "no event markers"

            # The screenshot of the canvas now.
            image = screenshot(browser)
            w, h = image.size
            spread = ImageStat.Stat(image.convert("L")).stddev[0]
            print(f"screenshot {image.width} x {image.height}, grey-level spread {spread:.1f}")
            assert spread > 10, "the replay's screenshot is blank"
            px, py = project(replay["cameras"][0], logged, image.width, image.height)
            share = orange_near(image, px, py, 6)
            print(f"the logged position projects to ({px:.1f}, {py:.1f}) px: "
                  f"{100 * share:.0f}% of the pixels around it are the object's colour")
            assert share > 0.5, "the object is not where its logged position projects"
            reference = source / REFERENCE
            if write_reference:
                image.save(reference)
                print(f"wrote {reference}")
            expected = Image.open(reference).convert("RGB")
            assert expected.size == image.size, f"reference is {expected.size}, shot {image.size}"
            diff = ImageChops.difference(image, expected)
            mean = sum(ImageStat.Stat(diff).mean) / 3
            far = sum(1 for p in diff.convert("L").getdata() if p > 48) / (w * h)
            print(f"against {REFERENCE}: mean difference {mean:.2f} / 255, "
                  f"{100 * far:.2f}% of the pixels off by more than 48")
            assert mean < MEAN_TOLERANCE and far < FAR_TOLERANCE, "the screenshot differs"

            # The friction cones, ticked on: drawn at the contacts, translucent.
            click(browser, "#replay-cones")
            browser.evaluate("(() => { const s = document.getElementById('replay-time'); "
                             f"s.value = '{SEEK_T}'; s.dispatchEvent(new Event('input')); }})()")
            coned = screenshot(browser)
            changed = sum(1 for p in ImageChops.difference(coned, image).convert("L").getdata()
                          if p > 16) / (w * h)
            print(f"with the friction cones: {100 * changed:.2f}% of the pixels change")
            assert changed > 0.002, "the cones box changed nothing"
            click(browser, "#replay-cones")

            # The controls as a user works them: a click on the marker of the contact
            # broken mid-motion seeks to it; the right arrow key steps one period on.
            marker = browser.evaluate("(() => { const m = document.querySelector("
                                      "'.replay-event.lost'); return m && [m.dataset.t, "
                                      "m.title]; })()")
            assert marker, "no marker of a contact lost"
            click(browser, ".replay-event.lost")
            state = browser.evaluate("handsimReplay.state()")
            assert abs(state["periodT"] - float(marker[0])) < 1e-9, (marker, state)
            browser.evaluate("document.getElementById('replay').focus()")
            for kind in ("keyDown", "keyUp"):
                browser.send("Input.dispatchKeyEvent", {"type": kind, "key": "ArrowRight",
                                                        "code": "ArrowRight",
                                                        "windowsVirtualKeyCode": 39})
            stepped = browser.evaluate("handsimReplay.state()")
            assert stepped["index"] == state["index"] + 1, (state, stepped)
            print(f"the marker '{marker[1]}' seeks to period {state['index']}; the right "
                  "arrow steps to the next")

            # Play from the start and measure the frames, at 1x and at 0.25x.
            for speed in ("1", "0.25"):
                played = browser.evaluate(
                    "new Promise(done => { const r = handsimReplay; "
                    f"document.getElementById('replay-speed').value = '{speed}'; r.seek(0); "
                    "r.frameTimes.length = 0; r.workTimes.length = 0; "
                    "r.periodsPlayed.shown = 0; r.periodsPlayed.skipped = 0; "
                    "const w0 = performance.now(); r.play(); setTimeout(() => { r.pause(); "
                    "done({ wall: (performance.now() - w0) / 1000, t: r.state().t, "
                    "frames: r.frameTimes.slice(), work: r.workTimes.slice(), "
                    f"periods: r.periodsPlayed }}); }}, {1000 * PLAY_S}); }})",
                    timeout=PLAY_S + 60)
                frames, work = sorted(played["frames"]), sorted(played["work"])
                # That it played; how smoothly depends on the machine's load, and is printed.
                assert frames and played["t"] > 0, f"the replay did not play: {played}"
                median = frames[len(frames) // 2]
                late = sum(1 for f in frames if f > 1.5 * median)
                print(f"{speed}x for {played['wall']:.2f} s: the replay's clock advanced "
                      f"{played['t']:.3f} s ({played['t'] / played['wall']:.3f} x wall) in "
                      f"{len(frames)} frames; between frames median {median:.1f} ms, p95 "
                      f"{frames[int(0.95 * (len(frames) - 1))]:.1f} ms, max {frames[-1]:.1f} ms, "
                      f"{late} over 1.5 x the median; work per frame median "
                      f"{work[len(work) // 2]:.2f} ms, max {work[-1]:.2f} ms; periods shown "
                      f"{played['periods']['shown']}, passed over {played['periods']['skipped']}")

            found = problems(browser.events)
            assert not found, "the page reported:\n" + "\n".join(found)
            if "--sweep-index" in sys.argv:
                check_sweep_index(browser, tmp)
                found = problems(browser.events)
                assert not found, "the sweep's index reported:\n" + "\n".join(found)
        finally:
            browser.close()
    print("replay in Chromium: OK")
    return 0


if __name__ == "__main__":
    sys.exit(main())
