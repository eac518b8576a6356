"""Independent tasks (sweep variants, packings, ensemble seeds) in worker
processes or on a Dask cluster, one failure never losing the others
(:func:`executor`, :class:`Tasks`).

A task that raises is reported with its message (:func:`failure`).  A
worker process that dies (killed, out of memory, a crash of the
interpreter) breaks a :class:`concurrent.futures.ProcessPoolExecutor` and
every task in it: those tasks are then run again one at a time, each alone
in a fresh process, so that the innocent ones complete and only a task that
kills its worker again is reported, as :class:`WorkerDied`.  (Dask
reschedules the tasks of a dead worker itself and reports one that keeps
killing workers as ``KilledWorker``.)
"""

from __future__ import annotations

from concurrent.futures import ProcessPoolExecutor
from concurrent.futures.process import BrokenProcessPool
from contextlib import contextmanager

__all__ = ["Tasks", "WorkerDied", "executor", "failure"]


class WorkerDied(RuntimeError):
    """The worker process of a task died while it ran, alone in its process."""


def failure(err: BaseException) -> str:
    """The status of a failed task: ``failed: <exception type>: <message>``."""
    return f"failed: {type(err).__name__}: {err}"


class Tasks:
    """``submit(fn, *args) -> future`` and ``result(future)`` on a process
    pool of ``jobs`` workers that survives the death of a worker (module
    docstring), or on a Dask client (``client``)."""

    def __init__(self, jobs: int, client=None):
        self.jobs, self._client = jobs, client
        self._pool: ProcessPoolExecutor | None = (ProcessPoolExecutor(max_workers=jobs)
                                                  if client is None else None)
        self._calls: dict = {}  # future of the pool -> (fn, args), to run it again

    def submit(self, fn, *args):
        if self._client is not None:
            return self._client.submit(fn, *args, pure=False)
        assert self._pool is not None           # without a client
        try:
            fut = self._pool.submit(fn, *args)
        except BrokenProcessPool:  # an earlier task killed a worker: a fresh pool
            self._pool.shutdown(wait=True)
            self._pool = ProcessPoolExecutor(max_workers=self.jobs)
            fut = self._pool.submit(fn, *args)
        self._calls[fut] = (fn, args)
        return fut

    def result(self, fut):
        """The task's result; its exception re-raised; :class:`WorkerDied`
        when it kills its worker again when run alone."""
        if self._client is not None:
            return fut.result()
        try:
            return fut.result()
        except BrokenProcessPool:
            fn, args = self._calls[fut]
        with ProcessPoolExecutor(max_workers=1) as alone:
            try:
                return alone.submit(fn, *args).result()
            except BrokenProcessPool:
                raise WorkerDied("the worker process died (killed, out of memory or a crash "
                                 "of the interpreter)") from None

    def close(self) -> None:
        if self._pool is not None:
            self._pool.shutdown(wait=True)


@contextmanager
def executor(jobs: int, dask: str | None):
    """:class:`Tasks` on a process pool of ``jobs`` workers (``dask``
    None), a Dask LocalCluster of ``jobs`` worker processes on the loopback
    interface (``dask`` "local"), or the Dask scheduler at the address
    ``dask``.  ValueError (one line) without Dask or when the scheduler
    cannot be reached."""
    if int(jobs) != jobs or jobs < 1:
        raise ValueError(f"jobs = {jobs!r}; expected an integer >= 1")
    if dask is None:
        tasks = Tasks(int(jobs))
        try:
            yield tasks
        finally:
            tasks.close()
        return
    try:
        from distributed import Client, LocalCluster
    except ImportError:
        raise ValueError("--dask needs Dask: pip install 'micropolar-dem[dask]'") from None
    if dask == "local":
        cluster = LocalCluster(n_workers=int(jobs), threads_per_worker=1, processes=True,
                               host="127.0.0.1", dashboard_address=None)
    else:
        cluster = None
    try:
        try:
            client = Client(cluster if cluster is not None else dask, timeout="20s")
        except OSError as err:
            raise ValueError(f"--dask {dask}: cannot reach the scheduler ({err})") from None
        with client:
            yield Tasks(int(jobs), client)
    finally:
        if cluster is not None:
            cluster.close()
