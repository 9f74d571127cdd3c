"""Element blocks and phases of the element pass (``fe_core.solver.topology``)."""

from __future__ import annotations

import numpy as np
import pytest

from fe_core.solver.topology import element_block_phases, thread_slots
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


@pytest.mark.parametrize("n_slots", [1, 2, 3])
def test_thread_slots_cut_each_phase_into_runs_of_balanced_work(n_slots):
    rng = np.random.default_rng(4)
    nb = 40
    work = rng.integers(1, 17, nb)
    phase_blocks = np.concatenate([np.sort(p) for p in np.array_split(rng.permutation(nb), 5)])
    phase_ptr = np.array([0, 8, 16, 24, 32, 40])
    slot_ptr = thread_slots(phase_ptr, phase_blocks, work, n_slots)
    slot_blocks = phase_blocks
    assert slot_ptr.shape == (5 * n_slots + 1,) and slot_ptr[-1] == nb
    # consecutive runs of each phase's list, in its order
    assert (np.diff(slot_ptr) >= 0).all()
    for ph in range(5):
        assert slot_ptr[ph * n_slots] == phase_ptr[ph]
        phase = phase_blocks[phase_ptr[ph] : phase_ptr[ph + 1]]
        loads = [
            work[slot_blocks[slot_ptr[ph * n_slots + t] : slot_ptr[ph * n_slots + t + 1]]].sum()
            for t in range(n_slots)
        ]
        # no slot exceeds an equal share by more than one block
        assert max(loads) <= work[phase].sum() / n_slots + work[phase].max()


def test_thread_slots_split_a_skewed_phase_better_than_equal_halves():
    """Equal halves of the block list would put 17 of the 20 chunks on one thread."""
    work = np.array([8, 8, 1, 1, 1, 1])
    slot_blocks = np.arange(6)
    slot_ptr = thread_slots(np.array([0, 6]), slot_blocks, work, 2)
    loads = [work[slot_blocks[slot_ptr[t] : slot_ptr[t + 1]]].sum() for t in range(2)]
    assert loads == [8, 12]


def test_slots_for_threads():
    from fe_core.solver.topology import SLOTS_PER_THREAD, slots_for_threads

    assert slots_for_threads(1) == 1
    assert slots_for_threads(2) == 2 * SLOTS_PER_THREAD
