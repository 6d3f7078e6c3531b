"""Output folders under kills, failures and full disks (runs.RunFolder, docs/decisions.md "Output
folders"): no sequence of runs loses the last complete result; a dead run is named killed; the
temporary files of a kill are removed; run.json says "failed" when the disk is full; signals end a
CFD run as an interrupt from the first instruction on."""

import errno
import json
import os
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from aeroarma import atomic, runs
from aeroarma.commands.cli import main
from aeroarma.runs import RunFolder, RunFolderError, folder_status

MODELS = Path(__file__).parents[1] / "models"

# a run that dies by SIGKILL half-way: its manifest says "running", a result is half-written
KILLED_RUN = """
import os, signal, sys
from aeroarma.runs import RunFolder
from aeroarma.atomic import atomic_open, write_json
run = RunFolder(sys.argv[1], "flutter").__enter__()
write_json(run.path / "sweep.csv", {{"rows": "of run {n}"}})
writing = atomic_open(run.path / "flutter.json")  # kept: a collected generator would close the file
f = writing.__enter__()
f.write('{{"half": ')
f.flush()
os.kill(os.getpid(), signal.SIGKILL)
"""


def finished_run(out: Path, n: int) -> None:
    with RunFolder(out, "flutter"):
        atomic.write_json(out / "flutter.json", {"run": n})


def killed_run(out: Path, n: int) -> None:
    died = subprocess.run([sys.executable, "-c", KILLED_RUN.format(n=n), str(out)], capture_output=True, text=True)
    assert died.returncode == -signal.SIGKILL, died.stderr


def manifest(folder: Path) -> dict:
    return json.loads((folder / "run.json").read_text())


def partials(folder: Path) -> list[str]:
    return sorted(p.name for p in folder.rglob("*") if ".partial" in p.name)


# ---- no result lost ---------------------------------------------------------------------------------

def test_the_issue_s_kill_sequence_keeps_the_only_complete_result(tmp_path):
    out = tmp_path / "out"
    finished_run(out, 1)
    killed_run(out, 2)
    assert partials(out) == [".flutter.%s.partial.json" % manifest(out)["pid"]]
    killed_run(out, 3)
    killed_run(out, 4)
    assert json.loads((out / "previous" / "flutter.json").read_text()) == {"run": 1}
    assert manifest(out / "previous")["status"] == "finished"
    # the last dead run's files are set aside for a look, marked for what they are
    with RunFolder(out, "flutter") as run:
        assert manifest(out / "unfinished")["status"] == "killed"
        assert json.loads((out / "unfinished" / "sweep.csv").read_text()) == {"rows": "of run 4"}
        assert any("marked killed" in note for note in run.notes)
        assert any("removed 1 temporary file(s)" in note for note in run.notes)
        assert json.loads((out / "previous" / "flutter.json").read_text()) == {"run": 1}
        assert partials(out) == []


def test_a_finished_run_replaces_the_finished_one_before_it(tmp_path):
    out = tmp_path / "out"
    finished_run(out, 1)
    finished_run(out, 2)
    killed_run(out, 3)
    finished_run(out, 4)
    assert json.loads((out / "flutter.json").read_text()) == {"run": 4}
    # run 3 died and never displaced run 2; run 4's start set run 3 aside without touching previous/
    assert json.loads((out / "previous" / "flutter.json").read_text()) == {"run": 2}
    assert manifest(out / "unfinished")["status"] == "killed"


@pytest.mark.parametrize("ending, status", [(KeyboardInterrupt, "interrupted"), (RuntimeError, "failed")])
def test_a_failed_or_interrupted_run_does_not_rotate_out_the_finished_result(tmp_path, ending, status):
    out = tmp_path / "out"
    finished_run(out, 1)
    with pytest.raises(ending):
        with RunFolder(out, "flutter"):
            raise ending("stopped")
    with pytest.raises(ending):
        with RunFolder(out, "flutter"):
            raise ending("stopped again")
    assert json.loads((out / "previous" / "flutter.json").read_text()) == {"run": 1}
    assert manifest(out / "unfinished")["status"] == status


def test_a_running_sweep_inside_the_folder_is_not_moved_from_under_it(tmp_path):
    out = tmp_path / "run"
    finished_run(out, 1)
    with RunFolder(out / "sweeps" / "0.1-0.5-5-zoh", "sweep"):
        with pytest.raises(RunFolderError, match=r"sweeps/0.1-0.5-5-zoh is in use by another run \(pid"):
            with RunFolder(out, "flutter"):
                pass
        assert json.loads((out / "flutter.json").read_text()) == {"run": 1}
        assert manifest(out)["status"] == "finished"


# a run that SIGKILLs itself at the k-th rename of its folder's set-aside (or at its end)
KILLED_AT_RENAME = """
import os, pathlib, signal, sys
from aeroarma.runs import RunFolder
k, renames = int(sys.argv[2]), [0]
rename = pathlib.Path.rename
def counted(self, target):
    renames[0] += 1
    if renames[0] == k:
        os.kill(os.getpid(), signal.SIGKILL)
    return rename(self, target)
pathlib.Path.rename = counted
RunFolder(sys.argv[1], "flutter").__enter__()
print(renames[0])
os.kill(os.getpid(), signal.SIGKILL)
"""


def test_a_kill_at_any_rename_of_the_set_aside_loses_nothing(tmp_path):
    renames = None
    k = 1
    while renames is None or k <= renames + 1:
        out = tmp_path / f"out{k}"
        finished_run(out, 1)
        atomic.write_json(out / "sweep.csv", {"rows": 1})
        finished_run(out, 2)
        died = subprocess.run([sys.executable, "-c", KILLED_AT_RENAME, str(out), str(k)], capture_output=True, text=True)
        assert died.returncode == -signal.SIGKILL, died.stderr
        if died.stdout.strip():  # not killed in the set-aside: it counted them
            renames = int(died.stdout)
        state = folder_status(out)
        assert state.last_finished is not None, f"killed at rename {k}: {state}"
        with RunFolder(out, "flutter") as run:  # the next run finds the folder whole
            assert json.loads((out / "previous" / "flutter.json").read_text()) == {"run": 2}, (k, run.notes)
            assert manifest(out / "previous")["status"] == "finished"
            assert not (out / ".set-aside").exists() and not list(out.glob(".discarded-*"))
        k += 1
    assert renames is not None and renames >= 4  # the entries, the old generation, the new one


def test_only_stale_temporary_files_of_the_run_s_own_writes_are_removed(tmp_path):
    out = tmp_path / "out"
    finished_run(out, 1)
    dead = subprocess.run([sys.executable, "-c", "import os; print(os.getpid())"], capture_output=True, text=True)
    stale = [out / f".flutter.{int(dead.stdout)}.partial.json", out / "fmus" / f".arma.{int(dead.stdout)}.partial.fmu",
             out / "checkpoints" / f".training_0.{int(dead.stdout)}.partial.npz"]
    kept = [out / "notes.partial", out / "my_notes" / f".draft.{int(dead.stdout)}.partial.txt",
            out / "my_notes" / "draft.npz.partial", out / f".live.{os.getpid()}.partial.json"]
    for path in stale + kept:
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text("x")
    with RunFolder(out, "flutter") as run:
        gone = [p for p in kept if not p.exists() and not (out / "previous" / p.relative_to(out)).exists()]
        assert [p for p in stale if p.exists()] == [] and gone == []  # kept, in place or set aside
        assert any("removed 3 temporary file(s)" in note for note in run.notes)


def test_a_killed_sweep_inside_the_run_is_marked_and_cleared(tmp_path):
    out = tmp_path / "run"
    finished_run(out, 1)
    sweep = out / "sweeps" / "0.5-0.9-3-foh"
    killed_run(sweep, 2)
    with RunFolder(out, "flutter") as run:
        moved = out / "previous" / "sweeps" / "0.5-0.9-3-foh"
        assert manifest(moved)["status"] == "killed" and partials(moved) == []
        assert any(f"the earlier run in {sweep}" in note and "marked killed" in note for note in run.notes)


def test_a_sweep_holds_its_run_so_no_new_run_sets_it_aside(tmp_path):
    from aeroarma.runs import reading_run
    out = tmp_path / "run"
    finished_run(out, 1)
    with reading_run(out):
        with pytest.raises(RunFolderError, match="in use by another run .a process that holds its lock: a run, or a "
                                                 "sweep reading it"):
            with RunFolder(out, "flutter"):
                pass
        assert json.loads((out / "flutter.json").read_text()) == {"run": 1}
    with RunFolder(out, "flutter"):  # and once the sweep is done, the run goes ahead
        pass
    with RunFolder(out, "flutter"):
        with pytest.raises(RunFolderError, match=r"is in use by a run \(pid"):
            with reading_run(out):
                pass


# ---- the status command -----------------------------------------------------------------------------

def test_status_tells_a_dead_run_from_a_running_one(tmp_path, capsys):
    out = tmp_path / "out"
    finished_run(out, 1)
    killed_run(out, 2)
    state = folder_status(out)
    assert (state.status, state.previous, state.last_finished) == ("killed", "finished", out / "previous")
    assert manifest(out)["status"] == "running"  # status writes nothing
    assert main(["status", str(out)]) == 1
    printed = capsys.readouterr().out
    assert "`aeroarma flutter` killed" in printed and f"last finished result: {out / 'previous'}" in printed
    with RunFolder(out, "flutter"):
        assert folder_status(out).status == "running"
        assert main(["status", str(out)]) == 3
    assert main(["status", str(out)]) == 0
    assert main(["status", str(tmp_path)]) == 2
    assert "not an aeroarma output folder (no run.json)" in capsys.readouterr().err


# ---- full disks ---------------------------------------------------------------------------------------

def test_a_full_disk_names_the_file_and_the_manifest_still_says_failed(tmp_path, monkeypatch):
    out = tmp_path / "out"
    real_replace = os.replace

    def disk_full(src, dst):
        if str(dst).endswith(".json"):
            raise OSError(errno.ENOSPC, "No space left on device")  # as write() raises it: no file named
        real_replace(src, dst)

    with pytest.raises(OSError) as raised:
        with RunFolder(out, "flutter"):
            monkeypatch.setattr(os, "replace", disk_full)
            atomic.write_json(out / "flutter.json", {"a": 1})
    assert raised.value.errno == errno.ENOSPC and raised.value.filename == str(out / "flutter.json")
    monkeypatch.undo()
    assert manifest(out)["status"] == "failed"  # written in place, the atomic copy having no room
    assert "No space left on device" in manifest(out)["message"]
    assert partials(out) == []


def test_a_manifest_that_cannot_be_written_at_all_leaves_no_empty_run_json(tmp_path, monkeypatch):
    out = tmp_path / "out"
    real_replace = os.replace

    def disk_full(src, dst):
        if str(dst).endswith("run.json"):
            raise OSError(errno.ENOSPC, "No space left on device")
        real_replace(src, dst)

    monkeypatch.setattr(os, "replace", disk_full)
    with pytest.raises(OSError) as raised:
        with RunFolder(out, "flutter"):
            pass
    assert raised.value.filename == str(out / "run.json")
    assert not (out / "run.json").exists() and partials(out) == []


def test_a_log_that_fills_the_disk_says_so_once_and_stops(tmp_path, capsys):
    import logging
    from aeroarma.commands.run_context import RunLog
    handler = RunLog(tmp_path / "run.log")
    handler.stream.close()
    handler.stream = open("/dev/full", "w")  # every write: ENOSPC
    logger = logging.getLogger("aeroarma.test_full_log")
    logger.addHandler(handler)
    try:
        for i in range(5):
            logger.warning("line %d", i)
    finally:
        logger.removeHandler(handler)
    err = capsys.readouterr().err
    assert err.count("aeroarma: warning:") == 1 and "run.log: the log stops here" in err
    assert "Traceback" not in err and "Logging error" not in err


def test_a_full_tmpfs_fails_the_run_with_one_line_naming_the_file(tmp_path):
    """On a real 1 MB file system (root only: mounting a tmpfs needs it)."""
    disk = tmp_path / "disk"
    disk.mkdir()
    mounted = subprocess.run(["mount", "-t", "tmpfs", "-o", "size=1m", "tmpfs", str(disk)], capture_output=True)
    if mounted.returncode != 0:
        pytest.skip(f"cannot mount a tmpfs here: {mounted.stderr.decode().strip()}")
    try:
        run = subprocess.run([sys.executable, "-m", "aeroarma", "flutter", str(MODELS / "typical_section"),
                              "--out", str(disk / "out")], capture_output=True, text=True, timeout=600)
        assert run.returncode == 1
        last = run.stderr.strip().splitlines()
        assert len(last) == 1 and "No space left on device" in last[0] and str(disk / "out") in last[0], run.stderr
        assert "Traceback" not in run.stderr
        assert manifest(disk / "out")["status"] == "failed"
    finally:
        subprocess.run(["umount", str(disk)], check=False)


# ---- signals ------------------------------------------------------------------------------------------

def endless_steady_case(tmp_path: Path) -> Path:
    """models/naca0012_transonic asked for a residual drop it never reaches, so it is surely running."""
    case = tmp_path / "case"
    shutil.copytree(MODELS / "naca0012_transonic", case)
    text = (case / "case.toml").read_text()
    (case / "case.toml").write_text(text.replace("orders = 8.0", "orders = 15.0")
                                    .replace("max_iterations = 2000", "max_iterations = 100000"))
    return case


@pytest.mark.parametrize("signum, code, name", [(signal.SIGINT, 130, "SIGINT"), (signal.SIGTERM, 143, "SIGTERM")])
def test_a_cfd_run_reaches_interrupted_after_gmsh_took_the_handlers(tmp_path, signum, code, name):
    out = tmp_path / "out"
    run = subprocess.Popen([sys.executable, "-m", "aeroarma", "steady", str(endless_steady_case(tmp_path)),
                            "--out", str(out)], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                           env={**os.environ, "OMP_NUM_THREADS": "1"},
                           preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL))
    for line in run.stdout:  # the mesh is made (gmsh initialized and finalized) before the iterations
        if "iteration" in line:
            break
    run.send_signal(signum)
    _, stderr = run.communicate(timeout=60)
    assert run.returncode == code, stderr
    assert stderr.strip().splitlines() == [stderr.strip()] and f"interrupted by {name}" in stderr
    assert "checkpoints" not in stderr  # a steady run has none to resume from
    assert manifest(out)["status"] == "interrupted"


def catches(pid: int, signum: int) -> bool:
    """Whether process `pid` has a handler of `signum` installed (its SigCgt mask in /proc)."""
    for line in Path(f"/proc/{pid}/status").read_text().splitlines():
        if line.startswith("SigCgt:"):
            return bool(int(line.split()[1], 16) >> (signum - 1) & 1)
    return False


@pytest.mark.parametrize("signum, code", [(signal.SIGINT, 130), (signal.SIGTERM, 143)])
def test_a_signal_during_the_imports_ends_with_one_line(tmp_path, signum, code):
    def default_handlers():  # as a terminal's job has them (a background suite may inherit them ignored)
        signal.signal(signal.SIGINT, signal.SIG_DFL)
        signal.signal(signal.SIGTERM, signal.SIG_DFL)

    run = subprocess.Popen([sys.executable, "-m", "aeroarma", "flutter", str(MODELS / "typical_section"), "--out",
                            str(tmp_path / "out")], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                           preexec_fn=default_handlers)
    # sent the moment the command's first instruction has installed the handlers: the commands'
    # imports (numpy, scipy, fmpy, matplotlib) that follow take the better part of a second
    deadline = time.monotonic() + 30
    while not catches(run.pid, signal.SIGTERM) and time.monotonic() < deadline:
        pass  # polled without sleeping: the imports follow the handlers within milliseconds
    numpy_loaded = "_multiarray_umath" in Path(f"/proc/{run.pid}/maps").read_text()
    run.send_signal(signum)
    assert not numpy_loaded  # the handlers came before the heavy imports
    _, stderr = run.communicate(timeout=60)
    assert run.returncode == code, stderr
    assert stderr.strip() == f"aeroarma: interrupted by {signal.Signals(signum).name}: nothing was written"
    assert not (tmp_path / "out").exists()


# ---- sweeping a run into itself -----------------------------------------------------------------------

@pytest.mark.parametrize("out, message", [
    ("{run}", "is the run being swept"),
    ("{run}/..", "holds the run being swept"),
    ("{run}/previous", "a sweep goes only to"),
])
def test_sweep_into_its_own_run_is_refused_before_anything_moves(tmp_path, capsys, out, message):
    run = tmp_path / "run"
    finished_run(run, 1)
    before = sorted(p.relative_to(tmp_path) for p in tmp_path.rglob("*"))
    assert main(["sweep", str(run), "--densities", "0.5:0.9:3", "--out", out.format(run=run)]) == 2
    assert message in capsys.readouterr().err
    assert sorted(p.relative_to(tmp_path) for p in tmp_path.rglob("*")) == before
    assert manifest(run)["status"] == "finished"


def test_sweep_of_a_killed_run_points_to_its_last_finished_result(tmp_path, capsys):
    run = tmp_path / "run"
    finished_run(run, 1)
    killed_run(run, 2)
    assert main(["sweep", str(run), "--densities", "0.5:0.9:3"]) == 2
    assert (f"status killed: a sweep needs a finished flutter run (its last finished run is in {run / 'previous'}: "
            "sweep that)") in capsys.readouterr().err
