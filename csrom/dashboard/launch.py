"""``csrom app``: start the dashboard (``streamlit run app/Home.py``) as a subprocess."""

from __future__ import annotations

import argparse
import subprocess
import sys
from pathlib import Path

from csrom.dashboard.config import REPO

ENTRY = REPO / "app" / "Home.py"


def command(port: int = 8501, headless: bool | None = None, address: str | None = None) -> list:
    """The ``streamlit run`` command line.

    Parameters
    ----------
    port : int
        Server port.
    headless : bool or None
        No browser is opened and no prompt asked; None: headless when stdin is not a terminal.
    address : str, optional
        Bind address (Streamlit's default: all interfaces).
    """
    if headless is None:
        headless = not sys.stdin.isatty()
    cmd = [
        sys.executable,
        "-m",
        "streamlit",
        "run",
        str(ENTRY),
        "--server.port",
        str(int(port)),
        "--server.headless",
        "true" if headless else "false",
        "--browser.gatherUsageStats",
        "false",
        "--global.developmentMode",
        "false",
        "--client.toolbarMode",
        "minimal",
    ]
    if address:
        cmd += ["--server.address", address]
    return cmd


def run_app(port: int = 8501, headless: bool | None = None, address: str | None = None) -> int:
    """Run the dashboard until it stops (Ctrl-C); returns Streamlit's exit code."""
    if not isinstance(port, int) or isinstance(port, bool) or not 1 <= port <= 65535:
        print(f"csrom: error: --port {port!r} is not allowed: an integer in [1, 65535]")
        return 2
    if not Path(ENTRY).is_file():  # pragma: no cover - broken install
        print(f"csrom: error: the dashboard entry {ENTRY} is missing", file=sys.stderr)
        return 2
    print(f"csrom dashboard on http://localhost:{port}", flush=True)
    try:
        return subprocess.call(command(port, headless, address))
    except KeyboardInterrupt:
        return 0


def main(argv: list[str] | None = None) -> int:
    """``python -m csrom.dashboard.launch [--port PORT] [--headless]``."""
    p = argparse.ArgumentParser(prog="csrom app", description="start the csrom dashboard")
    p.add_argument("--port", type=int, default=8501, help="server port (default 8501)")
    p.add_argument("--headless", action="store_true", default=None, help="never open a browser")
    p.add_argument("--address", default=None, help="bind address (default all interfaces)")
    a = p.parse_args(argv)
    return run_app(a.port, a.headless, a.address)


if __name__ == "__main__":
    sys.exit(main())
