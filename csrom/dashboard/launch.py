"""``csrom app``: start the dashboard (``streamlit run app/Home.py``) as a subprocess.

Safe by default: the server binds ``localhost`` unless ``--address`` says otherwise. The bind
address and the FE token reach the Streamlit process as environment variables
(``$CSROM_APP_ADDRESS``, ``$CSROM_FE_TOKEN``; ``csrom.dashboard.access``), never on its command
line, where every user of the machine could read them.
"""

from __future__ import annotations

import argparse
import os
import subprocess
import sys
from pathlib import Path

from csrom.dashboard import access
from csrom.dashboard.config import REPO
from fe_core.errors import InputError

ENTRY = REPO / "app" / "Home.py"
DEFAULT_ADDRESS = "localhost"


def command(
    port: int = 8501, headless: bool | None = None, address: str | None = DEFAULT_ADDRESS
) -> list:
    """The ``streamlit run`` command line.

    Parameters
    ----------
    port : int
        Server port.
    headless : bool or None
        No browser is opened and no prompt asked; None: headless when stdin is not a terminal.
    address : str, optional
        Bind address (default ``localhost``; None: Streamlit's default, every interface).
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


def app_env(address: str | None, fe_token: str | None, base: dict | None = None) -> dict:
    """The Streamlit process's environment: ``base`` (default ``os.environ``) with the bind
    address and, when given, the FE token (a token already in ``base`` is kept otherwise)."""
    env = dict(os.environ if base is None else base)
    env.pop(access.ADDRESS_ENV, None)
    if address:
        env[access.ADDRESS_ENV] = address
    if fe_token:
        env[access.TOKEN_ENV] = fe_token
    return env


def check_address(address: str | None) -> str:
    """A bind address: a non-empty host name or IP without white space."""
    if not isinstance(address, str) or not address.strip() or " " in address.strip():
        raise InputError(
            "csrom app",
            "--address",
            address,
            "a host name or IP address to bind (localhost, 127.0.0.1, 0.0.0.0, ...)",
        )
    return address.strip()


def run_app(
    port: int = 8501,
    headless: bool | None = None,
    address: str | None = DEFAULT_ADDRESS,
    fe_token: str | None = None,
) -> int:
    """Run the dashboard until it stops (Ctrl-C); returns Streamlit's exit code.

    Parameters
    ----------
    port : int
        Server port, [1, 65535].
    headless : bool or None
        As ``command``.
    address : str
        Bind address (default ``localhost``). Beyond loopback, FE runs need the token.
    fe_token : str, optional
        The FE token (default ``$CSROM_FE_TOKEN``): at least 8 characters, no white space.
    """
    if not isinstance(port, int) or isinstance(port, bool) or not 1 <= port <= 65535:
        print(f"csrom: error: --port {port!r} is not allowed: an integer in [1, 65535]")
        return 2
    try:
        address = check_address(address)
        token = access.check_token(fe_token) or access.check_token(
            access.configured_token(), field=f"${access.TOKEN_ENV}"
        )
    except InputError as exc:
        print(f"csrom: error: {exc}", file=sys.stderr)
        return 2
    if not Path(ENTRY).is_file():  # pragma: no cover - broken install
        print(f"csrom: error: the dashboard entry {ENTRY} is missing", file=sys.stderr)
        return 2
    print(f"csrom dashboard on http://{address}:{port}", flush=True)
    rule = access.fe_access(address, token)
    if rule.remote:
        print(
            "csrom: served beyond localhost: "
            + ("FE runs need the FE token." if rule.enabled else rule.reason),
            flush=True,
        )
    try:
        return subprocess.call(command(port, headless, address), env=app_env(address, token))
    except KeyboardInterrupt:
        return 0


def add_arguments(p: argparse.ArgumentParser) -> None:
    """``--port``, ``--headless``, ``--address``, ``--fe-token`` (``csrom app`` and this
    module's ``main``)."""
    p.add_argument("--port", type=int, default=8501, help="server port (default 8501)")
    p.add_argument(
        "--headless",
        action="store_true",
        default=None,
        help="do not open a browser (default: headless when not run from a terminal)",
    )
    p.add_argument(
        "--address",
        default=DEFAULT_ADDRESS,
        help="bind address (default localhost; e.g. 0.0.0.0 serves the network, and then FE "
        "runs need --fe-token)",
    )
    p.add_argument(
        "--fe-token",
        default=None,
        help=f"token that unlocks FE runs when served beyond localhost (default "
        f"${access.TOKEN_ENV}; the variable keeps it out of the process list)",
    )


def main(argv: list[str] | None = None) -> int:
    """``python -m csrom.dashboard.launch [--port PORT] [--headless] [--address A]
    [--fe-token T]``."""
    p = argparse.ArgumentParser(prog="csrom app", description="start the csrom dashboard")
    add_arguments(p)
    a = p.parse_args(argv)
    return run_app(a.port, a.headless, a.address, a.fe_token)


if __name__ == "__main__":
    sys.exit(main())
