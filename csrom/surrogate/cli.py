"""``csrom train`` and ``csrom predict``: ``register(subparsers)`` adds both to a parser.

Errors print ``csrom: error: ...`` on stderr and return 2 (no traceback), whoever wires them.
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

from csrom.feedstock import OPTIONS as FS
from csrom.options import add_argument, add_material_file_argument
from fe_core.errors import InputError


def _fail(exc: InputError) -> int:
    print(f"csrom: error: {exc}", file=sys.stderr)
    return 2


def _cmd_train(args: argparse.Namespace) -> int:
    from csrom.paths import store_layers, train_models_dir
    from csrom.surrogate.train import load_training_data, train
    from csrom.surrogate.validation import format_report, summary

    layers = store_layers(args.data)  # the user store is read over the shipped store
    if args.models:
        models = Path(args.models)
    elif args.data is not None:
        models = Path(args.data) / "models"
    else:
        models = train_models_dir()  # $CSROM_MODELS, else <user store>/models
    try:
        results = load_training_data(layers)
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


#: the query flags of ``csrom predict`` and the Feedstock fields they set
PREDICT_FLAGS = {
    "--particle": "particle_material",
    "--substrate": "substrate_material",
    "--diameter": "diameter_um",
    "--morphology": "morphology",
    "--aspect-ratio": "aspect_ratio",
    "--orientation": "orientation_deg",
    "--oxide": "oxide_thickness_um",
    "--angle": "impact_angle_deg",
    "--particle-temperature": "particle_temperature_K",
    "--substrate-temperature": "substrate_temperature_K",
    "--velocity": "velocity_m_s",
}


def _query_from_args(args: argparse.Namespace) -> dict:
    from csrom.materials import use_material_file

    for path in args.material_file:
        use_material_file(path)
    q = {name: getattr(args, flag[2:].replace("-", "_")) for flag, name in PREDICT_FLAGS.items()}
    if q["aspect_ratio"] is None:
        del q["aspect_ratio"]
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
    t.add_argument(
        "--data",
        default=None,
        help="training store (default: $CSROM_DATA, else the user store over the shipped "
        "store; --data training_data trains on the shipped store alone)",
    )
    t.add_argument(
        "--models",
        default=None,
        help="model folder (default DATA/models with --data, else $CSROM_MODELS or "
        "<user store>/models)",
    )
    t.add_argument("--seed", type=int, default=0, help="seed of optimiser restarts and CV folds")
    t.add_argument("--json", action="store_true", help="print one JSON object")
    t.set_defaults(func=_cmd_train)

    p = subparsers.add_parser("predict", help="surrogate Vcr, DR and P(bond) with a trust flag")
    for flag, name in PREDICT_FLAGS.items():
        kw = {"default": None} if name == "aspect_ratio" else {}  # the morphology's default
        add_argument(p, flag, FS[name], **kw)
    add_material_file_argument(p)
    p.add_argument("--models", default=None, help="model folder (default training_data/models)")
    p.add_argument("--json", action="store_true", help="print one JSON object")
    p.set_defaults(func=_cmd_predict)
