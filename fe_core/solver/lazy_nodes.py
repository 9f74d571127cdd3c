"""Lazy nodes of a subcycled run: their force-free drifts inside a window taken together.

With element subcycling (``fe_core.solver.subcycling``) a node whose elements are all on the top
level ``K``, that is not in a contact surface or a tie, and whose elements conduct heat on levels
``>= K`` carries no force between the ends of the top level's windows: its kick there is the
identity and its drift ``x += dt v`` (v constant) can wait. The fused kick-drift
(``fe_core.solver.nodal.kick_drift``) skips such nodes on the ``2^K - 2`` cycles inside a window
and adds the pending steps one by one, in order, before the last cycle, whose end the top
level's force needs. The same additions in the same order: bitwise the same run. Nothing else
reads such a node's position inside a window (docs/design.md, "Time integration").
"""

from __future__ import annotations

import numpy as np

from fe_core.solver.nodal import LAZY_CATCH_UP, LAZY_DEFER, LAZY_NOW, NODE_LAZY, catch_up


class LazyNodes:
    """The engine's lazy-node state: which nodes may be lazy and the drifts they have not taken.

    Parameters
    ----------
    asm : Assembly
        The run's assembly.
    code : (n,) uint8
        The engine's node codes (``nodal.node_codes``); the lazy bit is set in it by
        :meth:`assign`.
    window : int
        Cycles of the top level's window (``LevelSchedule.window``).
    allowed : bool
        False turns the lazy nodes off (mass scaling changes velocities inside a window;
        cohesive interfaces are not among the excluded surfaces).

    Attributes
    ----------
    on : bool
        Lazy nodes in use (``allowed`` and a window of more than two cycles).
    n_pending : int
        Drifts the lazy nodes have not taken yet (in ``pending``).
    """

    def __init__(self, asm, code: np.ndarray, window: int, allowed: bool):
        self.window = window
        self.on = allowed and window > 2
        self.pending = np.zeros(window)
        self.n_pending = 0
        if self.on:
            busy = np.zeros(asm.n_nodes, dtype=np.bool_)
            for cp in asm.contact_passes:
                busy[cp.slave_nodes] = True
                busy[cp.faces.ravel()] = True
            if asm.tie_slaves is not None:
                busy[asm.tie_slaves] = True
                busy[asm.tie_masters.ravel()] = True
            # the codes with the lazy bit on every node that may be lazy
            self.base = np.where(busy, code, code | NODE_LAZY).astype(np.uint8)

    def assign(self, sched, code: np.ndarray) -> None:
        """The lazy bits of ``code`` for the levels ``sched`` has just assigned."""
        if self.on:
            sched.lazy_codes(self.base, code)

    def mode(self, cycle: int, fuse: bool, x: np.ndarray, v: np.ndarray, code) -> int:
        """How the kick-drift closing the step that brought the count to ``cycle`` treats the
        lazy nodes (``nodal.LAZY_*``). Their drift waits inside the top level's window and is
        taken before its last cycle; a cycle that is not fused updates every node, so the
        pending drifts are taken first."""
        if not self.on:
            return LAZY_NOW
        if not fuse:
            self.catch_up(x, v, code)
            return LAZY_NOW
        m = cycle % self.window
        if m == 0:
            return LAZY_NOW
        return LAZY_CATCH_UP if m == self.window - 1 else LAZY_DEFER

    def stepped(self, mode: int, dt_next: float) -> None:
        """Book the kick-drift just made in ``mode`` (its drift of ``dt_next``)."""
        if mode == LAZY_DEFER:
            self.pending[self.n_pending] = dt_next
            self.n_pending += 1
        elif mode == LAZY_CATCH_UP:
            self.n_pending = 0

    def catch_up(self, x: np.ndarray, v: np.ndarray, code: np.ndarray) -> None:
        """The pending drifts of the lazy nodes (before an update of every node, or a stop)."""
        if self.n_pending:
            catch_up(x, v, code, self.pending, self.n_pending)
            self.n_pending = 0
