"""Plain-text progress lines of a campaign (stderr): done / failed / pending and an ETA."""

from __future__ import annotations

import sys
import time
from dataclasses import dataclass, field


def format_duration(seconds: float | None) -> str:
    """``1h02m``, ``3m05s`` or ``12s`` (``?`` when unknown)."""
    if seconds is None:
        return "?"
    s = int(round(seconds))
    if s >= 3600:
        return f"{s // 3600}h{(s % 3600) // 60:02d}m"
    if s >= 60:
        return f"{s // 60}m{s % 60:02d}s"
    return f"{s}s"


@dataclass
class Progress:
    """Counts of one campaign session and the line that shows them.

    The ETA is the session's throughput so far (runs finished per wall second, all workers
    together) applied to the runs still to do; unknown until the first run of the session ends.
    """

    name: str
    total: int
    done: int
    failed: int
    enabled: bool = True
    stream: object = None
    t0: float = field(default_factory=time.perf_counter)
    finished_here: int = 0

    @property
    def pending(self) -> int:
        return self.total - self.done - self.failed

    def eta(self) -> float | None:
        if self.finished_here == 0:
            return None
        rate = self.finished_here / max(time.perf_counter() - self.t0, 1e-9)
        return self.pending / rate

    def line(self, running: int = 0) -> str:
        el = time.perf_counter() - self.t0
        return (
            f"campaign {self.name}: {self.done}/{self.total} done, {self.failed} failed, "
            f"{self.pending} pending ({running} running) | elapsed {format_duration(el)}, "
            f"ETA {format_duration(self.eta()) if self.pending else '0s'}"
        )

    def finished(self, status: str) -> None:
        self.finished_here += 1
        if status == "done":
            self.done += 1
        else:
            self.failed += 1

    def show(self, running: int = 0, note: str = "") -> None:
        if self.enabled:
            stream = self.stream or sys.stderr
            print(self.line(running) + (f" | {note}" if note else ""), file=stream, flush=True)
