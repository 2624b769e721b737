"""``ld19 view --virtual`` in a real browser: Debian's chromium, headless, driven by Playwright.

The page is read two ways: its own state (``window.ld19view``: the decoded scan, where each point was drawn, the
scale) and a screenshot, whose pixels must show points where the default room's walls are and none in the free
space before them. The end-to-end latency (the pipeline returning a scan -> the page having drawn it) is measured
by the page on the wall clock and printed. The browser is the one thing the tests need that pip cannot install:
where it is missing these tests skip, saying how to get it (``.ci/run`` installs it and fails on any skip);
``LD19_CHROMIUM`` names another executable.
"""

from __future__ import annotations

import io
import math
import os
import re
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from PIL import Image
from playwright.sync_api import Browser, Page, sync_playwright
from test_view import view_process

pytestmark = pytest.mark.slow  # a browser per test: each takes seconds

CHROMIUM = os.environ.get("LD19_CHROMIUM", "/usr/bin/chromium")
VIEWPORT = {"width": 800, "height": 800}
WAIT_MS = 90_000  # generous: the machine is shared

# The default room seen from its start pose (the origin, facing +x): REP-103 bearings (rad, + = left) and ranges (m).
WALLS = {"ahead": (0.0, 2.5), "left": (math.pi / 2, 2.0), "right": (-math.pi / 2, 2.0), "behind": (math.pi, 2.5)}
PILLAR = (math.atan2(-1.0, 1.2), math.hypot(1.2, 1.0) - 0.15)  # the round pillar at (1.2, -1.0), r = 0.15: front right


@pytest.fixture(scope="module")
def browser() -> Iterator[Browser]:
    if not Path(CHROMIUM).exists():
        pytest.skip(
            f"needs a chromium browser at {CHROMIUM}, which pip cannot install: `sudo apt-get install chromium` "
            "(Debian, Ubuntu), or set LD19_CHROMIUM to another chromium executable"
        )
    with sync_playwright() as p:
        b = p.chromium.launch(executable_path=CHROMIUM, headless=True)
        yield b
        b.close()


def open_page(browser: Browser, url: str, scans: int) -> Page:
    """The page at ``url``, once it has drawn ``scans`` scans; page errors fail the test."""
    page = browser.new_page(viewport=VIEWPORT)  # type: ignore[arg-type]
    errors: list[str] = []
    page.on("pageerror", lambda e: errors.append(str(e)))
    page.goto(url)
    wait_drawn(page, scans)
    assert not errors, errors
    return page


def wait_drawn(page: Page, count: int) -> None:
    page.wait_for_function(f"() => window.ld19view && window.ld19view.drawn >= {count}", timeout=WAIT_MS)


STATE = """() => {
  const v = window.ld19view, s = v.scan, box = document.getElementById("radar").getBoundingClientRect();
  return {drawn: v.drawn, skipped: v.skipped, seq: s.seq, status: document.getElementById("status").textContent,
          n: s.n, angle: Array.from(s.angle), range: Array.from(s.range).map((r) => (r === r ? r : null)),
          px: Array.from(v.px), py: Array.from(v.py), scale: v.scale, cx: v.cx, cy: v.cy, left: box.left,
          top: box.top, latencies: v.latencies.slice(), twist: s.twist, nearest: v.nearest};
}"""


def snapshot(page: Page) -> tuple[dict[str, Any], np.ndarray]:
    """The page's state and a screenshot (RGB array) of the same moment (no frame runs while it is taken)."""
    page.evaluate("() => { window.ld19view.hold = true; }")
    state = page.evaluate(STATE)
    image = np.asarray(Image.open(io.BytesIO(page.screenshot())).convert("RGB")).astype(int)
    return state, image


def point_pixels(image: np.ndarray) -> np.ndarray:
    """Where the screenshot shows scan points: the intensity palette is saturated, the grid and text are grey."""
    spread: np.ndarray = image.max(axis=2) - image.min(axis=2)
    return spread > 60


def to_pixel(state: dict[str, Any], bearing: float, rng: float) -> tuple[float, float]:
    """Screenshot pixel (x, y) of the robot-frame point at ``bearing`` rad (+ = left), ``rng`` m: forward is up."""
    x = state["left"] + state["cx"] - rng * math.sin(bearing) * state["scale"]
    y = state["top"] + state["cy"] - rng * math.cos(bearing) * state["scale"]
    return x, y


def points_along(mask: np.ndarray, state: dict[str, Any], bearing: float, r0: float, r1: float) -> int:
    """Point pixels within 2 px of the ray at ``bearing`` between ``r0`` and ``r1`` m."""
    found = 0
    for r in np.arange(r0, r1, 0.5 / state["scale"]):
        x, y = to_pixel(state, bearing, float(r))
        found += int(mask[round(y) - 2 : round(y) + 3, round(x) - 2 : round(x) + 3].any())
    return found


def check_room(state: dict[str, Any], image: np.ndarray, free_from: float) -> None:
    """The walls (and the pillar on the right, not on the left) where the default room has them."""
    mask = point_pixels(image)
    tol = 0.08  # m: the sensor's noise, the wall's thickness in pixels and the 3 px point squares
    for name, (bearing, rng) in WALLS.items():
        assert points_along(mask, state, bearing, rng - tol, rng + tol) > 0, f"no points drawn on the wall {name}"
        assert points_along(mask, state, bearing, free_from, rng - 0.15) == 0, f"points drawn before the wall {name}"
    bearing, rng = PILLAR
    assert points_along(mask, state, bearing, rng - tol, rng + tol) > 0, "no points on the pillar (front right)"
    assert points_along(mask, state, -bearing, free_from, 1.6) == 0, "the pillar drawn mirrored (front left)"


def check_state(state: dict[str, Any]) -> None:
    """The decoded scan and where the page drew its points, against the room and the page's own scale."""
    angle, rng = np.array(state["angle"]), np.array(state["range"], dtype=float)
    ahead = (np.abs(angle) < math.radians(2)) & np.isfinite(rng)
    assert ahead.sum() >= 3 and np.median(rng[ahead]) == pytest.approx(2.5, abs=0.05)
    px, py = np.array(state["px"])[ahead], np.array(state["py"])[ahead]
    np.testing.assert_allclose(state["cy"] - py, rng[ahead] * np.cos(angle[ahead]) * state["scale"], atol=0.5)
    np.testing.assert_allclose(state["cx"] - px, rng[ahead] * np.sin(angle[ahead]) * state["scale"], atol=0.5)
    left = (np.abs(angle - math.pi / 2) < math.radians(2)) & np.isfinite(rng)
    assert np.all(np.array(state["px"])[left] < state["cx"] - 1.9 * state["scale"])  # +y is drawn on the left
    m = re.search(r"(\d+\.\d) Hz", state["status"])
    assert m and float(m.group(1)) == pytest.approx(10.0, abs=0.5), state["status"]
    m = re.search(r"nearest (\d+\.\d\d) m at (\d+\.\d)° (left|right)", state["status"])
    assert m, state["status"]
    assert float(m.group(1)) == pytest.approx(PILLAR[1], abs=0.05)
    assert (float(m.group(2)), m.group(3)) == (pytest.approx(-math.degrees(PILLAR[0]), abs=3), "right")
    assert "lost 0 packets" in state["status"] and "CRC failures 0" in state["status"]


def report_latency(state: dict[str, Any], label: str) -> float:
    """Print the latencies of the scans drawn after the first ten; return their median (ms)."""
    lat = np.array(state["latencies"][10:])
    assert lat.size >= 30, f"only {lat.size} latencies measured"
    median, p95 = float(np.median(lat)), float(np.percentile(lat, 95))
    print(f"\n{label}: latency over {lat.size} scans: median {median:.1f} ms, p95 {p95:.1f} ms, max {lat.max():.1f} ms")
    return median


@pytest.mark.parametrize(("model", "points"), [("LD19", 450), ("STL-27L", 2160)])
def test_page_draws_the_default_room(browser: Browser, tmp_path: Path, model: str, points: int) -> None:
    with view_process("--virtual", "--model", model) as url:
        page = open_page(browser, url, 60)
        state, image = snapshot(page)
        Image.fromarray(image.astype(np.uint8)).save(tmp_path / "view.png", optimize=True)
        page.close()
    assert abs(state["n"] - points) <= 2
    check_state(state)
    check_room(state, image, free_from=0.3)
    assert (tmp_path / "view.png").stat().st_size < 200_000
    median = report_latency(state, f"{model}, {state['n']} points")
    assert median < 100, "the page falls behind the scans"


def test_behaviour_window_and_twist_are_drawn(browser: Browser) -> None:
    with view_process("--virtual", "--model", "STL-27L", "--behaviour", "avoid") as url:
        page = open_page(browser, url, 30)
        state, image = snapshot(page)
        page.close()
    # Nothing is within avoid's 0.6 m in the default room: it drives straight on at its speed, 0.2 m/s.
    assert state["twist"] == {"x": pytest.approx(0.2), "z": 0.0, "published": True}
    assert "avoid: 0.20 m/s, +0.00 rad/s" in state["status"]
    check_room(state, image, free_from=0.7)
    x, y = to_pixel(state, 0.0, 0.3)  # the twist's arrow: 2 s of driving = 0.4 m straight ahead, in cyan
    assert tuple(image[round(y), round(x)]) == (0x4D, 0xD0, 0xE1)
    x, y = to_pixel(state, math.radians(30), 0.5)  # inside the window (+-45 deg, 0.6 m): tinted, not background
    assert tuple(image[round(y), round(x)]) != (0x10, 0x14, 0x18)
    x, y = to_pixel(state, math.radians(60), 0.5)  # outside it: background
    assert tuple(image[round(y), round(x)]) == (0x10, 0x14, 0x18)


def test_the_goal_of_goto_is_drawn(browser: Browser) -> None:
    with view_process("--virtual", "--behaviour", "goto", "--goal", "1.0,0.5") as url:
        page = open_page(browser, url, 10)
        state, image = snapshot(page)
        page.close()
    x, y = to_pixel(state, math.atan2(0.5, 1.0), math.hypot(1.0, 0.5))  # the centre of the cross, in gold
    assert tuple(image[round(y), round(x)]) == (0xFF, 0xC1, 0x07)
    x, y = to_pixel(state, math.atan2(-0.5, 1.0), math.hypot(1.0, 0.5))  # mirrored: no goal there
    assert tuple(image[round(y), round(x)]) != (0xFF, 0xC1, 0x07)


def test_a_stalled_page_skips_to_the_newest_scan(browser: Browser) -> None:
    with view_process("--virtual") as url:
        page = open_page(browser, url, 20)
        before = page.evaluate("() => window.ld19view.scan.seq")
        page.evaluate("() => { const end = performance.now() + 2000; while (performance.now() < end) {} }")
        drawn = page.evaluate("() => window.ld19view.drawn")
        wait_drawn(page, drawn + 3)
        state = page.evaluate(STATE)
        page.close()
    # Blocked for 2 s at 10 Hz: about 20 scans came and went; the page drew the newest, not each of them.
    assert state["seq"] - before >= 15 and state["skipped"] >= 10
    assert state["latencies"][-1] < 1000, "after the stall the page still draws old scans"
