"""The paper's procedure on the default case, against the exact continuous-time flutter density."""

import json
import zipfile
from pathlib import Path

import numpy as np
import pytest

from aeroarma.aeroelastic import coupled
from aeroarma.identification.arx import fit_arx, nrmse
from aeroarma.case import load_case
from aeroarma.fmi.cosim import CoSimUnit, run_driven
from aeroarma.aeroelastic.flutter import flutter_study
from aeroarma.atomic import finite
from aeroarma.commands.cli import main
from aeroarma.identification.signals import bdf2_velocity, training_signals
from aeroarma.structure.typical_section import TypicalSection, piston_matrices

CASE = Path(__file__).parents[1] / "models" / "typical_section"
SECTION = TypicalSection(0.5, -0.2, 0.4, 0.25, 10.0, 20.0, 80.0)


def flutter(case, out: Path, **options) -> dict:
    """flutter.json's content of the flutter study (aeroelastic.flutter), as the command writes it."""
    out.mkdir(parents=True, exist_ok=True)
    return json.loads(json.dumps(finite(flutter_study(case, out, **options).result)))


def test_arx_trained_on_piston_fmu_predicts_a_held_out_response(build):
    dt, rho = 1e-3, 0.915
    with CoSimUnit(build.piston(SECTION, rho=rho, dt=dt)) as aero:
        def drive(q):
            aero.reset()
            aero.initialize(rho=rho)
            return run_driven(aero, q, bdf2_velocity(q, dt), dt) / rho
        q_train = training_signals(2, "3211", 10, [0.005, 0.005], "staggered", tail_steps=100)
        q_eval = training_signals(2, "753211", 6, [0.004, 0.004], "uncorrelated", tail_steps=100, seed=1)
        fit = fit_arx([(q_train, drive(q_train))], 1, 3)
        reference = drive(q_eval)
    error = nrmse(fit.model.simulate(q_eval), reference)
    assert error < 0.01
    # piston theory is quasi-steady: q(k), q(k-1), q(k-2) carry qdot exactly through BDF2
    assert error < 1e-10


def test_exact_flutter_density_is_independent_of_the_fmus():
    # the continuous eigenvalues at the exact density have a root on the imaginary axis
    M, C, K = SECTION.matrices()
    E, D = piston_matrices(SECTION, 2.0, 340.29)
    point = coupled.continuous_flutter(lambda r: coupled.continuous_matrix(M, C, K, E, D, r),
                                       np.linspace(0.5, 1.0, 200))
    s = np.linalg.eigvals(coupled.continuous_matrix(M, C, K, E, D, point.density))
    assert abs(np.max(s.real)) < 1e-8 * np.abs(s).max()
    assert 0.82 < point.density < 0.84 and 17.0 < point.frequency_hz < 17.5


@pytest.fixture(scope="module")
def default_result(tmp_path_factory):
    """`aeroarma flutter` on the default case: flutter.json's content and the folder it wrote."""
    out = tmp_path_factory.mktemp("typical_section") / "out"
    assert main(["flutter", str(CASE), "--out", str(out)]) == 0
    result = json.loads((out / "flutter.json").read_text())
    result["out"] = out
    return result


def test_default_case_flutter_densities_within_one_percent(default_result):
    rho = default_result["flutter_density"]
    for method in ("tm", "arma", "arma_response"):
        assert abs(rho[method] - rho["exact"]) / rho["exact"] < 0.01, (method, rho)
    # the estimate from TM responses reproduces the roots of the discrete system it simulates
    assert abs(rho["tm"] - rho["tm_matrix"]) / rho["tm_matrix"] < 1e-5
    assert abs(rho["arma_response"] - rho["arma"]) / rho["arma"] < 1e-5
    f = default_result["flutter_frequency_hz"]
    assert abs(f["tm"] - f["exact"]) / f["exact"] < 0.01 and abs(f["arma"] - f["exact"]) / f["exact"] < 0.01


def test_default_case_writes_its_results(default_result):
    out = default_result["out"]
    for name in ("flutter.json", "sweep.csv", "identification.json", "training.csv", "root_locus.csv",
                 "damping_vs_density.png", "root_locus.png", "time_histories.png", "identification.png",
                 "fmus/structure.fmu", "fmus/piston.fmu", "fmus/arma.fmu", "fmus/aeroelastic.fmu", "aeroelastic.ssp"):
        assert (out / name).stat().st_size > 0, name
    # the system for other tools is the run's: its SSP holds the FMUs that produced the numbers
    assert default_result["fmus"]["aeroelastic"] == "fmus/aeroelastic.fmu"
    with zipfile.ZipFile(out / "aeroelastic.ssp") as ssp:
        for unit in ("structure", "arma"):
            assert ssp.read(f"resources/{unit}.fmu") == (out / "fmus" / f"{unit}.fmu").read_bytes()
    damping = np.array(default_result["damping"]["tm"])
    assert damping.shape == (len(default_result["densities"]), 2)
    # stable below flutter, unstable above, on both paths
    for method in ("tm", "arma", "arma_matrix"):
        least = np.min(default_result["damping"][method], axis=1)
        below = np.array(default_result["densities"]) < default_result["flutter_density"]["exact"] * 0.99
        assert np.all(least[below] > 0) and np.all(least[~below] < 0), method


def test_zero_order_hold_converges_at_first_order(tmp_path):
    # the paper's hold: the flutter-density error halves with the step (docs/time_step.md)
    M, C, K = SECTION.matrices()
    E, D = piston_matrices(SECTION, 2.0, 340.29)
    grid = np.linspace(0.3, 1.0, 300)
    exact = coupled.continuous_flutter(lambda r: coupled.continuous_matrix(M, C, K, E, D, r), grid).density
    errors = {}
    for hold in ("zoh", "foh"):
        for dt in (1e-3, 5e-4, 2.5e-4):
            structure = coupled.discretize_structure(M, C, K, dt, hold)
            aero = coupled.AeroStateSpace.quasi_steady(E, D)
            point = coupled.discrete_flutter(lambda r: coupled.coupled_matrix(structure, aero, r), grid, dt, hold)
            errors[hold, dt] = abs(point.density - exact) / exact
    zoh_order = np.log2(errors["zoh", 5e-4] / errors["zoh", 2.5e-4])
    foh_order = np.log(errors["foh", 1e-3] / errors["foh", 2.5e-4]) / np.log(4)
    assert 0.9 < zoh_order < 1.2 and foh_order > 1.8


def test_first_order_hold_flutter_density_converges_at_second_order_through_the_fmus(tmp_path, default_result):
    # issue 6: the observed order of the FOH flutter density between dt = 1e-3 and 2.5e-4 s, TM and
    # ARMA, the whole procedure through the FMUs (the multistep signals are durations in seconds)
    fine = flutter(load_case(CASE), tmp_path, dt=2.5e-4, hold="foh")
    assert default_result["hold"] == "foh" and default_result["dt"] == 1e-3
    for method in ("tm", "arma"):
        order = np.log(default_result["relative_error"][method] / fine["relative_error"][method]) / np.log(4)
        assert order >= 1.8, (method, order)


def test_plate_wing_runs_end_to_end_and_arma_matches_tm(tmp_path):
    # the paper's cantilever wing as a solid aluminium plate with piston theory at Mach 2: three
    # FE modes through structure.fmu, piston.fmu and arma.fmu; piston theory finds it stable in the
    # density range (aerodynamic damping grows with density), and the surrogate must say the same
    out = tmp_path / "out"
    assert main(["flutter", str(CASE.parent / "cantilever_wing"), "--out", str(out)]) == 0
    result = json.loads((out / "flutter.json").read_text())
    assert result["flutter_density"]["exact"] is None and "no flutter up to" in result["notes"]["exact"]
    tm, arma = np.array(result["damping"]["tm"]), np.array(result["damping"]["arma"])
    assert tm.shape == (6, 3) and np.all(tm > 0) and np.all(np.diff(tm, axis=0) > 0)
    assert np.abs(arma - tm).max() < 0.02 * np.abs(tm).max()
    assert (out / "damping_vs_density.png").stat().st_size > 0


def test_without_tm_the_surrogate_s_results_are_those_of_the_full_run(default_result, tmp_path):
    result = flutter(load_case(CASE), tmp_path, tm=False)
    assert result["reference"] == "exact"  # piston theory's closed form needs no time marching
    assert result["flutter_density"]["tm"] is None and "not run" in result["notes"]["tm"]
    assert "tm" not in result["damping"] and "tm" in default_result["damping"]
    for method in ("exact", "arma", "arma_response", "tm_matrix"):
        assert result["flutter_density"][method] == default_result["flutter_density"][method], method
    assert result["damping"]["arma"] == default_result["damping"]["arma"]
    assert result["steps"].get("tm") is None and result["steps"]["arma"] == default_result["steps"]["arma"]


def test_default_identification_is_steady_f0_and_kfold_at_one_run(default_result):
    import json
    ident = json.loads((default_result["out"] / "identification.json").read_text())
    assert ident["f0_source"] == "steady" and ident["clamped_variation"] is None
    assert ident["evaluation_method"] == "kfold" and ident["folds"] == 10
    assert ident["aero_steps"] == 310 and ident["aero_initializations"] == 1  # the training run alone
    assert ident["chosen"]["evaluation_nrmse"] < 1e-10  # piston theory: exact, as on a separate run
    assert ident["f0"] == [0.0, 0.0]


def test_clamped_f0_and_a_separate_run_give_the_piston_case_the_same_surrogate(default_result, tmp_path):
    """Piston theory at rest gives f0 = 0 either way, and both evaluations choose the same order:
    the default case's numbers do not depend on the [identification] f0 and evaluation keys."""
    import json
    text = (CASE / "case.toml").read_text().replace("max_nrmse = 0.01\n", 'max_nrmse = 0.01\nf0 = "clamped"\n'
                                                     'evaluation = "separate"\n')
    text += ('\n[evaluation]\npattern = "753211"\nbase_duration = 0.006\namplitude = [0.004, 0.004]\n'
             'arrangement = "uncorrelated"\ntail_duration = 0.1\nseed = 1\n')
    (tmp_path / "case").mkdir()
    (tmp_path / "case" / "case.toml").write_text(text)
    result = flutter(load_case(tmp_path / "case"), tmp_path / "out", tm=False)
    ident = json.loads((tmp_path / "out" / "identification.json").read_text())
    assert ident["f0_source"] == "clamped" and ident["clamped_variation"] == 0.0 and ident["evaluation_method"] == "separate"
    assert ident["aero_steps"] == 50 + 310 + 442 and ident["aero_initializations"] == 3
    assert ident["chosen"]["na"] == default_result["identification"]["chosen"]["na"]
    assert ident["chosen"]["nb"] == default_result["identification"]["chosen"]["nb"]
    assert result["flutter_density"]["arma"] == pytest.approx(default_result["flutter_density"]["arma"], rel=1e-12)
