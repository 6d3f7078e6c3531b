"""cfd.fmu: the Euler solver as an FMI unit. Its forces against the solver driven directly, a flat
clamped run, bitwise rollback and restart after SIGKILL, fmpy's validation, bad input; and the
typical section's flutter by ARMA against TM, both through cfd.fmu."""

import logging
import math
import signal
import subprocess
import sys
import zipfile

import numpy as np
import pytest
from fmpy.validation import validate_fmu

from aeroarma.case import load_case
from aeroarma.cfd.unsteady import ModalWall, TimeMarching, section_shapes
from aeroarma.fmi.cosim import Checkpoint, CoSimUnit, FmuError, run_driven
from aeroarma.aeroelastic.model import build_model
from fmu_replay import replayed_outputs

CASE = "models/typical_section_cfd"
COARSE = dict(surface_points=121, wall_size=0.02, leading_edge_size=0.004, trailing_edge_size=0.008,
              farfield_size=0.4, growth=1.2)  # 1.7k nodes


def coarse_case(inner_solver=None):
    case = load_case(CASE)
    case["geometry"].update(COARSE)
    if inner_solver:
        case["numerics"]["inner_solver"] = inner_solver
    if inner_solver == "newton_krylov":  # the preconditioner linearized anew within the rollback and the restart
        case["numerics"]["krylov_lag"] = 7
    return case


@pytest.fixture(scope="module")
def model(tmp_path_factory):
    return build_model(coarse_case(), tmp_path_factory.mktemp("cfd_fmu"))


@pytest.fixture(scope="module", params=["gauss_seidel", "newton_krylov"])
def model_by_solver(request, tmp_path_factory):
    """The coarse case's cfd.fmu with each inner solver."""
    return build_model(coarse_case(request.param), tmp_path_factory.mktemp(f"cfd_fmu_{request.param}"))


def pitch_signal(steps, dt, amplitude=0.004, frequency=20.0):
    """h and alpha moving smoothly from rest, and their rates."""
    t = dt * np.arange(steps)
    q = amplitude * np.c_[np.sin(np.pi * frequency * t) ** 2, np.sin(2 * np.pi * frequency * t) * t / t[-1]]
    return q, np.gradient(q, dt, axis=0)


def test_cfd_fmu_passes_fmpy_validation(model):
    assert validate_fmu(str(model.fmus["cfd"])) == []


def test_forces_equal_the_solver_driven_directly(model_by_solver):
    """The unit's SI scaling and timing against the Python path: fa(k) is the flow stepped to q(k)."""
    from aeroarma.aero.cfd import steady_flow
    model = model_by_solver
    case = model.case
    solver, _ = steady_flow(case)
    b, a_inf, rho = case["typical_section"]["semichord"], case["flow"]["speed_of_sound"], 0.7
    chord, dt = 2 * b, model.dt
    phi, dnormal = section_shapes(solver, ((1 + case["typical_section"]["elastic_axis"]) / 2, 0.0))
    phi[:, 1] *= chord
    wall = ModalWall(solver, phi, dnormal)
    flow = TimeMarching(solver)
    q, qdot = pitch_signal(12, dt)
    expected = []
    for k in range(len(q)):
        wall.apply(q[k], qdot[k], velocity_scale=1 / a_inf)
        flow.step(dt * a_inf / chord)
        expected.append(rho * a_inf**2 * chord * wall.generalized_forces())
    with CoSimUnit(model.fmus["cfd"]) as unit:
        unit.initialize(rho=rho)
        fa = run_driven(unit, q, qdot, dt)
    np.testing.assert_allclose(fa, np.array(expected), rtol=1e-12, atol=1e-9 * np.abs(expected).max())


def test_clamped_run_is_flat(model):
    with CoSimUnit(model.fmus["cfd"]) as unit:
        unit.initialize(rho=0.915)
        fa = run_driven(unit, np.zeros((200, 2)), np.zeros((200, 2)), model.dt)
    variation = np.abs(fa - fa[0]).max() / np.abs(fa[0]).max()
    assert variation < 1e-8, f"fa varied by {variation:.2e} of its size over 200 clamped steps"


def test_the_output_after_initialization_is_the_clamped_run_s_first_force(model):
    """f0 = "steady" reads fa after fmi2ExitInitializationMode: the step from the steady flow to the
    wall at rest that the clamped run's first step repeats, so no clamped run is needed."""
    from aeroarma.aeroelastic.training import steady_force
    with CoSimUnit(model.fmus["cfd"]) as unit:
        unit.initialize(rho=0.915)
        f0, variation, steps = steady_force(model, unit, "steady")
        clamped = run_driven(unit, np.zeros((50, 2)), np.zeros((50, 2)), model.dt)
    assert variation is None and steps == 0
    np.testing.assert_array_equal(f0, clamped[0])
    assert np.abs(f0 - clamped[-1]).max() < 1e-8 * np.abs(f0).max()


def test_rollback_of_ten_steps_and_a_serialized_state_reproduce_the_outputs_bitwise(model_by_solver):
    model = model_by_solver
    q, qdot = pitch_signal(20, model.dt)
    ahead, again, elsewhere = replayed_outputs(model.fmus["cfd"], q, qdot, model.dt, 10, 0.915)
    assert np.array_equal(ahead, again) and np.array_equal(ahead, elsewhere)


KILLED_RUN = """
import logging, os, signal, sys
import numpy as np
from aeroarma.fmi.cosim import Checkpoint, CoSimUnit, run_driven
fmu, signals, checkpoint, out, kill_at = sys.argv[1:6]
logging.basicConfig(level=logging.INFO)
data = np.load(signals)
def progress(done, total):
    if done == int(kill_at):
        os.kill(os.getpid(), signal.SIGKILL)
with CoSimUnit(fmu) as unit:
    unit.initialize(rho=0.915)
    fa = run_driven(unit, data["q"], data["qdot"], float(data["dt"]), progress=progress,
                    checkpoint=Checkpoint(checkpoint, 10))
np.save(out, fa)
"""


def test_a_training_run_killed_by_sigkill_restarts_from_its_checkpoint_bitwise(model_by_solver, tmp_path):
    model = model_by_solver
    q, qdot = pitch_signal(45, model.dt)
    np.savez(tmp_path / "signals.npz", q=q, qdot=qdot, dt=model.dt)
    with CoSimUnit(model.fmus["cfd"]) as unit:
        unit.initialize(rho=0.915)
        uninterrupted = run_driven(unit, q, qdot, model.dt)
    script = tmp_path / "run.py"
    script.write_text(KILLED_RUN)
    checkpoint = tmp_path / "training.npz"
    args = [sys.executable, str(script), str(model.fmus["cfd"]), str(tmp_path / "signals.npz"), str(checkpoint),
            str(tmp_path / "fa.npy")]
    killed = subprocess.run(args + ["35"], capture_output=True, text=True)
    assert killed.returncode == -signal.SIGKILL, killed.stderr
    with np.load(checkpoint) as saved:
        assert int(saved["steps"]) == 30  # the last checkpoint before the kill
    resumed = subprocess.run(args + ["0"], capture_output=True, text=True)
    assert resumed.returncode == 0, resumed.stderr
    assert "resumed from" in resumed.stderr and "at step 30" in resumed.stderr
    assert np.array_equal(np.load(tmp_path / "fa.npy"), uninterrupted)
    assert not checkpoint.exists()  # a finished run removes its checkpoint


def test_a_checkpoint_of_another_input_is_not_resumed(model, tmp_path):
    q, qdot = pitch_signal(25, model.dt)
    checkpoint = Checkpoint(tmp_path / "run.npz", 10)
    with CoSimUnit(model.fmus["cfd"]) as unit:
        unit.initialize(rho=0.915)
        record = np.zeros((25, 2))
        run_driven(unit, q[:11], qdot[:11], model.dt)  # leaves no checkpoint: it finished
        checkpoint.save(unit, np.ascontiguousarray(np.hstack([q, qdot])), record, 11)
        unit.reset()
        unit.initialize(rho=0.915)
        assert checkpoint.resume(unit, np.ascontiguousarray(np.hstack([2 * q, qdot])), record) == 0


def test_bad_input_is_refused_with_a_message(model, tmp_path, caplog):
    with CoSimUnit(model.fmus["cfd"]) as unit:
        unit.initialize(rho=0.915)
        with pytest.raises(FmuError, match=r"the value of 'q\[2\]' is not finite \(nan\)"):
            run_driven(unit, np.array([[0.0, math.nan]]), np.zeros((1, 2)), model.dt)
    with CoSimUnit(model.fmus["cfd"]) as unit:
        unit.initialize(rho=0.915)
        with pytest.raises(FmuError, match="but the unit's step_size is 0.001"):
            run_driven(unit, np.zeros((2, 2)), np.zeros((2, 2)), 2 * model.dt)
    # a wall moving at 30 times the speed of sound: the sweeps' update goes non-physical (an error);
    # Newton-Krylov shortens its steps to stay physical and reaches the cap (a warning, not converged)
    wild = np.array([[0.0, 0.0], [1e4, 0.0], [1e4, 0.0]])
    sweeps = build_model(coarse_case("gauss_seidel"), tmp_path / "sweeps")
    with CoSimUnit(sweeps.fmus["cfd"]) as unit:
        unit.initialize(rho=0.915)
        with pytest.raises(FmuError, match="the inner iterations diverged .* the flow of the last step is kept"):
            run_driven(unit, np.zeros((3, 2)), wild, model.dt)
    assert model.case["numerics"]["inner_solver"] == "auto"  # newton_krylov on this 2D mesh
    with CoSimUnit(model.fmus["cfd"]) as unit, caplog.at_level(logging.WARNING):
        unit.initialize(rho=0.915)
        fa = run_driven(unit, np.zeros((3, 2)), wild, model.dt)
    assert np.all(np.isfinite(fa)) and "the inner iterations reached the cap of 30" in caplog.text
    broken = tmp_path / "broken.fmu"
    with zipfile.ZipFile(model.fmus["cfd"]) as source, zipfile.ZipFile(broken, "w") as target:
        for item in source.infolist():
            if item.filename != "resources/cfd.dat":
                target.writestr(item, source.read(item))
    with pytest.raises(FmuError, match="cfd.dat"):
        CoSimUnit(broken)


def test_typical_section_flutter_by_arma_within_one_percent_of_tm_through_cfd_fmu(tmp_path):
    from aeroarma.aeroelastic.flutter import flutter_study
    case = coarse_case()
    case["sweep"].update(densities=[0.47, 0.48, 0.49, 0.50], duration=0.6, refine=False)  # flutter near 0.48
    result = flutter_study(case, tmp_path, tm=True).result  # a CFD case time-marches only when asked
    rho = result["flutter_density"]
    assert result["aerodynamics"] == "cfd" and result["reference"] == "tm"
    assert rho["tm"] is not None and rho["arma"] is not None, result["notes"]
    assert abs(rho["arma"] - rho["tm"]) / rho["tm"] < 0.01, rho
    assert rho["piston_theory"] is not None and rho["piston_theory"] > 1.5 * rho["tm"], rho
    # the cost of each phase: every CFD step of the identification and of TM counted with its work
    cost = result["cost"]
    assert cost["identification"]["aero_steps"] == result["steps"]["identification"] > 0
    assert cost["tm"]["steps"] == result["steps"]["tm"] >= 4 * 600  # 4 densities of 0.6 s at 1 ms
    for phase in ("identification", "tm"):  # Newton-Krylov on this 2D mesh: each step >= 1 Newton iteration
        steps = cost[phase].get("aero_steps", cost[phase].get("steps"))
        assert steps <= cost[phase]["inner_iterations"] < cost[phase]["residual_evaluations"], cost[phase]
    assert cost["model"]["steady_flow"]["iterations"] > 0 and cost["model"]["steady_flow"]["linear_iterations"] > 0
    assert "inner_iterations" not in cost["arma"] and cost["arma"]["steps"] == result["steps"]["arma"]


@pytest.mark.parametrize("edit, message", [
    (("[cfd]", '[numerics]\ninner_solver = "jacobi"\n\n[cfd]'), r"\[numerics\] inner_solver = 'jacobi'"),
    (("[cfd]", '[numerics]\nkrylov_preconditioner = "ilu"\n\n[cfd]'), r"\[numerics\] krylov_preconditioner = 'ilu'"),
    (('unit = "cfd"', 'unit = "piston"'), r'section \[geometry\] needs \[aerodynamics\] unit = "cfd"'),
    (('kind = "airfoil"', 'kind = "wedge"'), "kind = 'wedge': a typical section's CFD mesh is 'airfoil' or 'biconvex'"),
    (('airfoil = "NACA 0012"', 'airfoil = "NACA 2412"'), "airfoil = 'NACA 2412': unknown airfoil"),
    (("inner_max_iterations = 30", "inner_max_iterations = 0"), r"\[cfd\] inner_max_iterations"),
])
def test_bad_cfd_case_keys_are_refused(tmp_path, edit, message):
    from aeroarma.case import CaseError
    text = open(f"{CASE}/case.toml").read()
    assert edit[0] in text
    (tmp_path / "case.toml").write_text(text.replace(edit[0], edit[1]))
    with pytest.raises(CaseError, match=message):
        load_case(tmp_path)


def coarse_case_file(folder):
    """The coarse case (coarse_case()) as a case file in `folder`, for the command line."""
    import re
    text = open(f"{CASE}/case.toml").read()
    for key, value in COARSE.items():
        text, count = re.subn(rf"^{key} = \S+", f"{key} = {value!r}", text, flags=re.M)
        assert count == 1, key
    folder.mkdir(parents=True, exist_ok=True)
    (folder / "case.toml").write_text(text)
    assert load_case(folder)["geometry"] == coarse_case()["geometry"]
    return folder


def test_the_pressure_command_s_forces_equal_cfd_fmu_s_in_the_same_motion(model, tmp_path):
    """`aeroarma pressure` on the coarse section: its generalized forces' harmonic per unit density
    (SI, from the solver marched in Python) against cfd.fmu driven through FMI with the same pitch
    history, the same harmonic taken of fa / rho; the files it writes; its argument checks."""
    import csv
    import json
    import math
    from aeroarma.cfd.harmonic import first_harmonic
    from aeroarma.commands.cli import main
    steps, cycles, amplitude = 16, 2, 0.004
    frequency = 1.0 / (model.dt * steps)  # the unit's only step
    out = tmp_path / "out"
    assert main(["pressure", str(coarse_case_file(tmp_path / "case")), "--out", str(out), "--frequency", repr(frequency),
                 "--mode", "2", "--amplitude", repr(amplitude), "--steps-per-cycle", str(steps),
                 "--cycles", str(cycles)]) == 0
    result = json.loads((out / "harmonic_pressure.json").read_text())
    t = model.dt * np.arange(1, steps * cycles + 1)
    q = np.c_[np.zeros_like(t), amplitude * np.sin(2 * np.pi * frequency * t)]
    qdot = np.c_[np.zeros_like(t), amplitude * 2 * np.pi * frequency * np.cos(2 * np.pi * frequency * t)]
    rho = 0.7
    with CoSimUnit(model.fmus["cfd"]) as unit:
        unit.initialize(rho=rho)
        fa = run_driven(unit, q, qdot, model.dt)
    expected = first_harmonic(fa[-steps:] / rho, 2 * np.pi * frequency * t[-steps:]) / (-1j * amplitude)
    force = result["modes"][0]["generalized_force_per_density"]
    np.testing.assert_allclose(np.array(force["real"]) + 1j * np.array(force["imag"]), expected, rtol=1e-9)
    b = model.case["typical_section"]["semichord"]
    flow = model.case["flow"]
    assert result["reduced_frequency"] == pytest.approx(2 * math.pi * frequency * b / (flow["mach"] * flow["speed_of_sound"]))
    with open(out / "surface_cp_harmonic.csv") as f:
        rows = list(csv.DictReader(f))
    assert list(rows[0]) == ["x", "y", "mode2_re", "mode2_im", "upper"] and {r["upper"] for r in rows} == {"0", "1"}
    assert result["modes"][0]["mode"] == 2 and result["frequency_hz"] == frequency
    assert (out / "cp_harmonic.png").stat().st_size > 10_000 and (out / "surface_harmonic.vtu").is_file()


@pytest.mark.parametrize("arguments, message", [
    (["--frequency", "10", "--mode", "3"], "--mode 3: "),
    (["--frequency", "-1"], "--frequency -1.0: must be a finite number of Hz > 0"),
    (["--frequency", "10", "--cycles", "1"], "--cycles 1 must be >= 2"),
    (["--frequency", "nan"], "--frequency nan: must be a finite number of Hz > 0"),
    (["--frequency", "10", "--case", "models/typical_section"], "needs [aerodynamics] unit = \"cfd\""),
])
def test_the_pressure_command_refuses_bad_arguments_before_any_folder(tmp_path, arguments, message):
    import os
    import subprocess
    import sys
    out, case, arguments = tmp_path / "out", CASE, list(arguments)
    if "--case" in arguments:  # another case than the CFD one
        case = arguments.pop(arguments.index("--case") + 1)
        arguments.remove("--case")
    result = subprocess.run([sys.executable, "-m", "aeroarma", "pressure", case, "--out", str(out)] + arguments,
                            capture_output=True, text=True, env=dict(os.environ, OMP_NUM_THREADS="1"))
    assert result.returncode == 2 and message in result.stderr, result.stderr
    assert not out.exists()
