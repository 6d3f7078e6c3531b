"""Executors: what runs a sweep's points (densities of a TM or ARMA sweep, velocities, Mach numbers).

An executor maps a task over items and yields the results as they finish:

- `SerialExecutor` (the default): in this process, one after another, in order; Dask is not imported;
- `DaskExecutor`: as dask.distributed tasks, on a LocalCluster of N worker processes started here
  (`--workers N`, one OpenMP thread each unless `--threads-per-worker`) or on a running cluster
  (`--scheduler ADDRESS`). Tasks carry the FMU files' bytes, so workers need only the installed package.

A task is a callable with `files` (the FMU files it reads) and `relocated(files)` (the same task
reading them elsewhere): sweep.PointTask is one. Results are plain data; the submitting process
writes them (docs/architecture.md, "Executors").
"""

from __future__ import annotations

from typing import Callable, Iterable, Iterator, Protocol

from .serial import SerialExecutor

__all__ = ["Executor", "SerialExecutor", "make_executor", "add_executor_arguments"]


class Executor(Protocol):
    """map(task, items) yields task(item) for each item as each finishes (in order when serial)."""

    def map(self, task: Callable, items: Iterable) -> Iterator:
        """task(item) for each item, yielded as each finishes (in the order of the items when serial).

        Parameters
        ----------
        task : callable
            The task, with ``files`` and ``relocated(files)`` (see the module).
        items : iterable
            What the task is called on (densities, velocities, Mach numbers).

        Yields
        ------
        object
            Each item's result; a task's exception is raised where its result would be.
        """
        ...

    def close(self) -> None:
        """Release what the executor holds (a Dask client, a LocalCluster started for it)."""
        ...


def make_executor(workers: int | None = None, scheduler: str | None = None,
                  threads_per_worker: int | None = None) -> Executor:
    """The executor the command line asks for: serial without workers or a scheduler.

    Parameters
    ----------
    workers : int, optional
        --workers: the worker processes of a LocalCluster started here.
    scheduler : str, optional
        --scheduler: the address of a running Dask scheduler (tcp://host:port or tls://).
    threads_per_worker : int, optional
        --threads-per-worker: each local worker's OpenMP threads (1 when not given).

    Returns
    -------
    Executor
        A SerialExecutor, or a DaskExecutor.

    Raises
    ------
    ExecutorError
        A worker or thread count below 1, both workers and a scheduler, threads without workers,
        more workers than the machine holds (executors/limits.py), a malformed scheduler address,
        Dask not installed, or a scheduler that does not answer as Dask within CONNECT_TIMEOUT
        (executors/address.py).
    """
    from ..errors import ExecutorError
    for name, value in (("--workers", workers), ("--threads-per-worker", threads_per_worker)):
        if value is not None and value < 1:
            raise ExecutorError(f"{name} {value}: must be a whole number >= 1")
    if workers is not None and scheduler is not None:
        raise ExecutorError(f"--workers {workers} and --scheduler {scheduler}: give one (a scheduler's cluster "
                            "has its own workers)")
    if threads_per_worker is not None and workers is None:
        raise ExecutorError("--threads-per-worker needs --workers (a running cluster's workers have theirs)")
    if workers is None and scheduler is None:
        return SerialExecutor()
    # refused here, at once and before Dask is imported: a malformed address, too many workers
    if scheduler is not None:
        from .address import parse_scheduler_address
        parse_scheduler_address(scheduler)
    if workers is not None:
        from .limits import check_worker_count
        check_worker_count(workers, threads_per_worker or 1)
    from .dask_cluster import DaskExecutor
    return DaskExecutor(workers=workers, scheduler=scheduler, threads_per_worker=threads_per_worker or 1)


def add_executor_arguments(command) -> None:
    """--workers, --threads-per-worker and --scheduler on an argparse command that sweeps.

    Parameters
    ----------
    command : argparse.ArgumentParser
        The command's parser; the options go in a group of their own.
    """
    group = command.add_argument_group("where the sweep's points run (default: this process, one after another)")
    group.add_argument("--workers", type=int, metavar="N", help="run the points as Dask tasks on a LocalCluster of N "
                       "worker processes on this machine (needs the dask extra: pip install 'aeroarma[dask]'; at "
                       "most what the cores, the memory and the process limit hold)")
    group.add_argument("--threads-per-worker", type=int, metavar="T", help="OpenMP threads of each worker's CFD "
                       "solver (default 1; N x T should not exceed the cores, and may not exceed 4 a core)")
    group.add_argument("--scheduler", metavar="ADDRESS", help="run the points on a running Dask cluster, e.g. "
                       "tcp://10.0.0.5:8786, or tls:// with certificates in Dask's configuration (its workers need "
                       "aeroarma installed, nothing else)")
