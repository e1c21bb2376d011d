"""Open a report page in a real browser: Debian's headless Chromium driven by Playwright.

The folder is served on a localhost HTTP server (a thread), the page loaded, and what a
reader would see collected: every ``<img>`` with its ``naturalWidth`` (0 when the image did
not load or decode), every ``<a href>``, the console's error messages and uncaught
exceptions, and the HTTP status of every local link (fetched, not just listed).

Playwright's own browsers are never downloaded: Chromium is the Debian package
(``/usr/bin/chromium``, installed by ``./build.sh test`` when missing), launched with a fresh
user-data folder and no network side traffic, and stopped after each page.
"""
from __future__ import annotations

import functools
import http.server
import os
import shutil
import tempfile
import threading
import urllib.error
import urllib.parse
import urllib.request
from contextlib import contextmanager
from dataclasses import dataclass, field
from pathlib import Path
from typing import Iterator

import pytest

CHROMIUM = Path("/usr/bin/chromium")
CHROMIUM_ARGS = ["--headless", "--no-sandbox", "--disable-gpu", "--disable-quic",
                 "--no-first-run", "--disable-background-networking",
                 "--disable-component-update", "--disable-sync"]
#: Set by .ci/run: there a missing browser fails the test instead of skipping it.
REQUIRE_VARIABLE = "SLEIGH_REQUIRE_BROWSER"


def require_browser() -> None:
    """Skip (or, under ``SLEIGH_REQUIRE_BROWSER=1``, fail) unless Chromium and Playwright
    are both installed; skip under ``./build.sh sanitize`` (a page checks no memory)."""
    if os.environ.get("SLEIGH_SANITIZED") == "1":
        pytest.skip("report pages in a browser, not memory: not under ./build.sh sanitize")
    problem = None
    if not CHROMIUM.is_file():
        problem = (f"{CHROMIUM} is absent (./build.sh test installs Debian's chromium with "
                   "apt-get; that failed or was not run)")
    else:
        import importlib.util

        if importlib.util.find_spec("playwright") is None:
            problem = "playwright is not installed (pip install -e '.[test]')"
    if problem is None:
        return
    if os.environ.get(REQUIRE_VARIABLE) == "1":
        pytest.fail(f"{problem}, and {REQUIRE_VARIABLE}=1 requires the browser test")
    pytest.skip(problem)


class _QuietHandler(http.server.SimpleHTTPRequestHandler):
    def log_message(self, format, *args):  # noqa: A002 (the base class's name)
        pass


@contextmanager
def served(folder: Path) -> Iterator[str]:
    """``http://127.0.0.1:PORT/`` serving ``folder`` from a thread, for the block."""
    handler = functools.partial(_QuietHandler, directory=str(folder))
    server = http.server.ThreadingHTTPServer(("127.0.0.1", 0), handler)
    thread = threading.Thread(target=server.serve_forever, daemon=True)
    thread.start()
    try:
        yield f"http://127.0.0.1:{server.server_address[1]}/"
    finally:
        server.shutdown()
        server.server_close()
        thread.join(timeout=10)


@dataclass
class LoadedPage:
    """What a browser made of one page."""
    url: str
    title: str
    text: str                            # what a reader sees (document.body.innerText)
    images: list[tuple[str, int]]        # (absolute src, naturalWidth in px)
    links: list[str]                     # absolute href of every <a>
    ids: set[str]                        # every element id (for #fragment links)
    console_errors: list[str] = field(default_factory=list)
    link_status: dict[str, int] = field(default_factory=dict)   # local links only

    def local_files(self) -> set[str]:
        """The file names (relative to the page's folder) that the page links or shows."""
        base = self.url.rsplit("/", 1)[0] + "/"
        names = set()
        for ref in [src for src, _ in self.images] + self.links:
            ref = urllib.parse.urldefrag(ref).url
            if ref.startswith(base) and ref != self.url:
                names.add(urllib.parse.unquote(ref[len(base):]))
        return names


def _status(url: str) -> int:
    try:
        with urllib.request.urlopen(url, timeout=30) as response:
            response.read()
            return response.status
    except urllib.error.HTTPError as exc:
        return exc.code


@contextmanager
def _browser() -> Iterator:
    """Playwright's driver and Chromium in a fresh user-data folder, for one page: the
    driver runs an asyncio loop in this thread while it lives, and a loop left running
    would break every later ``asyncio.run`` of the test process (Dask's client)."""
    from playwright.sync_api import sync_playwright

    profile = tempfile.mkdtemp(prefix="sleigh-chromium-")
    try:
        with sync_playwright() as playwright:
            context = playwright.chromium.launch_persistent_context(
                profile, executable_path=str(CHROMIUM), headless=True, args=CHROMIUM_ARGS)
            try:
                yield context
            finally:
                context.close()
    finally:
        shutil.rmtree(profile, ignore_errors=True)


def load_page(url: str) -> LoadedPage:
    """Load ``url`` in headless Chromium (a new tab) and collect its images, links and
    console errors; fetch every link on the page's own host (``link_status``)."""
    errors: list[str] = []
    with _browser() as context:
        page = context.new_page()
        page.on("console", lambda message: errors.append(f"console {message.type}: "
                                                         f"{message.text}")
                if message.type == "error" else None)
        page.on("pageerror", lambda exc: errors.append(f"uncaught: {exc}"))
        page.on("requestfailed", lambda request: errors.append(
            f"request failed: {request.url} ({request.failure})"))
        response = page.goto(url, wait_until="load")
        if response is None or response.status != 200:
            errors.append(f"page {url}: status {response and response.status}")
        # every image done (loaded and decoded, or failed), then measured
        page.wait_for_function("Array.from(document.images).every(i => i.complete)")
        images = [(src, width) for src, width in page.evaluate(
            "Array.from(document.images).map(i => [i.src, i.naturalWidth])")]
        links = page.evaluate("Array.from(document.links).map(a => a.href)")
        ids = set(page.evaluate("Array.from(document.querySelectorAll('[id]')).map(e => e.id)"))
        text = page.evaluate("document.body.innerText")
        title = page.title()
    loaded = LoadedPage(url, title, text, images, links, ids, errors)
    host = urllib.parse.urlsplit(url).netloc
    for link in links:
        target = urllib.parse.urldefrag(link).url
        if urllib.parse.urlsplit(target).netloc == host and target not in loaded.link_status:
            loaded.link_status[target] = _status(target)
    return loaded


def assert_page_is_whole(page: LoadedPage) -> None:
    """Every image loaded, every local link answers 200 (and every ``#fragment`` names an
    element of the page), no console error."""
    assert page.images, f"{page.url}: no image"
    broken = [src for src, width in page.images if width <= 0]
    assert not broken, f"{page.url}: images that did not load: {broken}"
    bad = {link: status for link, status in page.link_status.items() if status != 200}
    assert not bad, f"{page.url}: links that do not resolve: {bad}"
    for link in page.links:
        target, fragment = urllib.parse.urldefrag(link)
        if fragment and target == page.url:
            assert urllib.parse.unquote(fragment) in page.ids, f"{page.url}: no #{fragment}"
    assert not page.console_errors, f"{page.url}: {page.console_errors}"


def check_folder_page(folder: Path, page_name: str = "index.html") -> tuple[LoadedPage, set[str]]:
    """Serve ``folder``, open its ``page_name`` in Chromium, hold it whole
    (:func:`assert_page_is_whole`) and every file of the folder linked from it; returns the
    page and the names of the folder's other files."""
    with served(folder) as base:
        page = load_page(base + page_name)
    assert_page_is_whole(page)
    on_disk = {p.name for p in folder.iterdir() if p.is_file()} - {page_name}
    assert on_disk <= page.local_files(), f"not linked: {on_disk - page.local_files()}"
    return page, on_disk
