"""Render a comparison report (``report.html``) in headless Chromium: check
that every figure decodes and displays and that the page logs no error,
and save a screenshot.

    python scripts/report_screenshot.py [REPORT] [--out PNG] [--height PX] [--from ID]

Small: any run's report, e.g. of 200 disks to 0.3 % (seconds; tests/test_scripts.py).

Defaults: ``runs/quick/compare/report.html`` (written by ``mpdem run
quick``) and ``docs/figures/report.png``.  Needs Debian's ``chromium``
(``apt-get install chromium``).  The browser is driven over the Chrome
DevTools protocol on a pipe (``--remote-debugging-pipe``: JSON messages
separated by NUL bytes on file descriptors 3 and 4), so nothing beyond the
standard library and the browser is needed; ``tests/test_browser.py`` uses
:func:`inspect_page` too.
"""

from __future__ import annotations

import argparse
import base64
import json
import os
import select
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

#: Chromium's flags: headless, as root, no network of its own, a fresh profile
FLAGS = ("--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
         "--disable-background-networking", "--disable-component-update", "--disable-sync",
         "--hide-scrollbars", "--remote-debugging-pipe")

# every <img>: decoded (img.decode() resolves), its natural and displayed size, and
# its ink: the fraction of its pixels (drawn at most 400 px wide) that are not near-white
_IMAGES_JS = """
function ink(img) {
  if (!img.naturalWidth) return 0;
  const w = Math.min(400, img.naturalWidth), h = Math.round(w * img.naturalHeight / img.naturalWidth);
  const c = document.createElement("canvas"); c.width = w; c.height = h;
  const g = c.getContext("2d"); g.fillStyle = "white"; g.fillRect(0, 0, w, h);
  g.drawImage(img, 0, 0, w, h);
  const d = g.getImageData(0, 0, w, h).data;
  let n = 0;
  for (let i = 0; i < d.length; i += 4) if (d[i] < 200 || d[i + 1] < 200 || d[i + 2] < 200) n++;
  return n / (w * h);
}
Promise.all([...document.images].map(img => img.decode().then(() => true, () => false)
  .then(ok => ({alt: img.alt, decoded: ok, complete: img.complete,
                natural: [img.naturalWidth, img.naturalHeight],
                shown: [img.getBoundingClientRect().width, img.getBoundingClientRect().height],
                visible: getComputedStyle(img).visibility === "visible"
                         && getComputedStyle(img).display !== "none",
                ink: ok ? ink(img) : 0}))))
"""


def find_chromium() -> str | None:
    """The Chromium executable on PATH, or None."""
    for name in ("chromium", "chromium-browser", "google-chrome"):
        path = shutil.which(name)
        if path:
            return path
    return None


class Browser:
    """A headless Chromium driven over ``--remote-debugging-pipe``: one page
    (a target attached in flat mode); :meth:`call` sends a command and
    returns its result, collecting the events meanwhile in :attr:`events`."""

    def __init__(self, executable: str, width: int = 1200, height: int = 900,
                 timeout: float = 60.0) -> None:
        self.timeout = timeout
        self.events: list[dict] = []
        self._profile = tempfile.mkdtemp(prefix="chromium-profile-")
        to_chrome, self._write = os.pipe()
        self._read, from_chrome = os.pipe()
        cmd = [executable, *FLAGS, f"--user-data-dir={self._profile}",
               f"--window-size={width},{height}", "about:blank"]
        # the browser reads commands on fd 3 and writes replies on fd 4
        self._proc = subprocess.Popen(
            ["bash", "-c", f'exec "$@" 3<&{to_chrome} 4>&{from_chrome}', "bash", *cmd],
            pass_fds=(to_chrome, from_chrome), stdin=subprocess.DEVNULL,
            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        os.close(to_chrome)
        os.close(from_chrome)
        self._buf = b""
        self._id = 0
        self._session = None
        target = self.call("Target.createTarget", {"url": "about:blank"})["targetId"]
        self._session = self.call("Target.attachToTarget",
                                  {"targetId": target, "flatten": True})["sessionId"]
        self.call("Emulation.setDeviceMetricsOverride",
                  {"width": width, "height": height, "deviceScaleFactor": 1, "mobile": False})
        for domain in ("Page", "Runtime", "Log"):
            self.call(f"{domain}.enable")

    def _message(self, deadline: float) -> dict:
        while b"\0" not in self._buf:
            left = deadline - time.monotonic()
            if left <= 0 or not select.select([self._read], [], [], left)[0]:
                raise TimeoutError("no answer from Chromium")
            chunk = os.read(self._read, 1 << 20)
            if not chunk:
                raise RuntimeError("Chromium closed the pipe")
            self._buf += chunk
        msg, _, self._buf = self._buf.partition(b"\0")
        return json.loads(msg)

    def call(self, method: str, params: dict | None = None) -> dict:
        self._id += 1
        msg = {"id": self._id, "method": method, "params": params or {}}
        if self._session is not None:
            msg["sessionId"] = self._session
        os.write(self._write, json.dumps(msg).encode() + b"\0")
        deadline = time.monotonic() + self.timeout
        while True:
            reply = self._message(deadline)
            if reply.get("id") == self._id:
                if "error" in reply:
                    raise RuntimeError(f"{method}: {reply['error']}")
                return reply["result"]
            self.events.append(reply)

    def wait_event(self, method: str) -> dict:
        deadline = time.monotonic() + self.timeout
        for i, ev in enumerate(self.events):
            if ev.get("method") == method:
                return self.events.pop(i)
        while True:
            ev = self._message(deadline)
            if ev.get("method") == method:
                return ev
            self.events.append(ev)

    def errors(self) -> list[str]:
        """Console errors, uncaught exceptions and browser log errors so far."""
        out = []
        for ev in self.events:
            m, p = ev.get("method"), ev.get("params", {})
            if m == "Runtime.consoleAPICalled" and p.get("type") in ("error", "assert"):
                out.append("console: " + " ".join(str(a.get("value", a.get("description")))
                                                  for a in p.get("args", [])))
            elif m == "Runtime.exceptionThrown":
                out.append("exception: " + p["exceptionDetails"].get("text", ""))
            elif m == "Log.entryAdded" and p["entry"].get("level") == "error":
                out.append(f"log ({p['entry'].get('source')}): {p['entry'].get('text')}")
        return out

    def close(self) -> None:
        try:
            self._session = None
            self.call("Browser.close")
        except (RuntimeError, TimeoutError, OSError):
            pass
        try:
            self._proc.wait(timeout=10)
        except subprocess.TimeoutExpired:
            self._proc.kill()
            self._proc.wait()
        os.close(self._read)
        os.close(self._write)
        shutil.rmtree(self._profile, ignore_errors=True)

    def __enter__(self) -> "Browser":
        return self

    def __exit__(self, *exc) -> None:
        self.close()


def inspect_page(path, executable: str, screenshot_height: int | None = None,
                 start_id: str | None = None) -> dict:
    """Load ``path`` (a local HTML file); return {"images": [per <img>: alt,
    decoded, complete, natural [w, h], shown [w, h] in CSS px, visible,
    ink (fraction of pixels that are not near-white)],
    "errors": [...], "title": str, "screenshot": PNG bytes or None
    (``screenshot_height`` CSS px at 1200 px width, from the top of the
    page or of the element with id ``start_id``)}."""
    url = Path(path).resolve().as_uri()
    with Browser(executable, height=screenshot_height or 900) as b:
        b.call("Page.navigate", {"url": url})
        b.wait_event("Page.loadEventFired")
        images = b.call("Runtime.evaluate", {"expression": _IMAGES_JS, "awaitPromise": True,
                                             "returnByValue": True})["result"]["value"]
        title = b.call("Runtime.evaluate", {"expression": "document.title",
                                            "returnByValue": True})["result"]["value"]
        png = None
        if screenshot_height:
            top = 0.0
            if start_id:
                top = b.call("Runtime.evaluate", {
                    "expression": f"document.getElementById({json.dumps(start_id)})"
                                  ".getBoundingClientRect().top + window.scrollY",
                    "returnByValue": True})["result"]["value"]
            clip = {"x": 0, "y": top, "width": 1200, "height": screenshot_height, "scale": 1}
            png = base64.b64decode(b.call("Page.captureScreenshot", {
                "format": "png", "clip": clip, "captureBeyondViewport": True})["data"])
        return {"images": images, "errors": b.errors(), "title": title, "screenshot": png}


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("report", nargs="?", type=Path,
                    default=Path("runs/quick/compare/report.html"))
    ap.add_argument("--out", type=Path, default=Path("docs/figures/report.png"))
    ap.add_argument("--height", type=int, default=1500, help="CSS px of the page shown")
    ap.add_argument("--from", dest="start_id", default=None,
                    help="start at the element with this id (e.g. path-scores)")
    args = ap.parse_args(argv)
    exe = find_chromium()
    if exe is None:
        print("report_screenshot: no chromium on PATH (apt-get install chromium)", file=sys.stderr)
        return 2
    if not args.report.is_file():
        print(f"report_screenshot: {args.report} does not exist (mpdem run quick writes it)",
              file=sys.stderr)
        return 2
    page = inspect_page(args.report, exe, screenshot_height=args.height, start_id=args.start_id)
    bad = [i["alt"] for i in page["images"] if not (i["decoded"] and min(i["natural"]) > 0)]
    for line in page["errors"] + [f"figure not decoded: {a}" for a in bad]:
        print(f"report_screenshot: {line}", file=sys.stderr)
    args.out.parent.mkdir(parents=True, exist_ok=True)
    args.out.write_bytes(page["screenshot"])
    print(f"{len(page['images'])} figures decoded, {len(page['errors'])} errors; "
          f"wrote {args.out}")
    return 1 if bad or page["errors"] else 0


if __name__ == "__main__":
    sys.exit(main())
