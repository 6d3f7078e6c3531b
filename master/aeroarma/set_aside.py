"""An earlier run's files set aside when a new run opens its folder, so that no kill at any moment
loses the last complete result (docs/decisions.md, "Output folders").

A finished run goes to OUT/previous/, an unfinished one (failed, interrupted, killed) to
OUT/unfinished/, each replacing the generation before it. The move is made safe against a kill:

1. the entries go one by one into OUT/.set-aside/ (run.json last);
2. the generation being replaced is renamed to OUT/.discarded-<name>/;
3. .set-aside/ is renamed to <name>/ (the one step that makes the new generation);
4. .discarded-<name>/ is deleted.

Each rename is atomic; a kill between two of them leaves a state that `recover` (run by the next
run first) takes back to the folder as it was before step 1, or forward past step 3. SIGINT and
SIGTERM are held off while it runs (they take effect once it is done).
"""

from __future__ import annotations

import contextlib
import fcntl
import os
import re
import shutil
import signal
import threading
from pathlib import Path

from .atomic import PARTIAL, fsync_folder
from .errors import RunFolderError
from .manifest import LOCK, MANIFEST, earlier_status, holder_text, process_alive

__all__ = ["PREVIOUS", "UNFINISHED", "STAGING", "KEPT", "recover", "set_aside", "remove_partials",
           "locked_nested_runs", "nested_runs"]

PREVIOUS, UNFINISHED, STAGING = "previous", "unfinished", ".set-aside"
DISCARDED = {name: f".discarded-{name}" for name in (PREVIOUS, UNFINISHED)}
# what a run leaves in place when the next one opens the folder (points: a boundary's finished
# Mach points, checkpoints: a resume's)
KEPT = ("checkpoints", PREVIOUS, UNFINISHED, STAGING, *DISCARDED.values(), LOCK, ".work", "points")
# a temporary file of an atomic write or a checkpoint: atomic.partial_path's `.NAME.PID.partial.SUFFIX`
ATOMIC_PARTIAL = re.compile(rf"^\..+\.(?P<pid>\d+){re.escape(PARTIAL)}(\.[^.]+)?$")
# where a run's atomic writes go: OUT itself and these of its folders (never a user's folder in OUT)
WRITTEN = ("fmus", "checkpoints", "points")


def recover(folder: Path) -> list[str]:
    """Finish or undo a set-aside that a kill interrupted; return what was done.

    Parameters
    ----------
    folder : Path
        The output folder (its lock held).

    Returns
    -------
    list of str
        A sentence for each repair made (empty when there was nothing to repair).
    """
    done = []
    for name, discarded in DISCARDED.items():
        if not (folder / discarded).exists():
            continue
        if (folder / name).exists():  # step 3 was done: the new generation is in place
            shutil.rmtree(folder / discarded)
        else:
            (folder / discarded).rename(folder / name)
            done.append(f"put {folder / name} back (a set-aside was interrupted before it was replaced)")
    staging = folder / STAGING
    if staging.exists():
        for entry in sorted(staging.iterdir(), key=lambda e: e.name == MANIFEST, reverse=True):
            if not (folder / entry.name).exists():
                entry.rename(folder / entry.name)  # run.json first: the folder is a run's again
        shutil.rmtree(staging)
        done.append(f"moved an interrupted set-aside's files back into {folder}")
    if done:
        fsync_folder(folder)
    return done


@contextlib.contextmanager
def _signals_held():
    """SIGINT and SIGTERM blocked in the block (the main thread only), delivered after it."""
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    held = {signal.SIGINT, signal.SIGTERM}
    previous = signal.pthread_sigmask(signal.SIG_BLOCK, held)
    try:
        yield
    finally:
        signal.pthread_sigmask(signal.SIG_SETMASK, previous)


def set_aside(folder: Path, status: str, is_result) -> tuple[Path, list[str]]:
    """Move the earlier run's result entries to previous/ if it finished, else to unfinished/.

    Parameters
    ----------
    folder : Path
        The output folder (its lock held).
    status : str
        The earlier run's status; "finished" sends its entries to previous/.
    is_result : callable
        ``is_result(name)``: whether an entry of the folder is one of the earlier run's results.
        Entries in KEPT stay whatever it says.

    Returns
    -------
    target : Path
        The folder the entries went to.
    others : list of str
        The names left in place that are neither kept nor results (a user's files).
    """
    target_name = PREVIOUS if status == "finished" else UNFINISHED
    target, staging, discarded = folder / target_name, folder / STAGING, folder / DISCARDED[target_name]
    with _signals_held():
        staging.mkdir()
        entries = [e for e in folder.iterdir() if e.name not in KEPT and is_result(e.name)]
        for entry in sorted(entries, key=lambda e: e.name == MANIFEST):  # run.json last
            entry.rename(staging / entry.name)
        fsync_folder(folder)
        if target.exists():
            target.rename(discarded)
        staging.rename(target)
        fsync_folder(folder)
        shutil.rmtree(discarded, ignore_errors=True)
    others = sorted(e.name for e in folder.iterdir() if e.name not in KEPT and not is_result(e.name))
    return target, others


def nested_runs(folder: Path) -> list[Path]:
    """The run folders below `folder` (a flutter run's sweeps/<name>/, each with its own lock).

    Parameters
    ----------
    folder : Path
        An output folder.

    Returns
    -------
    list of Path
        Sorted; `folder` itself excluded.
    """
    return sorted(lock.parent for lock in folder.glob(f"*/**/{LOCK}") if lock.parent != folder)


@contextlib.contextmanager
def locked_nested_runs(folder: Path, notes: list[str]):
    """Hold every nested run folder's lock while the earlier run is set aside.

    A sweep must not start in a folder that is being moved. Each dead nested run's manifest is
    marked killed and its temporary files removed.

    Parameters
    ----------
    folder : Path
        The output folder being set aside.
    notes : list of str
        Where to say which nested runs were marked killed.

    Raises
    ------
    RunFolderError
        Naming a nested folder whose lock a live run holds.
    """
    held = []
    try:
        for nested in nested_runs(folder):
            fd = os.open(nested / LOCK, os.O_RDWR)
            try:
                fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
            except OSError:
                os.close(fd)
                raise RunFolderError(f"--out {folder}: {nested} is in use by another run "
                                     f"({holder_text(nested / LOCK)}): wait for it to end") from None
            held.append(fd)
            earlier_status(nested, notes)
            remove_partials(nested)
        yield
    finally:
        for fd in held:
            os.close(fd)


def remove_partials(folder: Path) -> list[Path]:
    """Delete the temporary files that interrupted atomic writes left in a run folder.

    In OUT itself and its fmus/, checkpoints/ and points/, not in a nested run's or a user's folder;
    only those of a process that is gone. Only for a folder whose lock is held.

    Parameters
    ----------
    folder : Path
        The output folder.

    Returns
    -------
    list of Path
        The files removed.
    """
    removed = []
    places = [(folder, False)] + [(folder / name, True) for name in WRITTEN if (folder / name).is_dir()]
    for place, deep in places:
        files = (p for p in place.rglob("*") if p.is_file()) if deep else (p for p in place.iterdir() if p.is_file())
        for path in files:
            if _stale_partial(path):
                path.unlink(missing_ok=True)
                removed.append(path)
    return removed


def _stale_partial(path: Path) -> bool:
    match = ATOMIC_PARTIAL.match(path.name)
    return match is not None and not process_alive(int(match["pid"]))
