"""Contact surfaces of hex meshes: exterior faces, plane filters, surface nodes, nodal areas.

All functions are linear in the mesh size. ``exterior_faces`` finds the faces used by exactly one
element with an open-addressing hash table keyed on the sorted node ids of each face (Teschner et
al. 2003 style spatial/topological hashing), instead of an O(n log n) row sort.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from fe_core.element.hex8_kinematics import HEX_FACES
from fe_core.errors import InputError

from .quad import quad_area

_WHERE = "fe_core.contact.surface"


def _check_elements(elements: np.ndarray) -> np.ndarray:
    e = np.asarray(elements)
    if e.ndim != 2 or e.shape[1] != 8 or not np.issubdtype(e.dtype, np.integer):
        raise InputError(_WHERE, "elements", f"{e.dtype} {e.shape}", "an int (n_elems, 8) array")
    if e.size and e.min() < 0:
        raise InputError(_WHERE, "elements", int(e.min()), "node ids >= 0")
    return np.ascontiguousarray(e, dtype=np.int64)


def _check_faces(faces: np.ndarray) -> np.ndarray:
    fa = np.asarray(faces)
    if fa.ndim != 2 or fa.shape[1] != 4 or not np.issubdtype(fa.dtype, np.integer):
        raise InputError(_WHERE, "faces", f"{fa.dtype} {fa.shape}", "an int (n_faces, 4) array")
    return np.ascontiguousarray(fa, dtype=np.int64)


@njit(cache=True)
def _face_counts(keys, table_bits):
    """Occurrences of each sorted face key; ``first[i]`` is the index of the first equal key.

    ``keys`` is ``(m, 4)`` int64 with each row sorted. Open addressing with linear probing in a
    table of ``2**table_bits >= 2 m`` slots: expected O(1) probes per face, so O(m) in total.
    """
    m = keys.shape[0]
    size = 1 << table_bits
    mask = size - 1
    slot = np.full(size, -1, dtype=np.int64)
    count = np.zeros(m, dtype=np.int64)
    first = np.empty(m, dtype=np.int64)
    for i in range(m):
        k0, k1, k2, k3 = keys[i, 0], keys[i, 1], keys[i, 2], keys[i, 3]
        h = (k0 * 73856093) ^ (k1 * 19349663) ^ (k2 * 83492791) ^ (k3 * 2654435761)
        s = h & mask
        while True:
            j = slot[s]
            if j < 0:
                slot[s] = i
                first[i] = i
                count[i] = 1
                break
            if keys[j, 0] == k0 and keys[j, 1] == k1 and keys[j, 2] == k2 and keys[j, 3] == k3:
                first[i] = j
                count[j] += 1
                break
            s = (s + 1) & mask
    return first, count


def exterior_face_ids(elements: np.ndarray) -> np.ndarray:
    """Faces used by exactly one element as ``6 element + local face`` (``HEX_FACES``), sorted.

    The order of ``exterior_faces``; ``fe_core.mesh`` face sets store their rows this way.

    Raises
    ------
    InputError
        Bad array, or a face shared by more than two elements (non-manifold mesh).
    """
    e = _check_elements(elements)
    if e.shape[0] == 0:
        return np.zeros(0, dtype=np.int64)
    all_faces = e[:, HEX_FACES].reshape(-1, 4)  # (6 ne, 4), outward order
    keys = np.sort(all_faces, axis=1)
    bits = max(4, int(np.ceil(np.log2(2 * keys.shape[0]))))
    first, count = _face_counts(keys, bits)
    if count.max() > 2:
        bad = int(np.argmax(count))
        raise InputError(
            _WHERE,
            "elements",
            f"face {all_faces[bad].tolist()} shared by {int(count[bad])}",
            "a manifold mesh (each face in one or two elements)",
        )
    once = count[first] == 1
    return np.flatnonzero(once).astype(np.int64)


def exterior_faces(elements: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Faces used by exactly one element, with outward node order.

    Parameters
    ----------
    elements : (n_elems, 8) int
        Hex connectivity in the conventions' node order (positive volume).

    Returns
    -------
    faces : (n_faces, 4) int64
        Node ids counter-clockwise seen from outside (``HEX_FACES`` order of the owning element).
    face_elem : (n_faces,) int64
        Element each face belongs to.

    Raises
    ------
    InputError
        Bad array, or a face shared by more than two elements (non-manifold mesh).
    """
    e = _check_elements(elements)
    idx = exterior_face_ids(e)
    elem = idx // 6
    faces = e[elem[:, None], HEX_FACES[idx % 6]].reshape(-1, 4)
    return np.ascontiguousarray(faces), elem


def opposite_faces(elements: np.ndarray, faces: np.ndarray, face_elem: np.ndarray) -> np.ndarray:
    """The face opposite every face of ``faces`` in its element (hex8 faces come in opposite
    pairs ``HEX_FACES[2k]``, ``HEX_FACES[2k + 1]``).

    Parameters
    ----------
    elements : (n_elems, 8) int
        Hex connectivity.
    faces : (nf, 4) int
        Faces of the elements ``face_elem`` (any node order).
    face_elem : (nf,) int
        Element of every face.

    Returns
    -------
    (nf, 4) int64
        Nodes of the opposite face, in ``HEX_FACES`` order.

    Raises
    ------
    InputError
        A face that is not a face of its element.
    """
    e = _check_elements(elements)
    fc = _check_faces(faces)
    fe = np.asarray(face_elem, dtype=np.int64)
    local = e[fe][:, HEX_FACES]  # (nf, 6, 4)
    match = np.all(np.sort(local, axis=2) == np.sort(fc, axis=1)[:, None, :], axis=2)
    found = match.any(axis=1)
    if not found.all():
        bad = int(np.flatnonzero(~found)[0])
        raise InputError("opposite_faces", "faces", bad, "faces of their elements face_elem")
    idx = np.argmax(match, axis=1)
    return np.ascontiguousarray(local[np.arange(len(fc)), idx ^ 1], dtype=np.int64)


def faces_on_plane(
    nodes: np.ndarray, faces: np.ndarray, axis: int, value: float, tol: float
) -> np.ndarray:
    """Mask of faces whose four nodes lie on the plane ``x[axis] = value`` within ``tol`` (m).

    Used to drop symmetry-plane faces from a contact surface: ``faces[~mask]``.
    """
    fa = _check_faces(faces)
    if axis not in (0, 1, 2):
        raise InputError(_WHERE, "axis", axis, "0, 1 or 2")
    if not (np.isfinite(tol) and tol >= 0.0):
        raise InputError(_WHERE, "tol", tol, "a finite value >= 0")
    c = np.asarray(nodes, dtype=np.float64)[:, axis]
    return np.all(np.abs(c[fa] - value) <= tol, axis=1)


def surface_nodes(faces: np.ndarray) -> np.ndarray:
    """Sorted unique node ids of a face set, int64 (linear time: a mark array, no sort)."""
    fa = _check_faces(faces)
    if fa.size == 0:
        return np.zeros(0, dtype=np.int64)
    mark = np.zeros(int(fa.max()) + 1, dtype=bool)
    mark[fa.ravel()] = True
    return np.flatnonzero(mark).astype(np.int64)


@njit(cache=True)
def _node_owner(elements, n_nodes):
    owner = np.full(n_nodes, -1, dtype=np.int64)
    for e in range(elements.shape[0]):
        for a in range(8):
            n = elements[e, a]
            if owner[n] < 0:
                owner[n] = e
    return owner


def node_to_element(elements: np.ndarray, nodes_subset: np.ndarray) -> np.ndarray:
    """One element adjacent to each node of ``nodes_subset`` (the lowest-numbered one).

    Contact heat of a slave node goes to this element (``slave_elem`` of ``contact_pass``).

    Returns
    -------
    (len(nodes_subset),) int64
    """
    e = _check_elements(elements)
    sub = np.asarray(nodes_subset, dtype=np.int64)
    n_nodes = int(max(e.max(initial=-1), sub.max(initial=-1))) + 1
    owner = _node_owner(e, n_nodes)[sub]
    if np.any(owner < 0):
        bad = int(sub[np.argmax(owner < 0)])
        raise InputError(_WHERE, "nodes_subset", bad, "nodes used by at least one element")
    return owner


@njit(cache=True)
def _face_areas(nodes, faces):
    out = np.empty(faces.shape[0])
    for k in range(faces.shape[0]):
        out[k] = quad_area(nodes, faces[k, 0], faces[k, 1], faces[k, 2], faces[k, 3])
    return out


def nodal_areas(nodes: np.ndarray, faces: np.ndarray, n_nodes: int) -> np.ndarray:
    """Tributary area per node (m^2): a quarter of each face's area to each of its nodes.

    Returns
    -------
    (n_nodes,) float64
        Zero for nodes not on ``faces``; sums to the total face area.
    """
    fa = _check_faces(faces)
    if fa.size and fa.max() >= n_nodes:
        raise InputError(_WHERE, "n_nodes", n_nodes, f"> largest face node id {int(fa.max())}")
    x = np.ascontiguousarray(nodes, dtype=np.float64)
    area = _face_areas(x, fa)
    return np.bincount(fa.ravel(), weights=np.repeat(0.25 * area, 4), minlength=n_nodes)


def local_faces(faces: np.ndarray, nodes: np.ndarray, n_nodes: int) -> np.ndarray:
    """``faces`` (nf, 4) with each node id replaced by its position in ``nodes`` (-1 for a node
    not in it): the input of :func:`subset_nodal_areas`."""
    fa = _check_faces(faces)
    pos = np.full(int(n_nodes), -1, dtype=np.int64)
    pos[np.asarray(nodes, dtype=np.int64)] = np.arange(len(nodes), dtype=np.int64)
    return pos[fa]


@njit(cache=True)
def subset_nodal_areas(x, faces, local, out):
    """:func:`nodal_areas` at a subset of the nodes, without a full-size array: ``out[i]`` the
    tributary area of node ``i`` of the subset (``local = local_faces(faces, subset, n)``).
    Summed in the order of ``nodal_areas`` (face, then corner): bitwise its values."""
    out[:] = 0.0
    for k in range(faces.shape[0]):
        a = 0.25 * quad_area(x, faces[k, 0], faces[k, 1], faces[k, 2], faces[k, 3])
        for c in range(4):
            i = local[k, c]
            if i >= 0:
                out[i] += a
