"""The output folder of a run: one run at a time, a manifest, no files of two runs mixed, and no
complete result ever displaced by an incomplete one.

`RunFolder` is what every command that writes results opens first (docs/results.md, run.json):

- the folder must be a folder path: not empty, not an existing file, and, when it exists and is not
  empty, an earlier run's folder (it holds a run.json), never a source tree or any other folder;
- the run holds an exclusive lock on it (OUT/.lock, flock): a second run into it is refused at once,
  naming the running one's PID and start; the lock of a dead process is taken over with a note;
- an earlier run's files are set aside so that the folder holds this run's files only: a finished
  run's to OUT/previous/ (replacing the finished run before it), an unfinished one's (failed,
  interrupted, killed) to OUT/unfinished/, so previous/ always keeps the last finished result
  however many runs die after it; a manifest left "running" by a process that died (it held the
  lock, which the kernel released) is marked "killed" first; the temporary files of atomic writes
  that a kill left behind are removed (checkpoints stay, for a resume);
- run.json (the command, the case and its content hash, the versions, start, end, status running /
  finished / failed / interrupted / killed) is written first and finished last, atomically, and in
  place when the disk is too full for a temporary copy;
- the FMUs a run extracts go to OUT/.work/, removed at the end (and at the start of the next run,
  after a kill -9).

`folder_status` reads a folder's state without taking it over (`aeroarma status OUT`).
"""

from __future__ import annotations

import datetime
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
from pathlib import Path

from . import __version__
from .atomic import finite, fsync_folder, remove_partials, write_json
from .errors import RunFolderError

__all__ = ["RunFolder", "RunFolderError", "FolderStatus", "folder_status", "KEPT", "RESULTS", "LAST_OPENED",
           "PREVIOUS", "UNFINISHED"]

log = logging.getLogger(__name__)

PREVIOUS, UNFINISHED = "previous", "unfinished"  # where the last finished run and the last unfinished one go
KEPT = ("checkpoints", PREVIOUS, UNFINISHED, ".lock", ".work", "points")  # what an earlier run leaves in place (points: a boundary's finished Mach points)
# what a run writes (docs/results.md): an earlier run's entries of these names move to previous/;
# anything else in the folder is left alone (and named in the run's log)
RESULTS = ("*.json", "*.csv", "*.png", "*.vtu", "*.log", "*.ssp", "fmus", "sweeps")
# the folder of the last run opened in this process (for the line a signal prints), or None
LAST_OPENED: Path | None = None


def _is_result(name: str) -> bool:
    return any(fnmatch.fnmatch(name, pattern) for pattern in RESULTS)


def _earlier_run(folder: Path) -> bool:
    """Whether a folder holds an aeroarma run: a run.json of ours, or (from before run.json) a
    run.log beside one of the commands' result files."""
    manifest = folder / "run.json"
    if manifest.is_file():
        try:
            content = json.loads(manifest.read_text())
        except (OSError, ValueError):
            return False
        return isinstance(content, dict) and "command" in content and "aeroarma" in content.get("versions", {})
    return (folder / "run.log").is_file() and any((folder / name).is_file() for name in
                                                  ("flutter.json", "ase.json", "steady.json", "modes.json"))


def _now() -> str:
    return datetime.datetime.now(datetime.timezone.utc).isoformat(timespec="seconds")


def _alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        return True
    return True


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
    """sha256 of a case file's bytes and those of the files it extends (None without one)."""
    if path is None:
        return None
    from .case import case_files
    digest = hashlib.sha256()
    for file in case_files(path):
        digest.update(Path(file).read_bytes())
    return digest.hexdigest()


def _read_manifest(folder: Path) -> dict:
    """run.json of a folder as a dict ({} when absent or unreadable)."""
    try:
        content = json.loads((folder / "run.json").read_text())
    except (OSError, ValueError):
        return {}
    return content if isinstance(content, dict) else {}


def _write_manifest(path: Path, manifest: dict) -> None:
    """run.json, atomically; on a full disk (no room for the temporary copy) rewritten in place,
    which reuses the file's own blocks, so that a failed run still says so."""
    try:
        write_json(path, manifest)
    except OSError as error:
        if error.errno not in (errno.ENOSPC, errno.EDQUOT):
            raise
        text = json.dumps(finite(manifest), indent=None, allow_nan=False).encode()
        fd = os.open(path, os.O_WRONLY | os.O_CREAT, 0o644)
        try:
            os.write(fd, text)
            os.ftruncate(fd, len(text))
            os.fsync(fd)
        finally:
            os.close(fd)


def _lock_free(folder: Path) -> bool:
    """Whether no live process holds the folder's lock (probed with a shared lock, released at once)."""
    lock = folder / ".lock"
    if not lock.exists():
        return True
    try:
        fd = os.open(lock, os.O_RDONLY)
    except OSError:
        return True
    try:
        fcntl.flock(fd, fcntl.LOCK_SH | fcntl.LOCK_NB)
    except OSError:
        return False
    finally:
        os.close(fd)  # releases the probe's lock too
    return True


def _nested_runs(folder: Path) -> list[Path]:
    """The run folders below `folder` (a flutter run's sweeps/<name>/, each with its own lock)."""
    return sorted(lock.parent for lock in folder.glob("*/**/.lock") if lock.parent != folder)


def _mark_if_killed(folder: Path, notes: list[str]) -> str:
    """The status of the earlier run in `folder`, after marking a manifest left "running" as
    "killed": the caller holds the lock, so the process that wrote "running" has died without
    closing its run (SIGKILL, a crash in native code, power loss). A folder from before run.json
    (a run.log beside a result) counts as finished."""
    manifest = _read_manifest(folder)
    if not manifest:
        return "finished" if not (folder / "run.json").exists() else "unknown (run.json unreadable)"
    status = manifest.get("status", "unknown")
    if status == "running":
        manifest.update(status="killed", message=f"the process (pid {manifest.get('pid', '?')}) ended without "
                        f"closing its run: killed by a signal it cannot catch, or a crash; found {_now()}")
        _write_manifest(folder / "run.json", manifest)
        notes.append(f"the earlier run (pid {manifest.get('pid', '?')}, started {manifest.get('start', '?')}) "
                     "had died without closing run.json: marked killed")
        status = "killed"
    return status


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
            if entries and not _earlier_run(self.path):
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
        lock = self.path / ".lock"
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
            raise RunFolderError(f"--out {self.path} is in use by another run ({self._holder(lock)}): wait for "
                                 "it to end, or choose another folder") from None
        previous = self._holder(lock, raw=True)
        if previous and previous.get("pid") and not _alive(int(previous["pid"])):
            self.notes.append(f"took over the lock of a dead run (pid {previous.get('pid')}, "
                              f"`aeroarma {previous.get('command')}`, started {previous.get('start')})")
        os.ftruncate(fd, 0)
        os.write(fd, json.dumps({"pid": os.getpid(), "command": self.command, "start": _now()}).encode())
        os.fsync(fd)
        self._lock_fd = fd

    @staticmethod
    def _holder(lock: Path, raw: bool = False):
        try:
            holder = json.loads(lock.read_text() or "{}")
        except (OSError, ValueError):
            holder = {}
        if raw:
            return holder
        return (f"pid {holder.get('pid', '?')}, `aeroarma {holder.get('command', '?')}`, started "
                f"{holder.get('start', '?')}")

    def _set_aside_earlier_run(self) -> None:
        shutil.rmtree(self.work, ignore_errors=True)
        nested = _nested_runs(self.path)
        busy = [run for run in nested if not _lock_free(run)]
        if busy:  # a sweep running in OUT/sweeps/: moving its folder would break it
            raise RunFolderError(f"--out {self.path}: {busy[0]} is in use by another run "
                                 f"({self._holder(busy[0] / '.lock')}): wait for it to end")
        # a kill's leftovers; this run holds the lock, so no writer owns them (a nested run folder
        # clears its own when it is next opened)
        removed = remove_partials(self.path, prune=lambda sub: (sub / ".lock").exists())
        if removed:
            self.notes.append(f"removed {len(removed)} temporary file(s) of an interrupted write: "
                              f"{', '.join(sorted(str(p.relative_to(self.path)) for p in removed)[:4])}")
        if not _earlier_run(self.path):
            return
        status = _mark_if_killed(self.path, self.notes)
        # a finished result is displaced only into previous/, and only by the run after it; an
        # unfinished one never touches previous/, so the last finished result survives any kills
        target = self.path / (PREVIOUS if status == "finished" else UNFINISHED)
        shutil.rmtree(target, ignore_errors=True)
        target.mkdir()
        others = []
        for entry in self.path.iterdir():
            if entry.name in KEPT:
                continue
            if _is_result(entry.name):
                entry.rename(target / entry.name)
            else:
                others.append(entry.name)
        fsync_folder(self.path)
        self.notes.append(f"moved the earlier run's files (status {status}) to {target}")
        if others:
            self.notes.append(f"left in place, not a result of a run: {', '.join(sorted(others))}")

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
                             "start": _now(), "end": None, "status": "running"}
            _write_manifest(self.path / "run.json", self.manifest)
        except BaseException:
            self._unlock()
            raise
        return self

    def finish(self, status: str, message: str | None = None) -> None:
        """Close the manifest with a status (finished, failed, interrupted) and release the folder."""
        try:
            self.manifest.update(end=_now(), status=status, message=message)
            _write_manifest(self.path / "run.json", self.manifest)
        except OSError as error:  # the folder was deleted: say so, release anyway
            log.error("could not finish %s: %s", self.path / "run.json", error)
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


class FolderStatus:
    """What an output folder holds, read without taking it over (`aeroarma status OUT`).

    Attributes
    ----------
    path : the folder.
    status : its latest run's status: running, finished, failed, interrupted, killed (a manifest
        left "running" whose process no longer holds the lock), or None for no run.
    manifest : that run's run.json ({} without one).
    previous, unfinished : the status of the runs set aside in OUT/previous/ and OUT/unfinished/
        (None where there is none).
    """

    def __init__(self, path: Path, status: str | None, manifest: dict, previous: str | None,
                 unfinished: str | None):
        self.path, self.status, self.manifest = path, status, manifest
        self.previous, self.unfinished = previous, unfinished

    @property
    def last_finished(self) -> Path | None:
        """Where the folder's last complete result is: OUT, OUT/previous/ or nowhere."""
        if self.status == "finished":
            return self.path
        return self.path / PREVIOUS if self.previous == "finished" else None

    def __repr__(self) -> str:
        return (f"FolderStatus({self.path}: {self.status}, previous {self.previous}, unfinished "
                f"{self.unfinished}, last finished result {self.last_finished})")


def _status_of(folder: Path, live: bool) -> str | None:
    if not folder.is_dir() or not _earlier_run(folder):
        return None
    manifest = _read_manifest(folder)
    if not manifest:
        return "finished" if not (folder / "run.json").exists() else "unknown (run.json unreadable)"
    status = manifest.get("status", "unknown")
    return "killed" if status == "running" and not live else status


def folder_status(out: str | Path) -> FolderStatus:
    """The state of an output folder and of the runs set aside in it, with a manifest left
    "running" by a dead process reported as killed (nothing is written)."""
    path = Path(out)
    if not path.is_dir():
        raise RunFolderError(f"{path}: no such folder" if not path.exists() else f"{path}: not a folder")
    if not _earlier_run(path) and not any((path / name).is_dir() for name in (PREVIOUS, UNFINISHED)):
        raise RunFolderError(f"{path}: not an aeroarma output folder (no run.json)")
    return FolderStatus(path, _status_of(path, live=not _lock_free(path)), _read_manifest(path),
                        _status_of(path / PREVIOUS, live=False), _status_of(path / UNFINISHED, live=False))
