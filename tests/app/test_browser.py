"""A real browser on the real server: Debian chromium driven by Playwright, ``streamlit run``.

Loads the Query page, changes the diameter, waits for Vcr to change, saves a screenshot.
Skipped (with the reason) only when python ``playwright`` or ``/usr/bin/chromium`` is absent.
"""

from __future__ import annotations

import os
import shutil
import socket
import subprocess
import sys
import time
import urllib.request
from pathlib import Path

import pytest

from csrom.dashboard.launch import command

CHROMIUM = "/usr/bin/chromium"
ARGS = [
    "--headless",
    "--no-sandbox",
    "--disable-gpu",
    "--disable-background-networking",
    "--disable-component-update",
    "--disable-sync",
]
REPO = Path(__file__).parents[2]
# true once the Vcr metric shows a value other than ``b`` (found by label, as in the test)
VCR_TEXT_CHANGED = """b => {
  for (const m of document.querySelectorAll('[data-testid="stMetric"]')) {
    if (m.innerText.includes("Critical velocity Vcr")) {
      const v = m.querySelector('[data-testid="stMetricValue"]');
      return v !== null && v.innerText !== b && v.innerText.endsWith("m/s");
    }
  }
  return false;
}"""


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


@pytest.fixture
def server(store_template, tmp_path):
    pytest.importorskip("playwright.sync_api", reason="python playwright is not installed")
    if not (Path(CHROMIUM).is_file() or shutil.which("chromium")):
        pytest.skip(f"{CHROMIUM} is not installed (apt-get install -y chromium)")
    port = _free_port()
    env = dict(os.environ, CSROM_DATA=str(store_template), CSROM_APP_RUNS=str(tmp_path / "runs"))
    env["PYTHONPATH"] = str(REPO) + os.pathsep + env.get("PYTHONPATH", "")
    cmd = command(port, headless=True, address="127.0.0.1")
    log = open(tmp_path / "streamlit.log", "wb")
    proc = subprocess.Popen(cmd, env=env, stdout=log, stderr=subprocess.STDOUT, cwd=REPO)
    url = f"http://127.0.0.1:{port}"
    try:
        t0 = time.perf_counter()
        while True:
            try:
                with urllib.request.urlopen(url + "/_stcore/health", timeout=2) as r:
                    if r.status == 200:
                        break
            except OSError:
                pass
            if proc.poll() is not None or time.perf_counter() - t0 > 45:
                pytest.fail("streamlit did not start: " + (tmp_path / "streamlit.log").read_text())
            time.sleep(0.3)
        yield url
    finally:
        proc.terminate()
        try:
            proc.wait(10)
        except subprocess.TimeoutExpired:
            proc.kill()
        log.close()


def test_browser_diameter_changes_vcr(server, tmp_path):
    from playwright.sync_api import sync_playwright

    with sync_playwright() as p:
        browser = p.chromium.launch(executable_path=CHROMIUM, args=ARGS)
        try:
            page = browser.new_page(viewport={"width": 1400, "height": 1000})
            t0 = time.perf_counter()
            page.goto(server, timeout=60_000)
            # the Vcr metric by its label: the page's metrics need not arrive in screen order
            vcr = (
                page.locator('[data-testid="stMetric"]')
                .filter(has_text="Critical velocity Vcr")
                .locator('[data-testid="stMetricValue"]')
            )
            vcr.wait_for(timeout=60_000)
            ready_s = time.perf_counter() - t0
            before = vcr.inner_text()
            assert before.endswith("m/s"), page.inner_text("body")[:2000]
            # the spin button itself: the charts label their marks "diameter (um): ..." too
            box = page.get_by_role("spinbutton", name="Diameter (um)", exact=True)
            box.fill("60")
            box.press("Enter")
            page.wait_for_function(
                VCR_TEXT_CHANGED,
                arg=before,
                timeout=30_000,
            )
            after = vcr.inner_text()
            assert after != before and after.endswith("m/s"), page.inner_text("body")[:2000]
            page.wait_for_timeout(1500)  # let the charts draw for the picture
            shot = tmp_path / "query_page.png"
            page.screenshot(path=str(shot), full_page=True)
            assert shot.stat().st_size > 10_000
            keep = os.environ.get("CSROM_SCREENSHOTS")
            if keep:
                Path(keep).mkdir(parents=True, exist_ok=True)
                shutil.copy(shot, Path(keep) / shot.name)
            print(
                f"page ready in {ready_s:.1f} s; Vcr {before} -> {after}; {shot}", file=sys.stderr
            )
        finally:
            browser.close()
