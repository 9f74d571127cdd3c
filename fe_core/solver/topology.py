"""Mesh topology used by the engine: blocks of elements that may add into nodes concurrently."""

from __future__ import annotations

import numpy as np
import scipy.sparse as sp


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
