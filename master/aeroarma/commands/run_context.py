"""What every command's run shares: its output folder (runs.RunFolder) and its log, to the terminal
and to OUT/run.log; the executor of its sweeps; the closing lines it prints."""

from __future__ import annotations

import logging
import sys
from contextlib import contextmanager
from pathlib import Path

from ..runs import RunFolder

__all__ = ["RunLog", "configure_logging", "executor_of", "run_folder", "density_text", "print_closing"]


class RunLog(logging.FileHandler):
    """OUT/run.log; a write that fails (a full disk) is said once on stderr, with the file, and the
    log stops there, instead of logging's traceback at every line that follows."""

    def __init__(self, path: Path):
        super().__init__(path, mode="w")
        self.failed = False

    def emit(self, record: logging.LogRecord) -> None:
        if not self.failed:
            super().emit(record)

    def handleError(self, record: logging.LogRecord) -> None:
        if not self.failed:
            self.failed = True
            error = sys.exc_info()[1]
            print(f"aeroarma: warning: {self.baseFilename}: the log stops here: {error}", file=sys.stderr)


def configure_logging(out: Path | None, verbose: bool) -> None:
    """Log to the terminal and (out) to out/run.log: INFO, or DEBUG with -v (the FMUs' messages too)."""
    handlers: list[logging.Handler] = [logging.StreamHandler(sys.stdout)]
    if out is not None:
        out.mkdir(parents=True, exist_ok=True)
        handlers.append(RunLog(out / "run.log"))
    logging.basicConfig(level=logging.DEBUG if verbose else logging.INFO, handlers=handlers, force=True,
                        format="%(asctime)s %(levelname)s %(message)s", datefmt="%H:%M:%S")
    logging.getLogger("matplotlib").setLevel(logging.WARNING)


@contextmanager
def run_folder(args, command: str, case_path: Path | None):
    """The run's folder, opened (locked, manifest written, an earlier run set aside), with the log
    going to it; closed with the run's status however the block ends."""
    with RunFolder(args.out, command, case_path) as run:
        configure_logging(run.path, args.verbose)
        for note in run.notes:
            logging.getLogger("aeroarma").info("%s", note)
        yield run


@contextmanager
def executor_of(args):
    """The executor of a command's sweeps (--workers, --threads-per-worker, --scheduler: serial
    without them), started before the run's folder is touched and closed however the run ends."""
    from ..executors import make_executor
    executor = make_executor(getattr(args, "workers", None), getattr(args, "scheduler", None),
                             getattr(args, "threads_per_worker", None))
    try:
        yield executor
    finally:
        executor.close()


def density_text(value) -> str:
    """A flutter density as the commands print it ("none in range" where a search found none)."""
    return "none in range" if value is None else f"{value:.6g}"


def print_closing(result: dict, out, name: str) -> None:
    """The notes of a run (why a method has no result), then where the results are and the total time."""
    for method, reason in result["notes"].items():
        print(f"  {method}: {reason}")
    print(f"results in {out}/{name}; total {result['timing_s']['total']:.1f} s")
