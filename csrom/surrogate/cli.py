"""``csrom train`` and ``csrom predict``: ``register(subparsers)`` adds both to a parser.

Errors print ``csrom: error: ...`` on stderr and return 2 (no traceback), whoever wires them.
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

from fe_core.errors import InputError


def _fail(exc: InputError) -> int:
    print(f"csrom: error: {exc}", file=sys.stderr)
    return 2


def _cmd_train(args: argparse.Namespace) -> int:
    from csrom.surrogate.train import load_training_data, train
    from csrom.surrogate.validation import format_report, summary

    try:
        models = Path(args.models) if args.models else Path(args.data) / "models"
        results = load_training_data(args.data)
        sset, report = train(results, models, seed=args.seed)
    except InputError as exc:
        return _fail(exc)
    if args.json:
        out = {
            "models": str(models),
            "n_points": {k: int(v) for k, v in sset.n_points_.items()},
            "resolution": sset.resolution_,
            "report": summary(report),
        }
        print(json.dumps(out, indent=2, default=float))
    else:
        print(format_report(report))
        print(f"models, cards, report.json and parity PNGs written to {models}")
    return 0


def _query_from_args(args: argparse.Namespace) -> dict:
    q = {
        "particle_material": args.particle,
        "substrate_material": args.substrate,
        "diameter_um": args.diameter,
        "morphology": args.morphology,
        "orientation_deg": args.orientation,
        "oxide_thickness_um": args.oxide,
        "impact_angle_deg": args.angle,
        "particle_temperature_K": args.particle_temperature,
        "substrate_temperature_K": args.substrate_temperature,
        "velocity_m_s": args.velocity,
    }
    if args.aspect_ratio is not None:
        q["aspect_ratio"] = args.aspect_ratio
    return q


def _text(out: dict) -> str:
    def pm(mean, sd, lo, hi, unit):
        if mean is None:
            return "no prediction"
        return f"{mean:.4g} +/- {sd:.2g} {unit}(95 %: {lo:.4g} to {hi:.4g})"

    lines = [
        f"Vcr          {pm(out['vcr_m_s'], out['vcr_std_m_s'], out['vcr_lo_m_s'], out['vcr_hi_m_s'], 'm/s ')}",
        f"DR           {pm(out['dr'], out['dr_std'], out['dr_lo'], out['dr_hi'], '')}",
    ]
    if out["p_bond"] is not None:
        lines.append(f"P(bond)      {out['p_bond']:.3f}   (v / Vcr = {out['v_over_vcr']:.3f})")
    lines.append(f"needs FE     {'yes' if out['needs_fe'] else 'no'}")
    lines += [f"  - {r}" for r in out["reasons"]]
    scene = out["fe_scene"]
    if scene:
        lines += [f"  run: {c}" for c in scene["commands"]]
    return "\n".join(lines)


def _cmd_predict(args: argparse.Namespace) -> int:
    from csrom.surrogate.predict import predict_one

    try:
        out = predict_one(_query_from_args(args), models=args.models)
    except InputError as exc:
        return _fail(exc)
    if args.json:
        print(json.dumps(out, indent=2))
    else:
        print(_text(out))
    return 0


def register(subparsers) -> None:
    """Add ``train`` and ``predict`` to an ``argparse`` subparsers object."""
    t = subparsers.add_parser("train", help="fit the surrogates on the FE results and validate")
    t.add_argument("--data", default="training_data", help="training-data folder (campaign store)")
    t.add_argument("--models", default=None, help="model folder (default DATA/models)")
    t.add_argument("--seed", type=int, default=0, help="seed of optimiser restarts and CV folds")
    t.add_argument("--json", action="store_true", help="print one JSON object")
    t.set_defaults(func=_cmd_train)

    p = subparsers.add_parser("predict", help="surrogate Vcr, DR and P(bond) with a trust flag")
    p.add_argument("--diameter", type=float, default=40.0, help="particle diameter (um)")
    p.add_argument("--velocity", type=float, default=None, help="impact velocity (m/s)")
    p.add_argument("--particle-temperature", type=float, default=293.0, help="K")
    p.add_argument("--substrate-temperature", type=float, default=293.0, help="K")
    p.add_argument("--angle", type=float, default=90.0, help="impact angle (deg), 90 = normal")
    p.add_argument("--morphology", default="sphere", help="sphere, ellipsoid, dodecahedron, ...")
    p.add_argument("--aspect-ratio", type=float, default=None, help="ellipsoid long/short axis")
    p.add_argument("--orientation", type=float, default=0.0, help="tilt of the long axis (deg)")
    p.add_argument("--oxide", type=float, default=0.0, help="oxide shell thickness (um)")
    p.add_argument("--particle", default="pure_aluminium", help="particle material")
    p.add_argument("--substrate", default="pure_aluminium", help="substrate material")
    p.add_argument("--models", default=None, help="model folder (default training_data/models)")
    p.add_argument("--json", action="store_true", help="print one JSON object")
    p.set_defaults(func=_cmd_predict)
