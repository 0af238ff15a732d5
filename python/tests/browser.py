"""A headless Chromium driven through its DevTools protocol, for the tests
of the HTML reports (and scripts/report_screenshots.py).

Debian's `chromium` runs headless with a fresh profile and every
background service off; WebGL runs on SwiftShader, the CPU renderer. The
page's console errors, uncaught exceptions and network requests are
recorded from the protocol's events so a test can assert there were none.
"""

from __future__ import annotations

import base64
import json
import os
import re
import shutil
import subprocess
import tempfile
import time
from pathlib import Path
from typing import Any, Dict, List, Optional

import websocket

FLAGS = [
    "--headless",
    "--no-sandbox",
    "--disable-gpu",
    "--use-angle=swiftshader",
    "--enable-unsafe-swiftshader",
    "--disable-quic",
    "--no-first-run",
    "--disable-background-networking",
    "--disable-component-update",
    "--disable-sync",
    "--disable-extensions",
    "--disable-default-apps",
    "--mute-audio",
    "--hide-scrollbars",
]


def chromium() -> Optional[str]:
    """The Chromium binary, or None when it is not installed."""
    for name in ("chromium", "chromium-browser"):
        path = shutil.which(name)
        if path:
            return path
    return None


class Browser:
    """One Chromium process and one page, over the DevTools protocol."""

    def __init__(self, width: int = 1280, height: int = 1000):
        binary = chromium()
        if binary is None:
            raise RuntimeError("chromium is not installed (apt-get install chromium)")
        self.profile = tempfile.mkdtemp(prefix="raygait-chromium-")
        self.proc = subprocess.Popen(
            [binary, *FLAGS, f"--user-data-dir={self.profile}",
             f"--window-size={width},{height}", "--remote-debugging-port=0", "about:blank"],
            stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True,
        )
        url = self._devtools_url()
        port = re.search(r":(\d+)/", url).group(1)
        self.ws = websocket.create_connection(self._page_url(port), timeout=60)
        self.next_id = 0
        self.events: List[Dict[str, Any]] = []
        for domain in ("Page", "Runtime", "Log", "Network"):
            self.call(f"{domain}.enable")
        self.call("Emulation.setDeviceMetricsOverride", width=width, height=height,
                  deviceScaleFactor=1, mobile=False)

    def _devtools_url(self) -> str:
        deadline = time.time() + 60
        seen = []
        while time.time() < deadline:
            line = self.proc.stderr.readline()
            if not line:
                if self.proc.poll() is not None:
                    break
                continue
            seen.append(line)
            m = re.search(r"DevTools listening on (ws://\S+)", line)
            if m:
                return m.group(1)
        self.close()
        raise RuntimeError("chromium did not start: " + "".join(seen[-20:]))

    @staticmethod
    def _page_url(port: str) -> str:
        import urllib.request

        deadline = time.time() + 30
        while time.time() < deadline:
            with urllib.request.urlopen(f"http://127.0.0.1:{port}/json/list") as r:
                pages = [t for t in json.load(r) if t.get("type") == "page"]
            if pages:
                return pages[0]["webSocketDebuggerUrl"]
            time.sleep(0.1)
        raise RuntimeError("chromium opened no page")

    def call(self, method: str, **params: Any) -> Dict[str, Any]:
        """Sends one command and returns its result (events are kept)."""
        self.next_id += 1
        my = self.next_id
        self.ws.settimeout(120)
        self.ws.send(json.dumps({"id": my, "method": method, "params": params}))
        while True:
            msg = json.loads(self.ws.recv())
            if msg.get("id") == my:
                if "error" in msg:
                    raise RuntimeError(f"{method}: {msg['error']}")
                return msg.get("result", {})
            if "method" in msg:
                self.events.append(msg)

    def wait_event(self, method: str, timeout: float = 60) -> Dict[str, Any]:
        """Waits for the next event named `method`."""
        deadline = time.time() + timeout
        self.ws.settimeout(timeout)
        while time.time() < deadline:
            msg = json.loads(self.ws.recv())
            if "method" in msg:
                self.events.append(msg)
                if msg["method"] == method:
                    return msg
        raise TimeoutError(method)

    def open(self, path: Path) -> str:
        """Loads a file and waits for its load event; returns its URL."""
        url = Path(path).resolve().as_uri()
        self.call("Page.navigate", url=url)
        self.wait_event("Page.loadEventFired")
        return url

    def js(self, expression: str) -> Any:
        """The value of a JavaScript expression in the page."""
        r = self.call("Runtime.evaluate", expression=expression, returnByValue=True,
                      awaitPromise=True)
        if "exceptionDetails" in r:
            raise RuntimeError(f"{expression}: {r['exceptionDetails']}")
        return r["result"].get("value")

    def pump(self, seconds: float) -> None:
        """Lets the page run for `seconds`, keeping the events it sends."""
        deadline = time.time() + seconds
        while True:
            left = deadline - time.time()
            if left <= 0:
                return
            self.ws.settimeout(left)
            try:
                msg = json.loads(self.ws.recv())
            except websocket.WebSocketTimeoutException:
                return
            if "method" in msg:
                self.events.append(msg)

    def screenshot(self, selector: Optional[str] = None) -> bytes:
        """A PNG of the page, or of the element `selector` names."""
        params: Dict[str, Any] = {"format": "png"}
        if selector is not None:
            box = self.js(
                f"(() => {{ const r = document.querySelector({json.dumps(selector)})"
                ".getBoundingClientRect(); return [r.x + window.scrollX, r.y + window.scrollY,"
                " r.width, r.height]; })()"
            )
            params["clip"] = {"x": box[0], "y": box[1], "width": box[2], "height": box[3],
                              "scale": 1}
            params["captureBeyondViewport"] = True
        return base64.b64decode(self.call("Page.captureScreenshot", **params)["data"])

    def full_page(self) -> bytes:
        """A PNG of the whole page, however long."""
        h = self.js("document.documentElement.scrollHeight")
        w = self.js("document.documentElement.scrollWidth")
        return base64.b64decode(self.call(
            "Page.captureScreenshot", format="png", captureBeyondViewport=True,
            clip={"x": 0, "y": 0, "width": w, "height": h, "scale": 1})["data"])

    def mouse(self, kind: str, x: float, y: float, **extra: Any) -> None:
        """One mouse event at page point (x, y) of the viewport."""
        self.call("Input.dispatchMouseEvent", type=kind, x=x, y=y, **extra)

    def center(self, selector: str) -> List[float]:
        """The viewport centre of the element `selector` names, scrolled into view."""
        return self.js(
            f"(() => {{ const e = document.querySelector({json.dumps(selector)});"
            " e.scrollIntoView({block: 'center'}); const r = e.getBoundingClientRect();"
            " return [r.x + r.width / 2, r.y + r.height / 2]; })()"
        )

    def console_errors(self) -> List[str]:
        """Console errors and uncaught exceptions the page reported."""
        out = []
        for e in self.events:
            p = e.get("params", {})
            if e["method"] == "Runtime.exceptionThrown":
                out.append(json.dumps(p.get("exceptionDetails", {}))[:500])
            elif e["method"] == "Runtime.consoleAPICalled" and p.get("type") in ("error", "assert"):
                out.append(json.dumps(p.get("args", []))[:500])
            elif e["method"] == "Log.entryAdded" and p.get("entry", {}).get("level") == "error":
                out.append(p["entry"].get("text", "")[:500])
        return out

    def requests(self) -> List[str]:
        """The URLs of every request the page made."""
        return [e["params"]["request"]["url"] for e in self.events
                if e["method"] == "Network.requestWillBeSent"]

    def close(self) -> None:
        try:
            self.ws.close()
        except Exception:
            pass
        if self.proc.poll() is None:
            self.proc.terminate()
            try:
                self.proc.wait(timeout=10)
            except subprocess.TimeoutExpired:
                self.proc.kill()
                self.proc.wait()
        shutil.rmtree(self.profile, ignore_errors=True)


# The page-side measure of the 3-D canvas: the share of pixels that are not
# the white background, the number of distinct colours, and a hash of all
# pixels, read by drawing the WebGL canvas (its buffer preserved) into a 2-D one.
CANVAS_STATS = """(() => {
  const c = document.getElementById('fin3d');
  const t = document.createElement('canvas'); t.width = c.width; t.height = c.height;
  const x = t.getContext('2d'); x.drawImage(c, 0, 0);
  const d = x.getImageData(0, 0, t.width, t.height).data;
  let ink = 0, h = 2166136261; const colours = new Set();
  for (let i = 0; i < d.length; i += 4) {
    if (d[i] < 250 || d[i + 1] < 250 || d[i + 2] < 250) ink += 1;
    if (i % 64 === 0) colours.add((d[i] << 16) | (d[i + 1] << 8) | d[i + 2]);
    h = Math.imul(h ^ d[i] ^ (d[i + 1] << 8) ^ (d[i + 2] << 16), 16777619) >>> 0;
  }
  return {ink: ink / (d.length / 4), colours: colours.size, hash: h};
})()"""


def write_png(path: Path, png: bytes) -> None:
    """Writes a screenshot (for the docs' pictures)."""
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_bytes(png)


def env_ci() -> bool:
    """Whether this runs in CI (where a missing browser is a failure)."""
    return os.environ.get("CI", "") not in ("", "0", "false")
