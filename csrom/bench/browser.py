"""``csrom bench browser``: time from an input change to the updated metrics in a real browser.

Starts the dashboard (``streamlit run``, the command of ``csrom app``) on a free loopback port,
drives Debian's ``chromium`` with Playwright, and measures in the page's own clock
(``performance.now()``): from the Enter key that commits a new diameter to the moment both the
Vcr and the v/Vcr metrics show new values (a ``MutationObserver``). The diameter alternates
between two values, so every change is a real one. One JSON object:

- ``input_to_metrics_ms``: ``median``, ``p90``, ``min``, ``max`` and the ``samples``;
- ``goal_ms`` (200) and ``meets_goal`` (median within it);
- ``page_ready_s``: ``goto`` to the first Vcr metric (server warm-up included);
- ``cores``, ``load_average`` (1-minute, before and after: other work on the machine slows
  the browser and the server alike), ``data`` and ``models`` (what the app served),
  ``repeats``.

Needs python ``playwright`` and ``/usr/bin/chromium`` (``apt-get install chromium``); traffic
goes to 127.0.0.1 only, the loop is bounded by ``repeats`` and ``timeout_s``.
"""

from __future__ import annotations

import argparse
import contextlib
import json
import os
import shutil
import socket
import subprocess
import sys
import tempfile
import time
import urllib.request
from pathlib import Path

from fe_core.errors import InputError

CHROMIUM = "/usr/bin/chromium"
#: chromium flags for a headless run in a container
ARGS = [
    "--headless",
    "--no-sandbox",
    "--disable-gpu",
    "--disable-background-networking",
    "--disable-component-update",
    "--disable-sync",
]
REPO = Path(__file__).resolve().parents[2]
GOAL_MS = 200.0

#: body of a function returning the metric values by label (the page's metrics need not arrive
#: in screen order)
_READ = """
  const out = {};
  for (const m of document.querySelectorAll('[data-testid="stMetric"]')) {
    const v = m.querySelector('[data-testid="stMetricValue"]');
    const l = m.querySelector('[data-testid="stMetricLabel"]');
    if (v && l) out[l.innerText.trim()] = v.innerText.trim();
  }
  return out;
"""
METRICS_JS = "() => {" + _READ + "}"
#: arm the clock: t0 at the Enter key, t1 when every watched metric differs from ``before``
ARM_JS = (
    """([before, labels]) => {
  window.__csrom_t0 = null; window.__csrom_t1 = null;
  const read = () => {"""
    + _READ
    + """};
  const onKey = e => { if (e.key === 'Enter' && window.__csrom_t0 === null)
    window.__csrom_t0 = performance.now(); };
  document.addEventListener('keydown', onKey, true);
  const obs = new MutationObserver(() => {
    if (window.__csrom_t0 === null) return;
    const now = read();
    if (labels.every(k => now[k] !== undefined && now[k] !== before[k])) {
      window.__csrom_t1 = performance.now();
      obs.disconnect();
      document.removeEventListener('keydown', onKey, true);
    }
  });
  obs.observe(document.body, {subtree: true, childList: true, characterData: true});
}"""
)
WATCHED = ("Critical velocity Vcr", "v / Vcr")


def free_port() -> int:
    """A free TCP port on 127.0.0.1."""
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def have_browser() -> str | None:
    """Why the browser cannot run here (None: it can)."""
    try:
        import playwright.sync_api  # noqa: F401
    except ImportError:
        return "python playwright is not installed"
    if not (Path(CHROMIUM).is_file() or shutil.which("chromium")):
        return f"{CHROMIUM} is not installed (apt-get install -y chromium)"
    return None


@contextlib.contextmanager
def streamlit_server(env: dict, log_path: Path, start_timeout_s: float = 60.0):
    """Run the dashboard on a free loopback port with ``env``; yields its URL.

    The server is the command of ``csrom app`` (``csrom.dashboard.launch.command``); it is
    terminated (then killed) on exit. Raises ``RuntimeError`` with its log when it does not
    answer ``/_stcore/health`` within ``start_timeout_s``.
    """
    from csrom.dashboard.launch import command

    port = free_port()
    env = dict(env)
    env["PYTHONPATH"] = str(REPO) + os.pathsep + env.get("PYTHONPATH", "")
    cmd = command(port, headless=True, address="127.0.0.1")
    url = f"http://127.0.0.1:{port}"
    with open(log_path, "wb") as log:
        proc = subprocess.Popen(cmd, env=env, stdout=log, stderr=subprocess.STDOUT, cwd=REPO)
        try:
            t0 = time.perf_counter()
            while True:
                try:
                    with urllib.request.urlopen(url + "/_stcore/health", timeout=2) as r:
                        if r.status == 200:
                            break
                except OSError:
                    pass
                if proc.poll() is not None or time.perf_counter() - t0 > start_timeout_s:
                    raise RuntimeError("streamlit did not start: " + Path(log_path).read_text())
                time.sleep(0.3)
            yield url
        finally:
            proc.terminate()
            try:
                proc.wait(10)
            except subprocess.TimeoutExpired:
                proc.kill()
                proc.wait(10)


def _percentile(xs: list[float], q: float) -> float:
    s = sorted(xs)
    k = min(len(s) - 1, max(0, round(q * (len(s) - 1))))
    return s[k]


def measure(page, repeats: int, timeout_s: float, values=(60.0, 40.0)) -> list[float]:
    """Milliseconds from Enter to the updated metrics, ``repeats`` times (page already loaded)."""
    box = page.get_by_role("spinbutton", name="Diameter (um)", exact=True)
    samples = []
    for i in range(repeats):
        before = page.evaluate(METRICS_JS)
        box.fill(f"{values[i % len(values)]:g}")
        page.evaluate(ARM_JS, [before, list(WATCHED)])
        box.press("Enter")
        page.wait_for_function("window.__csrom_t1 !== null", timeout=timeout_s * 1e3)
        t0, t1 = page.evaluate("[window.__csrom_t0, window.__csrom_t1]")
        samples.append(round(t1 - t0, 1))
        page.wait_for_timeout(300)  # let the rest of the script run finish (charts)
    return samples


def bench_browser(data: str | Path | None = None, repeats: int = 10, timeout_s: float = 60.0):
    """Run the benchmark (module docstring) and return its JSON-ready dict."""
    if not isinstance(repeats, int) or isinstance(repeats, bool) or not 1 <= repeats <= 200:
        raise InputError("csrom bench browser", "repeats", repeats, "an integer in [1, 200]")
    why = have_browser()
    if why:
        raise InputError("csrom bench browser", "browser", "missing", why)
    from playwright.sync_api import sync_playwright

    from csrom.dashboard import config

    root = Path(data) if data is not None else config.data_root()
    load_before = os.getloadavg()[0]
    with tempfile.TemporaryDirectory(prefix="csrom-bench-browser-") as tmp:
        env = dict(os.environ, CSROM_DATA=str(root), CSROM_APP_RUNS=str(Path(tmp) / "runs"))
        if data is not None:
            env.pop("CSROM_MODELS", None)  # the models of the store given
        with streamlit_server(env, Path(tmp) / "streamlit.log") as url, sync_playwright() as p:
            browser = p.chromium.launch(executable_path=CHROMIUM, args=ARGS)
            try:
                page = browser.new_page(viewport={"width": 1400, "height": 1000})
                t0 = time.perf_counter()
                page.goto(url, timeout=timeout_s * 1e3)
                page.locator('[data-testid="stMetric"]').filter(
                    has_text="Critical velocity Vcr"
                ).locator('[data-testid="stMetricValue"]').wait_for(timeout=timeout_s * 1e3)
                ready = time.perf_counter() - t0
                page.wait_for_timeout(1000)
                samples = measure(page, repeats, timeout_s)
            finally:
                browser.close()
    med = _percentile(samples, 0.5)
    return {
        "input_to_metrics_ms": {
            "median": med,
            "p90": _percentile(samples, 0.9),
            "min": min(samples),
            "max": max(samples),
            "samples": samples,
        },
        "goal_ms": GOAL_MS,
        "meets_goal": med <= GOAL_MS,
        "page_ready_s": round(ready, 2),
        "cores": os.cpu_count(),
        "load_average": [round(load_before, 2), round(os.getloadavg()[0], 2)],
        "data": str(root),
        "models": str(root / "models") if data is not None else str(config.models_dir()),
        "repeats": repeats,
    }


def main(argv: list[str] | None = None) -> int:
    """``python -m csrom.bench.browser [--data DIR] [--repeats N]``: print the JSON."""
    ap = argparse.ArgumentParser(prog="csrom bench browser", description=__doc__.split("\n")[0])
    ap.add_argument("--data", default=None, help="training store (default: the app's)")
    ap.add_argument("--repeats", type=int, default=10, help="input changes timed (default 10)")
    ap.add_argument("--json", action="store_true", help="print one JSON object (the default)")
    args = ap.parse_args(argv)
    try:
        out = bench_browser(data=args.data, repeats=args.repeats)
    except InputError as exc:
        print(f"csrom: error: {exc}", file=sys.stderr)
        return 2
    print(json.dumps(out, indent=2))
    return 0


if __name__ == "__main__":  # pragma: no cover
    raise SystemExit(main())
