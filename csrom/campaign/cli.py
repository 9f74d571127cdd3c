"""``csrom campaign run|refine|status``: the command line of FE campaigns.

``register(subparsers)`` adds the ``campaign`` command to the ``csrom`` parser; ``main`` is the
same command standalone (``python -m csrom.campaign run FILE ...``).

Without ``--root`` the commands use the default store (``csrom.paths.store_layers``):
``$CSROM_DATA``, else the user store, written layered over the read-only shipped store, so a
run of the shipped campaign finds the shipped runs done. ``--root DIR`` targets one store
explicitly (``--root training_data``: maintainers updating the shipped data).
"""

from __future__ import annotations

import argparse
import json
import shlex
import sys

#: ``--root`` when not given: the default store (``csrom.paths.store_layers``)
DEFAULT_ROOT = None


def run_command(args: argparse.Namespace) -> str:
    """The ``csrom campaign run`` command line of parsed ``args`` (for the campaign log)."""
    parts = ["csrom", "campaign", "run", args.file]
    if args.root is not None:
        parts += ["--root", args.root]
    if args.workers is not None:
        parts += ["--workers", str(args.workers)]
    if args.scheduler is not None:
        parts += ["--scheduler", args.scheduler]
    if getattr(args, "output", None):
        parts += ["--output", args.output]
    parts += [f for f, on in (("--retry-failed", args.retry_failed), ("--json", args.json)) if on]
    return " ".join(shlex.quote(str(p)) for p in parts)


def _cmd_run(args: argparse.Namespace) -> int:
    from csrom.campaign.runner import CampaignAborted, run_campaign

    try:
        out = run_campaign(
            args.file,
            root=args.root,
            workers=args.workers,
            scheduler=args.scheduler,
            progress=not args.quiet,
            retry_failed=args.retry_failed,
            command=run_command(args),
            outputs=None if args.output is None else tuple(args.output.split(",")),
        )
    except CampaignAborted as exc:
        print(f"csrom: campaign aborted: {exc}", file=sys.stderr)
        return 4
    if args.json:
        print(json.dumps(out, indent=2, default=str))
    else:
        print(
            f"campaign {out['campaign']}: {out['done']} done, {out['failed']} failed, "
            f"{out['pending']} pending of {out['tasks']} ({out['ran']} run now, "
            f"{out['skipped_done']} already done) in {out['wall_s']} s; store {out['store']}"
        )
    return 0 if out["pending"] == 0 else 1


def _cmd_status(args: argparse.Namespace) -> int:
    from csrom.campaign.status import campaign_status, format_status

    st = campaign_status(args.file, root=args.root)
    if args.json:
        print(json.dumps(st, indent=2, default=str))
    else:
        print(format_status(st))
    return 0


def _cmd_refine(args: argparse.Namespace) -> int:
    from csrom.campaign.refine import refine_campaign

    out = refine_campaign(
        args.file,
        add=args.add,
        root=args.root,
        models=args.models,
        outputs=None if args.output is None else tuple(args.output.split(",")),
        workers=args.workers,
        seed=args.seed,
        progress=not args.json,
    )
    if args.json:
        print(json.dumps(out, indent=2, default=str))
    else:
        for name, o in out["outputs"].items():
            print(f"{name}: {len(o['points'])} new points, {o['done']} done, {o['failed']} failed")
        print(f"retrained into {out['models']}: {out['retrained']}")
    return 0


def _add_common(p: argparse.ArgumentParser) -> None:
    p.add_argument("file", help="campaign TOML file (training_data/campaigns/*.toml)")
    p.add_argument(
        "--root",
        default=DEFAULT_ROOT,
        help="training store folder (default: $CSROM_DATA, else the user store over the "
        "read-only shipped store; --root training_data writes the shipped store)",
    )
    p.add_argument("--json", action="store_true", help="print one JSON object")


def register(subparsers) -> argparse.ArgumentParser:
    """Add ``campaign run|refine|status`` to a ``csrom`` subparsers object; return the parser."""
    cp = subparsers.add_parser("campaign", help="FE campaigns into the training store")
    csub = cp.add_subparsers(dest="campaign_command", required=True)

    r = csub.add_parser("run", help="run a campaign's unfinished FE runs (resumable)")
    _add_common(r)
    r.add_argument(
        "--workers", type=int, default=None, help="local processes (default: one per core)"
    )
    r.add_argument(
        "--scheduler", default=None, help="Dask scheduler address (tcp://host:8786) to run on"
    )
    r.add_argument("--retry-failed", action="store_true", help="run failed runs again")
    r.add_argument("--quiet", action="store_true", help="no progress lines")
    r.add_argument("--output", default=None, help="run only these outputs (comma list: vcr, dr)")
    r.set_defaults(func=_cmd_run)

    f = csub.add_parser("refine", help="run the N most useful new points, then retrain")
    _add_common(f)
    f.add_argument("--add", type=int, required=True, help="new points per output")
    f.add_argument("--output", default=None, help="outputs to refine (comma list; default all)")
    f.add_argument(
        "--models",
        default=None,
        help="model folder (default ROOT/models with --root, else $CSROM_MODELS or the user's)",
    )
    f.add_argument("--workers", type=int, default=None, help="local processes")
    f.add_argument("--seed", type=int, default=0, help="seed of the candidate set")
    f.set_defaults(func=_cmd_refine)

    s = csub.add_parser("status", help="done / failed / pending runs and time spent")
    _add_common(s)
    s.set_defaults(func=_cmd_status)
    return cp


def dispatch(args: argparse.Namespace) -> int:
    """Run a parsed ``campaign`` command; an input error is one line on stderr and exit 2.

    (The ``csrom`` main does the same for every command; a backend failure is exit 4.)
    """
    from fe_core.errors import InputError

    try:
        return int(args.func(args))
    except InputError as exc:
        print(f"csrom: error: {exc}", file=sys.stderr)
        return 2


def main(argv: list[str] | None = None) -> int:
    """``python -m csrom.campaign run|status ...``."""
    argv = list(sys.argv[1:] if argv is None else argv)
    parser = argparse.ArgumentParser(prog="csrom", description="csrom FE campaigns")
    sub = parser.add_subparsers(dest="command", required=True)
    register(sub)
    return dispatch(parser.parse_args(["campaign", *argv]))
