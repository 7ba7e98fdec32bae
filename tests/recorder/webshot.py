"""Serve a recording with ``crowdnav-play --web`` and photograph it in headless Chromium.

Used by the browser test and, run as a script, to make the docs' screenshot::

    python tests/recorder/webshot.py runs/demo.rrd docs/images/recorder.png --scrub 0.45
"""

from __future__ import annotations

import argparse
import os
import re
import shutil
import socket
import subprocess
import sys
import time
import urllib.request
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path

import numpy as np

CHROMIUM_ARGS = [
    "--headless", "--no-sandbox", "--disable-gpu", "--disable-background-networking",
    "--disable-component-update", "--disable-sync", "--no-first-run",
]  # fmt: skip
URL_LINE = re.compile(r"serving .* at (http://127\.0\.0\.1:\d+/\?url=\S+)")


def chromium_path() -> str | None:
    """Debian's chromium (or $CHROMIUM), never a browser Playwright would download."""
    found = os.environ.get("CHROMIUM") or shutil.which("chromium") or "/usr/bin/chromium"
    return found if Path(found).is_file() else None


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


@contextmanager
def served(path: str | Path, timeout: float = 60.0) -> Iterator[str]:
    """The viewer URL of ``path`` served by crowdnav-play; the server stops on exit."""
    port = free_port()
    env = {**os.environ, "CI": "1"}  # rerun sends no usage analytics on CI
    command = [sys.executable, "-m", "crowdnav_bench.recorder.play", str(path), "--web"]
    process = subprocess.Popen(
        [*command, "--port", str(port)], stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
        text=True, env=env,
    )  # fmt: skip
    try:
        url = _wait_for_url(process, timeout)
        _wait_http(f"http://127.0.0.1:{port}/", timeout)
        yield url
    finally:
        process.terminate()
        try:
            process.wait(timeout=10)
        except subprocess.TimeoutExpired:
            process.kill()
            process.wait()


def _wait_for_url(process: subprocess.Popen, timeout: float) -> str:
    deadline = time.monotonic() + timeout
    assert process.stdout is not None
    seen = []
    while time.monotonic() < deadline:
        line = process.stdout.readline()
        if not line and process.poll() is not None:
            break
        seen.append(line)
        match = URL_LINE.search(line)
        if match:
            return match.group(1)
    raise RuntimeError("crowdnav-play printed no viewer URL:\n" + "".join(seen[-20:]))


def _wait_http(url: str, timeout: float) -> None:
    deadline = time.monotonic() + timeout
    while True:
        try:
            with urllib.request.urlopen(url, timeout=5) as response:  # noqa: S310 - localhost
                if response.status == 200:
                    return
        except OSError:
            if time.monotonic() > deadline:
                raise
            time.sleep(0.3)


# The collapsed time panel's scrub bar, as fractions of the page (rerun 0.41's layout at
# 1600 x 900): only the docs' screenshot uses it, to show a moment mid-run.
SCRUB_BAR = (0.21, 0.932, 0.983)  # x start, x end, y


def photograph(
    url: str,
    out: str | Path,
    settle: float = 8.0,
    size: tuple[int, int] = (1600, 900),
    scrub: float | None = None,
    zoom_at: tuple[float, float] | None = None,
) -> np.ndarray:
    """Open ``url`` in headless Chromium, wait for the canvas and ``settle`` seconds for the
    data to stream in, optionally click the time bar at fraction ``scrub`` of the run, save a
    PNG; the picture as an (H, W, 3) array."""
    from PIL import Image
    from playwright.sync_api import sync_playwright

    with sync_playwright() as p:
        browser = p.chromium.launch(executable_path=chromium_path(), args=CHROMIUM_ARGS)
        try:
            page = browser.new_page(viewport={"width": size[0], "height": size[1]})
            page.goto(url)
            page.wait_for_selector("canvas", timeout=90_000)
            time.sleep(settle)
            if scrub is not None:
                x0, x1, y = SCRUB_BAR
                page.mouse.click((x0 + (x1 - x0) * scrub) * size[0], y * size[1])
                time.sleep(2.0)
            if zoom_at is not None:  # mouse wheel over that spot of the page: the map zooms
                page.mouse.move(zoom_at[0] * size[0], zoom_at[1] * size[1])
                page.keyboard.down("Control")  # rerun: wheel pans, Ctrl+wheel zooms
                for _ in range(4):
                    page.mouse.wheel(0, -40)
                    time.sleep(0.3)
                page.keyboard.up("Control")
                page.mouse.move(0.2 * size[0], 0.02 * size[1])  # top bar: no tooltip in the picture
                time.sleep(2.0)
            page.screenshot(path=str(out))
        finally:
            browser.close()
    return np.asarray(Image.open(out).convert("RGB"))


def colour_pixels(image: np.ndarray, colour, tolerance: int = 8) -> int:
    diff = np.abs(image.astype(int) - np.asarray(colour, dtype=int)).max(axis=-1)
    return int((diff <= tolerance).sum())


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("recording")
    p.add_argument("out")
    p.add_argument("--scrub", type=float, default=None, help="time cursor at this fraction")
    p.add_argument(
        "--zoom-at",
        type=float,
        nargs=2,
        default=None,
        metavar=("X", "Y"),
        help="zoom the map around this point (fractions of the page)",
    )
    p.add_argument("--settle", type=float, default=10.0)
    args = p.parse_args(argv)
    with served(args.recording) as url:
        photograph(url, args.out, settle=args.settle, scrub=args.scrub, zoom_at=args.zoom_at)
    print(args.out)
    return 0


if __name__ == "__main__":
    sys.exit(main())
