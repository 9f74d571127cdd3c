"""Element blocks and phases of the element pass (``fe_core.solver.topology``)."""

from __future__ import annotations

import numpy as np
import pytest

from fe_core.solver.topology import element_block_phases
from tests.fe.helpers import grid


@pytest.mark.parametrize("block", [32, 64, 512])
def test_blocks_of_one_phase_share_no_node(block):
    nodes, conn = grid(10, 9, 11)
    rng = np.random.default_rng(0)
    conn = conn[rng.permutation(conn.shape[0])]  # no locality: many phases, still correct
    blk_elem, phase_ptr, phase_blocks = element_block_phases(conn, nodes.shape[0], block)
    nb = blk_elem.size - 1
    assert blk_elem[0] == 0 and blk_elem[-1] == conn.shape[0]
    assert np.all(np.diff(blk_elem)[:-1] == block)
    assert np.array_equal(np.sort(phase_blocks), np.arange(nb))  # each block in one phase
    for k in range(phase_ptr.size - 1):
        seen = np.zeros(nodes.shape[0], dtype=int)
        for b in phase_blocks[phase_ptr[k] : phase_ptr[k + 1]]:
            nodes_b = np.unique(conn[blk_elem[b] : blk_elem[b + 1]])
            seen[nodes_b] += 1
        assert seen.max() == 1


def test_layered_numbering_needs_few_phases():
    nodes, conn = grid(40, 40, 40)
    _, phase_ptr, _ = element_block_phases(conn, nodes.shape[0], 512)
    assert phase_ptr.size - 1 <= 4


def test_single_block():
    nodes, conn = grid(2, 2, 2)
    blk_elem, phase_ptr, phase_blocks = element_block_phases(conn, nodes.shape[0], 512)
    assert blk_elem.tolist() == [0, 8]
    assert phase_ptr.tolist() == [0, 1]
    assert phase_blocks.tolist() == [0]
