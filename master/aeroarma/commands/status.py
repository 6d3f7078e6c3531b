"""`aeroarma status OUT`: what an output folder holds, told truthfully, touching nothing."""

from __future__ import annotations

from ..runs import folder_status

__all__ = ["HELP", "main"]

HELP = """\
Report an output folder's state without taking it over: its latest run's command, status
(running, finished, failed, interrupted, or killed: a run.json left "running" by a process that
died), start, end and message, and where its last finished result is (OUT itself or
OUT/previous/; OUT/unfinished/ holds the last run that did not finish). Exit code 0 when OUT's
latest run finished, 3 while it runs, 1 otherwise, 2 when OUT is not an output folder."""

EXIT = {"finished": 0, "running": 3}


def main(args) -> int:
    """`aeroarma status OUT`."""
    state = folder_status(args.out_dir)
    manifest = state.manifest
    if state.status is None:
        print(f"{state.path}: no run in the folder itself")
    else:
        print(f"{state.path}: `aeroarma {manifest.get('command', '?')}` {state.status} (pid {manifest.get('pid', '?')}, "
              f"started {manifest.get('start', '?')}, ended {manifest.get('end') or '-'})")
        if manifest.get("message"):
            print(f"  message: {manifest['message']}")
    for name, status in (("previous", state.previous), ("unfinished", state.unfinished)):
        if status is not None:
            print(f"  {name}/: a run that {'finished' if status == 'finished' else 'did not finish (' + status + ')'}")
    last = state.last_finished
    print(f"  last finished result: {last if last is not None else 'none'}")
    return EXIT.get(state.status, 1)
