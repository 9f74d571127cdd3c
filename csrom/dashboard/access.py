"""Who may do what in the dashboard: local or remote serving, the FE token, the queue bounds.

Rules (docs/app.md, "Safety"):

* served on a loopback address (``csrom app`` binds ``localhost`` unless ``--address``): FE
  jobs can be started and cancelled by whoever reaches the page (that is, this machine's
  users), within the queue bounds;
* served beyond loopback (``--address 0.0.0.0``, a host name, or ``streamlit run`` without an
  address, which binds every interface): starting or cancelling an FE job needs the token
  (``csrom app --fe-token`` or ``$CSROM_FE_TOKEN``), compared in constant time
  (``hmac.compare_digest``); with no token configured FE is disabled. Every other page only
  reads (the stores, the models, the job folders);
* the queue: at most ``MAX_ACTIVE_PER_USER`` active (queued, running, refitting) jobs per user
  and ``MAX_ACTIVE_TOTAL`` in all, checked by ``jobs.submit`` under a lock.

User identity: the client's address as Streamlit reports it (``st.context.ip_address``; None on
localhost, then ``LOCAL_USER``). An address rather than the browser session, because a new tab
is a new session: a bound per session bounds tabs, a bound per address needs another machine.
Behind a reverse proxy every visitor has the proxy's address and the per-user bound acts as a
second total bound (safe, not fair). Streamlit warns that the address can be spoofed: the
per-user bound is fairness, the total bound and the token are the protection. Job folders keep
``user_key(address)`` (a hash), not the address.

The bind address reaches the Streamlit process in ``$CSROM_APP_ADDRESS`` and the token in
``$CSROM_FE_TOKEN`` (``csrom.dashboard.launch``), never on a command line.
"""

from __future__ import annotations

import hashlib
import hmac
import ipaddress
import os
from dataclasses import dataclass

from fe_core.errors import InputError

ADDRESS_ENV = "CSROM_APP_ADDRESS"
TOKEN_ENV = "CSROM_FE_TOKEN"
#: active FE jobs (queued, running, refitting) allowed per user and in total
MAX_ACTIVE_PER_USER = 2
MAX_ACTIVE_TOTAL = 6
#: the identity of a client Streamlit gives no address for (one on this machine)
LOCAL_USER = "localhost"
MIN_TOKEN_LENGTH = 8
ENABLE_HINT = (
    "start the app with `csrom app --address ADDRESS --fe-token TOKEN` (or set "
    f"${TOKEN_ENV}), or serve it on localhost"
)


def is_loopback(address: str | None) -> bool:
    """Whether a bind address only accepts connections from this machine.

    ``localhost`` and loopback IPs (127.0.0.0/8, ::1) are; None (Streamlit's default: every
    interface), ``0.0.0.0``, ``::`` and any other host name are not.
    """
    if not address:
        return False
    name = address.strip().strip("[]").lower()
    if name == "localhost":
        return True
    try:
        return ipaddress.ip_address(name).is_loopback
    except ValueError:
        return False


def served_address(option: str | None = None) -> str | None:
    """The app's bind address: ``$CSROM_APP_ADDRESS`` (set by ``csrom app``), else ``option``
    (Streamlit's ``server.address``), else None (every interface)."""
    return os.environ.get(ADDRESS_ENV) or option or None


def configured_token() -> str | None:
    """The FE token of this app (``$CSROM_FE_TOKEN``), None when there is none."""
    return os.environ.get(TOKEN_ENV) or None


def check_token(token: str | None, field: str = "--fe-token") -> str | None:
    """A valid FE token or None; the error never repeats the token itself.

    Raises
    ------
    InputError
        Shorter than ``MIN_TOKEN_LENGTH`` characters or containing white space.
    """
    if token is None:
        return None
    if (
        not isinstance(token, str)
        or len(token) < MIN_TOKEN_LENGTH
        or token != "".join(token.split())
    ):
        shown = f"<hidden, {len(token)} characters>" if isinstance(token, str) else token
        raise InputError(
            "csrom app",
            field,
            shown,
            f"a token of at least {MIN_TOKEN_LENGTH} characters without white space",
        )
    return token


def token_matches(given: str | None, expected: str | None) -> bool:
    """Whether ``given`` is the configured token (constant-time comparison)."""
    if not given or not expected:
        return False
    return hmac.compare_digest(given.encode(), expected.encode())


def user_key(address: str | None) -> str:
    """The identity kept in job folders: a hash of the client address (``LOCAL_USER`` when
    Streamlit gives none)."""
    name = address or LOCAL_USER
    return hashlib.sha256(f"csrom-app-user:{name}".encode()).hexdigest()[:16]


@dataclass(frozen=True)
class FeAccess:
    """What the Run FE page may do for this visitor.

    Attributes
    ----------
    remote : bool
        Served beyond loopback.
    enabled : bool
        FE can be started at all (local, or remote with a token configured).
    needs_token : bool
        The visitor must give the token (remote with a token configured).
    reason : str
        Why FE is disabled, or what the token is for ("" when local).
    """

    remote: bool
    enabled: bool
    needs_token: bool
    reason: str

    def allows(self, given: str | None, expected: str | None) -> bool:
        """Whether starting or cancelling FE is allowed with the ``given`` token."""
        if not self.enabled:
            return False
        return token_matches(given, expected) if self.needs_token else True


def fe_access(address: str | None, token: str | None) -> FeAccess:
    """The FE rule for an app bound to ``address`` with the configured ``token``."""
    if is_loopback(address):
        return FeAccess(False, True, False, "")
    where = address or "every interface"
    if not token:
        return FeAccess(
            True,
            False,
            False,
            f"This app is served beyond localhost ({where}) without an FE token, so FE runs "
            f"are disabled and every page is read-only. To enable them, {ENABLE_HINT}.",
        )
    return FeAccess(
        True,
        True,
        True,
        f"This app is served beyond localhost ({where}): starting or cancelling an FE run "
        "needs the FE token.",
    )


def queue_refusal(active: list[dict], user: str) -> str | None:
    """Why a new job of ``user`` (a ``user_key``) is refused, or None when it may start.

    ``active``: ``jobs.active_jobs`` (their ``job["user"]``).
    """
    mine = sum(1 for j in active if (j.get("job") or {}).get("user") == user)
    if mine >= MAX_ACTIVE_PER_USER:
        return (
            f"you have {mine} FE jobs queued or running (at most {MAX_ACTIVE_PER_USER} per "
            "user): wait for one to finish or cancel it"
        )
    if len(active) >= MAX_ACTIVE_TOTAL:
        return (
            f"{len(active)} FE jobs are queued or running (at most {MAX_ACTIVE_TOTAL} in all): "
            "wait for one to finish"
        )
    return None
