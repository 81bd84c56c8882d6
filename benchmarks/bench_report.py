"""Size of the paper run's ``report.html``, the time to write it, and the time it takes to open in
headless chromium (issue 17's targets: under 5 MB, opens in under 2 s).

Usage: ``python benchmarks/bench_report.py [--repeat N]``. Runs ``strapdown run paper`` (60 s at
1 kHz) once into a temporary folder, then writes the report N times in this process
(:func:`strapdown.report.write_report`, reading ``trajectory.nc``) and opens it N times in a fresh
chromium page. "Opens" is the time from the start of navigation until the last plot is drawn
(Bokeh's document is idle), as the page's own ``performance.now()`` counts it, and the part of it
the page's main thread was busy (the DevTools ``TaskDuration`` metric), which a loaded host
inflates less than the wall time. Prints a Markdown
table of the median and the best, as ``docs/benchmarks.md`` records it.
"""

from __future__ import annotations

import argparse
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

_IDLE = "return !!(window.Bokeh && Bokeh.documents.length && Bokeh.documents[0].is_idle)"
_SIZE_TARGET_B = 5 * 1024 * 1024
_OPEN_TARGET_S = 2.0


def _open_seconds(page: Path) -> tuple[float, float]:
    from selenium import webdriver
    from selenium.webdriver.chrome.service import Service

    options = webdriver.ChromeOptions()
    options.binary_location = shutil.which("chromium") or "chromium"
    for argument in ("--headless=new", "--no-sandbox", "--disable-gpu", "--window-size=1300,2000"):
        options.add_argument(argument)
    driver = webdriver.Chrome(options=options, service=Service(shutil.which("chromedriver")))
    try:
        driver.execute_cdp_cmd("Performance.enable", {})
        driver.get(page.as_uri())
        deadline = time.monotonic() + 60.0
        while not driver.execute_script(_IDLE):
            if time.monotonic() > deadline:
                raise RuntimeError("the report did not finish rendering in 60 s")
            time.sleep(0.01)
        # The idle moment is noted by polling; Bokeh logs its own, which is at most this late.
        seconds: float = driver.execute_script("return performance.now() / 1000")
        metrics = driver.execute_cdp_cmd("Performance.getMetrics", {})["metrics"]
        busy_s = sum(m["value"] for m in metrics if m["name"] == "TaskDuration")
        return seconds, busy_s
    finally:
        driver.quit()


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=5)
    repeat = parser.parse_args().repeat
    from strapdown import report

    with tempfile.TemporaryDirectory() as temporary:
        folder = Path(temporary) / "paper"
        subprocess.run(
            [sys.executable, "-m", "strapdown", "run", "paper", "-o", str(folder), "-q"],
            check=True,
        )
        write_s = []
        for _ in range(repeat):
            start = time.perf_counter()
            page = report.write_report(folder)
            write_s.append(time.perf_counter() - start)
        opened = [_open_seconds(page) for _ in range(repeat)]
        open_s = [wall for wall, _ in opened]
        busy_s = [busy for _, busy in opened]
        size_b = page.stat().st_size
    print("| measure | median | best | target |")
    print("|---|---|---|---|")
    print(f"| size of report.html | {size_b / 1e6:.2f} MB | | < {_SIZE_TARGET_B / 1e6:.2f} MB |")
    print(
        f"| write (in-process, from trajectory.nc) | {statistics.median(write_s):.2f} s "
        f"| {min(write_s):.2f} s | |"
    )
    print(
        f"| open in headless chromium, until drawn | {statistics.median(open_s):.2f} s "
        f"| {min(open_s):.2f} s | < {_OPEN_TARGET_S:g} s |"
    )
    print(
        f"| of which the page's main thread busy (CDP TaskDuration) "
        f"| {statistics.median(busy_s):.2f} s | {min(busy_s):.2f} s | |"
    )


if __name__ == "__main__":
    main()
