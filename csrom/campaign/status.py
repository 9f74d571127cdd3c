"""What a campaign has made so far: done / failed / pending, time spent, why runs failed."""

from __future__ import annotations

import json
from pathlib import Path

from csrom.campaign import manifest


def _rows(store, tasks: dict, name: str) -> dict:
    """``{key: manifest row}`` of one store: the campaign's design tasks and its extra points."""
    if not manifest.manifest_path(store).is_file():
        return {}
    conn = manifest.connect(store, create=False)
    try:
        in_design = manifest.statuses(conn, list(tasks))
        keys = set(in_design) | {r["key"] for r in manifest.rows(conn, "campaign = ?", (name,))}
        return {r["key"]: r for r in manifest.rows(conn) if r["key"] in keys}
    finally:
        conn.close()


def campaign_status(spec_or_path, root=None) -> dict:
    """Status of a campaign's runs in the store at ``root`` (read-only).

    The campaign's runs are its design tasks plus the extra points run under its name
    (``add_points``). A ``running`` row with no live runner is a leftover of a killed campaign
    and is counted as pending (``running`` tells how many such rows there are). ``root`` (a
    path, ``csrom.paths.Layers`` or None: ``$CSROM_DATA``, else the user store) is read with
    its layers: a run done in the shipped store counts as done, as ``run_campaign`` counts it.

    Returns
    -------
    dict
        ``campaign``, ``root`` (the store written), ``store`` (with the store below it),
        ``tasks``, ``done``, ``failed``, ``pending``, ``running``,
        ``by_output`` (the same counts per output), ``wall_s_total`` and ``wall_s_mean``
        (done runs), ``failed_runs`` (``key``, ``output``, ``feedstock``, ``error``),
        ``runner_active`` (a campaign is running into the store now).
    """
    from csrom.campaign.runner import as_spec
    from csrom.campaign.tasks import campaign_tasks
    from csrom.paths import as_layers

    spec = as_spec(spec_or_path)
    layers = as_layers(root)
    root = layers.top
    tasks = {t.key: t for t in campaign_tasks(spec)}
    rows: dict = {}
    for store in layers.stores:  # lower first: a done row there is kept (as the runner does)
        for key, r in _rows(store, tasks, spec.name).items():
            if key not in rows or rows[key]["status"] != "done":
                rows[key] = r
    outputs = {t.output for t in tasks.values()} | {r["output"] for r in rows.values()}
    by_output = {o: {"tasks": 0, "done": 0, "failed": 0, "pending": 0} for o in sorted(outputs)}
    out = {"campaign": spec.name, "root": str(Path(root)), "store": layers.describe()}
    out.update(tasks=0, done=0, failed=0)
    out.update(pending=0, running=0)
    walls, failed = [], []
    for key in list(tasks) + [k for k in rows if k not in tasks]:
        r = rows.get(key)
        status = "pending" if r is None else r["status"]
        output = tasks[key].output if key in tasks else r["output"]
        if status == "running":
            out["running"] += 1
            status = "pending"
        out["tasks"] += 1
        out[status] += 1
        by_output[output]["tasks"] += 1
        by_output[output][status] += 1
        if status == "done" and r["wall_s"] is not None:
            walls.append(float(r["wall_s"]))
        if status == "failed":
            from csrom.feedstock import Feedstock

            failed.append(
                {
                    "key": key,
                    "output": output,
                    "feedstock": Feedstock.from_dict(json.loads(r["params"])).describe(),
                    "error": r["error"],
                }
            )
    from csrom.campaign.store import runner_active

    out["runner_active"] = runner_active(root)  # the store written
    out["by_output"] = by_output
    out["wall_s_total"] = round(sum(walls), 2)
    out["wall_s_mean"] = round(sum(walls) / len(walls), 2) if walls else None
    out["failed_runs"] = failed
    return out


def format_status(st: dict) -> str:
    """Plain-text table of ``campaign_status``."""
    from csrom.campaign.progress import format_duration

    lines = [
        f"campaign {st['campaign']} (store {st.get('store', st['root'])})",
        f"{'output':8s} {'tasks':>6s} {'done':>6s} {'failed':>7s} {'pending':>8s}",
    ]
    for o, c in st["by_output"].items():
        lines.append(f"{o:8s} {c['tasks']:6d} {c['done']:6d} {c['failed']:7d} {c['pending']:8d}")
    lines.append(
        f"{'all':8s} {st['tasks']:6d} {st['done']:6d} {st['failed']:7d} {st['pending']:8d}"
    )
    mean = st["wall_s_mean"]
    lines.append(
        f"FE wall time: {format_duration(st['wall_s_total'])} total"
        + (f", {mean:.1f} s per done run" if mean is not None else "")
    )
    if st["running"]:
        lines.append(
            f"{st['running']} run(s) left 'running' by a stopped runner (resumed next run)"
        )
    for f in st["failed_runs"]:
        lines.append(f"failed {f['output']} {f['key'][:12]} {f['feedstock']}: {f['error']}")
    return "\n".join(lines)
