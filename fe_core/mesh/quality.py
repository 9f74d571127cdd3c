"""Element quality measures of hexahedral meshes: scaled Jacobian, aspect ratio, report, check."""

from __future__ import annotations

import numpy as np

from fe_core.errors import InputError
from fe_core.mesh._kernels import (
    HEX_EDGES,
    aspect_ratios_kernel,
    scaled_jacobians_kernel,
)
from fe_core.mesh.hexmesh import HexMesh, characteristic_lengths


def _flat(nodes: np.ndarray, elements: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    nodes = np.ascontiguousarray(nodes, dtype=np.float64)
    elements = np.ascontiguousarray(elements, dtype=np.int64)
    if nodes.ndim != 2 or nodes.shape[1] != 3:
        raise InputError("quality", "nodes.shape", nodes.shape, "(n_nodes, 3)")
    if elements.ndim != 2 or elements.shape[1] != 8:
        raise InputError("quality", "elements.shape", elements.shape, "(n_elems, 8)")
    if elements.size and (elements.min() < 0 or elements.max() >= nodes.shape[0]):
        raise InputError("quality", "elements", "index out of range", f"[0, {nodes.shape[0]})")
    return nodes, elements


def scaled_jacobians(nodes: np.ndarray, elements: np.ndarray) -> np.ndarray:
    """Minimum scaled Jacobian of every element, ``(n_elems,)`` float64 (dimensionless).

    At each of the 8 corners the three edges leaving it (along xi, eta, zeta) are normalised and
    their triple product taken; the element value is the minimum over the corners. 1 for a cube,
    ``sin`` of the shear angle for a sheared brick, <= 0 for an element inverted at a corner.
    Works on raw arrays so it can also check deformed (possibly inverted) configurations.

    Parameters
    ----------
    nodes : (n_nodes, 3) float64 (m)
    elements : (n_elems, 8) int64, VTK/C3D8 order
    """
    nodes, elements = _flat(nodes, elements)
    out = np.empty(elements.shape[0])
    scaled_jacobians_kernel(nodes, elements, out)
    return out


def aspect_ratios(nodes: np.ndarray, elements: np.ndarray) -> np.ndarray:
    """Longest over shortest of the 12 edges of every element, ``(n_elems,)`` float64 (>= 1)."""
    nodes, elements = _flat(nodes, elements)
    out = np.empty(elements.shape[0])
    aspect_ratios_kernel(nodes, elements, HEX_EDGES, out)
    return out


def quality_report(
    mesh: HexMesh, sj_thresholds: tuple[float, ...] = (0.2, 0.3, 0.5)
) -> dict[str, float | int]:
    """Summary of the element quality of a mesh.

    Returns
    -------
    dict
        ``n_elems``, ``n_nodes``, ``min_scaled_jacobian``, ``mean_scaled_jacobian``,
        ``worst_element`` (index of the minimum scaled Jacobian), ``max_aspect_ratio``,
        ``mean_aspect_ratio``, ``n_sj_below_<t>`` for every threshold ``t``,
        ``min_characteristic_length`` and ``max_characteristic_length`` (m).
    """
    sj = scaled_jacobians(mesh.nodes, mesh.elements)
    ar = aspect_ratios(mesh.nodes, mesh.elements)
    lc = characteristic_lengths(mesh)
    report: dict[str, float | int] = {
        "n_elems": mesh.n_elems,
        "n_nodes": mesh.n_nodes,
        "min_scaled_jacobian": float(sj.min()),
        "mean_scaled_jacobian": float(sj.mean()),
        "worst_element": int(np.argmin(sj)),
        "max_aspect_ratio": float(ar.max()),
        "mean_aspect_ratio": float(ar.mean()),
        "min_characteristic_length": float(lc.min()),
        "max_characteristic_length": float(lc.max()),
    }
    for t in sj_thresholds:
        report[f"n_sj_below_{t:g}"] = int(np.count_nonzero(sj < t))
    return report


def check_quality(
    mesh: HexMesh, min_scaled_jacobian: float = 0.2, max_aspect_ratio: float = 20.0
) -> None:
    """Raise ``InputError`` naming the worst element if the mesh fails the quality limits.

    Raises
    ------
    InputError
        ``field`` is ``elements[i].scaled_jacobian`` or ``elements[i].aspect_ratio`` with ``i``
        the worst element; the scaled-Jacobian limit is checked first.
    """
    sj = scaled_jacobians(mesh.nodes, mesh.elements)
    i = int(np.argmin(sj))
    if sj[i] < min_scaled_jacobian:
        raise InputError(
            "check_quality",
            f"elements[{i}].scaled_jacobian",
            float(sj[i]),
            f">= {min_scaled_jacobian} ({int(np.count_nonzero(sj < min_scaled_jacobian))} "
            "elements below)",
        )
    ar = aspect_ratios(mesh.nodes, mesh.elements)
    i = int(np.argmax(ar))
    if ar[i] > max_aspect_ratio:
        raise InputError(
            "check_quality",
            f"elements[{i}].aspect_ratio",
            float(ar[i]),
            f"<= {max_aspect_ratio} ({int(np.count_nonzero(ar > max_aspect_ratio))} elements above)",
        )
