"""End to end: the recording served by ``crowdnav-play --web`` shows in headless Chromium.

Skipped unless Debian's chromium and Playwright's Python package are installed (`.ci/run`
installs both); Playwright never downloads a browser here, it drives /usr/bin/chromium.
"""

from __future__ import annotations

import importlib.util
from pathlib import Path

import numpy as np
import pytest

from crowdnav_bench.recorder import entities as E

pytestmark = pytest.mark.browser


@pytest.fixture(scope="module")
def helpers():
    """tests/recorder/webshot.py, loaded by path: tests/recorder is not a package."""
    spec = importlib.util.spec_from_file_location("webshot", Path(__file__).with_name("webshot.py"))
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    if importlib.util.find_spec("playwright") is None:
        pytest.skip("Playwright's Python package is not installed")
    if module.chromium_path() is None:
        pytest.skip("chromium is not installed (apt-get install chromium)")
    return module


def test_web_viewer_shows_the_recording(recorded, helpers, tmp_path):
    path, _ = recorded
    with helpers.served(path) as url:
        assert url.startswith("http://127.0.0.1:")
        image = helpers.photograph(url, tmp_path / "viewer.png", settle=8.0)
    height, width, _ = image.shape
    assert image.reshape(-1, 3).std(axis=0).max() > 10, "blank page"
    # The map view (left ~60 %, below the top bar) is drawn from the recording: its walls in
    # the recorder's wall colour and the goal ring in its green. Neither colour is the UI's.
    view = image[int(0.06 * height) : int(0.9 * height), : int(0.6 * width)]
    walls = helpers.colour_pixels(view, E.WALL_COLOUR)
    goal = helpers.colour_pixels(view, E.GOAL_COLOUR, tolerance=20)
    assert walls > 2000, f"only {walls} wall-coloured pixels: the map did not render"
    assert goal > 20, f"only {goal} goal-coloured pixels in the map view"
    assert np.isfinite(image).all()
