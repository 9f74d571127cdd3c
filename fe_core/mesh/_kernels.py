"""numba kernels shared by the mesh tools: per-element geometry and the coincident-node hash.

All kernels work on flat arrays (``nodes float64 (n, 3)``, ``elements int64 (ne, 8)``) and write
into preallocated outputs, as the conventions ask.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from fe_core.element.hex8_kinematics import (
    max_face_area,
    min_scaled_corner_jacobian,
    volume_gradient,
)

# The 12 edges of the hexahedron as node pairs.
HEX_EDGES = np.array(
    [
        [0, 1], [1, 2], [2, 3], [3, 0],
        [4, 5], [5, 6], [6, 7], [7, 4],
        [0, 4], [1, 5], [2, 6], [3, 7],
    ],
    dtype=np.int64,
)  # fmt: skip


@njit(cache=True)
def element_volumes_kernel(nodes, elements, out):
    """Exact trilinear volume of every element (m^3) into ``out (ne,)``."""
    xe = np.empty((8, 3))
    b = np.empty((8, 3))
    for e in range(elements.shape[0]):
        for a in range(8):
            n = elements[e, a]
            xe[a, 0] = nodes[n, 0]
            xe[a, 1] = nodes[n, 1]
            xe[a, 2] = nodes[n, 2]
        out[e] = volume_gradient(xe, b)


@njit(cache=True)
def characteristic_lengths_kernel(nodes, elements, out):
    """Volume over largest face area (m) of every element into ``out (ne,)``."""
    xe = np.empty((8, 3))
    b = np.empty((8, 3))
    for e in range(elements.shape[0]):
        for a in range(8):
            n = elements[e, a]
            xe[a, 0] = nodes[n, 0]
            xe[a, 1] = nodes[n, 1]
            xe[a, 2] = nodes[n, 2]
        out[e] = volume_gradient(xe, b) / max_face_area(xe)


@njit(cache=True)
def scaled_jacobians_kernel(nodes, elements, out):
    """Minimum over the 8 corners of det(unit edge vectors) into ``out (ne,)``
    (``hex8_kinematics.min_scaled_corner_jacobian``).

    A zero-length edge gives 0 (degenerate), so such elements are reported as bad, not as NaN.
    """
    xe = np.empty((8, 3))
    for e in range(elements.shape[0]):
        for a in range(8):
            n = elements[e, a]
            xe[a, 0] = nodes[n, 0]
            xe[a, 1] = nodes[n, 1]
            xe[a, 2] = nodes[n, 2]
        out[e] = min_scaled_corner_jacobian(xe, 0.0)


@njit(cache=True)
def aspect_ratios_kernel(nodes, elements, edges, out):
    """Longest over shortest edge of every element into ``out (ne,)`` (inf for a zero edge)."""
    for e in range(elements.shape[0]):
        lmin = 1.0e300
        lmax = 0.0
        for m in range(12):
            p = elements[e, edges[m, 0]]
            q = elements[e, edges[m, 1]]
            dx = nodes[q, 0] - nodes[p, 0]
            dy = nodes[q, 1] - nodes[p, 1]
            dz = nodes[q, 2] - nodes[p, 2]
            ln = np.sqrt(dx * dx + dy * dy + dz * dz)
            lmin = min(lmin, ln)
            lmax = max(lmax, ln)
        out[e] = lmax / lmin if lmin > 0.0 else np.inf


@njit(cache=True, inline="always")
def _slot(ix, iy, iz, mask):
    # Large odd multipliers spread neighbouring cells over the table (Teschner et al. 2003).
    h = (ix * 73856093) ^ (iy * 19349663) ^ (iz * 83492791)
    return h & mask


@njit(cache=True)
def _find(keys, used, ix, iy, iz, mask):
    """Slot holding cell (ix, iy, iz), or -1 (open addressing, linear probing)."""
    s = _slot(ix, iy, iz, mask)
    while used[s]:
        if keys[s, 0] == ix and keys[s, 1] == iy and keys[s, 2] == iz:
            return s
        s = (s + 1) & mask
    return -1


@njit(cache=True)
def merge_nodes_kernel(nodes, h, keys, used, head, nxt, cells, old_to_new):
    """Map every node to the first earlier node within ``h`` (max norm); returns the unique count.

    Nodes are binned into cubic cells of size ``h`` in a hash table (``keys (size, 3)``, ``used``,
    ``head`` of size a power of two >= 2 n, ``nxt (n,)`` linked lists, ``cells (n, 3)``); each node
    looks at its own and the 26 neighbouring cells, so two nodes closer than ``h`` are found even
    when rounding puts them in different cells. Expected time is linear in n.
    ``old_to_new (n,)`` receives the new index (representatives numbered in order of appearance).
    """
    n = nodes.shape[0]
    mask = keys.shape[0] - 1
    for i in range(n):
        cells[i, 0] = np.int64(np.floor(nodes[i, 0] / h))
        cells[i, 1] = np.int64(np.floor(nodes[i, 1] / h))
        cells[i, 2] = np.int64(np.floor(nodes[i, 2] / h))
    for i in range(n):
        ix, iy, iz = cells[i, 0], cells[i, 1], cells[i, 2]
        s = _find(keys, used, ix, iy, iz, mask)
        if s < 0:
            s = _slot(ix, iy, iz, mask)
            while used[s]:
                s = (s + 1) & mask
            used[s] = True
            keys[s, 0] = ix
            keys[s, 1] = iy
            keys[s, 2] = iz
            head[s] = -1
        nxt[i] = head[s]
        head[s] = i
    rep = np.full(n, -1, dtype=np.int64)
    n_new = 0
    for i in range(n):
        best = i
        for dx in range(-1, 2):
            for dy in range(-1, 2):
                for dz in range(-1, 2):
                    s = _find(
                        keys, used, cells[i, 0] + dx, cells[i, 1] + dy, cells[i, 2] + dz, mask
                    )
                    if s < 0:
                        continue
                    j = head[s]
                    while j >= 0:
                        # Only earlier representatives: the result does not depend on chains.
                        if j < best and rep[j] == j:
                            d = max(
                                abs(nodes[i, 0] - nodes[j, 0]),
                                abs(nodes[i, 1] - nodes[j, 1]),
                                abs(nodes[i, 2] - nodes[j, 2]),
                            )
                            if d <= h:
                                best = j
                        j = nxt[j]
        rep[i] = best
        if best == i:
            old_to_new[i] = n_new
            n_new += 1
        else:
            old_to_new[i] = old_to_new[best]
    return n_new
