"""Result files written atomically: a temporary file in the same folder, fsync, rename.

A kill at any moment leaves the previous complete file or the new one, never a half-written one
(a rename within a file system is atomic); a failure while writing (a full disk) removes the
temporary file and leaves the previous result in place.
"""

from __future__ import annotations

import json
import math
import os
from contextlib import contextmanager
from pathlib import Path
from typing import Iterator

__all__ = ["PARTIAL", "partial_path", "atomic_path", "atomic_open", "write_text", "write_json", "finite", "write_mesh", "write_csv", "fsync_folder"]


def fsync_folder(folder: Path) -> None:
    """Flush a folder's entries (a rename into it) to disk.

    Parameters
    ----------
    folder : Path
        The folder to flush.
    """
    fd = os.open(folder, os.O_RDONLY)
    try:
        os.fsync(fd)
    finally:
        os.close(fd)


PARTIAL = ".partial"  # the mark of a temporary file, `.NAME.PID.partial.SUFFIX` (set_aside.py removes stale ones)


def partial_path(path: Path) -> Path:
    """The temporary name of `path` while it is written: hidden, this process's, with its suffix.

    Parameters
    ----------
    path : Path
        The file to be written.

    Returns
    -------
    Path
        ``.NAME.PID.partial.SUFFIX`` in the same folder.
    """
    return path.with_name(f".{path.stem}.{os.getpid()}{PARTIAL}{path.suffix}")


def _named(error: OSError, path: Path) -> OSError:
    """`error` with the file it was writing, when it names none (a full disk's ENOSPC from write())."""
    if error.filename is not None or error.errno is None:
        return error
    return OSError(error.errno, error.strerror, str(path))


@contextmanager
def atomic_path(path: str | Path) -> Iterator[Path]:
    """A temporary path beside `path`, renamed onto `path` once the block succeeds.

    The temporary path keeps the suffix, so that writers that go by the suffix (matplotlib, meshio)
    write the right format. It is fsynced before the rename, and removed if the block fails.

    Parameters
    ----------
    path : str or Path
        The file to write.

    Yields
    ------
    Path
        The temporary path to write to.

    Raises
    ------
    OSError
        From writing or renaming; one that names no file is re-raised naming `path`.
    """
    path = Path(path)
    tmp = partial_path(path)
    try:
        yield tmp
        with open(tmp, "rb+") as f:
            os.fsync(f.fileno())
        os.replace(tmp, path)
        fsync_folder(path.parent)
    except OSError as error:
        named = _named(error, path)
        if named is error:
            raise
        raise named from error
    finally:
        if tmp.exists():
            tmp.unlink()


@contextmanager
def atomic_open(path: str | Path, mode: str = "w", newline: str | None = None):
    """An open file whose content replaces `path` only when the block succeeds.

    Parameters
    ----------
    path : str or Path
        The file to write.
    mode : str, optional
        The mode of :func:`open` ("w" by default); a text mode writes UTF-8.
    newline : str or None, optional
        As for :func:`open` ("" for csv).

    Yields
    ------
    file object
        The temporary file, open.
    """
    with atomic_path(path) as tmp:
        with open(tmp, mode, newline=newline, encoding=None if "b" in mode else "utf-8") as f:
            yield f


def write_text(path: str | Path, text: str) -> None:
    """Replace `path` by `text`, atomically.

    Parameters
    ----------
    path : str or Path
        The file to write.
    text : str
        Its new content (written as UTF-8).
    """
    with atomic_open(path) as f:
        f.write(text)


def finite(content):
    """`content` with every non-finite float replaced by None (JSON has no NaN or infinity).

    Parameters
    ----------
    content : object
        A float, or dicts, lists and tuples of them (recursively); other values pass unchanged.

    Returns
    -------
    object
        The same structure, tuples as lists, NaN and infinities as None.
    """
    if isinstance(content, float):
        return content if math.isfinite(content) else None
    if isinstance(content, dict):
        return {key: finite(value) for key, value in content.items()}
    if isinstance(content, (list, tuple)):
        return [finite(value) for value in content]
    return content


def write_json(path: str | Path, content, indent: int | None = 2) -> None:
    """Replace `path` by the JSON of `content`, non-finite numbers as null, atomically.

    Parameters
    ----------
    path : str or Path
        The file to write.
    content : object
        What :func:`json.dumps` takes; non-finite floats are written as null (see :func:`finite`).
    indent : int or None, optional
        The indentation of the JSON (2 by default; None for one line).
    """
    write_text(path, json.dumps(finite(content), indent=indent, allow_nan=False))


def write_mesh(path: str | Path, mesh) -> None:
    """Replace `path` by a meshio mesh (the format from the suffix: .vtu), atomically.

    Parameters
    ----------
    path : str or Path
        The file to write; its suffix chooses meshio's format.
    mesh : meshio.Mesh
        The mesh to write.
    """
    import meshio
    with atomic_path(path) as tmp:
        meshio.write(tmp, mesh)


def write_csv(path: str | Path, header: list[str], rows) -> None:
    """Replace `path` by a CSV of a header and rows, atomically.

    Parameters
    ----------
    path : str or Path
        The file to write.
    header : list of str
        The column names, the first row.
    rows : iterable of sequences
        The data rows.
    """
    import csv
    with atomic_open(path, newline="") as f:
        writer = csv.writer(f)
        writer.writerow(header)
        writer.writerows(rows)
