"""A DEM run whose snapshot files are read once: the one pass of a comparison.

:func:`compare.compare_runs` (the path, the band analysis, the stages, the
Cosserat profiles, the kinematic test) and :func:`compare.write_report`
(pictures of particles) ask for the same snapshots several times and in
no single order (a strain window pairs snapshot k with k + w, the band
profiles pair the onset with stage 3).  :class:`CachedRun` keeps every
snapshot it has read, so that each file is read from disk once per
comparison; ``loads`` counts the reads.  Memory: one snapshot of N disks
and C contacts holds about 8 (8 N + 13 C) bytes (N = 8000: about 2 MB; a
61-snapshot run about 120 MB).
"""

from __future__ import annotations

import dem

__all__ = ["CachedRun", "cached_run"]


class CachedRun:
    """``run`` (a :class:`dem.Run`) with :meth:`snapshot` memoised; every
    other attribute is the run's own."""

    def __init__(self, run: dem.Run) -> None:
        self._run = run
        self._snapshots: dict = {}
        #: number of snapshot files read from disk so far
        self.loads = 0

    def __getattr__(self, name):
        return getattr(self._run, name)

    def snapshot(self, k: int) -> dem.Snapshot:
        """Snapshot ``k`` (negative from the end), read from disk the first
        time only (IndexError out of range, as :meth:`dem.Run.snapshot`)."""
        n = self._run.n_snapshots
        if not -n <= k < n:
            raise IndexError(f"snapshot index {k} out of range for {n} snapshots")
        k %= n
        if k not in self._snapshots:
            self._snapshots[k] = self._run.snapshot(k)
            self.loads += 1
        return self._snapshots[k]

    def __repr__(self) -> str:
        return f"CachedRun({self._run!r}, loaded={sorted(self._snapshots)})"


def cached_run(run: dem.Run | CachedRun) -> CachedRun:
    """``run`` as a :class:`CachedRun` (itself if it is one already)."""
    return run if isinstance(run, CachedRun) else CachedRun(run)
