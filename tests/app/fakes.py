"""Stand-in FE for the dashboard tests (closed forms, no solver). Never training data.

``install()`` is the ``$CSROM_DASHBOARD_FE_HOOK`` of the FE job worker: it replaces
``csrom.impact.bonding.simulate`` by ``fake_simulate``, so the job runs the real store,
critical-velocity search, refit and progress code around a millisecond "impact".
"""

from __future__ import annotations

import time
from pathlib import Path

import numpy as np

from csrom.campaign.tasks import OUTPUT_COLUMNS
from csrom.surrogate.analytic import dr_truth, vcr_truth

HOOK = "tests.app.fakes:install"
# a 1x1 PNG
PNG = bytes.fromhex(
    "89504e470d0a1a0a0000000d4948445200000001000000010806000000"
    "1f15c4890000000d49444154789c6360f8cf000000030101005fd1f7a80000000049454e44ae426082"
)


def fake_simulate(scene, bonding=True, params=None, out_dir=None, progress=None):
    """``simulate`` stand-in: analytic Vcr decides bonding, analytic DR, a 1-pixel picture."""
    d_um = np.array(scene.diameter * 1e6)
    vcr = float(vcr_truth(d_um, np.array(scene.particle_temperature)))
    dr = float(dr_truth(d_um, np.array(scene.velocity)))
    for i in range(3):
        if progress is not None:
            progress("damage" if bonding else "impact", (i + 1) * 1e-9, 3e-9, i)
        time.sleep(0.01)
    if out_dir is not None:
        Path(out_dir).mkdir(parents=True, exist_ok=True)
        (Path(out_dir) / "section_peeq.png").write_bytes(PNG)
    out = {c: 0.0 for c in OUTPUT_COLUMNS["dr"]}
    out.update(dr=dr, bonded=bool(scene.velocity > vcr), wall_s=0.03, runs=[], energies={})
    out["model"] = {}
    return out


def install() -> None:
    """Replace the FE impact by ``fake_simulate`` in this process."""
    from csrom.impact import bonding

    bonding.simulate = fake_simulate
