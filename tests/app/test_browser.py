"""A real browser on the real server: Debian chromium driven by Playwright, ``streamlit run``.

Loads the Query page, changes the diameter and sees Vcr change, walks the three trust states
(FE advised with its Run-FE link, Answer, Unsupported without one), pins two queries, compares
them on the Compare page and downloads the answers (JSON with the provenance) and a chart
(PNG); screenshots of both pages. Skipped (with the reason) only when python ``playwright`` or
``/usr/bin/chromium`` is absent.
"""

from __future__ import annotations

import json
import os
import shutil
import sys
import time
from pathlib import Path

import pytest

from csrom.bench.browser import ARGS, CHROMIUM, have_browser, streamlit_server
from csrom.dashboard.ui import PNG_LABEL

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
RUN_FE_LINK = "Run FE now for this query"


@pytest.fixture
def server(store_template, tmp_path):
    why = have_browser()
    if why:
        pytest.skip(why)
    env = dict(os.environ, CSROM_DATA=str(store_template), CSROM_APP_RUNS=str(tmp_path / "runs"))
    env.pop("CSROM_MODELS", None)
    with streamlit_server(env, tmp_path / "streamlit.log") as url:
        yield url


def _keep(shot: Path) -> None:
    keep = os.environ.get("CSROM_SCREENSHOTS")
    if keep:
        Path(keep).mkdir(parents=True, exist_ok=True)
        shutil.copy(shot, Path(keep) / shot.name)


def _set(page, label: str, value: float) -> None:
    # the spin button itself: the charts label their marks "Diameter (um): ..." too
    box = page.get_by_role("spinbutton", name=label, exact=True)
    box.fill(f"{value:g}")
    box.press("Enter")


def _badge(page, title: str, timeout: float = 30_000) -> str:
    """Wait for the trust badge whose bold title is ``title``; returns its text."""
    alert = page.locator('[data-testid="stAlert"]').filter(has_text=f"{title}:").first
    alert.wait_for(timeout=timeout)
    return alert.inner_text()


def _link_count(page, text: str) -> int:
    return page.locator('[data-testid="stPageLink"]').filter(has_text=text).count()


def test_browser_query_states_pin_compare_export(server, tmp_path):
    from playwright.sync_api import sync_playwright

    with sync_playwright() as p:
        browser = p.chromium.launch(executable_path=CHROMIUM, args=ARGS)
        try:
            page = browser.new_page(viewport={"width": 1400, "height": 1000}, accept_downloads=True)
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
            # the default 650 m/s is near the stand-in Vcr (~660 m/s): the decision is in doubt
            assert "in doubt" in _badge(page, "FE advised")
            assert _link_count(page, RUN_FE_LINK) == 1
            _set(page, "Diameter (um)", 60.0)
            page.wait_for_function(VCR_TEXT_CHANGED, arg=before, timeout=30_000)
            after = vcr.inner_text()
            assert after != before and after.endswith("m/s"), page.inner_text("body")[:2000]
            _badge(page, "Answer")
            assert _link_count(page, RUN_FE_LINK) == 0
            # pin two queries
            page.get_by_role("button", name="Pin this query").click()
            page.get_by_text("Pinned as P1").wait_for(timeout=30_000)
            _set(page, "Diameter (um)", 30.0)
            page.wait_for_function(VCR_TEXT_CHANGED, arg=after, timeout=30_000)
            page.get_by_role("button", name="Pin this query (1 of 4 pinned)").click()
            page.get_by_text("Pinned as P2").wait_for(timeout=30_000)
            # an oxide shell: unsupported, no Run-FE link, text instead of charts
            _set(page, "Oxide shell thickness (um)", 0.5)
            assert "oxide shell of 0.5 um is not simulated" in _badge(page, "Unsupported")
            page.get_by_text("No Vcr curve: fe_core cannot simulate").wait_for(timeout=30_000)
            assert _link_count(page, RUN_FE_LINK) == 0
            page.wait_for_timeout(1000)
            shot = tmp_path / "query_page.png"
            page.screenshot(path=str(shot), full_page=True)
            assert shot.stat().st_size > 10_000
            _keep(shot)
            # compare the pinned queries (same session: the page link, not a new goto)
            page.locator('[data-testid="stPageLink"]').filter(
                has_text="Compare the pinned queries"
            ).click()
            page.get_by_text("Compare pinned queries").first.wait_for(timeout=30_000)
            charts = page.locator('[data-testid="stVegaLiteChart"]')
            charts.nth(2).wait_for(timeout=30_000)
            assert charts.count() == 3
            with page.expect_download(timeout=30_000) as dl:
                page.get_by_role("button", name="Download JSON").click()
            got = json.loads(Path(dl.value.path()).read_text())
            assert [a["pin"] for a in got["answers"]] == ["P1", "P2"]
            assert len(got["provenance"]["model_hash"]) == 64
            assert got["provenance"]["physics_version"]
            assert got["answers"][0]["answer"]["trust"] == "answer"
            with page.expect_download(timeout=60_000) as dl:
                page.get_by_role("button", name=PNG_LABEL, exact=True).first.click()
            assert Path(dl.value.path()).read_bytes()[:4] == b"\x89PNG"
            page.wait_for_timeout(1000)
            shot2 = tmp_path / "compare_page.png"
            page.screenshot(path=str(shot2), full_page=True)
            _keep(shot2)
            print(
                f"page ready in {ready_s:.1f} s; Vcr {before} -> {after}; {shot}, {shot2}",
                file=sys.stderr,
            )
        finally:
            browser.close()


def test_bench_browser_rejects_bad_repeats():
    from csrom.bench.browser import bench_browser
    from fe_core.errors import InputError

    with pytest.raises(InputError, match="repeats"):
        bench_browser(repeats=0)


def test_bench_browser_times_input_to_metrics(store_template):
    """``csrom bench browser`` on the test store, two input changes (the figure itself is
    measured by the command, not asserted here: the machine may be loaded)."""
    why = have_browser()
    if why:
        pytest.skip(why)
    from csrom.bench.browser import GOAL_MS, bench_browser

    out = bench_browser(data=store_template, repeats=2)
    ms = out["input_to_metrics_ms"]
    assert len(ms["samples"]) == 2 and 0 < ms["min"] <= ms["median"] <= ms["max"]
    assert out["goal_ms"] == GOAL_MS and out["meets_goal"] == (ms["median"] <= GOAL_MS)
    assert out["cores"] >= 1 and out["page_ready_s"] > 0 and len(out["load_average"]) == 2
    assert out["models"] == str(store_template / "models")
    json.dumps(out)
