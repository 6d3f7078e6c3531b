"""How many local Dask workers this machine holds, checked before a LocalCluster starts.

`--workers N --threads-per-worker T` is bounded three ways (docs/decisions.md, "Dask addresses and
worker counts"):

- cores: N x T <= CORES_MULTIPLE x the cores this process may run on. A sweep's points are
  CPU-bound; past a few threads a core each only runs slower, and a count far beyond is a typo;
- memory: N x WORKER_MEMORY <= the memory available (the system's, or the cgroup's if less);
- processes: CLUSTER_TASKS + N x (WORKER_TASKS + T) <= RLIMIT_NPROC's soft limit minus the tasks
  the user already runs. On Linux the limit counts threads, and a worker has several; it does not
  hold root (in the initial user namespace), for whom this bound is not applied.

The per-worker figures were measured here (Dask 2026.11, Python 3.11, models/typical_section with
--workers 2): a worker process holds 67 MB idle (RSS) and 182 MB at its peak running points, with 4 threads
at OMP_NUM_THREADS=1; the LocalCluster adds 8 threads to this process and a resource tracker process.
"""

from __future__ import annotations

import os
from pathlib import Path
from typing import NamedTuple

from ..errors import ExecutorError

try:
    import resource
except ImportError:  # not on a Unix: no process limit to read
    resource = None

__all__ = ["Capacity", "machine_capacity", "worker_bounds", "check_worker_count", "exempt_from_task_limit"]

CORES_MULTIPLE = 4  # worker threads a core
WORKER_MEMORY = 200 * 10**6  # bytes a worker process is taken to hold (182 MB measured at its peak)
WORKER_TASKS = 3  # threads of a worker process besides its OpenMP threads (4 measured with one)
CLUSTER_TASKS = 10  # threads the cluster adds to this process (8) and its resource tracker (1), rounded up
CAP_SYS_ADMIN, CAP_SYS_RESOURCE = 21, 24  # the capabilities that lift RLIMIT_NPROC (linux/capability.h)


class Capacity(NamedTuple):
    """What this machine offers to new worker processes (None: not known, or no limit)."""

    cores: int
    memory: int | None  # bytes available
    task_limit: int | None  # RLIMIT_NPROC's soft limit (tasks: processes and threads)
    tasks: int | None  # tasks the user runs now


def machine_capacity() -> Capacity:
    """The cores, available memory and process limit of this machine for this user, now."""
    return Capacity(_cores(), _available_memory(), _task_limit(), _user_tasks())


def _cores() -> int:
    try:
        return len(os.sched_getaffinity(0))  # the cores this process may run on (a cpuset, taskset)
    except AttributeError:  # not on Linux
        return os.cpu_count() or 1


def _available_memory() -> int | None:
    """MemAvailable of /proc/meminfo, or the cgroup's limit minus its usage if that is less."""
    try:
        fields = dict(line.split(":", 1) for line in Path("/proc/meminfo").read_text().splitlines() if ":" in line)
        available = int(fields["MemAvailable"].split()[0]) * 1024
    except (OSError, KeyError, ValueError):
        return None
    for limit, usage in (("memory.max", "memory.current"),  # cgroup v2
                         ("memory/memory.limit_in_bytes", "memory/memory.usage_in_bytes")):  # cgroup v1
        try:
            left = int(Path("/sys/fs/cgroup", limit).read_text()) - int(Path("/sys/fs/cgroup", usage).read_text())
        except (OSError, ValueError):  # absent, or "max": no limit
            continue
        available = min(available, max(left, 0))
    return available


def _task_limit() -> int | None:
    """RLIMIT_NPROC's soft limit, None where it is infinite or Linux does not hold this process to it."""
    if resource is None or not hasattr(resource, "RLIMIT_NPROC"):
        return None
    soft, _ = resource.getrlimit(resource.RLIMIT_NPROC)
    return None if soft == resource.RLIM_INFINITY or exempt_from_task_limit() else soft


def exempt_from_task_limit() -> bool:
    """Whether Linux lets this process's user past RLIMIT_NPROC: root, or a process with CAP_SYS_ADMIN
    or CAP_SYS_RESOURCE, in the initial user namespace (fork's check, kernel/fork.c)."""
    try:
        initial = Path("/proc/self/uid_map").read_text().split() == ["0", "0", "4294967295"]
        status = dict(line.split(":", 1) for line in Path("/proc/self/status").read_text().splitlines() if ":" in line)
        capabilities = int(status["CapEff"].strip(), 16)
    except (OSError, KeyError, ValueError):  # not Linux: the limit is taken to hold
        return False
    privileged = os.getuid() == 0 or capabilities & (1 << CAP_SYS_ADMIN | 1 << CAP_SYS_RESOURCE)
    return initial and bool(privileged)


def _user_tasks() -> int | None:
    """The threads of this user's processes, as Linux counts them against RLIMIT_NPROC."""
    proc = Path("/proc")
    if not (proc / "self" / "status").exists():
        return None
    uid, total = str(os.getuid()), 0
    for entry in proc.iterdir():
        if not entry.name.isdigit():
            continue
        try:
            status = (entry / "status").read_text()
        except OSError:  # gone since the listing
            continue
        fields = dict(line.split(":", 1) for line in status.splitlines() if ":" in line)
        if fields.get("Uid", "").split()[:1] == [uid]:  # the real user id
            total += int(fields.get("Threads", "1"))
    return total


def worker_bounds(capacity: Capacity, threads_per_worker: int) -> list[tuple[int, str]]:
    """The most workers of `threads_per_worker` threads each that each bound allows, with its numbers.

    Parameters
    ----------
    capacity : Capacity
        The machine's cores, available memory and process limit.
    threads_per_worker : int
        The OpenMP threads of each worker.

    Returns
    -------
    list of tuple of (int, str)
        For each bound (cores, and memory and the process limit where known): the most workers, and
        the bound's numbers for a message.
    """
    per_core = f"{CORES_MULTIPLE} worker threads a core" + (f", {threads_per_worker} threads a worker"
                                                           if threads_per_worker > 1 else "")
    bounds = [(capacity.cores * CORES_MULTIPLE // threads_per_worker, f"its {capacity.cores} cores ({per_core})")]
    if capacity.memory is not None:
        bounds.append((capacity.memory // WORKER_MEMORY, f"its memory ({capacity.memory / 1e9:.1f} GB available, "
                                                         f"about {WORKER_MEMORY / 1e6:.0f} MB a worker)"))
    if capacity.task_limit is not None and capacity.tasks is not None:
        each = WORKER_TASKS + threads_per_worker
        free = max(capacity.task_limit - capacity.tasks - CLUSTER_TASKS, 0)
        bounds.append((free // each, f"the process limit (ulimit -u {capacity.task_limit}, {capacity.tasks} threads "
                                     f"already running as this user, {each} threads a worker and "
                                     f"{CLUSTER_TASKS} for the cluster)"))
    return bounds


def check_worker_count(workers: int, threads_per_worker: int = 1, capacity: Capacity | None = None) -> None:
    """Refuse a LocalCluster larger than the machine holds, before anything starts.

    Parameters
    ----------
    workers : int
        The worker processes asked for (--workers).
    threads_per_worker : int, optional
        The OpenMP threads of each (1 by default).
    capacity : Capacity, optional
        The machine's capacity; measured (machine_capacity) when not given.

    Raises
    ------
    ExecutorError
        With the count asked for, each bound it exceeds with its numbers, and the most that fits.
    """
    capacity = capacity or machine_capacity()
    bounds = worker_bounds(capacity, threads_per_worker)
    exceeded = [f"at most {most} by {why}" for most, why in bounds if workers > most]
    if not exceeded:
        return
    asked = f"--workers {workers}" + (f" --threads-per-worker {threads_per_worker}" if threads_per_worker > 1 else "")
    most = min(most for most, _ in bounds)
    if most >= 1:
        advice = f"give --workers {most} or fewer"
    elif threads_per_worker > 1 and min(most for most, _ in worker_bounds(capacity, 1)) >= 1:
        advice = "give fewer --threads-per-worker"  # one worker of fewer threads fits
    else:
        advice = "run without --workers"
    raise ExecutorError(f"{asked}: more workers than this machine holds: {'; '.join(exceeded)}; {advice}")
