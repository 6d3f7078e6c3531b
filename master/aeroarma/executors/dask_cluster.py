"""The dask.distributed executor: a sweep's points as tasks on a LocalCluster or a running cluster.

What a task carries (docs/architecture.md, "Executors"): the task object (plain data: the sweep's
configuration), the item (a density) and the FMU files' bytes, scattered once per file and keyed by
the FMU's GUID (a hash of its content), so that each worker unpacks each file once into its own
temporary folder. Workers need the installed package and nothing of the submitting machine.
Dask reruns a task whose worker died on another worker (the result is the same: a point depends on
its arguments only); results come back as plain data, as each finishes.
"""

from __future__ import annotations

import contextlib
import gc
import logging
import os
import sys
import tempfile
import time
from pathlib import Path
from typing import Callable, Iterable, Iterator

from ..errors import ExecutorError
from ..progress import PointsBar
from .address import SchedulerAddress, parse_scheduler_address, probe_scheduler

__all__ = ["CONNECT_TIMEOUT", "DaskExecutor", "unpacked_fmu"]

log = logging.getLogger(__name__)

CONNECT_TIMEOUT = 5.0  # s: a scheduler that has not answered by then is reported, not waited for
# s: the least the client is given after the probe (which shares CONNECT_TIMEOUT with it), so that a
# scheduler that greeted late is not refused for the probe's sake
CLIENT_LEAST_TIME = 1.0


def _distributed():
    try:
        import distributed
    except ImportError as error:
        raise ExecutorError(f"--workers and --scheduler run the points on Dask, which is not installed here "
                            f"({error}): pip install 'aeroarma[dask]'") from error
    return distributed


class DaskExecutor:
    """Points as dask.distributed tasks.

    Parameters
    ----------
    workers : int, optional
        Start a LocalCluster of this many worker processes (one task at a time each).
    scheduler : str, optional
        Or connect to the scheduler at this address (tcp://host:port).
    threads_per_worker : int, optional
        The OpenMP threads of each local worker's solver (1 by default).
    connect_timeout : float, optional
        How long a scheduler has to greet as Dask and register the client [s] (CONNECT_TIMEOUT).

    Raises
    ------
    ExecutorError
        Dask not installed, a malformed scheduler address, or a scheduler that does not answer as
        Dask within `connect_timeout`.
    """

    def __init__(self, workers: int | None = None, scheduler: str | None = None, threads_per_worker: int = 1,
                 connect_timeout: float = CONNECT_TIMEOUT):
        distributed = _distributed()
        self.cluster, self.address, self._shipped = None, scheduler, {}
        if scheduler is not None:
            address = parse_scheduler_address(scheduler)
            self.client, self.address = _scheduler_client(distributed, address, connect_timeout), address.url
        else:
            import dask
            threads = str(threads_per_worker)
            # each worker process runs one task at a time; its solver gets the OpenMP threads (set
            # before the worker starts, so that the OpenMP runtime reads it when it loads)
            with dask.config.set({"distributed.nanny.pre-spawn-environ.OMP_NUM_THREADS": threads}):
                self.cluster = distributed.LocalCluster(
                    n_workers=workers, threads_per_worker=1, processes=True, dashboard_address=":0",
                    silence_logs=logging.ERROR, env={"OMP_NUM_THREADS": threads})
            self.client = distributed.Client(self.cluster, set_as_default=False)
            self.address = self.cluster.scheduler_address
        self.workers = max(1, sum(self.client.nthreads().values()))
        link = self.client.dashboard_link
        log.info("Dask: scheduler %s, %d worker thread(s), dashboard %s", self.address, self.workers, link)
        print(f"Dask dashboard: {link} (scheduler {self.address}, {self.workers} worker threads)", file=sys.stderr)

    def __repr__(self) -> str:
        where = "LocalCluster" if self.cluster is not None else "cluster"
        return f"DaskExecutor({where} at {self.address}, {self.workers} workers)"

    def _ship(self, path: Path):
        """A future of (GUID, file name, bytes) of an FMU, scattered once per GUID."""
        from fmpy import read_model_description
        guid = read_model_description(str(path)).guid
        if guid not in self._shipped:
            payload = (guid, Path(path).name, Path(path).read_bytes())
            self._shipped[guid] = self.client.scatter(payload, hash=False)
        return self._shipped[guid]

    def map(self, task: Callable, items: Iterable) -> Iterator:
        """task(item) for each item as Dask tasks, yielded as each finishes, with a bar of points.

        The task's FMU files are scattered once per GUID; tasks not finished when the map is abandoned
        (an error, an interrupt) are cancelled.

        Parameters
        ----------
        task : callable
            The task, with ``files`` and ``relocated(files)`` (and, optionally, ``label`` for the bar).
        items : iterable
            What the task is called on.

        Yields
        ------
        object
            Each item's result, in the order they finish; a task's exception is raised here.
        """
        distributed = _distributed()
        items = list(items)
        files = [(str(path), self._ship(path)) for path in task.files]
        paths = [p for p, _ in files]
        futures = [self.client.submit(_run_remote, task, item, paths, *(f for _, f in files), pure=False)
                   for item in items]
        bar = PointsBar(getattr(task, "label", "points"), len(items))
        bar(0, min(len(items), self.workers))
        finished = 0
        try:
            for future in distributed.as_completed(futures, loop=self.client.loop):
                finished += 1
                bar(finished, min(len(items) - finished, self.workers))
                yield future.result()  # a task's exception is raised here, with its traceback
        finally:
            for future in futures:  # an abandoned map (an error, an interrupt) leaves nothing running
                if not future.done():
                    future.cancel()

    def close(self) -> None:
        """Disconnect; a LocalCluster started here is shut down."""
        self.client.close()
        if self.cluster is not None:
            self.cluster.close()

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()


def _scheduler_client(distributed, address: SchedulerAddress, timeout: float):
    """A Client of the scheduler at the address, once a probe has seen it greet as Dask.

    The probe (executors/address.py) answers for silent, web and other non-Dask servers within
    `timeout`; the client is given the time left, at least CLIENT_LEAST_TIME.
    """
    start = time.monotonic()
    probe_scheduler(address, timeout, _tls_context(distributed, address))
    left = max(timeout - (time.monotonic() - start), CLIENT_LEAST_TIME)
    failure = None
    try:
        return _quiet_client(distributed)(address.url, timeout=f"{left:.3f}s", set_as_default=False)
    except Exception as error:  # whatever registering raised: a timeout, a closed comm, a version refused
        failure = (f"--scheduler {address.url}: {address.where} greeted as a Dask scheduler but did not register "
                   f"this client within {timeout:g} s ({_described(error)})")
    # raised outside the handler, so that no traceback keeps the failed connection's objects alive
    # and the collection below finds them
    _collect_quietly()
    raise ExecutorError(failure)


def _described(error: BaseException) -> str:
    text = str(error)
    return f"{type(error).__name__}: {text}" if text else type(error).__name__


def _tls_context(distributed, address: SchedulerAddress):
    """The client's TLS context for a tls:// address, from Dask's configuration (as Client takes it)."""
    if address.scheme != "tls":
        return None
    context = distributed.Security().get_connection_args("client").get("ssl_context")
    if context is None:
        raise ExecutorError(f"--scheduler {address.url}: a tls:// scheduler needs this client's certificates in "
                            "Dask's configuration (distributed.comm.tls.ca-file, distributed.comm.tls.client.cert "
                            "and .key); none are set")
    return context


def _quiet_client(distributed):
    """distributed.Client, closed at once when its construction fails.

    A half-built Client is otherwise closed by its __del__, which waits up to twice its timeout on
    a connection that is not there and prints the TimeoutError's traceback, at exit at the latest.
    """
    class QuietClient(distributed.Client):
        def __init__(self, *args, **kwargs):
            try:
                super().__init__(*args, **kwargs)
            except BaseException:
                with contextlib.suppress(Exception):
                    self.close(timeout=CLIENT_LEAST_TIME)
                self.status = "closed"  # whatever the close achieved: __del__ is not to try again
                raise
    return QuietClient


def _collect_quietly() -> None:
    """Collect the objects of a failed connection now, their warnings muted.

    The comm a failed registration leaves open warns "Closing dangling stream" when it is collected
    (at exit otherwise): nothing the user can act on once the failure is reported.
    """
    dask_log = logging.getLogger("distributed")
    level = dask_log.level
    dask_log.setLevel(logging.CRITICAL)
    try:
        gc.collect()
    finally:
        dask_log.setLevel(level)


def unpacked_fmu(guid: str, name: str, data: bytes) -> Path:
    """The FMU file on this worker: written once per GUID under the temporary folder, atomically.

    Parameters
    ----------
    guid : str
        The FMU's GUID (its folder's name, alphanumerics and hyphens kept).
    name : str
        The FMU's file name.
    data : bytes
        The FMU file's content.

    Returns
    -------
    Path
        The file, TMPDIR/aeroarma-fmus/GUID/NAME.
    """
    folder = Path(tempfile.gettempdir()) / "aeroarma-fmus" / "".join(c for c in guid if c.isalnum() or c == "-")
    path = folder / name
    if not path.exists():
        folder.mkdir(parents=True, exist_ok=True)
        partial = folder / f".{name}.{os.getpid()}.{time.monotonic_ns()}"
        partial.write_bytes(data)
        os.replace(partial, path)
    return path


def _run_remote(task, item, paths: list[str], *payloads: tuple[str, str, bytes]):
    """On a worker: the task with its FMU files unpacked here, on the item."""
    local = {Path(path): unpacked_fmu(*payload) for path, payload in zip(paths, payloads)}
    return task.relocated(local)(item)
