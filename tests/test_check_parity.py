"""`aeroarma check` refuses what a run would refuse up front (the same pre-flight functions, in the
user's terms, within seconds on any case file), and the cases that are physics, not mistakes (pitch
below plunge, equal frequencies, densities past flutter), run (issue 35, item 5 and item 3's check).

check and the refusals run in this process (commands.cli.main); the runs are piston cases of a
few seconds in subprocesses.
"""

from __future__ import annotations

import json
import math
import os
import shutil
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

from aeroarma import defaults
from aeroarma.aeroelastic.sweep import damping_crossing, least_damped, unresolved_padded
from aeroarma.case import load_case, mode_count, read_toml, validate
from aeroarma.commands.cli import main
from aeroarma.identification.arx import contiguous_folds, excitation_outside, fewest_folds
from aeroarma.identification.damping import ModalEstimate
from aeroarma.identification.signals import configured_signals
from aeroarma.preflight import TrainingExcitation, fold_count

MODELS = Path(__file__).parents[1] / "models"
DEFAULT, FLAP = MODELS / "typical_section", MODELS / "typical_section_flap"
CHECK_SECONDS = 5.0  # issue 35's target for `check` on any input


def edited(tmp_path: Path, source: Path, *edits: tuple[str, str], name: str = "case") -> Path:
    """A copy of the case folder `source` with each (old, new) replaced once (old must be there)."""
    folder = tmp_path / name
    shutil.copytree(source, folder)
    text = (folder / "case.toml").read_text()
    for old, new in edits:
        assert old in text, old
        text = text.replace(old, new, 1)
    (folder / "case.toml").write_text(text)
    return folder


def run_cli(capsys, *argv) -> tuple[int, str, str]:
    """(exit code, stdout, stderr) of `aeroarma ARGV` in this process (argparse's exits included)."""
    try:
        code = main([str(a) for a in argv])
    except SystemExit as stop:
        code = stop.code
    out, err = capsys.readouterr()
    return code, out, err


def aeroarma(*args) -> subprocess.CompletedProcess:
    env = dict(os.environ, OMP_NUM_THREADS="1")
    return subprocess.run([sys.executable, "-m", "aeroarma", *map(str, args)], capture_output=True, text=True, env=env)


# ---- refusals: check and the run say the same, naming the file, section, key and value ----------------

REFUSALS = {
    # a section far lighter than the air it moves: roots no step resolves (the run: "Array must not
    # contain infs or NaNs" after two scipy warnings)
    "mass 1e-300": (DEFAULT, [("mass_per_span = 80.0", "mass_per_span = 1e-300")],
                    ["at [sweep] densities 0.5 kg/m^3", "[typical_section] mass_per_span = 1e-300 kg/m",
                     "mass ratio m / (pi rho b^2) = 2.55e-300", "steps a cycle", "[time] dt = 0.001 s"]),
    # light but finite: the co-simulation diverges (the run: "state q[1] = inf"); 3 kg/m runs
    "mass 2": (DEFAULT, [("mass_per_span = 80.0", "mass_per_span = 2.0")],
               ["at [sweep] densities 0.8 kg/m^3", "[typical_section] mass_per_span = 2 kg/m",
                "3.7 steps a cycle", "[time] dt at most 0.000925 s"]),
    # the run's `ase`: "0.0 steps a cycle", exit 1
    "actuator 1e6 Hz": (FLAP, [("frequency_hz = 50.0", "frequency_hz = 1e6")],
                        ["[actuator] frequency_hz = 1e+06 Hz gives 0.001 steps a cycle at [time] dt = 0.001 s",
                         "frequency_hz at most 125 Hz", "[time] dt at most 1.25e-07 s"]),
    # was "every element must be a finite number (found 1e+300)"
    "amplitude 1e300": (DEFAULT, [("amplitude = [0.005, 0.005]", "amplitude = [1e300, 1e300]")],
                        ["[training] amplitude = [1e+300, 1e+300] every element must be in (0, 1000] "
                         "(found 1e+300)"]),
    # was a piston.fmu whose Mach start value lies below its declared minimum
    "piston below Mach 1": (DEFAULT, [("mach = 2.0", "mach = 0.8")],
                            ['[flow] mach = 0.8 with [aerodynamics] unit = "piston": piston theory needs a supersonic '
                             "flow, M > 1"]),
    "piston boundary below Mach 1": (DEFAULT, [("[flow]", "[boundary]\nmach = [0.9, 2.0]\nspeed_of_sound = [340.0, "
                                                "340.0]\ndensity = [0.5, 0.5]\nsemichord = 0.5\n"
                                                "torsion_frequency_hz = 20.0\nmass = 80.0\nvolume = 0.785\n\n[flow]")],
                                     ['[boundary] mach = 0.9 with [aerodynamics] unit = "piston"', "M > 1"]),
    # was "must be a int"
    "an integer": (DEFAULT, [("panels = 4 ", "panels = 4.5 ")], ["[aerodynamics] panels = 4.5 must be an integer"]),
    # past flutter the response overflows before its end (the run: "state q[1] = inf" at 9.5 s)
    "growth past floats": (DEFAULT, [("densities = [0.5, 0.6, 0.7, 0.8, 0.9, 1.0]", "densities = [1, 2, 3]"),
                                     ("duration = 2.0 ", "duration = 12.0 ")],
                           ["at [sweep] densities 2 kg/m^3",
                            "past flutter: a root of 17.64 Hz and damping ratio -0.553 grows by 10^383",
                            "[sweep] duration = 12 s", "[sweep] duration at most 7.83 s"]),
    "too few cycles": (DEFAULT, [("duration = 2.0 ", "duration = 0.15 ")],
                       ["[sweep] duration = 0.15 s is 1.38 cycles of the slowest mode (9.232 Hz)", "0.217 s or more"]),
    # check ran > 300 s (1e4) and to 3.3 GB (1e5): now the folds' excitation without the signals,
    # and the memory estimate before it
    "tail 1e4": (DEFAULT, [("tail_duration = 0.1 ", "tail_duration = 1e4 ")],
                 ['[identification] evaluation = "kfold": no number of folds from 10 to 1000',
                  "10000210 samples, 10000000 of them the tail's zeros", "shorten [training] tail_duration"]),
    "tail 1e5": (DEFAULT, [("tail_duration = 0.1 ", "tail_duration = 1e5 ")],
                 ["the run would need about 22.4 GiB", "over the limit of 4 GiB"]),
}


@pytest.mark.parametrize("name", REFUSALS)
def test_check_refuses_in_seconds_what_the_run_refuses_with_the_same_line(tmp_path, capsys, name):
    source, edits, fragments = REFUSALS[name]
    case = edited(tmp_path, source, *edits)
    start = time.perf_counter()
    code, out, err = run_cli(capsys, "check", case)
    assert time.perf_counter() - start < CHECK_SECONDS
    assert code == 2 and out == "", (out, err)
    assert err.startswith(f"aeroarma: error: {case / 'case.toml'}: ") and len(err.strip().splitlines()) == 1, err
    for fragment in fragments:
        assert fragment in err, (fragment, err)
    # the run says the same before it touches its folder: check's functions are the run's
    command = "ase" if source == FLAP else "flutter"
    code, _, run_err = run_cli(capsys, command, case, "--out", tmp_path / "out")
    assert code == 2 and run_err == err and not (tmp_path / "out").exists()


def test_a_case_file_with_a_byte_order_mark_is_read(tmp_path, capsys):
    case = edited(tmp_path, DEFAULT)
    path = case / "case.toml"
    path.write_bytes(b"\xef\xbb\xbf" + path.read_bytes())
    code, out, _ = run_cli(capsys, "check", case)
    assert code == 0 and out.strip() == f"{path}: valid"


@pytest.mark.parametrize("links, message", [
    ({"case.toml": "case.toml"}, "is a loop of symbolic links"),
    ({"case.toml": "other.toml", "other.toml": "case.toml"}, "is a loop of symbolic links"),
    ({"case.toml": "nowhere.toml"}, "is a symbolic link to nowhere.toml, which does not exist"),
])
def test_a_symbolic_link_loop_is_named_so(tmp_path, capsys, links, message):
    for name, target in links.items():
        (tmp_path / name).symlink_to(target)
    code, _, err = run_cli(capsys, "check", tmp_path)
    assert code == 2 and err.strip() == f"aeroarma: error: case file {tmp_path / 'case.toml'} {message}"


def test_a_missing_base_case_that_is_a_link_loop_is_named_so(tmp_path, capsys):
    case = edited(tmp_path, DEFAULT, ("[case]", '[case]\nextends = "base.toml"'))
    (case / "base.toml").symlink_to("base.toml")
    code, _, err = run_cli(capsys, "check", case)
    assert code == 2 and f"[case] extends = 'base.toml': {case / 'base.toml'} is a loop of symbolic links" in err


def test_check_takes_verbose(tmp_path, capsys):
    assert run_cli(capsys, "check", "-v", DEFAULT)[0] == 0
    case = edited(tmp_path, DEFAULT, ("panels = 4 ", "panels = 4.5 "))
    code, _, err = run_cli(capsys, "check", "--verbose", case)
    assert code == 2 and "Traceback" in err and err.strip().endswith("must be an integer")


@pytest.mark.parametrize("argv, flags", [
    (["flutter", DEFAULT, "--out", "o", "--tm", "--no-tm"], "--tm and --no-tm"),
    (["flutter", DEFAULT, "--out", "o", "--no-tm", "--tm"], "--tm and --no-tm"),
    (["ase", FLAP, "--out", "o", "--tm", "--no-tm"], "--tm and --no-tm"),
    (["boundary", DEFAULT, "--out", "o", "--no-tm", "--tm"], "--tm and --no-tm"),
    (["sweep", "RUN", "--densities", "0.5:1:6", "--refine", "--no-refine"], "--refine and --no-refine"),
])
def test_flags_that_exclude_each_other_are_refused_together(capsys, argv, flags):
    code, _, err = run_cli(capsys, *argv)
    assert code == 2 and f"{flags} were given together: they exclude each other, give one" in err, err


def test_a_flag_given_twice_the_same_way_is_not_a_conflict(tmp_path, capsys):
    code, _, err = run_cli(capsys, "flutter", DEFAULT, "--out", tmp_path / "o", "--no-tm", "--no-tm", "--dt", "1e-12")
    assert code == 2 and "given together" not in err and "steps of --dt = 1e-12 s" in err


@pytest.mark.parametrize("spec", ["-1:1:5", "-0.5,1", "-.5:1:3"])
def test_a_density_range_starting_below_zero_gets_the_real_error(tmp_path, capsys, spec):
    code, _, err = run_cli(capsys, "sweep", tmp_path / "run", "--densities", spec)
    assert code == 2 and "expected one argument" not in err
    assert f"--densities {spec}: every density must be finite and in (0, 100] kg/m^3" in err, err


# ---- the cases that are physics: they run ---------------------------------------------------------

def test_pitch_below_plunge_runs_and_finds_flutter_where_the_exact_system_has_it(tmp_path):
    """ω_alpha < ω_h is a real section (a heavy store aft, a soft torsion spring): its flutter lies
    at 0.133 kg/m^3, below the default densities; with densities around it, the surrogate finds it."""
    case = edited(tmp_path, DEFAULT, ("pitch_frequency_hz = 20.0", "pitch_frequency_hz = 5.0"),
                  ("densities = [0.5, 0.6, 0.7, 0.8, 0.9, 1.0]", "densities = [0.05, 0.1, 0.15, 0.2, 0.25, 0.3]"))
    run = aeroarma("flutter", case, "--out", tmp_path / "out", "--no-tm")
    assert run.returncode == 0, run.stderr
    result = json.loads((tmp_path / "out" / "flutter.json").read_text())
    rho = result["flutter_density"]
    assert rho["exact"] == pytest.approx(0.1334, rel=1e-3)
    assert rho["arma"] == pytest.approx(rho["exact"], rel=0.01)
    assert rho["arma_response"] == pytest.approx(rho["exact"], rel=0.01)


@pytest.mark.parametrize("edits, warning", [
    ([("pitch_frequency_hz = 20.0", "pitch_frequency_hz = 5.0")],
     "below 0.1334 kg/m^3, where piston theory flutters, to find it (the flutter density follows [typical_section] "
     "pitch_frequency_hz / plunge_frequency_hz = 5 / 10 Hz"),
    ([("pitch_frequency_hz = 20.0", "pitch_frequency_hz = 10.0")], "below 0.189 kg/m^3"),
    ([("densities = [0.5, 0.6, 0.7, 0.8, 0.9, 1.0]", "densities = [1, 2, 3]")], "below 0.8286 kg/m^3"),
], ids=["pitch below plunge", "equal frequencies", "densities 1, 2, 3"])
def test_a_sweep_past_flutter_runs_with_the_swamped_mode_not_measured(tmp_path, capsys, edits, warning):
    """Past flutter the growing mode swamps the other, damped at 0.7 (the run said `count=2 exceeds
    the 1 modes in the estimate`, exit 1): check warns that the sweep starts past flutter, the run
    finishes, the unmeasured mode is null and named in the notes."""
    case = edited(tmp_path, DEFAULT, *edits)
    code, out, _ = run_cli(capsys, "check", case)
    assert code == 0 and "the structure with piston theory is past flutter already" in out and warning in out, out
    run = aeroarma("flutter", case, "--out", tmp_path / "out")
    assert run.returncode == 0, run.stderr
    result = json.loads((tmp_path / "out" / "flutter.json").read_text())
    for method in ("arma", "tm"):
        assert any(None in row for row in result["damping"][method])
        assert all(min(d for d in row if d is not None) < 0 for row in result["damping"][method])  # past flutter
        note = result["notes"][f"{method}_unresolved_modes"]
        assert "the others decayed below the matrix pencil's resolution" in note
    assert "does not cross zero" in result["notes"]["arma_response"]


def test_an_unresolved_mode_is_nan_and_the_least_damping_is_the_measured_one():
    one = ModalEstimate(np.array([0.9 + 0.3j]), np.array([10.0]), np.array([-0.2]), np.array([1.0]), 1e-3)
    padded = unresolved_padded(one, 2)
    assert len(padded) == 2 and padded.frequency_hz[0] == 10.0 and np.isnan(padded.damping_ratio[1])
    assert least_damped(padded) == 0 and padded.amplitude[1] == 0.0
    with pytest.raises(ValueError, match="read-only"):
        padded.damping_ratio[0] = 1.0


def test_the_crossing_skips_unmeasured_modes():
    one = ModalEstimate(np.array([0.9 + 0.3j]), np.array([12.0]), np.array([0.0]), np.array([1.0]), 1e-3)

    class Sweep:  # the crossing asks the sweep for the modes at the density it found
        label = "arma"

        def modes(self, rho):
            return unresolved_padded(one, 2)

    damping = np.array([[0.02, 0.05], [0.01, np.nan], [-0.01, np.nan]])
    point = damping_crossing(Sweep(), np.array([0.5, 0.6, 0.7]), damping, refine=False)
    assert point.density == pytest.approx(0.65) and point.frequency_hz == 12.0


# ---- `aeroarma sweep`: its --duration and --densities through the same checks -------------------------

@pytest.fixture(scope="module")
def finished_run(tmp_path_factory):
    """A finished `flutter` run of the default case (no TM, no refinement: seconds)."""
    root = tmp_path_factory.mktemp("parity_run")
    case = edited(root, DEFAULT, ("refine = true", "refine = false"))
    run = aeroarma("flutter", case, "--out", root / "run", "--no-tm")
    assert run.returncode == 0, run.stderr
    return root / "run"


@pytest.mark.parametrize("options, fragments", [
    (["--duration", "0.01"], ["--duration = 0.01 s is 8 free-response samples at the run's dt = 0.001 s",
                              "the damping estimate of 2 modes needs at least 100 (50 a mode): a duration of 0.102 s "
                              "or more"]),
    (["--densities", "1:3:3", "--duration", "12"], ["at --densities 2 kg/m^3", "grows by 10^383 over --duration = 12 s",
                                                    "--duration at most 7.83 s"]),
    (["--densities", "1:60:3"], ["at --densities 30.5 kg/m^3", "the run's dt = 0.001 s gives 3.84 steps a cycle",
                                 "mass ratio m / (pi rho b^2) = 3.34"]),
])
def test_sweep_refuses_a_response_the_damping_estimate_cannot_use(finished_run, capsys, options, fragments):
    """`sweep --duration 0.01` said `count=2 exceeds the 1 modes in the estimate` (exit 1)."""
    argv = ["sweep", finished_run, "--densities", "0.5:1:6", *options]
    if "--densities" in options:
        argv[2:4] = []
    code, _, err = run_cli(capsys, *argv)
    assert code == 2 and err.startswith(f"aeroarma: error: {finished_run} (case "), err
    for fragment in fragments:
        assert fragment in err, (fragment, err)
    assert not (finished_run / "sweeps").exists()


# ---- the folds' excitation without the signals: the same folds as the arrays' ----------------------

@pytest.mark.parametrize("seed", range(6))
def test_the_training_excitation_is_the_arrays_and_chooses_their_folds(seed):
    rng = np.random.default_rng(seed)
    for _ in range(30):
        n = int(rng.integers(1, 5))
        config = dict(pattern=str(rng.choice(["3211", "753211"])), base_duration=float(rng.choice([1e-3, 2e-3, 0.01,
                                                                                                    0.013])),
                      amplitude=[float(rng.choice([0.005, 0.001, 0.1, 3e-7, 0.0037])) for _ in range(n)],
                      arrangement=str(rng.choice(["staggered", "uncorrelated", "per_mode"])),
                      tail_duration=float(rng.choice([0.0, 0.05, 0.1, 0.0123, 0.3])), seed=int(rng.integers(0, 5)))
        runs = configured_signals(config, n, 1e-3)
        excitation = TrainingExcitation(config, n, 1e-3)
        assert excitation.lengths == [len(q) for q in runs]
        every = np.concatenate([np.zeros((1, n)), np.cumsum(np.concatenate(runs) ** 2, axis=0)])
        mine = excitation.up_to(np.arange(excitation.total + 1)).astype(float)
        assert np.allclose(mine / mine[-1], every / every[-1], rtol=1e-12, atol=0)
        for k in (k for k in (2, 7, 10) if k <= excitation.total):
            arrays = excitation_outside(runs, contiguous_folds([len(q) for q in runs], k))
            assert np.allclose(excitation.outside(k), arrays, atol=1e-12)
        ident = {"folds": None}
        expected = fewest_folds(runs, defaults.MIN_FOLD_EXCITATION, defaults.MIN_FOLDS)
        if expected is None:
            with pytest.raises(Exception, match="no number of folds"):
                fold_count(config, ident, n, 1e-3)
        else:
            assert fold_count(config, ident, n, 1e-3) == expected


@pytest.mark.parametrize("name", ["typical_section", "typical_section_flap", "cantilever_wing", "agard445",
                                  "nastran_plate_2mode"])
def test_the_shipped_cases_keep_their_folds(name):
    """models/agard445's 17 folds hold exactly half of a coordinate's excitation, which the float
    sums of the arrays put a rounding below half: 18 folds, kept (TrainingExcitation.judged)."""
    path, raw = read_toml(MODELS / name)
    sections = validate(raw, str(path))
    n, dt = mode_count(sections), sections["time"]["dt"]
    runs = configured_signals(sections["training"], n, dt)
    expected = fewest_folds(runs, defaults.MIN_FOLD_EXCITATION, defaults.MIN_FOLDS)
    assert fold_count(sections["training"], sections["identification"], n, dt) == expected
    if name == "agard445":
        assert expected == 18 and TrainingExcitation(sections["training"], n, dt).outside(17).min() == 0.5


def test_the_shipped_piston_cases_pass_with_no_new_warning():
    for name in ("typical_section", "typical_section_flap"):
        assert load_case(MODELS / name).warnings == ()
    assert math.isclose(load_case(MODELS / "typical_section")["sweep"]["duration"], 2.0)
