"""``report.html`` in a real headless browser (Debian's chromium through selenium and
chromedriver; ``make browser``, run by ``make test``, installs them): the page loads with no
console error and fetches nothing from the network, every figure renders with a non-zero size
and draws its curves, a run with saturated samples shades exactly its flagged spans, and with
JavaScript off every figure shows its static image instead.

The saturated run is the paper scenario with a stop of 0.9 rad on accelerometer A1 (hinge axis
Z), whose angle φ_z = 1.0 sin(0.6 t) rad passes the stop twice in 12 s. The expected spans are
read from that run's ``trajectory.csv`` flags column, not from the report.
"""

from __future__ import annotations

import base64
import io
import json
import re
import shutil
import subprocess
import sys
import time
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from strapdown._layout import CSV_COLUMNS, CSV_GROUPS
from strapdown.outputs import FLAG_BITS
from strapdown.report import FLAG_ALPHA, FLAG_COLOURS
from strapdown.scenario import builtin_text

webdriver = pytest.importorskip("selenium.webdriver", reason="selenium is in the [test] extra")

_CHROMIUM = shutil.which("chromium") or shutil.which("chromium-browser")
_DRIVER = shutil.which("chromedriver")
_MISSING = (
    "Debian's chromium and chromium-driver are not installed; `make browser` installs them "
    "(apt-get, as root)"
)
_LOAD_TIMEOUT_S = 60.0

# A figure's frame, its pixel box on the page and its time range, for every plot of the page.
_FRAMES = """
function plots(view, found) {
  if (view.model.type === 'Figure') found.push(view);
  for (const child of (view.child_views || [])) plots(child, found);
  return found;
}
const frames = [];
Object.values(Bokeh.index).forEach((root, figure) => {
  for (const plot of plots(root, [])) {
    const box = plot.el.getBoundingClientRect();
    const frame = plot.frame.bbox;
    frames.push({figure: figure, x: box.left + window.scrollX + frame.left,
                 y: box.top + window.scrollY + frame.top, width: frame.width,
                 height: frame.height, start: plot.model.x_range.start,
                 end: plot.model.x_range.end});
  }
});
return frames;
"""


def _strapdown(*arguments: str) -> None:
    done = subprocess.run(
        [sys.executable, "-m", "strapdown", *arguments, "--quiet"],
        capture_output=True,
        text=True,
        timeout=600,
        check=False,
    )
    assert done.returncode == 0, done.stderr
    assert "warning" not in done.stderr, done.stderr


@pytest.fixture(scope="module")
def folders(tmp_path_factory: pytest.TempPathFactory) -> dict[str, Path]:
    """Result folders of the four kinds of report: the paper run (60 s at 1 kHz, as the README
    runs it), a saturated run, and `compare` on the paper and on a truth scenario."""
    root = tmp_path_factory.mktemp("reports")
    saturated = root / "saturated.toml"
    saturated.write_text(
        builtin_text("paper").replace("[instruments.A1]\n", "[instruments.A1]\nstop_rad = 0.9\n"),
        encoding="utf-8",
    )
    _strapdown("run", "paper", "-o", str(root / "paper"))
    _strapdown(
        "run",
        str(saturated),
        "-o",
        str(root / "saturated"),
        "--duration-s",
        "12",
        "--rate-hz",
        "200",
    )
    _strapdown(
        "compare", "paper", "-o", str(root / "compare"), "--duration-s", "5", "--rate-hz", "200"
    )
    _strapdown(
        "compare",
        "static",
        "-o",
        str(root / "compare-truth"),
        "--duration-s",
        "2",
        "--rate-hz",
        "200",
    )
    return {path.name: path for path in root.iterdir() if path.is_dir()}


def _options(*, javascript: bool) -> Any:
    options = webdriver.ChromeOptions()
    options.binary_location = _CHROMIUM
    for argument in (
        "--headless=new",
        "--no-sandbox",
        "--disable-gpu",
        "--disable-dev-shm-usage",
        "--window-size=1300,2000",
        "--hide-scrollbars",
        "--force-device-scale-factor=1",
    ):
        options.add_argument(argument)
    options.set_capability("goog:loggingPrefs", {"browser": "ALL", "performance": "ALL"})
    if not javascript:
        options.add_experimental_option(
            "prefs", {"profile.managed_default_content_settings.javascript": 2}
        )
    return options


def _driver(*, javascript: bool) -> Iterator[Any]:
    if _CHROMIUM is None or _DRIVER is None:
        pytest.skip(_MISSING)
    from selenium.webdriver.chrome.service import Service

    # The driver's path is given, so selenium never looks for (or downloads) one of its own.
    driver = webdriver.Chrome(options=_options(javascript=javascript), service=Service(_DRIVER))
    try:
        driver.set_page_load_timeout(_LOAD_TIMEOUT_S)
        driver.execute_cdp_cmd("Network.enable", {})
        # Belt and braces: a request that slipped through would fail, and still be logged.
        driver.execute_cdp_cmd(
            "Network.setBlockedURLs", {"urls": ["http://*", "https://*", "ws://*", "wss://*"]}
        )
        yield driver
    finally:
        driver.quit()


@pytest.fixture(scope="module")
def browser() -> Iterator[Any]:
    yield from _driver(javascript=True)


@pytest.fixture(scope="module")
def browser_without_javascript() -> Iterator[Any]:
    yield from _driver(javascript=False)


def _open(browser: Any, folder: Path) -> None:
    browser.get_log("browser")
    browser.get_log("performance")
    browser.get((folder / "report.html").as_uri())
    deadline = time.monotonic() + _LOAD_TIMEOUT_S
    idle = "return !!(window.Bokeh && Bokeh.documents.length && Bokeh.documents[0].is_idle)"
    while not browser.execute_script(idle):
        assert time.monotonic() < deadline, "the plots did not finish rendering"
        time.sleep(0.05)


def _screenshot(browser: Any, frame: dict[str, float]) -> np.ndarray[Any, Any]:
    """The frame's pixels (rows, columns, RGB) in page coordinates, scrolled in or not."""
    from PIL import Image

    shot = browser.execute_cdp_cmd(
        "Page.captureScreenshot",
        {
            "clip": {k: frame[k] for k in ("x", "y", "width", "height")} | {"scale": 1},
            "captureBeyondViewport": True,
        },
    )
    image = Image.open(io.BytesIO(base64.b64decode(shot["data"]))).convert("RGB")
    return np.asarray(image, dtype=np.int16)


KINDS = ("paper", "saturated", "compare", "compare-truth")


@pytest.mark.parametrize("kind", KINDS)
def test_page_loads_without_console_errors_or_network_requests(
    browser: Any, folders: dict[str, Path], kind: str
) -> None:
    _open(browser, folders[kind])
    problems = [e for e in browser.get_log("browser") if e["level"] in ("SEVERE", "WARNING")]
    assert problems == []
    requests = [
        json.loads(entry["message"])["message"]["params"]["request"]["url"]
        for entry in browser.get_log("performance")
        if '"Network.requestWillBeSent"' in entry["message"]
    ]
    page = (folders[kind] / "report.html").as_uri()
    assert page in requests, "the performance log records requests"
    assert [url for url in requests if url != page and not url.startswith("data:")] == []


@pytest.mark.parametrize(
    ("kind", "figures"), [("paper", 6), ("saturated", 6), ("compare", 4), ("compare-truth", 3)]
)
def test_every_figure_renders_with_a_nonzero_size_and_draws_curves(
    browser: Any, folders: dict[str, Path], kind: str, figures: int
) -> None:
    _open(browser, folders[kind])
    divs = browser.execute_script(
        "return [...document.querySelectorAll('div.figure:not(.static)')]"
        ".map(d => [d.getBoundingClientRect().width, d.getBoundingClientRect().height])"
    )
    assert len(divs) == figures
    assert all(width > 100 and height > 100 for width, height in divs), divs
    frames = browser.execute_script(_FRAMES)
    assert {frame["figure"] for frame in frames} == set(range(figures))
    for frame in frames:
        assert frame["width"] > 100, frame
        assert frame["height"] > 50, frame
        pixels = _screenshot(browser, frame)
        # A curve: pixels of a saturated colour, far from the white, grey or pale background.
        coloured = (pixels.max(axis=2) - pixels.min(axis=2)) > 80
        assert coloured.sum() > frame["width"] / 2, f"no curve drawn in {frame}"


def test_saturated_run_shades_its_flag_spans(browser: Any, folders: dict[str, Path]) -> None:
    folder = folders["saturated"]
    path = folder / "trajectory.csv"
    header = path.read_text(encoding="utf-8").split("\n", 1)[0].split(",")
    table = np.loadtxt(path, delimiter=",", skiprows=1)
    t_s, flags = table[:, 0], table[:, header.index("flags")].astype(np.uint32)
    marked = (flags & (1 << FLAG_BITS["saturated"])) != 0
    edges = np.flatnonzero(np.diff(np.concatenate([[0], marked.astype(int), [0]])))
    period_s = t_s[1] - t_s[0]
    spans = [
        (t_s[a] - period_s / 2, t_s[b - 1] + period_s / 2)
        for a, b in zip(edges[::2], edges[1::2], strict=True)
    ]
    assert len(spans) == 2, "φ_z passes the 0.9 rad stop once each way"
    _open(browser, folder)
    rows = browser.execute_script(
        "return [...document.querySelectorAll('tr.flag')].map(r => [r.dataset.flag, "
        "r.dataset.spans])"
    )
    assert ["saturated", "2"] in rows
    red = np.array([int(FLAG_COLOURS["saturated"][i : i + 2], 16) for i in (1, 3, 5)])
    shade = np.round(255 - FLAG_ALPHA * (255 - red))  # the fill blended onto the white frame
    for frame in browser.execute_script(_FRAMES):
        pixels = _screenshot(browser, frame)
        shaded = (np.abs(pixels - shade).max(axis=2) <= 6).mean(axis=0)  # per pixel column
        x_px = np.arange(pixels.shape[1]) + 0.5
        t_column = frame["start"] + x_px / pixels.shape[1] * (frame["end"] - frame["start"])
        px_s = (frame["end"] - frame["start"]) / pixels.shape[1]
        inside = np.zeros(t_column.size, dtype=bool)
        near = np.zeros(t_column.size, dtype=bool)
        for first, last in spans:
            inside |= (t_column > first + 2 * px_s) & (t_column < last - 2 * px_s)
            near |= (t_column > first - 2 * px_s) & (t_column < last + 2 * px_s)
        assert inside.sum() > 0.1 * inside.size
        # A vertical grid line crosses a shaded band in a column or two of other colour.
        assert np.mean(shaded[inside] > 0.5) > 0.97, f"flagged columns not shaded in {frame}"
        assert shaded[~near].max() < 0.05, f"an unflagged column is shaded in {frame}"


@pytest.mark.parametrize(("kind", "figures"), [("paper", 6), ("compare", 4)])
def test_without_javascript_every_figure_shows_its_image(
    browser_without_javascript: Any, folders: dict[str, Path], kind: str, figures: int
) -> None:
    browser = browser_without_javascript
    browser.get((folders[kind] / "report.html").as_uri())
    images = browser.find_elements("css selector", "div.figure img.fallback")
    assert len(images) == figures
    for image in images:
        assert image.get_property("naturalWidth") > 300
        assert image.size["width"] > 300
        assert image.size["height"] > 200
    text = browser.find_element("tag name", "body").text
    assert "Bokeh" not in text, "no script ran, so nothing of the library shows"
    for heading in ("Summary", "Assumptions", "Flags", "Tables", "Scenario"):
        assert heading in text


_TOOLTIP_TEXT = """
function visit(root, found) {
  for (const element of root.querySelectorAll('*')) {
    if (element.classList.contains('bk-Tooltip') && element.getBoundingClientRect().width > 0) {
      found.push(element);
    }
    if (element.shadowRoot) visit(element.shadowRoot, found);
  }
  return found;
}
function text(node) {
  let words = node.shadowRoot ? text(node.shadowRoot) : '';
  for (const child of node.childNodes) {
    if (child.nodeType === 3) words += child.textContent;
    else if (child.nodeType === 1 && child.tagName !== 'STYLE') words += ' ' + text(child);
  }
  return words;
}
return visit(document, []).map(text).join(' | ');
"""


def test_hover_shows_the_sample_under_the_pointer(browser: Any, folders: dict[str, Path]) -> None:
    """The pointer on the drawn a_x curve of the saturated run: the tooltip names the curve and
    gives the time and value of a sample of trajectory.csv near the pointer, to 9 digits."""
    from selenium.webdriver.common.actions.action_builder import ActionBuilder

    folder = folders["saturated"]
    table = np.loadtxt(folder / "trajectory.csv", delimiter=",", skiprows=1)
    variable, prefix, unit = CSV_GROUPS[0]
    a_x = table[:, CSV_COLUMNS.index(f"{prefix}_x_{unit}")]
    _open(browser, folder)
    frame = browser.execute_script(_FRAMES)[0]
    pixels = _screenshot(browser, frame)
    drawn = (pixels.max(axis=2) - pixels.min(axis=2)) > 80
    columns = np.flatnonzero(drawn.any(axis=0))
    column = int(columns[columns >= 0.7 * pixels.shape[1]][0])
    rows = np.flatnonzero(drawn[:, column])
    x, y = frame["x"] + column + 0.5, frame["y"] + rows[0] + 0.5
    browser.execute_script(f"window.scrollTo(0, {y - 300})")
    scrolled = browser.execute_script("return window.scrollY")
    action = ActionBuilder(browser)
    action.pointer_action.move_to_location(int(x), int(y - scrolled))  # type: ignore[no-untyped-call]
    action.perform()
    deadline = time.monotonic() + 10.0
    while "value:" not in (tip := browser.execute_script(_TOOLTIP_TEXT)):
        assert time.monotonic() < deadline, "no tooltip"
        time.sleep(0.05)
    assert f"{variable}[x]" in tip
    found = re.search(r"t, s:\s*(\S+)\s+value:\s*(\S+)", tip)
    assert found is not None, tip
    t_s, value = float(found.group(1)), float(found.group(2))
    pointer_s = frame["start"] + (column + 0.5) / pixels.shape[1] * (frame["end"] - frame["start"])
    assert abs(t_s - pointer_s) < 3 * (frame["end"] - frame["start"]) / pixels.shape[1]
    sample = int(np.argmin(np.abs(table[:, 0] - t_s)))
    assert abs(table[sample, 0] - t_s) < 1e-9
    assert value == pytest.approx(a_x[sample], rel=1e-8, abs=1e-12)
