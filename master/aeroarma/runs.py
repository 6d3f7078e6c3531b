"""The output folder of a run: one run at a time, a manifest, no files of two runs mixed, and no
complete result ever displaced by an incomplete one.

`RunFolder` is what every command that writes results opens first (docs/results.md, run.json):

- the folder must be a folder path: not empty, not an existing file, and, when it exists and is not
  empty, an earlier run's folder (it holds a run.json), never a source tree or any other folder;
- the run holds an exclusive lock on it (OUT/.lock, flock): a second run into it is refused at once,
  naming the running one's PID and start; the lock of a dead process is taken over with a note;
- an earlier run's files are set aside (set_aside.py) so that the folder holds this run's files
  only: a finished run's to OUT/previous/, an unfinished one's to OUT/unfinished/, by renames that
  no kill can leave half done; a manifest left "running" by a process that died is marked
  "killed" first (manifest.py); the temporary files of atomic writes that a kill left behind are
  removed (checkpoints stay, for a resume);
- run.json (the command, the case and its content hash, the versions, start, end, status running /
  finished / failed / interrupted / killed) is written first and finished last, atomically, and in
  place when the disk is too full for a temporary copy;
- the FMUs a run extracts go to OUT/.work/, removed at the end (and at the start of the next run,
  after a kill -9).

`folder_status` reads a folder's state without taking it over (`aeroarma status OUT`).
"""

from __future__ import annotations

import errno
import fcntl
import fnmatch
import hashlib
import json
import logging
import os
import platform
import shutil
import sys
from contextlib import contextmanager
from pathlib import Path

from . import __version__
from .errors import RunFolderError
from .manifest import LOCK, MANIFEST, earlier_status, holder, holder_text, is_run_folder, lock_free, now, \
    process_alive, read_manifest, write_manifest
from .set_aside import KEPT, PREVIOUS, STAGING, UNFINISHED, locked_nested_runs, recover, remove_partials, set_aside

__all__ = ["RunFolder", "RunFolderError", "FolderStatus", "folder_status", "reading_run", "case_hash", "KEPT",
           "RESULTS", "LAST_OPENED", "PREVIOUS", "UNFINISHED"]

log = logging.getLogger(__name__)

# what a run writes (docs/results.md): an earlier run's entries of these names are set aside;
# anything else in the folder is left alone (and named in the run's log)
RESULTS = ("*.json", "*.csv", "*.png", "*.vtu", "*.log", "*.ssp", "fmus", "sweeps")
# the folder of the last run opened in this process (for the line a signal prints), or None
LAST_OPENED: Path | None = None


def _is_result(name: str) -> bool:
    return any(fnmatch.fnmatch(name, pattern) for pattern in RESULTS)


def _versions() -> dict[str, str]:
    from importlib.metadata import PackageNotFoundError, version
    found = {"aeroarma": __version__, "python": platform.python_version()}
    for name in ("numpy", "scipy", "fmpy", "control", "gmsh"):
        try:
            found[name] = version(name)
        except PackageNotFoundError:
            found[name] = "absent"
    return found


def case_hash(path: Path | None) -> str | None:
    """The sha256 of a case file's bytes and those of the files it extends.

    Parameters
    ----------
    path : the case file, or None.

    Returns
    -------
    str or None
        The hex digest (None without a case file).
    """
    if path is None:
        return None
    from .case import case_files
    digest = hashlib.sha256()
    for file in case_files(path):
        digest.update(Path(file).read_bytes())
    return digest.hexdigest()


class RunFolder:
    """The output folder of one run; use as a context manager around the run.

    Parameters
    ----------
    out : the folder (the command's --out), as the user typed it.
    command : the command's name ("flutter").
    case_path : the case file the run reads (hashed into run.json), if any.
    argv : the command line, for run.json.
    """

    def __init__(self, out: str | Path, command: str, case_path: Path | None = None, argv=None):
        text = str(out)
        if not text.strip():
            raise RunFolderError("--out is empty: give the folder to write the results to")
        self.path = Path(text)
        self.command, self.case_path = command, case_path
        self.argv = list(sys.argv if argv is None else argv)
        self.manifest: dict = {}
        self.notes: list[str] = []  # what opening the folder did, for the run's log
        self._lock_fd: int | None = None

    @property
    def work(self) -> Path:
        """Where the run's FMUs are extracted (removed at the end of the run)."""
        return self.path / ".work"

    def _check_path(self) -> None:
        if self.path.exists() and not self.path.is_dir():
            raise RunFolderError(f"--out {self.path} is an existing file, not a folder")
        if self.path.is_dir():
            entries = [e.name for e in self.path.iterdir() if e.name not in KEPT]
            # an interrupted set-aside holds the run's manifest in its staging folder
            ours = is_run_folder(self.path) or (self.path / STAGING / MANIFEST).is_file()
            if entries and not ours:
                raise RunFolderError(
                    f"--out {self.path} holds {len(entries)} entries ({', '.join(sorted(entries)[:4])}"
                    f"{', ...' if len(entries) > 4 else ''}) and no run.json of aeroarma: it is not an aeroarma output "
                    "folder, and a run writes only into a new, empty or earlier output folder")
        try:
            self.path.mkdir(parents=True, exist_ok=True)
        except OSError as error:
            raise RunFolderError(f"--out {self.path}: cannot create the folder: {error.strerror}") from None
        if not os.access(self.path, os.W_OK):
            raise RunFolderError(f"--out {self.path}: the folder is not writable")

    def _lock(self) -> None:
        lock = self.path / LOCK
        try:
            fd = os.open(lock, os.O_RDWR | os.O_CREAT, 0o644)
        except OSError as error:
            raise RunFolderError(f"--out {self.path}: cannot create its lock {lock}: {error.strerror}") from None
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except OSError as error:
            os.close(fd)
            if error.errno not in (errno.EAGAIN, errno.EACCES):
                raise
            raise RunFolderError(f"--out {self.path} is in use by another run ({holder_text(lock)}): wait for "
                                 "it to end, or choose another folder") from None
        previous = holder(lock)
        if previous.get("pid") and not process_alive(int(previous["pid"])):
            self.notes.append(f"took over the lock of a dead run (pid {previous.get('pid')}, "
                              f"`aeroarma {previous.get('command')}`, started {previous.get('start')})")
        try:
            os.ftruncate(fd, 0)
            os.write(fd, json.dumps({"pid": os.getpid(), "command": self.command, "start": now()}).encode())
            os.fsync(fd)
        except OSError as error:  # a full disk: the holder's note is a courtesy, the flock is the lock
            self.notes.append(f"could not write who holds {lock}: {error.strerror}")
        self._lock_fd = fd

    def _set_aside_earlier_run(self) -> None:
        shutil.rmtree(self.work, ignore_errors=True)
        self.notes.extend(recover(self.path))  # a set-aside that a kill interrupted, finished or undone
        with locked_nested_runs(self.path, self.notes):
            removed = remove_partials(self.path)
            if removed:
                self.notes.append(f"removed {len(removed)} temporary file(s) of an interrupted write: "
                                  f"{', '.join(sorted(str(p.relative_to(self.path)) for p in removed)[:4])}")
            status = earlier_status(self.path, self.notes)
            if status is None:
                return
            target, others = set_aside(self.path, status, _is_result)
        self.notes.append(f"moved the earlier run's files (status {status}) to {target}")
        if others:
            self.notes.append(f"left in place, not a result of a run: {', '.join(others)}")

    def __enter__(self) -> "RunFolder":
        global LAST_OPENED
        digest = case_hash(self.case_path)  # before anything moves (a case file may live in OUT)
        self._check_path()
        self._lock()
        LAST_OPENED = self.path
        try:
            self._set_aside_earlier_run()
            self.work.mkdir(exist_ok=True)
            from .fmi import cosim
            cosim.EXTRACTION_ROOT = self.work.resolve()  # absolute: fmpy makes file URIs of it
            self.manifest = {"command": self.command, "argv": self.argv,
                             "case": None if self.case_path is None else str(Path(self.case_path).resolve()),
                             "case_sha256": digest, "versions": _versions(), "pid": os.getpid(),
                             "start": now(), "end": None, "status": "running"}
            write_manifest(self.path / MANIFEST, self.manifest)
        except BaseException:
            self._unlock()
            raise
        return self

    def finish(self, status: str, message: str | None = None) -> None:
        """Close the manifest with a status and release the folder.

        Parameters
        ----------
        status : finished, failed or interrupted.
        message : the error of a failed run, or what interrupted it.
        """
        try:
            self.manifest.update(end=now(), status=status, message=message)
            write_manifest(self.path / MANIFEST, self.manifest)
        except OSError as error:  # the folder was deleted, or no byte of the disk is left: say so, release anyway
            log.error("could not finish %s: %s", self.path / MANIFEST, error)
        finally:
            from .fmi import cosim
            cosim.EXTRACTION_ROOT = None
            shutil.rmtree(self.work, ignore_errors=True)
            self._unlock()

    def _unlock(self) -> None:
        if self._lock_fd is not None:
            try:
                os.ftruncate(self._lock_fd, 0)
            except OSError:
                pass
            os.close(self._lock_fd)  # releases the flock
            self._lock_fd = None

    def __exit__(self, kind, error, traceback) -> None:
        if kind is None:
            self.finish("finished")
        elif issubclass(kind, KeyboardInterrupt):
            self.finish("interrupted", str(error) or "interrupted")
        else:
            self.finish("failed", f"{kind.__name__}: {error}")

    def __repr__(self) -> str:
        return f"RunFolder({self.path}, {self.command}, status {self.manifest.get('status', 'not open')})"


@contextmanager
def reading_run(run_dir: Path):
    """Hold a shared lock on a finished run's folder while a sweep reads it.

    So that no new run into it sets its files aside meanwhile. A folder without a lock file (from
    before the lock, or not a run's) is read without one.

    Parameters
    ----------
    run_dir : str or Path
        The run folder read.

    Raises
    ------
    RunFolderError
        While a run holds the folder's lock (writes into it).
    """
    lock = Path(run_dir) / LOCK
    try:
        fd = os.open(lock, os.O_RDONLY)
    except OSError:  # no lock: a run folder from before the lock, or not one (the caller checks)
        yield
        return
    try:
        try:
            fcntl.flock(fd, fcntl.LOCK_SH | fcntl.LOCK_NB)
        except OSError:
            raise RunFolderError(f"{run_dir} is in use by a run ({holder_text(lock)}): wait for it to end") from None
        yield
    finally:
        os.close(fd)


class FolderStatus:
    """What an output folder holds, read without taking it over (`aeroarma status OUT`).

    Parameters
    ----------
    path : the folder.
    status : its latest run's status: running, finished, failed, interrupted, killed (a manifest
        left "running" whose process no longer holds the lock), or None for no run.
    manifest : that run's run.json ({} without one).
    previous, unfinished : the status of the runs set aside in OUT/previous/ and OUT/unfinished/
        (None where there is none).
    latest : where the latest run's files are: OUT, or OUT/.set-aside/ after a kill interrupted
        their set-aside (the next run puts them back).
    """

    def __init__(self, path: Path, status: str | None, manifest: dict, previous: str | None,
                 unfinished: str | None, latest: Path | None = None):
        self.path, self.status, self.manifest = path, status, manifest
        self.previous, self.unfinished = previous, unfinished
        self.latest = path if latest is None else latest

    @property
    def last_finished(self) -> Path | None:
        """Where the folder's last complete result is: OUT (or its .set-aside/), OUT/previous/ or nowhere."""
        if self.status == "finished":
            return self.latest
        return self.path / PREVIOUS if self.previous == "finished" else None

    def __repr__(self) -> str:
        return (f"FolderStatus({self.path}: {self.status}, previous {self.previous}, unfinished "
                f"{self.unfinished}, last finished result {self.last_finished})")


def folder_status(out: str | Path) -> FolderStatus:
    """The state of an output folder and of the runs set aside in it (nothing is written).

    Parameters
    ----------
    out : the folder.

    Returns
    -------
    FolderStatus
        With a manifest left "running" by a dead process reported as killed.

    Raises
    ------
    RunFolderError
        When `out` is not a folder, or holds no run.
    """
    path = Path(out)
    if not path.is_dir():
        raise RunFolderError(f"{path}: no such folder" if not path.exists() else f"{path}: not a folder")
    if not is_run_folder(path) and not any((path / name).is_dir() for name in (PREVIOUS, UNFINISHED, STAGING)):
        raise RunFolderError(f"{path}: not an aeroarma output folder (no run.json)")
    # a set-aside that a kill interrupted holds the latest run's files until the next run puts them back
    latest = path / STAGING if not is_run_folder(path) and is_run_folder(path / STAGING) else path
    return FolderStatus(path, earlier_status(latest, live=not lock_free(path)), read_manifest(latest),
                        earlier_status(path / PREVIOUS), earlier_status(path / UNFINISHED), latest)
