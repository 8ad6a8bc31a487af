"""Render an HTML file in headless Chromium through the DevTools protocol (stdlib only).

Chromium is started with ``--remote-debugging-pipe``: it reads commands from
file descriptor 3 and writes replies and events to descriptor 4, each message
one JSON object ended by a NUL byte.  :func:`render` opens the file in a fresh
page, waits for the load event and a quiet network, takes a screenshot and
returns it with every console error, uncaught exception and every request for
something that is not the file itself or inline data (a self-contained report
makes none).

Used by the browser test and by ``examples/report_screenshots.py``; needs the
``chromium`` executable (Debian package ``chromium``).
"""

from __future__ import annotations

import base64
import json
import os
import shutil
import subprocess
import tempfile
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

__all__ = ["BrowserError", "Rendering", "chromium_path", "render"]

CANDIDATES = ("chromium", "chromium-browser", "google-chrome", "google-chrome-stable")


class BrowserError(RuntimeError):
    """Chromium is missing, crashed or did not answer in time."""


@dataclass(frozen=True)
class Rendering:
    """What the browser saw: the screenshot (PNG bytes), console errors, requests other than the page itself."""

    png: bytes
    console_errors: tuple[str, ...] = ()
    external_requests: tuple[str, ...] = ()
    title: str = ""
    height_px: int = 0
    log: tuple[str, ...] = field(default=(), repr=False)


def chromium_path() -> str | None:
    """The Chromium executable on PATH (or ``$CHROMIUM``), or None."""
    env = os.environ.get("CHROMIUM")
    if env and Path(env).exists():
        return env
    for name in CANDIDATES:
        p = shutil.which(name)
        if p:
            return p
    return None


class _Pipe:
    def __init__(self, exe: str, width: int, height: int) -> None:
        self.profile = tempfile.TemporaryDirectory(prefix="discsqueal-chromium-")
        import fcntl

        to_r, to_w = os.pipe()      # we write commands to to_w, chromium reads them on its fd 3
        from_r, from_w = os.pipe()  # chromium writes on its fd 4, we read from_r
        # the child ends, moved above 10 so that putting them on 3 and 4 cannot overwrite one another
        child_r = fcntl.fcntl(to_r, fcntl.F_DUPFD_CLOEXEC, 10)
        child_w = fcntl.fcntl(from_w, fcntl.F_DUPFD_CLOEXEC, 10)
        os.close(to_r)
        os.close(from_w)
        args = [exe, "--headless=new", "--remote-debugging-pipe", "--no-sandbox", "--disable-gpu",
                "--disable-dev-shm-usage", "--no-first-run", "--no-default-browser-check", "--disable-extensions",
                "--disable-background-networking", "--disable-sync", "--disable-component-update",
                "--hide-scrollbars", "--mute-audio", f"--window-size={width},{height}",
                f"--user-data-dir={self.profile.name}", "about:blank"]

        def child() -> None:
            os.dup2(child_r, 3)
            os.dup2(child_w, 4)

        self.proc = subprocess.Popen(args, stdin=subprocess.DEVNULL, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
                                     pass_fds=(3, 4), preexec_fn=child)
        to_r, from_w = child_r, child_w
        os.close(to_r)
        os.close(from_w)
        self.w = os.fdopen(to_w, "wb", buffering=0)
        self.r = from_r
        os.set_blocking(self.r, False)
        self.buf = b""
        self.next_id = 0
        self.events: list[dict[str, Any]] = []

    def send(self, method: str, params: dict[str, Any] | None = None, session: str | None = None,
             timeout: float = 30.0) -> dict[str, Any]:
        self.next_id += 1
        msg: dict[str, Any] = {"id": self.next_id, "method": method, "params": params or {}}
        if session:
            msg["sessionId"] = session
        self.w.write(json.dumps(msg).encode() + b"\0")
        want = self.next_id
        deadline = time.monotonic() + timeout
        while True:
            for m in self._read(deadline):
                if m.get("id") == want:
                    if "error" in m:
                        raise BrowserError(f"{method}: {m['error']}")
                    return m.get("result", {})
                self.events.append(m)

    def _read(self, deadline: float) -> list[dict[str, Any]]:
        import select

        while b"\0" not in self.buf:
            left = deadline - time.monotonic()
            if left <= 0:
                raise BrowserError("chromium did not answer in time")
            if self.proc.poll() is not None:
                raise BrowserError(f"chromium exited with status {self.proc.returncode}")
            ready, _, _ = select.select([self.r], [], [], min(left, 0.5))
            if ready:
                chunk = os.read(self.r, 1 << 20)
                if not chunk:
                    raise BrowserError("chromium closed the pipe")
                self.buf += chunk
        *msgs, self.buf = self.buf.split(b"\0")
        return [json.loads(m) for m in msgs if m]

    def pump(self, seconds: float) -> None:
        """Collect events for ``seconds``."""
        end = time.monotonic() + seconds
        while time.monotonic() < end:
            try:
                self.events.extend(self._read(min(end, time.monotonic() + 0.2)))
            except BrowserError as exc:
                if "in time" not in str(exc):
                    raise

    def close(self) -> None:
        try:
            self.w.write(json.dumps({"id": 0, "method": "Browser.close", "params": {}}).encode() + b"\0")
        except OSError:
            pass
        try:
            self.proc.wait(timeout=10)
        except subprocess.TimeoutExpired:
            self.proc.kill()
            self.proc.wait()
        self.w.close()
        os.close(self.r)
        self.profile.cleanup()


def render(path: str | Path, *, width: int = 1200, height: int = 1600, full_page: bool = False,
           timeout: float = 60.0, executable: str | None = None) -> Rendering:
    """Open ``path`` (an HTML file) in headless Chromium; screenshot, console errors and foreign requests.

    ``full_page`` captures the whole page (up to 12000 px high) instead of the first ``height`` pixels.
    """
    exe = executable or chromium_path()
    if exe is None:
        raise BrowserError("no chromium executable found (Debian: apt-get install chromium; or set $CHROMIUM)")
    page = Path(path).resolve()
    url = page.as_uri()
    pipe = _Pipe(exe, width, height)
    try:
        target = pipe.send("Target.createTarget", {"url": "about:blank"}, timeout=timeout)["targetId"]
        session = pipe.send("Target.attachToTarget", {"targetId": target, "flatten": True}, timeout=timeout)["sessionId"]
        for domain in ("Page", "Runtime", "Log", "Network"):
            pipe.send(f"{domain}.enable", session=session, timeout=timeout)
        pipe.send("Emulation.setDeviceMetricsOverride",
                  {"width": width, "height": height, "deviceScaleFactor": 1, "mobile": False}, session=session)
        pipe.events.clear()
        pipe.send("Page.navigate", {"url": url}, session=session, timeout=timeout)
        deadline = time.monotonic() + timeout
        while not any(e.get("method") == "Page.loadEventFired" for e in pipe.events):
            if time.monotonic() > deadline:
                raise BrowserError(f"{url}: no load event within {timeout:g} s")
            pipe.pump(0.2)
        pipe.pump(0.5)  # late console messages and requests
        metrics = pipe.send("Page.getLayoutMetrics", session=session)
        content = metrics.get("cssContentSize") or metrics.get("contentSize") or {}
        page_h = int(content.get("height", height))
        params: dict[str, Any] = {"format": "png"}
        if full_page:
            h = min(page_h, 12000)
            params.update(captureBeyondViewport=True, clip={"x": 0, "y": 0, "width": width, "height": h, "scale": 1})
        shot = pipe.send("Page.captureScreenshot", params, session=session, timeout=timeout)
        title = pipe.send("Runtime.evaluate", {"expression": "document.title", "returnByValue": True},
                          session=session).get("result", {}).get("value", "")
        errors, requests, log = [], [], []
        for e in pipe.events:
            m, p = e.get("method", ""), e.get("params", {})
            if m == "Runtime.consoleAPICalled":
                text = " ".join(str(a.get("value", a.get("description", ""))) for a in p.get("args", []))
                log.append(f"console.{p.get('type')}: {text}")
                if p.get("type") in ("error", "assert"):
                    errors.append(text)
            elif m == "Runtime.exceptionThrown":
                d = p.get("exceptionDetails", {})
                errors.append(d.get("exception", {}).get("description") or d.get("text", "exception"))
            elif m == "Log.entryAdded":
                entry = p.get("entry", {})
                log.append(f"log.{entry.get('level')}: {entry.get('text')}")
                if entry.get("level") == "error":
                    errors.append(f"{entry.get('text')} ({entry.get('url', '')})")
            elif m == "Network.requestWillBeSent":
                u = p.get("request", {}).get("url", "")
                if u != url and not u.startswith(("data:", "about:")):
                    requests.append(u)
            elif m == "Network.loadingFailed":
                log.append(f"loading failed: {p.get('errorText')}")
        return Rendering(png=base64.b64decode(shot["data"]), console_errors=tuple(errors),
                         external_requests=tuple(requests), title=str(title), height_px=page_h, log=tuple(log))
    finally:
        pipe.close()
