"""An output folder's manifest (run.json) and lock (.lock): reading, writing on a full disk, and
telling a live run from a dead one.

A live run holds an exclusive flock on OUT/.lock; the kernel releases it when the process dies, so
a manifest that says "running" while nobody holds the lock was left by a process that died without
closing its run (SIGKILL, a crash in native code, power loss).
"""

from __future__ import annotations

import datetime
import errno
import fcntl
import json
import os
from pathlib import Path

from .atomic import finite, write_json

__all__ = ["MANIFEST", "LOCK", "now", "read_manifest", "write_manifest", "is_run_folder", "lock_free",
           "process_alive", "earlier_status", "holder", "holder_text"]

MANIFEST, LOCK = "run.json", ".lock"
FULL_DISK = (errno.ENOSPC, errno.EDQUOT)


def now() -> str:
    """The time in UTC, ISO 8601 to the second, as run.json holds it."""
    return datetime.datetime.now(datetime.timezone.utc).isoformat(timespec="seconds")


def read_manifest(folder: Path) -> dict:
    """run.json of `folder` as a dict ({} when absent, unreadable or not an object).

    Parameters
    ----------
    folder : Path
        An output folder.

    Returns
    -------
    dict
    """
    try:
        content = json.loads((folder / MANIFEST).read_text())
    except (OSError, ValueError):
        return {}
    return content if isinstance(content, dict) else {}


def write_manifest(path: Path, manifest: dict) -> None:
    """Write run.json atomically; on a full disk (no room for the temporary copy) rewrite an
    existing one in place, in its own blocks, so that a failed run still says so.

    Parameters
    ----------
    path : the run.json to write.
    manifest : its content.

    Raises
    ------
    OSError
        The atomic write's error (naming the file) when the in-place rewrite is not possible either.
    """
    try:
        write_json(path, manifest)
    except OSError as error:
        if error.errno not in FULL_DISK or not path.is_file():
            raise
        try:
            _rewrite_in_place(path, json.dumps(finite(manifest), indent=None, allow_nan=False).encode())
        except OSError:
            raise error from None


def _rewrite_in_place(path: Path, text: bytes) -> None:
    fd = os.open(path, os.O_WRONLY)  # no O_CREAT: only a file whose blocks exist
    try:
        written = 0
        while written < len(text):
            written += os.write(fd, text[written:])
        os.ftruncate(fd, len(text))
        os.fsync(fd)
    finally:
        os.close(fd)


def is_run_folder(folder: Path) -> bool:
    """Whether `folder` holds an aeroarma run.

    That is a run.json of ours, an unreadable run.json beside our lock (a run whose manifest was
    damaged), or (from before run.json) a run.log beside one of the commands' result files.

    Parameters
    ----------
    folder : Path
        The folder to look at.

    Returns
    -------
    bool
    """
    manifest = folder / MANIFEST
    if manifest.is_file():
        content = read_manifest(folder)
        if content:
            return "command" in content and "aeroarma" in content.get("versions", {})
        return (folder / LOCK).is_file()
    return (folder / "run.log").is_file() and any((folder / name).is_file() for name in
                                                  ("flutter.json", "ase.json", "steady.json", "modes.json"))


def holder(lock: Path) -> dict:
    """What the holder of a lock wrote into it: pid, command, start ({} when nothing).

    Parameters
    ----------
    lock : Path
        The lock file (OUT/.lock).

    Returns
    -------
    dict
    """
    try:
        content = json.loads(lock.read_text() or "{}")
    except (OSError, ValueError):
        content = {}
    return content if isinstance(content, dict) else {}


def holder_text(lock: Path) -> str:
    """The holder of a lock as a refusal names it.

    Parameters
    ----------
    lock : Path
        The lock file (OUT/.lock).

    Returns
    -------
    str
        Its pid, command and start, or, for a lock that says nothing (a shared one), a run or a sweep.
    """
    content = holder(lock)
    if not content:  # a shared lock (a sweep reading the run) writes nothing into the file
        return "a process that holds its lock: a run, or a sweep reading it"
    return (f"pid {content.get('pid', '?')}, `aeroarma {content.get('command', '?')}`, started "
            f"{content.get('start', '?')}")


def lock_free(folder: Path) -> bool:
    """Whether no live process holds the folder's lock exclusively.

    Probed with a shared, non-blocking lock, released at once; a folder without a lock file is free.

    Parameters
    ----------
    folder : Path
        An output folder.

    Returns
    -------
    bool
    """
    try:
        fd = os.open(folder / LOCK, os.O_RDONLY)
    except OSError:
        return True
    try:
        fcntl.flock(fd, fcntl.LOCK_SH | fcntl.LOCK_NB)
    except OSError:
        return False
    finally:
        os.close(fd)
    return True


def process_alive(pid: int) -> bool:
    """Whether a process of this PID exists (someone else's counts; an impossible PID is nobody's).

    Parameters
    ----------
    pid : int
        The process id.

    Returns
    -------
    bool
    """
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        return True
    except OverflowError:
        return False
    return True


def earlier_status(folder: Path, notes: list[str] | None = None, live: bool = False) -> str | None:
    """The status of the run in `folder`, with a "running" one whose process is gone told as
    "killed" (and, with `notes`, marked so in its run.json: the caller holds the lock).

    Parameters
    ----------
    folder : an output folder.
    notes : where to say what was marked; None reads only.
    live : whether a live process holds the folder's lock (then "running" is true).

    Returns
    -------
    str or None
        running, finished, failed, interrupted, killed, "unknown (run.json unreadable)", or None
        where the folder holds no run; a folder from before run.json counts as finished.
    """
    if not folder.is_dir() or not is_run_folder(folder):
        return None
    manifest = read_manifest(folder)
    if not manifest:
        return "unknown (run.json unreadable)" if (folder / MANIFEST).exists() else "finished"
    status = manifest.get("status", "unknown")
    if status != "running" or live:
        return status
    if notes is not None:
        manifest.update(status="killed", message=f"the process (pid {manifest.get('pid', '?')}) ended without "
                        f"closing its run: killed by a signal it cannot catch, or a crash; found {now()}")
        write_manifest(folder / MANIFEST, manifest)
        notes.append(f"the earlier run in {folder} (pid {manifest.get('pid', '?')}, started "
                     f"{manifest.get('start', '?')}) had died without closing run.json: marked killed")
    return "killed"
