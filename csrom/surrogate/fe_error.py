"""The FE's own resolution, added to the GP's predictive (docs/surrogates.md, "Honest intervals").

A surrogate trained on FE runs at one fidelity can at best reproduce those runs; the FE value is
itself uncertain in two measured ways, and the interval a user sees must contain both:

* **the Vcr search bracket**: a search reports the first bonding velocity ``v`` of its grid of
  step ``w`` (25 m/s), with the grid velocity below it run and rebounded, so the bonding
  threshold lies in ``(v - w, v]``. The surrogate keeps reporting ``v`` (the FE's and the
  published convention), and the threshold it predicts is ``v - U w`` with ``U`` uniform on
  [0, 1): mean ``mu - w / 2``, variance ``sigma_gp^2 + w^2 / 12`` (moment-matched Gaussian);
* **the mesh error of the production fidelity**, from the accuracy-cost study of the same
  store (``csrom accuracy-cost``: the same particle at several resolutions): the difference of
  each quantity between the training resolution and the finest level that has it. The measured
  difference is taken as the 95 % bound of the mesh error, std ``|difference| / 1.96`` (in the
  GP's transformed units: ``|ln(y_res / y_fine)| / 1.96`` for a log-modelled output), so the
  interval contains the measured error and adds it to the GP's in quadrature. Where
  the study has no finer value (no Vcr at the finer level, or no study at all) the mesh error
  is *not measured*, and the note says so: the interval then holds the GP and the bracket only.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass

import numpy as np

from csrom.surrogate.gp import Z95
from csrom.surrogate.outputs import OutputSpec


@dataclass(frozen=True)
class FEResolution:
    """The FE's own uncertainty of one output at the training fidelity.

    Attributes
    ----------
    bracket : float or None
        Step of the Vcr search grid (m/s); None for outputs without a search.
    mesh_error : float or None
        Measured difference from the finest level (output units) at the accuracy-cost point.
    mesh_sd : float
        Std of the mesh error in the GP's transformed units (0 when not measured): the
        measured difference over 1.96.
    note : str
        How it was measured, or why not.
    """

    bracket: float | None
    mesh_error: float | None
    mesh_sd: float
    note: str

    def latent_shift(self) -> float:
        """Shift of the predicted threshold from the FE grid value (transformed units)."""
        return -0.5 * self.bracket if self.bracket else 0.0

    def latent_var(self) -> float:
        """Variance added to the GP's latent variance (transformed units squared)."""
        var = self.mesh_sd**2
        if self.bracket:
            var += self.bracket**2 / 12.0
        return var

    def to_dict(self) -> dict:
        return asdict(self)


NONE = FEResolution(None, None, 0.0, "no FE resolution term")


def _finite(v) -> bool:
    return isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v)


def mesh_error(spec: OutputSpec, study: dict | None, resolution: int | None):
    """(error in output units, latent std, note) of ``spec`` at ``resolution`` from an
    accuracy-cost ``study`` (``csrom.impact.accuracy_cost.accuracy_cost`` dict)."""
    if not study or not isinstance(study.get("levels"), list):
        return None, 0.0, "mesh error not measured (no accuracy-cost study beside the store)"
    levels = [r for r in study["levels"] if isinstance(r, dict) and "resolution" in r]
    at = [r for r in levels if r["resolution"] == resolution]

    def num(key, scale=1.0):
        v = study.get(key)
        return f"{scale * v:g}" if _finite(v) else "?"

    where = f"{num('diameter_m', 1e6)} um, {num('particle_temperature_K')} K"
    if spec.run == "dr":
        where += f", {num('dr_velocity_m_s')} m/s"
    if not at or not _finite(at[0].get(spec.mesh_key)):
        return (
            None,
            0.0,
            (
                f"mesh error not measured: the accuracy-cost study has no {spec.label} at "
                f"R/{resolution}"
            ),
        )
    y = float(at[0][spec.mesh_key])
    finer = [r for r in levels if r["resolution"] > resolution]
    valued = [r for r in finer if _finite(r.get(spec.mesh_key))]
    if not valued:
        missing = ", ".join(f"R/{r['resolution']}" for r in finer if spec.mesh_key in r)
        why = f"no {spec.label} at {missing}" if missing else "no finer level"
        if spec.name == "vcr" and missing:
            why += " (the search there found no bond: the bonding criterion is mesh-dependent)"
        return None, 0.0, f"mesh error not measured: {why}"
    fine = max(valued, key=lambda r: r["resolution"])
    yf = float(fine[spec.mesh_key])
    err = y - yf
    if spec.transform == "log" and y > 0 and yf > 0:
        sd = abs(math.log(y / yf)) / Z95
    else:
        sd = abs(err) / Z95
    note = (
        f"mesh error R/{resolution} - R/{fine['resolution']} = {err:+.3g}"
        f"{' ' + spec.unit if spec.unit else ''} at {where} (accuracy-cost study)"
    )
    return err, sd, note


def fe_resolution(spec: OutputSpec, rows, study: dict | None, resolution: int | None):
    """The ``FEResolution`` of ``spec`` for its training ``rows`` (DataFrame)."""
    bracket = None
    if spec.name == "vcr" and "vcr_resolution_m_s" in getattr(rows, "columns", ()):
        w = np.asarray(rows["vcr_resolution_m_s"], dtype=float)
        w = w[np.isfinite(w)]
        bracket = float(np.median(w)) if w.size else None
    err, sd, note = mesh_error(spec, study, resolution)
    if bracket:
        note = f"search bracket {bracket:g} m/s; {note}"
    return FEResolution(bracket, err, float(sd), note)
