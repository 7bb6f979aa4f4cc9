"""A minimal Chrome DevTools Protocol client for headless Chromium over ``--remote-debugging-pipe``.

Why CDP over a pipe rather than Selenium/WebDriver: it needs no Python package beyond the
standard library and no ``chromedriver`` (so no Selenium Manager that could try to download a
driver or a browser), and the DevTools ``Network``, ``Log`` and ``Runtime`` domains report every
request, console message and uncaught exception as it happens, including failed requests
that ``performance.getEntriesByType('resource')`` can miss. Messages are JSON objects, each
terminated by a NUL byte; Chromium reads them on fd 3 and writes on fd 4.
"""

from __future__ import annotations

import base64
import functools
import http.server
import json
import os
import re
import shutil
import subprocess
import tempfile
import threading
import time
from dataclasses import dataclass, field
from pathlib import Path

from ndclab.course.build.handouts import CHROMIUM_FLAGS as HEADLESS_FLAGS
from ndclab.course.build.handouts import chromium_binary

__all__ = ["CHROMIUM_FLAGS", "Chromium", "PageReport", "chromium_binary", "redirect_target",
           "serve"]

# one Chromium finder and one set of headless flags for the tests and the handouts
CHROMIUM_FLAGS = (*HEADLESS_FLAGS, "--hide-scrollbars", "--window-size=1280,900")


REDIRECT = re.compile(r"""<meta\s+http-equiv=["']?refresh["']?\s+content=["']\d+;\s*url=([^"']+)""",
                      re.IGNORECASE)

def redirect_target(path: Path) -> str | None:
    """The URL of a ``<meta http-equiv="Refresh">`` redirect page, or None for a real page."""
    m = REDIRECT.search(path.read_text(encoding="utf-8", errors="replace")[:2000])
    return m.group(1) if m else None


class _QuietHandler(http.server.SimpleHTTPRequestHandler):
    def log_message(self, format, *args):  # noqa: A002 - signature of the base class
        pass


def serve(root: Path) -> http.server.ThreadingHTTPServer:
    """Start a threaded HTTP server for ``root`` on a free localhost port; return it."""
    handler = functools.partial(_QuietHandler, directory=str(root))
    server = http.server.ThreadingHTTPServer(("127.0.0.1", 0), handler)
    threading.Thread(target=server.serve_forever, daemon=True).start()
    return server


@dataclass
class PageReport:
    """What one page load showed.

    Attributes
    ----------
    url : str
        The page URL.
    console_errors : list of str
        ``console.error`` calls, uncaught exceptions and browser log entries of level error.
    requests : list of str
        URL of every request the page made (from ``Network.requestWillBeSent``).
    failed_requests : list of str
        ``url: reason`` of every request that failed or got an HTTP status >= 400.
    math_total, math_rendered, math_errors : int
        Number of Sphinx math elements (``.math``), of those containing an ``mjx-container``,
        and of MathJax TeX errors (``mjx-merror``).
    images : list of dict
        ``{"src", "naturalWidth", "complete"}`` for every ``<img>``.
    dropdowns : list of dict
        Filled by ``Chromium.open_dropdowns`` when asked: ``{"before", "after", "text"}``.
    hidden : dict
        Filled by ``Chromium.hidden_snapshot`` when asked (before any click): what the page
        shows and what its closed dropdowns hold.
    """

    url: str
    console_errors: list[str] = field(default_factory=list)
    requests: list[str] = field(default_factory=list)
    failed_requests: list[str] = field(default_factory=list)
    math_total: int = 0
    math_rendered: int = 0
    math_errors: int = 0
    images: list[dict] = field(default_factory=list)
    dropdowns: list[dict] = field(default_factory=list)
    hidden: dict = field(default_factory=dict)


_SETTLE_JS = """
(async () => {
  const imgs = [...document.images];
  imgs.forEach(i => { i.loading = 'eager'; });
  await Promise.all(imgs.map(i => i.complete ? null :
      new Promise(r => { i.addEventListener('load', r); i.addEventListener('error', r); })));
  if (window.MathJax && MathJax.startup && MathJax.startup.promise) {
    await MathJax.startup.promise;
  }
  return true;
})()
"""

_INSPECT_JS = """
(() => {
  const math = [...document.querySelectorAll('.math')];
  return {
    math_total: math.length,
    math_rendered: math.filter(m => m.querySelector('mjx-container')).length,
    math_errors: document.querySelectorAll('mjx-merror').length,
    images: [...document.images].map(i => ({src: i.currentSrc || i.src,
        naturalWidth: i.naturalWidth, complete: i.complete})),
  };
})()
"""

_FIND_DROPDOWNS = """
(() => {
  const main = document.querySelector('main article') || document.querySelector('main') || document;
  const items = [...main.querySelectorAll('.admonition.dropdown, .admonition.toggle')]
      .map(el => ({el, handle: el.querySelector(':scope > .admonition-title'),
                   content: [...el.children].filter(c => !c.matches('.admonition-title'))}));
  for (const el of main.querySelectorAll('details:not([open])')) {
    items.push({el, handle: el.querySelector(':scope > summary'),
                content: [...el.children].filter(c => c.tagName !== 'SUMMARY')});
  }
  window.__ndcDropdowns = items;
  return items.length;
})()
"""

_DROPDOWN_STATES = """
(() => {
  const shown = c => c.checkVisibility({opacityProperty: true, visibilityProperty: true})
      && c.getBoundingClientRect().height > 0;
  return window.__ndcDropdowns.map(d => ({
      visible: d.content.length > 0 && d.content.every(shown),
      text: d.content.map(c => c.innerText).join('\\n')}));
})()
"""


_HIDDEN_SNAPSHOT = r"""
(() => {
  const main = document.querySelector('main article') || document.querySelector('main')
      || document.body;
  const norm = s => s.replace(/\s+/g, ' ').trim();
  const file = src => decodeURIComponent(src.split('?')[0].split('#')[0].split('/').pop());
  const shown = el => el.checkVisibility({opacityProperty: true, visibilityProperty: true});
  const closed = [...main.querySelectorAll('details:not([open])')].map(d => ({
      text: norm(d.textContent), images: [...d.querySelectorAll('img')].map(i => file(i.src))}));
  const walker = document.createTreeWalker(main, NodeFilter.SHOW_TEXT);
  const visible = [];
  for (let n = walker.nextNode(); n; n = walker.nextNode()) {
    if (n.parentElement && shown(n.parentElement)) visible.push(n.nodeValue);
  }
  return {closed, visible_text: norm(visible.join('')), all_text: norm(main.textContent),
          visible_images: [...main.querySelectorAll('img')].filter(shown).map(i => file(i.src)),
          all_images: [...main.querySelectorAll('img')].map(i => file(i.src))};
})()
"""


class Chromium:
    """One headless Chromium process driven through the DevTools protocol over a pipe.

    Use as a context manager; ``close()`` ends the process and removes its profile folder.
    """

    def __init__(self, binary: str, timeout: float = 30.0):
        self.timeout = timeout
        self._profile = tempfile.mkdtemp(prefix="ndclab-chromium-")
        to_chrome_r, self._to_chrome = os.pipe()
        self._from_chrome, from_chrome_w = os.pipe()

        # bash puts the pipe on fds 3 and 4 and then execs Chromium (no preexec_fn, which is
        # unsafe once the test's server threads run).
        redirect = 'exec 3<&"$1" 4>&"$2"; shift 2; exec "$@"'
        cmd = ["/bin/bash", "-c", redirect, "bash", str(to_chrome_r), str(from_chrome_w), binary,
               *CHROMIUM_FLAGS, "--remote-debugging-pipe", f"--user-data-dir={self._profile}",
               "about:blank"]
        self._proc = subprocess.Popen(cmd, stdin=subprocess.DEVNULL, stdout=subprocess.DEVNULL,
                                      stderr=subprocess.DEVNULL,
                                      pass_fds=(to_chrome_r, from_chrome_w))
        os.close(to_chrome_r)
        os.close(from_chrome_w)
        self._next_id = 0
        self._lock = threading.Lock()
        self._cond = threading.Condition()
        self._replies: dict[int, dict] = {}
        self._events: list[dict] = []
        self._reader = threading.Thread(target=self._read_loop, daemon=True)
        self._reader.start()

    # -- protocol -------------------------------------------------------------------------
    def _read_loop(self) -> None:
        buf = b""
        while True:
            try:
                chunk = os.read(self._from_chrome, 1 << 20)
            except OSError:
                chunk = b""
            if not chunk:
                with self._cond:
                    self._events.append({"method": "_closed"})
                    self._cond.notify_all()
                return
            buf += chunk
            *messages, buf = buf.split(b"\0")
            with self._cond:
                for raw in messages:
                    msg = json.loads(raw)
                    if "id" in msg:
                        self._replies[msg["id"]] = msg
                    else:
                        self._events.append(msg)
                self._cond.notify_all()

    def call(self, method: str, params: dict | None = None, session: str | None = None) -> dict:
        """Send one command and return its ``result``; raise RuntimeError on a protocol error."""
        with self._lock:
            self._next_id += 1
            msg_id = self._next_id
        msg = {"id": msg_id, "method": method, "params": params or {}}
        if session:
            msg["sessionId"] = session
        os.write(self._to_chrome, json.dumps(msg).encode() + b"\0")
        deadline = time.monotonic() + self.timeout
        with self._cond:
            while msg_id not in self._replies:
                if self._proc.poll() is not None:
                    raise RuntimeError(f"Chromium exited ({self._proc.returncode}) during {method}")
                if not self._cond.wait(timeout=max(0.0, deadline - time.monotonic())):
                    raise TimeoutError(f"no reply to {method} within {self.timeout} s")
            reply = self._replies.pop(msg_id)
        if "error" in reply:
            raise RuntimeError(f"{method}: {reply['error']}")
        return reply.get("result", {})

    def events(self, session: str) -> list[dict]:
        """All events received so far for ``session``."""
        with self._cond:
            return [e for e in self._events if e.get("sessionId") == session]

    def wait_event(self, session: str, method: str) -> dict:
        """Block until an event ``method`` has arrived for ``session`` and return it."""
        deadline = time.monotonic() + self.timeout
        with self._cond:
            while True:
                for e in self._events:
                    if e.get("sessionId") == session and e.get("method") == method:
                        return e
                if not self._cond.wait(timeout=max(0.0, deadline - time.monotonic())):
                    raise TimeoutError(f"no {method} event within {self.timeout} s")

    def evaluate(self, session: str, expression: str):
        """Evaluate a JavaScript expression (awaiting a promise) and return its value."""
        res = self.call("Runtime.evaluate", {"expression": expression, "awaitPromise": True,
                                             "returnByValue": True}, session)
        if "exceptionDetails" in res:
            raise RuntimeError(f"JavaScript error: {res['exceptionDetails']}")
        return res["result"].get("value")

    # -- pages ----------------------------------------------------------------------------
    def open(self, url: str, width: int | None = None) -> str:
        """Open ``url`` in a new tab, wait for its load event and return the session id.

        ``width`` (CSS px) emulates a viewport of that width, 900 px high, as a phone's
        (``mobile``) below 600 px; None keeps the window's 1280x900.
        """
        target = self.call("Target.createTarget", {"url": "about:blank"})["targetId"]
        session = self.call("Target.attachToTarget", {"targetId": target, "flatten": True})[
            "sessionId"]
        if width is not None:
            self.call("Emulation.setDeviceMetricsOverride", {
                "width": width, "height": 900, "deviceScaleFactor": 1,
                "mobile": width < 600}, session)
        for domain in ("Page", "Runtime", "Log", "Network"):
            self.call(f"{domain}.enable", session=session)
        self.call("Page.navigate", {"url": url}, session)
        self.wait_event(session, "Page.loadEventFired")
        self.evaluate(session, _SETTLE_JS)
        return session

    def close_tab(self, session: str) -> None:
        """Close the tab of ``session`` and drop its events."""
        target = self.call("Target.getTargetInfo", session=session)["targetInfo"]["targetId"]
        self.call("Target.closeTarget", {"targetId": target})
        with self._cond:
            self._events = [e for e in self._events if e.get("sessionId") != session]

    def report(self, session: str, url: str) -> PageReport:
        """Console errors, requests, math and images of the loaded page in ``session``."""
        rep = PageReport(url=url, **self.evaluate(session, _INSPECT_JS))
        urls = {}
        for e in self.events(session):
            m, p = e.get("method"), e.get("params", {})
            if m == "Network.requestWillBeSent":
                rep.requests.append(p["request"]["url"])
                urls[p["requestId"]] = p["request"]["url"]
            elif m == "Network.responseReceived" and p["response"]["status"] >= 400:
                rep.failed_requests.append(f"{p['response']['url']}: HTTP "
                                           f"{p['response']['status']}")
            elif m == "Network.loadingFailed" and not p.get("canceled"):
                rep.failed_requests.append(f"{urls.get(p['requestId'], '?')}: "
                                           f"{p.get('errorText')}")
            elif m == "Runtime.consoleAPICalled" and p["type"] in ("error", "assert"):
                text = " ".join(str(a.get("value", a.get("description", ""))) for a in p["args"])
                rep.console_errors.append(f"console.{p['type']}: {text}")
            elif m == "Runtime.exceptionThrown":
                d = p["exceptionDetails"]
                text = d.get("exception", {}).get("description", d.get("text"))
                rep.console_errors.append(f"exception: {text}")
            elif m == "Log.entryAdded" and p["entry"]["level"] == "error":
                rep.console_errors.append(f"log: {p['entry']['text']} {p['entry'].get('url', '')}")
        return rep

    def screenshot(self, session: str, path: Path) -> Path:
        """Write a PNG of the viewport (1280x900) of the page in ``session`` to ``path``."""
        data = self.call("Page.captureScreenshot", {"format": "png",
                                                    "captureBeyondViewport": False}, session)
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_bytes(base64.b64decode(data["data"]))
        return path

    def click(self, session: str, selector_js: str) -> None:
        """Scroll the element that ``selector_js`` evaluates to into view and click its centre."""
        box = self.evaluate(session, f"""(() => {{
            const el = {selector_js};
            el.scrollIntoView({{block: 'center'}});
            const r = el.getBoundingClientRect();
            return {{x: r.left + Math.min(r.width / 2, 40), y: r.top + r.height / 2}};
        }})()""")
        for kind in ("mousePressed", "mouseReleased"):
            self.call("Input.dispatchMouseEvent", {"type": kind, "x": box["x"], "y": box["y"],
                                                   "button": "left", "clickCount": 1}, session)

    def hidden_snapshot(self, session: str) -> dict:
        """What the page in ``session`` shows and hides, before anything is clicked.

        Returns ``{"closed", "visible_text", "all_text", "visible_images", "all_images"}``:
        one ``{"text", "images"}`` per closed ``<details>`` in the main content (its text,
        whitespace collapsed, and the file names of its images); the text of the main
        content that is rendered visibly (text nodes whose element ``checkVisibility()``),
        all of its text, and the file names of its visible and of all its images.
        """
        return self.evaluate(session, _HIDDEN_SNAPSHOT)

    def open_dropdowns(self, session: str, wait: float = 5.0) -> list[dict]:
        """Click the title of every closed dropdown in the page's main content.

        Dropdowns are admonitions with class ``dropdown``/``toggle`` (sphinx-togglebutton) and
        closed ``<details>`` (myst-nb ``hide-input``). Returns one ``{"before", "after",
        "text"}`` per dropdown: whether its content was visible before the clicks and after
        (polled up to ``wait`` seconds, for the CSS transition), and the text it shows.
        """
        n = self.evaluate(session, _FIND_DROPDOWNS)
        before = self.evaluate(session, _DROPDOWN_STATES)
        for i in range(n):
            self.click(session, f"window.__ndcDropdowns[{i}].handle")
        deadline = time.monotonic() + wait
        after = self.evaluate(session, _DROPDOWN_STATES)
        while not all(s["visible"] for s in after) and time.monotonic() < deadline:
            time.sleep(0.05)
            after = self.evaluate(session, _DROPDOWN_STATES)
        return [{"before": b["visible"], "after": a["visible"], "text": a["text"]}
                for b, a in zip(before, after, strict=True)]

    # -- lifetime -------------------------------------------------------------------------
    def close(self) -> None:
        """End Chromium and remove its profile folder."""
        try:
            self.call("Browser.close")
        except (RuntimeError, TimeoutError, OSError):
            pass
        try:
            self._proc.wait(timeout=10)
        except subprocess.TimeoutExpired:
            self._proc.kill()
            self._proc.wait()
        for fd in (self._to_chrome, self._from_chrome):
            try:
                os.close(fd)
            except OSError:
                pass
        shutil.rmtree(self._profile, ignore_errors=True)

    def __enter__(self) -> Chromium:
        return self

    def __exit__(self, *exc) -> None:
        self.close()
