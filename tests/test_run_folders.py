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
        time.sleep(0.002)
    run.send_signal(signum)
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
