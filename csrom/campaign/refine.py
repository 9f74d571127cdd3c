"""``csrom campaign refine FILE --add N``: the N most useful new FE runs, run, then retrain.

For each output of the campaign: fit the surrogates on the store (or use the saved ones), pick
``N`` points in the campaign's design domain by greedy largest predictive variance with
fantasised updates (``csrom.surrogate.refine.select_refinement_points``), run them at the
campaign's fidelity under its name (``add_points``: same keys, lock, atomic writes and failure
handling as ``campaign run``), and retrain the surrogates on the whole store
(``csrom.surrogate.train.train``), writing models, cards and the validation report.
"""

from __future__ import annotations

from pathlib import Path

from fe_core.errors import InputError


def design_domain(spec, output: str) -> dict:
    """The campaign's design box of ``output``: ``{field: (lo, hi) or value}``."""
    d = spec.design(output)
    domain: dict = {f: v for f, v in d.fixed}
    for f, lo, hi in d.ranges:
        domain[f] = (float(lo), float(hi))
    for f, values in d.levels:
        if len(values) != 1:
            raise InputError(
                spec.source,
                f"outputs.{output}.levels.{f}",
                values,
                "a single level for refinement (refine each level with its own campaign)",
            )
        domain[f] = values[0]
    return domain


def refine_campaign(
    spec_or_path,
    add: int,
    root=None,
    models=None,
    outputs: tuple[str, ...] | None = None,
    workers: int | None = None,
    seed: int = 0,
    progress: bool = True,
) -> dict:
    """Pick, run and learn from ``add`` new points per output (module docstring).

    ``root`` is the store written (default: ``$CSROM_DATA``, else the user store over the
    shipped store, ``csrom.paths.store_layers``); the fit reads all its layers. ``models``
    default: ``<root>/models`` for an explicit ``root``, else ``csrom.paths.train_models_dir()``
    (``$CSROM_MODELS``, else the user's models).

    Returns
    -------
    dict
        Per output: the points picked (Feedstock dicts), the run summary, and the retrained
        models' cross-validation summary.
    """
    from csrom.campaign.points import add_points
    from csrom.campaign.results import load_results
    from csrom.campaign.runner import as_spec
    from csrom.paths import as_layers, train_models_dir
    from csrom.surrogate.model_set import SurrogateSet
    from csrom.surrogate.refine import select_refinement_points
    from csrom.surrogate.train import train
    from csrom.surrogate.validation import summary

    if isinstance(add, bool) or not isinstance(add, int) or not 1 <= add <= 1000:
        raise InputError("campaign refine", "--add", add, "an integer in [1, 1000]")
    spec = as_spec(spec_or_path)
    layers = as_layers(root)
    if models is not None:
        models_dir = Path(models)
    else:
        models_dir = train_models_dir() if root is None else Path(layers.top) / "models"
    outs = spec.output_names if outputs is None else tuple(outputs)
    data = load_results(layers)
    if data.empty:
        raise InputError(
            "campaign refine",
            "store",
            layers.describe(),
            "finished FE runs first (csrom campaign run)",
        )
    sset = SurrogateSet(random_state=seed).fit(data)
    result: dict = {"campaign": spec.name, "outputs": {}}
    for out in outs:
        domain = design_domain(spec, out)
        points = select_refinement_points(sset, out, domain, add, seed=seed)
        run = add_points(spec, points, out, root=layers, workers=workers, progress=progress)
        result["outputs"][out] = {
            "points": [p.to_dict() for p in points],
            "done": run["done"],
            "failed": run["failed"],
            "wall_s": run["wall_s"],
        }
    # the stores, written one first, also give the accuracy-cost study and the held-out runs
    stores = [str(p) for p in reversed(layers.stores)]
    _, report = train(load_results(layers), models_dir, seed=seed, data_root=stores)
    result["retrained"] = summary(report)
    result["models"] = str(models_dir)
    return result
