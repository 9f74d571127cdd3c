"""Critical-velocity search: the published sweep and a faster bracket-and-bisect on the same grid.

Both search the velocity grid ``v_k = start + k step`` ([CSF] section 4: start 300 m/s, step
25 m/s) and report the first grid velocity at which the particle bonds.

* ``sweep``: evaluate ``start, start + step, ...`` until the particle bonds (the source's
  procedure; ``(Vcr - start) / step + 1`` evaluations).
* ``bisect``: evaluate ``start`` (must rebound), then a guess ``hint`` (default
  ``start + BRACKET step`` = 400 m/s), stepping upwards by ``BRACKET step`` (100 m/s) until it
  bonds; then bisect the grid
  interval until the bracket is one step wide. The result is confirmed by the bracket itself:
  the grid velocity one step below Vcr was run and rebounded, Vcr was run and bonded. It assumes
  a single rebound-to-bond transition inside the bracket (true below the deposition window's
  upper limit); when a sweep and a bisection disagree, the sweep is the reference.

Each evaluation is a full two-analysis bonding simulation, so the search is a plain loop over a
user-supplied ``evaluate(velocity) -> dict`` with at least ``bonded`` (bool).
"""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import dataclass, field

from fe_core.errors import InputError, SimulationFailed

START = 300.0
STEP = 25.0
V_MAX = 1500.0
#: grid steps between the upward bracket probes of the bisection (4 x 25 = 100 m/s)
BRACKET = 4


@dataclass
class VcrSearch:
    """Result of a critical-velocity search.

    Attributes
    ----------
    vcr_m_s : float or None
        First grid velocity at which the particle bonds (None: no bonding up to ``v_max``).
    resolution_m_s : float
        Grid step.
    mode : str
        ``"sweep"`` or ``"bisect"``.
    runs : list of dict
        Every evaluation in order (velocity and the evaluator's outcome).
    window_upper_m_s : float or None
        First grid velocity above Vcr at which bonding is lost again, when asked for.
    wall_s : float
        Wall time of the search (s).
    """

    vcr_m_s: float | None
    resolution_m_s: float
    mode: str
    runs: list = field(default_factory=list)
    window_upper_m_s: float | None = None
    wall_s: float = 0.0
    message: str = ""

    def as_dict(self) -> dict:
        return {
            "vcr_m_s": self.vcr_m_s,
            "resolution_m_s": self.resolution_m_s,
            "mode": self.mode,
            "window_upper_m_s": self.window_upper_m_s,
            "runs": self.runs,
            "n_velocities": len(self.runs),
            "wall_s": round(self.wall_s, 2),
            "message": self.message,
        }


def _validate(mode: str, start: float, step: float, v_max: float) -> None:
    if mode not in ("sweep", "bisect"):
        raise InputError("critical_velocity", "mode", mode, "'sweep' or 'bisect'")
    if not (isinstance(step, (int, float)) and 1.0 <= step <= 200.0):
        raise InputError("critical_velocity", "step", step, "a number in [1, 200] m/s")
    if not (isinstance(start, (int, float)) and 1.0 <= start < v_max):
        raise InputError("critical_velocity", "start", start, f"a number in [1, {v_max}) m/s")
    if not (isinstance(v_max, (int, float)) and start < v_max <= 3000.0):
        raise InputError("critical_velocity", "v_max", v_max, f"a number in ({start}, 3000] m/s")


def search_vcr(
    evaluate: Callable[[float], dict],
    mode: str = "bisect",
    start: float = START,
    step: float = STEP,
    v_max: float = V_MAX,
    hint: float | None = None,
    window_upper: bool = False,
) -> VcrSearch:
    """Search the critical velocity with ``evaluate(v)`` (see the module docstring).

    Parameters
    ----------
    evaluate : callable
        ``evaluate(velocity_m_s) -> dict`` with key ``bonded`` (bool); may raise to abort.
    mode : "sweep" | "bisect"
    start, step, v_max : float
        Grid origin, spacing and the highest velocity tried (m/s).
    hint : float, optional
        First upper guess of the bisection (m/s).
    window_upper : bool
        Also step upwards from Vcr (by ``2 step``) to the first velocity that no longer bonds.
    """
    _validate(mode, start, step, v_max)
    t0 = time.perf_counter()
    cache: dict[int, bool] = {}
    runs: list[dict] = []
    k_max = int((v_max - start) // step)

    ceiling = [k_max]  # highest grid index still worth trying (lowered when a run fails)
    failures: list[str] = []

    def bonded(k: int) -> bool | None:
        """Outcome at grid index k; None when the FE run failed (recorded, never data)."""
        if k not in cache:
            v = start + k * step
            try:
                out = dict(evaluate(v))
                cache[k] = bool(out["bonded"])
                runs.append({"velocity_m_s": v, **out})
            except SimulationFailed as exc:
                cache[k] = None
                runs.append({"velocity_m_s": v, "bonded": None, "failed": str(exc)})
                failures.append(f"{v:g} m/s: {exc}")
                ceiling[0] = min(ceiling[0], k - 1)
        return cache[k]

    res = VcrSearch(None, float(step), mode)
    k_cr = None
    if mode == "sweep":
        for k in range(k_max + 1):
            if k > ceiling[0]:
                break
            b = bonded(k)
            if b:
                k_cr = k
                break
    else:
        if bonded(0):
            k_cr = 0
        elif cache[0] is not None:
            lo = 0
            hi = BRACKET if hint is None else max(1, int(round((hint - start) / step)))
            hi = min(hi, k_max)
            while True:
                b = bonded(hi)
                if b:
                    break
                if b is None:  # failed: bisect below the failing velocity
                    hi = ceiling[0]
                    if hi <= lo:
                        hi = None
                        break
                    continue
                lo = hi
                if hi >= ceiling[0]:
                    hi = None
                    break
                # equal upward steps, not doubling: in this model a particle can rebound again
                # well above Vcr (ties sheared off by the long jet slide), so a far jump could
                # step over the whole bonding window
                hi = min(ceiling[0], hi + BRACKET)
            if hi is not None:
                while hi - lo > 1:
                    mid = (lo + hi) // 2
                    b = bonded(mid)
                    if b:
                        hi = mid
                    elif b is None:
                        # a failure inside the bracket: the transition cannot be confirmed
                        hi = None
                        break
                    else:
                        lo = mid
                k_cr = hi
    if k_cr is None:
        top = start + min(k_max, ceiling[0]) * step
        res.message = f"no bonding up to {top:g} m/s"
        if failures:
            res.message += "; FE runs failed at " + "; ".join(failures)
    else:
        res.vcr_m_s = start + k_cr * step
        res.message = (
            f"bonds already at the grid start {res.vcr_m_s:g} m/s (Vcr <= start)"
            if k_cr == 0
            else f"rebounds at {res.vcr_m_s - step:g} m/s, bonds at {res.vcr_m_s:g} m/s"
        )
        if window_upper:
            k = k_cr + 2
            while k <= ceiling[0]:
                if not bonded(k):
                    res.window_upper_m_s = start + k * step
                    break
                k += 2
    res.runs = sorted(runs, key=lambda r: r["velocity_m_s"])
    res.wall_s = time.perf_counter() - t0
    return res
