"""A headless Chromium driven through its DevTools protocol over a pipe, for the browser tests.

``--remote-debugging-pipe`` makes the browser read JSON commands, each ended by a NUL byte, from
its file descriptor 3 and write replies and events to descriptor 4. Nothing listens on a port.
Every command waits at most `timeout` seconds, so a browser that stops answering fails the test
with the command's name instead of hanging it; no virtual time is used (Chromium's
``--virtual-time-budget`` with ``--screenshot`` hung in about 3 of 10 runs on 2 cores).
"""

from __future__ import annotations

import base64
import io
import json
import os
import select
import signal
import subprocess
import sys
import time
from pathlib import Path
from typing import Any

import numpy as np
from PIL import Image

FLAGS = (
    "--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
    "--disable-background-networking", "--disable-component-update", "--disable-sync",
    "--use-angle=swiftshader", "--enable-unsafe-swiftshader",  # software WebGL
    "--hide-scrollbars", "--window-size=800,600",
)
WIDTH, HEIGHT = 800, 600  # [px] viewport of every page

# Before any page script: count meshcat's pending loads (the exported page fetches each command
# from a data: URL, then reads its bytes, then hands them to the viewer).
TRACK_LOADS = """
window.__pending = [];
const track = (p) => { window.__pending.push(p); return p; };
const fetch0 = window.fetch;
window.fetch = (...args) => track(fetch0(...args));
const bytes0 = Response.prototype.arrayBuffer;
Response.prototype.arrayBuffer = function () { return track(bytes0.call(this)); };
"""
# Resolves once every load started so far, and every load those started, has been handled.
LOADS_HANDLED = """
(async () => {
  for (;;) {
    const n = window.__pending.length;
    await Promise.allSettled(window.__pending);
    await new Promise((done) => setTimeout(done, 0));
    if (window.__pending.length === n) return n;
  }
})()
"""
PIPE_SHIM = ("import os, sys; os.dup2(int(sys.argv[1]), 3); os.dup2(int(sys.argv[2]), 4); "
             "os.execv(sys.argv[3], sys.argv[3:])")
NEXT_FRAMES = "new Promise((done) => requestAnimationFrame(() => requestAnimationFrame(done)))"


class BrowserError(RuntimeError):
    """The browser did not answer a command in time, or answered with an error."""


class Chromium:
    """One headless browser process and one page (tab) in it."""

    def __init__(self, executable: str, profile: Path, timeout: float = 120.0):
        self.timeout = timeout
        self._next_id = 0
        self._buffer = b""
        self._events: list[dict[str, Any]] = []
        to_browser_r, self._to_browser = os.pipe()
        self._from_browser, from_browser_w = os.pipe()
        # the browser expects the pipe on descriptors 3 and 4: a Python shim puts it there
        args = [executable, *FLAGS, f"--user-data-dir={profile}", "--remote-debugging-pipe",
                "about:blank"]
        self.process = subprocess.Popen(
            [sys.executable, "-c", PIPE_SHIM, str(to_browser_r), str(from_browser_w), *args],
            pass_fds=(to_browser_r, from_browser_w), stdin=subprocess.DEVNULL,
            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, start_new_session=True)
        os.close(to_browser_r)
        os.close(from_browser_w)
        target = self.call("Target.createTarget", {"url": "about:blank"})["targetId"]
        self._session = self.call("Target.attachToTarget",
                                  {"targetId": target, "flatten": True})["sessionId"]
        self.call("Page.enable", session=True)
        self.call("Emulation.setDeviceMetricsOverride", {
            "width": WIDTH, "height": HEIGHT, "deviceScaleFactor": 1, "mobile": False},
            session=True)
        self.call("Page.addScriptToEvaluateOnNewDocument", {"source": TRACK_LOADS},
                  session=True)

    def close(self) -> None:
        """End the browser and its helper processes (its own process group)."""
        for fd in (self._to_browser, self._from_browser):
            try:
                os.close(fd)
            except OSError:
                pass
        try:
            os.killpg(self.process.pid, signal.SIGKILL)
        except ProcessLookupError:
            pass
        self.process.wait()

    def call(self, method: str, params: dict[str, Any] | None = None,
             session: bool = False) -> dict[str, Any]:
        """Send one command and return its result; BrowserError after `timeout` seconds."""
        self._next_id += 1
        message: dict[str, Any] = {"id": self._next_id, "method": method, "params": params or {}}
        if session:
            message["sessionId"] = self._session
        os.write(self._to_browser, json.dumps(message).encode() + b"\0")
        reply = self._receive(lambda m: m.get("id") == self._next_id, method)
        if "error" in reply:
            raise BrowserError(f"{method}: {reply['error'].get('message')}")
        return reply.get("result", {})

    def wait_event(self, name: str) -> dict[str, Any]:
        """The next event called `name` (one already received counts)."""
        for i, event in enumerate(self._events):
            if event.get("method") == name:
                return self._events.pop(i)
        return self._receive(lambda m: m.get("method") == name, name)

    def evaluate(self, expression: str) -> Any:
        """The value of a JavaScript expression in the page (promises are awaited)."""
        result = self.call("Runtime.evaluate", {
            "expression": expression, "awaitPromise": True, "returnByValue": True},
            session=True)
        if "exceptionDetails" in result:
            raise BrowserError(f"{expression[:60]!r}: {result['exceptionDetails'].get('text')}")
        return result["result"].get("value")

    def open(self, page: Path) -> int:
        """Load `page` and wait until its scripts have handled every load; returns their number."""
        self._events.clear()
        self.call("Page.navigate", {"url": page.resolve().as_uri()}, session=True)
        self.wait_event("Page.loadEventFired")
        return int(self.evaluate(LOADS_HANDLED))

    def screenshot(self) -> np.ndarray:
        """RGB pixels (HEIGHT, WIDTH, 3) of the page after its next two frames."""
        self.evaluate(NEXT_FRAMES)
        data = self.call("Page.captureScreenshot", {"format": "png"}, session=True)["data"]
        image = Image.open(io.BytesIO(base64.b64decode(data)))
        return np.asarray(image.convert("RGB"), dtype=int)

    def _receive(self, wanted: Any, what: str) -> dict[str, Any]:
        deadline = time.monotonic() + self.timeout
        while True:
            while b"\0" in self._buffer:
                raw, self._buffer = self._buffer.split(b"\0", 1)
                message = json.loads(raw)
                if wanted(message):
                    return message
                if "method" in message:
                    self._events.append(message)
            left = deadline - time.monotonic()
            ready, _, _ = select.select([self._from_browser], [], [], max(left, 0.0))
            if not ready:
                raise BrowserError(f"{what}: no answer from the browser in {self.timeout:.0f} s")
            chunk = os.read(self._from_browser, 1 << 20)
            if not chunk:
                raise BrowserError(f"{what}: the browser ended (exit {self.process.poll()})")
            self._buffer += chunk
