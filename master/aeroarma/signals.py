"""SIGINT and SIGTERM as exceptions, from a command's first instruction to its last.

A command installs them before its heavy imports (`install`), so a signal at any moment ends the
run as an interrupt does: its `with` blocks close, run.json says "interrupted", one line is printed.
Native libraries that install C signal handlers of their own (gmsh's initialize does, for SIGTERM
among others) silently replace Python's; `reassert` puts Python's back after such a call.
"""

from __future__ import annotations

import signal
import threading

from .errors import Terminated

__all__ = ["install", "restore", "reassert"]

HANDLED = (signal.SIGINT, signal.SIGTERM)


def _terminate(signum, frame):
    raise Terminated()


def install() -> dict:
    """SIGTERM raises Terminated, SIGINT KeyboardInterrupt (unless the parent ignores SIGINT, as a
    background job's does); return the handlers replaced, for `restore`."""
    previous = {signum: signal.getsignal(signum) for signum in HANDLED}
    signal.signal(signal.SIGTERM, _terminate)
    if previous[signal.SIGINT] is not signal.SIG_IGN:
        signal.signal(signal.SIGINT, signal.default_int_handler)
    return previous


def restore(previous: dict) -> None:
    """Put back the handlers `install` replaced.

    Parameters
    ----------
    previous : dict
        Signal number to handler, as `install` returned it; a None handler (one not set from
        Python) is left alone.
    """
    for signum, handler in previous.items():
        if handler is not None:
            signal.signal(signum, handler)


def reassert() -> None:
    """Reinstall Python's own handlers of SIGINT and SIGTERM, which a native library may have
    overwritten at the C level (Python still reports its own, so nothing else would notice).
    Only the main thread may set handlers; elsewhere (a Dask worker's task) this does nothing."""
    if threading.current_thread() is not threading.main_thread():
        return
    for signum in HANDLED:
        handler = signal.getsignal(signum)
        if handler is not None:
            signal.signal(signum, handler)
