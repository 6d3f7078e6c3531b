"""Aeroservoelasticity: the flap and its actuator, the law on G_sa, the closed loop through FMI."""

import json
import math
import tomllib
import zipfile

import numpy as np
import pytest
from fmpy import read_model_description
from fmpy.validation import validate_fmu

from aeroarma.ase import design as ase

from aeroarma.aeroelastic import coupled

from aeroarma.ase.controller import controller_fmu
from aeroarma.aero.piston import piston_fmu
from aeroarma.structure.fmu import structure_fmu
from aeroarma.structure.actuators import Actuators
from aeroarma.ase.procedure import check_windows, prepare
from aeroarma.commands.cli import main
from aeroarma.case import CaseError, load_case, validate
from aeroarma.fmi.cosim import CoSimUnit, FmuError, run_coupled
from aeroarma.structure.typical_section import COORDINATES, FLAP, TypicalSection, piston_matrices

CASE = "models/typical_section_flap"
SECTION = TypicalSection(0.5, -0.2, 0.4, 0.25, 10.0, 20.0, 80.0)
MACH, A_INF = 2.0, 340.29


@pytest.fixture(scope="module")
def ase_result(tmp_path_factory):
    """`aeroarma ase` on the flap case: ase.json's content and the folder the command wrote."""
    out = tmp_path_factory.mktemp("ase") / "out"
    assert main(["ase", CASE, "--out", str(out)]) == 0
    return json.loads((out / "ase.json").read_text()), out


@pytest.fixture(scope="module")
def flap_model(tmp_path_factory):
    """The flap case's model, its ARMA surrogate and the law, as `aeroarma ase` builds them."""
    prepared = prepare(load_case(CASE), tmp_path_factory.mktemp("flap"))
    return dict(model=prepared.model, structure=prepared.structure, law=prepared.law, plant=prepared.plant,
                plants=prepared.plants, open_loop=prepared.open_loop["arma"].density)


def test_flap_piston_matrices_against_closed_form_and_the_fmu(tmp_path):
    """The flap's columns by hand (phi_beta = x - x_h aft of the hinge), and piston.fmu's quadrature."""
    b, xh = SECTION.semichord, SECTION.hinge_position(0.8)
    V = MACH * A_INF
    E, D = piston_matrices(SECTION, MACH, A_INF, xh)
    ab = SECTION.elastic_axis * b
    # E_jb = -2 a V int phi_j dx over the flap; D_bb = -2 a int (x - xh)^2 dx
    assert E[0, 2] == pytest.approx(-2 * A_INF * V * (b - xh), rel=1e-14)
    assert E[1, 2] == pytest.approx(-2 * A_INF * V * ((b**2 - xh**2) / 2 - ab * (b - xh)), rel=1e-14)
    assert E[2, 2] == pytest.approx(-2 * A_INF * V * (b - xh) ** 2 / 2, rel=1e-14)
    assert D[2, 2] == pytest.approx(-2 * A_INF * (b - xh) ** 3 / 3, rel=1e-14)
    assert np.allclose(D, D.T, rtol=0, atol=1e-12 * np.abs(D).max())
    rho = 0.7
    fmu = piston_fmu(SECTION.surface_points(5, xh), 3, MACH, A_INF, rho, 1e-3, COORDINATES + (FLAP,),
                           tmp_path, "test")
    rng = np.random.default_rng(4)
    with CoSimUnit(fmu) as unit:
        unit.initialize(rho=rho)
        for _ in range(5):
            q, qdot = rng.normal(size=3), rng.normal(size=3)
            unit.set(q=q, qdot=qdot)
            fa = np.array([unit.get(f"fa[{i}]") for i in (1, 2, 3)])
            reference = rho * (E @ q + D @ qdot)
            assert np.abs(fa - reference).max() < 1e-12 * np.abs(reference).max()


def actuator_unit(tmp_path, stroke=0.2, rate=50.0, frequency=40.0, zeta=0.6):
    """structure.fmu with the section's pitch and plunge and one flap actuator."""
    actuators = Actuators(2, frequency, zeta, stroke, rate)
    M, C, K = actuators.augment(*SECTION.matrices())
    fmu = structure_fmu(M, C, K, 1e-3, "foh", COORDINATES + (FLAP,), tmp_path, "test", actuators)
    return fmu, actuators


def test_actuator_step_is_the_exact_second_order_response(tmp_path):
    fmu, _ = actuator_unit(tmp_path)
    assert validate_fmu(str(fmu)) == []
    command, w, zeta, dt = 0.05, 2 * math.pi * 40.0, 0.6, 1e-3
    wd = w * math.sqrt(1 - zeta**2)
    with CoSimUnit(fmu) as unit:
        unit.initialize()
        unit.set(delta_cmd=[command], f=[0.0, 0.0, 1e6])  # a hinge moment must not move the flap
        beta, h = [], []
        for k in range(300):
            beta.append(unit.get("q[3]"))
            h.append(unit.get("q[1]"))
            unit.check(unit.dll.fmi2DoStep(unit.component, k * dt, dt, 1), "fmi2DoStep")
        assert unit.get_integer("stroke_limit_steps") == 0 and unit.get_integer("rate_limit_steps") == 0
    t = dt * np.arange(300)
    exact = command * (1 - np.exp(-zeta * w * t) * (np.cos(wd * t) + zeta / math.sqrt(1 - zeta**2) * np.sin(wd * t)))
    assert np.abs(np.array(beta) - exact).max() < 1e-12 * command
    assert np.all(np.array(h) == 0.0)  # a massless flap moves nothing by inertia


def step(unit, steps, dt=1e-3):
    beta, rate = [], []
    for k in range(steps):
        unit.check(unit.dll.fmi2DoStep(unit.component, k * dt, dt, 1), "fmi2DoStep")
        beta.append(unit.get("q[3]"))
        rate.append(unit.get("qdot[3]"))
    return np.array(beta), np.array(rate)


def test_the_stroke_clips_the_command_and_stops_the_flap(tmp_path):
    """A command five times the stroke is clipped to it; the second-order overshoot beyond the stroke
    meets the hard stop: there the flap sits at the stroke with no outward rate."""
    fmu, _ = actuator_unit(tmp_path, stroke=0.1, rate=50.0, zeta=0.3)
    with CoSimUnit(fmu) as unit:
        unit.initialize()
        unit.set(delta_cmd=[0.5])
        beta, rate = step(unit, 200)
        stroke_steps, rate_steps = unit.get_integer("stroke_limit_steps"), unit.get_integer("rate_limit_steps")
        warnings = [text for status, _, text in unit.messages if status == 1]
    at_stop = np.nonzero(beta == 0.1)[0]
    assert at_stop.size > 0 and beta.max() == 0.1  # zeta = 0.3 overshoots 37%: the stop acts
    assert np.all(rate[at_stop[0]] == 0.0)  # arriving at the stop the outward rate is removed
    assert stroke_steps == 200 and rate_steps == 0  # the command clipped at every step
    assert any("beyond the stroke limit 0.1" in w for w in warnings)
    assert any("at its stop 0.1" in w for w in warnings)


def test_the_rate_limit_clips_the_rate(tmp_path):
    fmu, _ = actuator_unit(tmp_path, stroke=0.2, rate=2.0)
    with CoSimUnit(fmu) as unit:
        unit.initialize()
        unit.set(delta_cmd=[0.05])  # inside the stroke; unlimited, the peak rate would be about 6.5 rad/s
        beta, rate = step(unit, 300)
        stroke_steps, rate_steps = unit.get_integer("stroke_limit_steps"), unit.get_integer("rate_limit_steps")
        warnings = [text for status, _, text in unit.messages if status == 1]
    assert np.abs(rate).max() == 2.0 and stroke_steps == 0 and 0 < rate_steps < 300
    assert any("rate" in w and "beyond its limit 2" in w for w in warnings)
    assert beta[-1] == pytest.approx(0.05, rel=1e-3)  # it still settles on the command


def test_a_failing_controller_is_named(flap_model, tmp_path):
    """A command that overflows to inf is refused by the controller itself (a unit never returns a
    non-finite output with fmi2OK; before issue 14 it did and the structure refused it), and that
    (not a later call) is the error reported."""
    model = flap_model["model"]
    huge = controller_fmu(np.zeros((1, 1)), np.zeros((1, 6)), np.zeros((1, 1)), np.full((1, 6), 1e308),
                                model.dt, tmp_path, "test")
    with CoSimUnit(model.fmus["structure"]) as s, CoSimUnit(model.fmus["piston"]) as a, CoSimUnit(huge) as c:
        s.initialize(q0=[1.0, 1.0, 0.0])
        a.initialize(rho=0.5)
        c.initialize()
        with pytest.raises(FmuError, match=r"controller: fmi2GetReal\(u\) at t = 0 s returned fmi2Error: "
                                           r"fmi2GetReal: u\[1\] = inf at t = 0 s: the output is not finite"):
            run_coupled(s, a, 5, model.dt, controller=c)


def closed_loop_recursion(A, B, Cy, law, x0, n_steps, n, switch_step):
    """[X; x_c] with the command off before switch_step, on after."""
    off = ase.closed_loop_matrix(A, B, Cy, law, enabled=False)
    on = ase.closed_loop_matrix(A, B, Cy, law)
    x, q = np.r_[x0, np.zeros(law.A.shape[0])], np.empty((n_steps, n))
    for k in range(n_steps):
        q[k] = x[:n]
        x = (on if k >= switch_step else off) @ x
    return q


@pytest.mark.parametrize("aero_unit", ["arma", "piston"])
def test_closed_loop_cosimulation_equals_the_closed_loop_recursion(flap_model, aero_unit):
    model, law = flap_model["model"], flap_model["law"]
    A_of, B, Cy = flap_model["plants"]["arma" if aero_unit == "arma" else "tm_matrix"]
    rho, n, steps, switch = 1.05 * flap_model["open_loop"], model.n, 2000, 500
    q0 = np.array([1e-5, 1e-4, 0.0])  # small enough for the actuator to stay inside its limits
    with CoSimUnit(model.fmus["structure"]) as s, CoSimUnit(model.fmus[aero_unit]) as a, \
            CoSimUnit(model.fmus["controller"]) as c:
        s.initialize(q0=q0)
        a.initialize(rho=rho)
        c.initialize(switch_on_time=switch * model.dt)
        response = run_coupled(s, a, steps, model.dt, controller=c)
        assert s.get_integer("stroke_limit_steps") == 0 and s.get_integer("rate_limit_steps") == 0
    # initial state: x_s = [q0; 0], f(-1) = f(0) (no history: the unit holds f(0)), x_a = 0; f(0) is
    # the feedthrough of x_s into the force row of G_sa (no aerodynamic state yet)
    x0 = np.zeros(A_of(rho).shape[0])
    x0[:n] = q0
    x0[2 * n:3 * n] = A_of(rho)[2 * n:3 * n, :2 * n] @ x0[:2 * n]
    expected = closed_loop_recursion(A_of(rho), B, Cy, law, x0, steps, n, switch)
    assert np.max(np.abs(response.q - expected)) / np.max(np.abs(expected)) < 1e-10
    # and it is a real switch: growing before, decaying after
    envelope = np.abs(response.q[:, 1])
    assert envelope[400:500].max() > envelope[100:200].max() and envelope[1900:].max() < envelope[500:600].max()


def test_margins_by_frequency_response_and_by_eigenvalues_agree(flap_model):
    plant, law = flap_model["plant"], flap_model["law"]
    margins = ase.margins(plant, law)
    lower, upper = ase.gain_limits(plant, law)
    assert 20 * np.log10(upper) == pytest.approx(margins.upper_gain_margin_db, abs=1e-6)
    assert 20 * np.log10(lower) == pytest.approx(margins.lower_gain_margin_db, abs=1e-6)
    assert ase.phase_limit(plant, law) == pytest.approx(margins.phase_margin_deg, abs=1e-3)


def test_ase_meets_the_targets(ase_result):
    result, out = ase_result
    stored = json.loads((out / "ase.json").read_text())
    for key in ("open_loop_flutter_density", "closed_loop_flutter_density", "gain_margin_db", "phase_margin_deg",
                "switch_on_time"):
        assert stored[key] is not None and math.isfinite(stored[key])
    # the open loop is the default section's (the flap held at zero): exact 0.828565 kg/m^3
    assert result["open_loop"]["exact"] == pytest.approx(0.828565, rel=1e-5)
    assert result["closed_loop_flutter_density"] >= 1.3 * result["open_loop_flutter_density"]
    assert result["gain_margin_db"] >= 6.0 and result["phase_margin_deg"] >= 45.0
    # the same law with the ARMA surrogate and with the piston unit itself (TM, through the FMUs)
    closed = result["closed_loop"]
    assert abs(closed["tm"] - closed["arma"]) <= 0.02 * closed["tm"]
    assert abs(closed["arma_response"] - closed["arma"]) <= 0.02 * closed["arma"]
    assert abs(closed["tm_matrix"] - closed["arma"]) <= 0.02 * closed["arma"]
    for name in ("ase_time_history.png", "ase_root_locus.png", "ase_damping_vs_density.png", "ase_sweep.csv",
                 "ase_time_history.csv"):
        assert (out / name).stat().st_size > 0
    # the system for other tools: aeroelastic.fmu with the flap's command input, the SSP with the law
    assert stored["fmus"]["aeroelastic"] == "fmus/aeroelastic.fmu"
    variables = {v.name for v in read_model_description(str(out / "fmus" / "aeroelastic.fmu")).modelVariables}
    assert {"delta_cmd[1]", "f_ext[3]", "trailing_edge.twist", "stroke_limit_steps"} <= variables
    with zipfile.ZipFile(out / "aeroelastic.ssp") as ssp:
        for unit in ("structure", "arma", "controller"):
            assert ssp.read(f"resources/{unit}.fmu") == (out / "fmus" / f"{unit}.fmu").read_bytes()


def test_ase_json_carries_the_loops_intervals(ase_result):
    """Both loops' 95% intervals about their densities; piston theory is noise-free, so each is
    rounding-wide (the variance of a deterministic unit's fit), and the delta and Monte Carlo agree."""
    result, _ = ase_result
    for key, density in (("open_loop_interval", "open_loop_flutter_density"),
                         ("closed_loop_interval", "closed_loop_flutter_density")):
        entry = result[key]
        lo, hi = entry["delta"]
        assert entry["value"] == result[density] and lo <= result[density] <= hi
        assert 0 < (hi - lo) / result[density] < 1e-8
        assert entry["monte_carlo"][0] < result[density] < entry["monte_carlo"][1]
    assert result["uncertainty"]["parameters"]["n_params"] > 0


def test_fig7_grows_before_the_switch_on_and_decays_after_inside_the_limits(ase_result):
    result, _ = ase_result
    response = result["response"]
    assert response["density"] == pytest.approx(1.1 * result["open_loop_flutter_density"])
    assert response["growth_before_switch_on"] > 10.0   # the envelope over [0.8, 1) s vs [0.2, 0.4) s
    assert response["decay_after_switch_on"] < 1e-3     # the last 0.2 s vs [1, 1.2) s
    assert response["stroke_limit_steps"] == 0 and response["rate_limit_steps"] == 0
    assert response["max_deflection"] < response["stroke"] and response["max_rate"] < response["rate_limit"]


def test_a_controller_of_the_wrong_size_is_refused(flap_model, tmp_path):
    model = flap_model["model"]
    wrong = controller_fmu(np.eye(2) * 0.5, np.ones((2, 4)), np.ones((1, 2)), np.zeros((1, 4)), model.dt,
                                 tmp_path, "test")
    with CoSimUnit(model.fmus["structure"]) as s, CoSimUnit(model.fmus["piston"]) as a, CoSimUnit(wrong) as c:
        for unit in (s, a, c):
            unit.initialize()
        with pytest.raises(ValueError, match="4 inputs y and 1 outputs u, but the loop measures 6"):
            run_coupled(s, a, 10, model.dt, controller=c)


def test_a_non_finite_gain_is_refused(tmp_path):
    A, B, C, D = np.eye(1) * 0.5, np.ones((1, 2)), np.array([[np.inf]]), np.zeros((1, 2))
    with pytest.raises(ValueError, match="controller data record 'C' has non-finite values"):
        controller_fmu(A, B, C, D, 1e-3, tmp_path, "test")
    law = ase.ControlLaw(A, B, C, D, np.zeros((1, 1)), 1e-3, 1.0)
    with pytest.raises(ValueError, match="matrix C has non-finite values"):
        ase.check_finite(law)


@pytest.mark.parametrize("key, value, message", [
    ("damping_ratio", -0.1, "damping_ratio = -0.1 must be finite and > 0"),
    ("frequency_hz", 0.0, "frequency_hz = 0.0 must be finite and > 0"),
    ("stroke", -1.0, "stroke = -1.0 must be finite and > 0"),
])
def test_an_unstable_or_undefined_actuator_is_refused(tmp_path, key, value, message):
    lines = []
    for line in open(f"{CASE}/case.toml").read().splitlines():
        if line.split("=")[0].strip() == key:  # the case's own value, replaced
            line = f"{key} = {value}"
        lines.append(line)
    path = tmp_path / "case.toml"
    path.write_text("\n".join(lines))
    with pytest.raises(CaseError, match=message):
        load_case(path)


def test_an_actuator_too_fast_for_the_step_is_refused():
    with pytest.raises(ValueError, match="actuator frequency 200 Hz gives 5.0 steps a cycle"):
        Actuators(2, 200.0, 0.7, 0.2, 3.0).check_resolved(1e-3)
    with pytest.raises(ValueError, match="damping_ratio must be 1 positive"):
        Actuators(2, 50.0, -0.7, 0.2, 3.0)


def test_the_switch_on_must_leave_room_for_the_envelope():
    config = dict(load_case(CASE)["control"], switch_on_time=0.0)
    with pytest.raises(ValueError, match=r"switch_on_time = 0 s must lie in \[0.4, 2.8\] s"):
        check_windows(config)
    with pytest.raises(ValueError, match="no commanded coordinates"):
        coupled.coupled_input(coupled.discretize_structure(*SECTION.matrices(), 1e-3),
                              coupled.AeroStateSpace.quasi_steady(np.zeros((2, 2)), np.zeros((2, 2))))


def test_control_sections_need_a_flap():
    raw = tomllib.loads(open(f"{CASE}/case.toml").read())
    del raw["flap"]
    with pytest.raises(CaseError, match=r"section \[actuator\] needs a \[flap\] section"):
        validate(raw, "test.toml")


def test_structure_refuses_a_bad_actuator_record(tmp_path):
    actuators = Actuators(2, 40.0, 0.6, 0.2, 5.0)
    M, C, K = actuators.augment(*SECTION.matrices())
    bad = Actuators.__new__(Actuators)  # a data file with a zero stroke, as a hand-edited one could be
    object.__setattr__(bad, "free", 2)
    for name, value in (("frequency_hz", [40.0]), ("damping_ratio", [0.6]), ("stroke", [0.0]), ("rate_limit", [5.0])):
        object.__setattr__(bad, name, np.array(value))
    # the unit itself refuses it (the builder asks the unit for its variables, so at build time)
    with pytest.raises(ValueError, match="actuator 1 has stroke 0 and rate limit 5; both must be positive"):
        structure_fmu(M, C, K, 1e-3, "foh", COORDINATES + (FLAP,), tmp_path, "test", bad)


def test_the_phase_limit_of_a_loop_unstable_without_any_phase_change_is_refused():
    """A loop that is unstable at phi = 0 has no phase to lose: refused by name, not a bracket error."""
    one = np.ones((1, 1))
    plant = ase.Plant(A=1.1 * one, B=one, Cy=one, dt=0.01, density=0.9)
    nothing = ase.ControlLaw(A=0 * one, B=0 * one, C=0 * one, D=0 * one, E=0 * one, dt=0.01, design_density=0.9)
    with pytest.raises(ValueError, match="not stable at phi = 0 .spectral radius 1.1 at rho = 0.9"):
        ase.phase_limit(plant, nothing)
    damped = ase.Plant(A=0.5 * one, B=one, Cy=one, dt=0.01, density=0.9)
    assert ase.phase_limit(damped, nothing) == float("inf")  # a law that does nothing cannot destabilize it


def test_the_least_damping_of_a_system_without_oscillatory_roots_is_nan():
    from aeroarma.ase.procedure import least_damping
    assert math.isnan(least_damping(np.array([0.5, 0.9 + 0j]), 0.01))
    z = np.exp(0.01 * np.array([-0.1 + 10j, -0.1 - 10j, -2.0 + 0j]))
    assert least_damping(z, 0.01) == pytest.approx(0.1 / math.hypot(0.1, 10.0), rel=1e-9)
