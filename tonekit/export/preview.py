"""The three.js export in a real browser: serve a folder, open a page, take its frame.

For checks and figures (the export tests, ``scripts/docs_export_figure.py``): Playwright
(the ``browser`` extra) drives Debian's ``chromium`` package headless, with WebGL 2 on
SwiftShader. Playwright's own browser download is never used.
"""

from __future__ import annotations

import contextlib
import functools
import http.server
import io as _io
import threading
from collections.abc import Iterator
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
from PIL import Image

from tonekit.errors import TonekitError

#: Debian's chromium, and the flags it needs headless here: software WebGL, and no
#: background connections (the machine's network is closed).
CHROMIUM = Path("/usr/bin/chromium")
CHROMIUM_ARGS = (
    "--use-angle=swiftshader",
    "--enable-unsafe-swiftshader",
    "--no-sandbox",
    "--disable-background-networking",
    "--disable-component-update",
    "--disable-sync",
    "--no-first-run",
)


class BrowserError(TonekitError):
    """No browser to run the page in, or the page failed to draw."""


class _Quiet(http.server.SimpleHTTPRequestHandler):
    def log_message(self, *args):  # callers report failures themselves
        pass


@contextlib.contextmanager
def serve(folder: Path) -> Iterator[str]:
    """Serve ``folder`` on a free localhost port for the duration; yields the base URL."""
    handler = functools.partial(_Quiet, directory=str(folder))
    server = http.server.ThreadingHTTPServer(("127.0.0.1", 0), handler)
    thread = threading.Thread(target=server.serve_forever, daemon=True)
    thread.start()
    try:
        yield f"http://127.0.0.1:{server.server_address[1]}"
    finally:
        server.shutdown()
        server.server_close()
        thread.join()


@contextlib.contextmanager
def chromium(executable: Path = CHROMIUM):
    """A headless chromium (Playwright ``Browser``)."""
    try:
        from playwright.sync_api import sync_playwright
    except ImportError:
        raise BrowserError("Playwright is missing: pip install 'tonekit[browser]'") from None
    if not Path(executable).exists():
        raise BrowserError(f"no chromium at {executable} (Debian: apt-get install chromium)")
    with sync_playwright() as p:
        browser = p.chromium.launch(executable_path=str(executable), args=list(CHROMIUM_ARGS))
        try:
            yield browser
        finally:
            browser.close()


@dataclass
class PageLog:
    """What a page did: console messages (type, text), requests, failed requests."""

    console: list = field(default_factory=list)
    requests: list = field(default_factory=list)
    failed: list = field(default_factory=list)

    @property
    def errors(self) -> list[str]:
        return [text for kind, text in self.console if kind == "error"]


def open_page(browser, url: str, size, *, timeout_s: float = 120.0):
    """``(page, log)``: the page at ``url`` in a ``size`` viewport, once its title says
    ``tonekit:ready`` (the export's index.html) or ``tonekit:error``."""
    page = browser.new_page(viewport={"width": int(size[0]), "height": int(size[1])})
    log = PageLog()
    page.on("console", lambda m: log.console.append((m.type, m.text)))
    page.on("pageerror", lambda e: log.console.append(("error", str(e))))
    page.on("request", lambda r: log.requests.append(r.url))
    page.on("requestfailed", lambda r: log.failed.append(r.url))
    page.goto(url)
    page.wait_for_function("document.title.startsWith('tonekit:')", timeout=timeout_s * 1000)
    return page, log


def canvas_image(page):
    """The page's canvas as an (H, W, 4) float sRGB straight-alpha image (the page itself is
    transparent: a transparent background stays transparent)."""
    png = page.locator("canvas").screenshot(omit_background=True)  # keep the canvas alpha
    return np.asarray(Image.open(_io.BytesIO(png)).convert("RGBA"), dtype=np.float32) / 255.0


def frame_of(folder: Path, size, *, query: str = ""):
    """The frame an exported three.js folder draws: serve it, open ``index.html``, take
    the canvas. Raises :class:`BrowserError` when the page reports an error."""
    with serve(Path(folder)) as base, chromium() as browser:
        page, log = open_page(browser, f"{base}/index.html{query}", size)
        if page.title() != "tonekit:ready" or log.errors:
            raise BrowserError(f"the page failed: {'; '.join(log.errors) or page.title()}")
        return canvas_image(page)
