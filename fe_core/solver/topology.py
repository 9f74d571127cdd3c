"""Mesh topology used by the engine: blocks of elements that may add into nodes concurrently."""

from __future__ import annotations

import numpy as np
import scipy.sparse as sp
from numba import njit


def element_block_phases(
    conn: np.ndarray, n_nodes: int, block: int
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Blocks of ``block`` consecutive elements grouped into phases of node-disjoint blocks.

    The element pass adds each element's forces straight into the nodes; two threads may do so
    only for blocks that share no node. The blocks are coloured greedily (in block order, each
    takes the lowest colour none of its neighbours has) on the graph "shares a node"; a colour is
    a phase. A mesh numbered with some locality (every mesher here numbers in layers) needs a
    handful of phases.

    Parameters
    ----------
    conn : (ne, 8) int64
    n_nodes : int
    block : int
        Elements per block (a multiple of the element pass's chunk).

    Returns
    -------
    blk_elem : (nb + 1,) int64
        Block b holds the elements ``[blk_elem[b], blk_elem[b + 1])``.
    phase_ptr : (n_phases + 1,) int64
    phase_blocks : (nb,) int64
        The blocks of phase k are ``phase_blocks[phase_ptr[k]:phase_ptr[k + 1]]`` (ascending).
    """
    ne = conn.shape[0]
    nb = max(1, -(-ne // block))
    blk_elem = np.minimum(np.arange(nb + 1, dtype=np.int64) * block, ne)
    elem_block = np.repeat(np.arange(nb), 8 * np.diff(blk_elem))
    incidence = sp.csr_matrix(
        (np.ones(elem_block.size), (elem_block, conn.ravel())), shape=(nb, n_nodes)
    )
    adj = (incidence @ incidence.T).tocsr()
    color = np.full(nb, -1, dtype=np.int64)
    for b in range(nb):
        used = set(color[adj.indices[adj.indptr[b] : adj.indptr[b + 1]]].tolist())
        c = 0
        while c in used:
            c += 1
        color[b] = c
    phase_blocks = np.argsort(color, kind="stable").astype(np.int64)
    phase_ptr = np.searchsorted(color[phase_blocks], np.arange(color.max() + 2)).astype(np.int64)
    return blk_elem, phase_ptr, phase_blocks


#: slots (contiguous runs of a phase's blocks) per thread in the element pass, which hands them
#: out dynamically: a thread slowed by other work on its core takes fewer
SLOTS_PER_THREAD = 4


def slots_for_threads(threads: int) -> int:
    """Slots per phase of the element pass for ``threads`` threads (1 for one thread)."""
    return 1 if threads <= 1 else SLOTS_PER_THREAD * threads


@njit(cache=True)
def thread_slots(phase_ptr, phase_blocks, work, n_slots):
    """Each phase's blocks split among ``n_slots`` threads with balanced work.

    The element pass runs a phase's blocks in parallel, one slot per loop iteration. When the
    blocks differ in work (a subcycling level holds a few chunks of some blocks and all of
    others) equal numbers of blocks can leave one thread waiting for the other. Here the
    phase's blocks, in their order, are cut into ``n_slots`` contiguous runs of about equal work
    (a block goes to the slot its work's midpoint falls in, so no slot exceeds an equal share by
    more than one block). Contiguous runs of several blocks, not single blocks dealt out in
    turn: a slot keeps a region of the mesh and of the nodal arrays together (single-block
    longest-first lists moved the nodes' cache lines between the cores at every phase). The
    blocks of one phase share no node, so the split does not change the forces. The engine
    makes ``slots_for_threads`` slots (``SLOTS_PER_THREAD`` per thread) and has numba hand them
    out one at a time (``set_parallel_chunksize(1)``), so a thread slowed by other work on its
    core (a shared virtual CPU) takes fewer instead of holding up the phase.

    Parameters
    ----------
    phase_ptr : (n_phases + 1,) int64, phase_blocks : (nb,) int64
        Blocks per phase (``element_block_phases`` or a subset of it).
    work : (n_blocks,) int64
        Work of each block (its chunks to update), indexed by block id.
    n_slots : int
        Runs per phase (>= 1).

    Returns
    -------
    slot_ptr : (n_phases * n_slots + 1,) int64
        The blocks of slot ``t`` of phase ``k`` are
        ``phase_blocks[slot_ptr[k * n_slots + t]:slot_ptr[k * n_slots + t + 1]]`` (the slots of
        a phase are consecutive runs of its list).
    """
    n_ph = phase_ptr.shape[0] - 1
    slot_ptr = np.empty(n_ph * n_slots + 1, dtype=np.int64)
    slot_ptr[0] = 0
    for ph in range(n_ph):
        b0 = phase_ptr[ph]
        b1 = phase_ptr[ph + 1]
        total = 0
        for i in range(b0, b1):
            total += work[phase_blocks[i]]
        # slot t ends after the last block whose work's midpoint lies below (t + 1) / n of the
        # phase's work
        i = b0
        done = 0
        for t in range(n_slots):
            while i < b1 and (2 * done + work[phase_blocks[i]]) * n_slots < 2 * total * (t + 1):
                done += work[phase_blocks[i]]
                i += 1
            slot_ptr[ph * n_slots + t + 1] = i
        slot_ptr[(ph + 1) * n_slots] = b1
    return slot_ptr
