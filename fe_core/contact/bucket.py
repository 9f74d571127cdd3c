"""Bucket (hashed uniform grid) search for node-to-surface contact.

Every cycle the master faces are binned into a uniform grid of cubic cells (cell size = mean
expanded face extent, at least 1/8 of the largest, so graded meshes do not blow up the entry
count). A face is entered into every cell its *expanded* bounding box touches; the expansion is
the face's capture distance ``delta_f`` plus the in-plane "inside" tolerance. Hence a slave point
only has to look at the single cell that contains it: any face it can be accepted on (projection
inside within tolerance, ``|gap| <= delta_f``) has an expanded box containing the point, so it is
in that cell. The search is therefore exact (tested against brute force), not heuristic.

Buckets are stored in CSR form (``cell_start``, ``cell_items``). When the grid over the faces'
bounding box has at most ``4 n_entries + 1024`` cells (a surface is thin in at least one
direction, so this is the usual case) the cells are indexed densely; otherwise they are hashed
(Teschner et al. 2003, "Optimized spatial hashing for collision detection of deformable
objects") into ``2**k >= 2 n_entries`` buckets, so memory and time stay linear in the number of
faces whatever the empty space around the bodies. Hash collisions only add candidates, which the
bounding-box test rejects.

Rebuild policy: the grid is rebuilt on every call (two linear passes over the faces). This is
always correct, needs no displacement bookkeeping, and costs less than the slave queries; see
``tests/contact/test_performance.py`` for the measured split.
"""

from __future__ import annotations

import numpy as np
from numba import njit, prange

from .quad import diagonal_cross, quad_area

# Layout of the float64 ``grid`` descriptor written by ``build_face_grid``.
G_OX, G_OY, G_OZ, G_INV_CELL, G_NI, G_NJ, G_NK, G_MASK, G_NENTRIES = range(9)
N_GRID = 9

# Upper bound on cells per face and axis through the cell size (graded meshes).
_MAX_CELLS_PER_FACE_AXIS = 8.0


@njit(cache=True, inline="always")
def _bucket_id(i, j, k, nj, nk, mask):
    """Dense row-major cell index when ``mask < 0``, else the spatial hash of the cell."""
    if mask < 0:
        return (i * nj + j) * nk + k
    return ((i * 73856093) ^ (j * 19349663) ^ (k * 83492791)) & mask


def table_capacity(n_items: int) -> int:
    """Length of ``cell_start`` (hash table + 1) for a ``cell_items`` capacity of ``n_items``."""
    return (1 << max(4, int(np.ceil(np.log2(max(2 * n_items, 2)))))) + 1


@njit(cache=True, parallel=True)
def _face_boxes(x, faces, capture, inside_tol, delta_abs, face_bb, face_cap, face_len):
    for f in prange(faces.shape[0]):
        n0, n1, n2, n3 = faces[f, 0], faces[f, 1], faces[f, 2], faces[f, 3]
        ext = 0.0
        for c in range(3):
            lo = min(min(x[n0, c], x[n1, c]), min(x[n2, c], x[n3, c]))
            hi = max(max(x[n0, c], x[n1, c]), max(x[n2, c], x[n3, c]))
            face_bb[f, c] = lo
            face_bb[f, 3 + c] = hi
            ext = max(ext, hi - lo)
        length = np.sqrt(quad_area(x, n0, n1, n2, n3))
        delta = max(capture * length, delta_abs)
        # An accepted projection with |xi|, |eta| <= 1 + t lies within (t + t^2) * ext of the
        # face's box (bilinear extrapolation), plus |gap| <= delta along the normal.
        e = delta + 2.0 * inside_tol * ext + 1e-9 * ext
        for c in range(3):
            face_bb[f, c] -= e
            face_bb[f, 3 + c] += e
        face_cap[f] = delta
        face_len[f] = length


@njit(cache=True)
def build_face_grid(
    x,
    faces,
    capture,
    inside_tol,
    delta_abs,
    face_bb,
    face_cap,
    face_len,
    cell_start,
    cell_items,
    grid,
):
    """Bin the faces into the hashed grid (CSR), writing every output in place.

    Parameters
    ----------
    x : (n_nodes, 3) float64
        Current nodal positions (m).
    faces : (n_faces, 4) int64
        Master faces, outward order.
    capture : float
        Capture distance as a fraction of the face length ``sqrt(area)``.
    inside_tol : float
        Accepted overshoot of the natural coordinates beyond +-1.
    delta_abs : float
        Absolute lower bound of the capture distance (m), e.g. twice the closing travel per step.
    face_bb : (n_faces, 6) float64
        Output: expanded bounding boxes ``(min xyz, max xyz)`` (m).
    face_cap, face_len : (n_faces,) float64
        Output: capture distance ``delta_f`` and length ``sqrt(area)`` per face (m).
    cell_start : (table_capacity(len(cell_items)),) int64
        Output: CSR offsets of the buckets.
    cell_items : (capacity,) int64
        Output: face ids per bucket.
    grid : (N_GRID,) float64
        Output: grid descriptor (``G_*`` constants).

    Returns
    -------
    int
        Number of entries, or ``-needed`` when ``cell_items`` is too small (nothing is usable
        then; grow the arrays and call again).
    """
    face_boxes(x, faces, capture, inside_tol, delta_abs, face_bb, face_cap, face_len)
    return bin_boxes(face_bb, cell_start, cell_items, grid)


@njit(cache=True)
def face_boxes(x, faces, capture, inside_tol, delta_abs, face_bb, face_cap, face_len):
    """The expanded boxes, capture distances and lengths of :func:`build_face_grid` alone."""
    if faces.shape[0]:
        _face_boxes(x, faces, capture, inside_tol, delta_abs, face_bb, face_cap, face_len)


@njit(cache=True, parallel=True)
def inflate_boxes(face_bb, face_len, margin, bin_bb):
    """``bin_bb``: each box of ``face_bb`` grown by ``margin`` times its face length (m)."""
    for f in prange(face_bb.shape[0]):
        e = margin * face_len[f]
        for c in range(3):
            bin_bb[f, c] = face_bb[f, c] - e
            bin_bb[f, 3 + c] = face_bb[f, 3 + c] + e


@njit(cache=True, parallel=True)
def boxes_escaped(face_bb, bin_bb):
    """Number of boxes of ``face_bb`` not inside their ``bin_bb`` (NaN boxes count)."""
    n = 0
    for f in prange(face_bb.shape[0]):
        inside = True
        for c in range(3):
            if not (bin_bb[f, c] <= face_bb[f, c] and face_bb[f, 3 + c] <= bin_bb[f, 3 + c]):
                inside = False
        if not inside:
            n += 1
    return n


@njit(cache=True)
def bin_boxes(face_bb, cell_start, cell_items, grid):
    """Bin the boxes ``face_bb`` (n_faces, 6) into the hashed grid (CSR): the second half of
    :func:`build_face_grid`, also used with boxes grown for reuse over several steps."""
    nf = face_bb.shape[0]
    grid[G_NENTRIES] = 0.0
    if nf == 0:
        grid[G_MASK] = 0.0
        cell_start[0] = 0
        cell_start[1] = 0
        return 0
    lo0, lo1, lo2 = np.inf, np.inf, np.inf
    hi0, hi1, hi2 = -np.inf, -np.inf, -np.inf
    ext_sum = 0.0
    ext_max = 0.0
    for f in range(nf):
        lo0 = min(lo0, face_bb[f, 0])
        lo1 = min(lo1, face_bb[f, 1])
        lo2 = min(lo2, face_bb[f, 2])
        hi0 = max(hi0, face_bb[f, 3])
        hi1 = max(hi1, face_bb[f, 4])
        hi2 = max(hi2, face_bb[f, 5])
        e = max(
            max(face_bb[f, 3] - face_bb[f, 0], face_bb[f, 4] - face_bb[f, 1]),
            face_bb[f, 5] - face_bb[f, 2],
        )
        ext_sum += e
        ext_max = max(ext_max, e)
    if not (np.isfinite(lo0 + lo1 + lo2 + hi0 + hi1 + hi2)):
        # Non-finite positions: no contact this call (the solver's NaN guard reports it).
        grid[G_MASK] = 0.0
        return 0
    cell = max(ext_sum / nf, ext_max / _MAX_CELLS_PER_FACE_AXIS)
    if not cell > 0.0:
        cell = 1.0
    inv = 1.0 / cell
    ni = int((hi0 - lo0) * inv) + 1
    nj = int((hi1 - lo1) * inv) + 1
    nk = int((hi2 - lo2) * inv) + 1
    grid[G_OX] = lo0
    grid[G_OY] = lo1
    grid[G_OZ] = lo2
    grid[G_INV_CELL] = inv
    grid[G_NI] = ni
    grid[G_NJ] = nj
    grid[G_NK] = nk
    total = 0
    for f in range(nf):
        di = int((face_bb[f, 3] - lo0) * inv) - int((face_bb[f, 0] - lo0) * inv) + 1
        dj = int((face_bb[f, 4] - lo1) * inv) - int((face_bb[f, 1] - lo1) * inv) + 1
        dk = int((face_bb[f, 5] - lo2) * inv) - int((face_bb[f, 2] - lo2) * inv) + 1
        total += di * dj * dk
    if total > cell_items.shape[0]:
        return -total
    # A dense grid when it is small compared with the entries (cache-friendly, no collisions),
    # else a hash table of 2**k >= 2 total buckets (memory independent of the empty space).
    n_dense = float(ni) * float(nj) * float(nk)
    if n_dense <= 4.0 * total + 1024.0 and n_dense + 1.0 <= cell_start.shape[0]:
        size = ni * nj * nk
        mask = -1
    else:
        size = 16
        while size < 2 * total:
            size *= 2
        if size + 1 > cell_start.shape[0]:
            return -total
        mask = size - 1
    grid[G_MASK] = mask
    grid[G_NENTRIES] = total
    for b in range(size + 1):
        cell_start[b] = 0
    # Counting sort: count into cell_start[b], cumulate to the bucket ends, then fill while
    # decrementing so that cell_start[b] ends as the start of bucket b.
    for f in range(nf):
        i0 = int((face_bb[f, 0] - lo0) * inv)
        j0 = int((face_bb[f, 1] - lo1) * inv)
        k0 = int((face_bb[f, 2] - lo2) * inv)
        i1 = int((face_bb[f, 3] - lo0) * inv)
        j1 = int((face_bb[f, 4] - lo1) * inv)
        k1 = int((face_bb[f, 5] - lo2) * inv)
        for i in range(i0, i1 + 1):
            for j in range(j0, j1 + 1):
                for k in range(k0, k1 + 1):
                    cell_start[_bucket_id(i, j, k, nj, nk, mask)] += 1
    acc = 0
    for b in range(size):
        acc += cell_start[b]
        cell_start[b] = acc
    cell_start[size] = total
    for f in range(nf):
        i0 = int((face_bb[f, 0] - lo0) * inv)
        j0 = int((face_bb[f, 1] - lo1) * inv)
        k0 = int((face_bb[f, 2] - lo2) * inv)
        i1 = int((face_bb[f, 3] - lo0) * inv)
        j1 = int((face_bb[f, 4] - lo1) * inv)
        k1 = int((face_bb[f, 5] - lo2) * inv)
        for i in range(i0, i1 + 1):
            for j in range(j0, j1 + 1):
                for k in range(k0, k1 + 1):
                    b = _bucket_id(i, j, k, nj, nk, mask)
                    cell_start[b] -= 1
                    cell_items[cell_start[b]] = f
    return total


@njit(cache=True, inline="always")
def point_bucket(px, py, pz, grid):
    """Bucket id of the cell containing a point, or -1 outside the grid (no face can capture)."""
    if grid[G_NENTRIES] <= 0.0:
        return -1
    inv = grid[G_INV_CELL]
    fi = (px - grid[G_OX]) * inv
    fj = (py - grid[G_OY]) * inv
    fk = (pz - grid[G_OZ]) * inv
    # The comparisons are written so that NaN coordinates also fall outside.
    if not (fi >= 0.0 and fj >= 0.0 and fk >= 0.0):
        return -1
    if not (fi < grid[G_NI] and fj < grid[G_NJ] and fk < grid[G_NK]):
        return -1
    return _bucket_id(
        int(fi), int(fj), int(fk), int(grid[G_NJ]), int(grid[G_NK]), int(grid[G_MASK])
    )


@njit(cache=True, parallel=True)
def penetration_limits(x, faces, face_opp, fraction, face_pen):
    """Deepest accepted penetration behind every face into ``face_pen`` (m): ``fraction`` of the
    thickness of the face's element, the distance along the face's unit normal (right-hand
    rule, outward) from the centroid of the element's opposite face ``face_opp`` to the face's
    centroid (0 for an element turned inside out).

    A slave deeper than that behind a face is not on it: it came from elsewhere (the far side
    of a thin sheet, a fold or a jet a few elements thick, where the capture distance, a fraction
    of the face length, reaches through the master element).
    """
    for f in prange(faces.shape[0]):
        n0, n1, n2, n3 = faces[f, 0], faces[f, 1], faces[f, 2], faces[f, 3]
        nx, ny, nz = diagonal_cross(x, n0, n1, n2, n3)
        nl = np.sqrt(nx * nx + ny * ny + nz * nz)
        d = 0.0
        if nl > 0.0:
            for c, nc in ((0, nx), (1, ny), (2, nz)):
                cf = 0.25 * (x[n0, c] + x[n1, c] + x[n2, c] + x[n3, c])
                co = 0.25 * (
                    x[face_opp[f, 0], c] + x[face_opp[f, 1], c] + x[face_opp[f, 2], c]
                    + x[face_opp[f, 3], c]
                )  # fmt: skip
                d += nc / nl * (cf - co)
        face_pen[f] = fraction * max(d, 0.0)
