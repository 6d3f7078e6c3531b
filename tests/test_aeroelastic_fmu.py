"""aeroelastic.fmu (issue 17) run by masters nobody here wrote: fmpy.simulate_fmu and libcosim's
default (fixed-step, Jacobi) algorithm give the project's two-unit co-simulation, structure.fmu +
arma.fmu stepped by run_coupled in docs/design.md's feedthrough order, to 1e-10 of the response's size:
at every density of the default case with either hold, and on the flap case with its command input
(the ase law's, closed through controller.fmu in libcosim, or replayed as an input by fmpy).

The unit's outputs depend on its state only, so a Jacobi master, which lags the two-unit loop by a
step, steps it exactly; each test also checks that the lagged answer is far from the one compared.
"""

from __future__ import annotations

import ctypes

import numpy as np
import pytest
from fmpy import read_model_description, simulate_fmu
from fmpy.validation import validate_fmu

from aeroarma.ase.procedure import disturbance
from aeroarma.fmi.cosim import CoSimUnit, FmuError, run_coupled
from masters import OUTPUTS, STEPS, by_fmpy, by_libcosim

TOLERANCE = 1e-10


def impulse_forcing(model) -> np.ndarray:
    """The [sweep] impulse over the first step, on the free coordinates (zero on a flap)."""
    forcing = np.zeros((1, model.n))
    forcing[0, : model.free] = np.asarray(model.case["sweep"]["impulse"]) / model.dt
    return forcing


def two_units(model, rho, forcing, order="gauss-seidel", controller=None, switch_on_time=0.0):
    """The project's co-simulation of structure.fmu + arma.fmu (+ controller.fmu) from rest."""
    with CoSimUnit(model.fmus["structure"]) as s, CoSimUnit(model.fmus["arma"]) as a:
        s.initialize()
        a.initialize(rho=rho)
        if controller is None:
            return run_coupled(s, a, STEPS, model.dt, forcing, order=order)
        with CoSimUnit(controller) as c:
            c.initialize(switch_on_time=switch_on_time)
            return run_coupled(s, a, STEPS, model.dt, forcing, order=order, controller=c,
                               measurements=model.case["control"]["measurements"])


def input_rows(model, forcing, command=None) -> dict[str, np.ndarray]:
    """aeroelastic.fmu's input columns over the run: f_ext[i] (the forcing, zero after it) and delta_cmd[j]."""
    columns = {}
    for i in range(model.n):
        column = np.zeros(STEPS)
        column[: len(forcing)] = forcing[:, i]
        columns[f"f_ext[{i + 1}]"] = column
    if model.actuators is not None:
        command = np.zeros((STEPS, model.actuators.count)) if command is None else command
        columns.update({f"delta_cmd[{j + 1}]": command[:, j] for j in range(command.shape[1])})
    return columns


def relative_errors(result: dict, reference) -> dict[str, float]:
    """max |result - reference| / max |reference| of q, qdot and fa."""
    return {field: float(np.abs(result[field] - getattr(reference, field)).max()
                         / np.abs(getattr(reference, field)).max()) for field in OUTPUTS}


@pytest.mark.parametrize("hold", ["zoh", "foh"])
def test_default_case_by_fmpy_and_libcosim_equals_the_two_unit_cosimulation(default_case, hold):
    model = default_case[hold]
    fmu = model.fmus["aeroelastic"]
    assert validate_fmu(str(fmu)) == []
    forcing = impulse_forcing(model)
    worst = {"fmpy": 0.0, "libcosim": 0.0}
    peaks = []
    for rho in model.case["sweep"]["densities"]:
        reference = two_units(model, rho, forcing)
        peaks.append(np.abs(reference.q).max())
        for master, run in (("fmpy", by_fmpy), ("libcosim", by_libcosim)):
            errors = relative_errors(run(fmu, model.n, model.dt, rho, input_rows(model, forcing)), reference)
            assert max(errors.values()) < TOLERANCE, f"{master}, rho = {rho}: {errors}"
            worst[master] = max(worst[master], *errors.values())
        # the same pair under a Jacobi master is far off: the agreement is not a lag the test misses
        lagged = two_units(model, rho, forcing, order="jacobi")
        assert np.abs(lagged.q - reference.q).max() / np.abs(reference.q).max() > 1e-3
    assert max(peaks) / min(peaks) > 10  # past flutter (0.82) the responses grow: rho took effect
    print(f"hold {hold}: largest relative difference over {len(peaks)} densities: {worst}")


def test_physical_outputs_of_the_section(default_case):
    """The section's outputs are its coordinates: deflection (up) at the elastic axis -h, twist alpha;
    the trailing edge moves up by -(h + (b - a b) alpha) (typical_section.py's plate)."""
    model = default_case["foh"]
    forcing = impulse_forcing(model)
    reference = two_units(model, 0.7, forcing)
    outputs = ["elastic_axis.deflection", "elastic_axis.twist", "trailing_edge.deflection"]
    signals = np.zeros(STEPS, dtype=[("time", float), ("f_ext[1]", float), ("f_ext[2]", float)])
    signals["time"] = model.dt * np.arange(STEPS)
    signals["f_ext[1]"][0], signals["f_ext[2]"][0] = forcing[0]
    result = simulate_fmu(str(model.fmus["aeroelastic"]), stop_time=(STEPS - 1) * model.dt, output_interval=model.dt,
                          input=signals, start_values={"rho": 0.7}, output=outputs)
    section = model.case["typical_section"]
    b, ab = section["semichord"], section["elastic_axis"] * section["semichord"]
    h, alpha = reference.q[:, 0], reference.q[:, 1]
    for name, expected in zip(outputs, (-h, alpha, -(h + (b - ab) * alpha))):
        assert np.abs(result[name] - expected).max() <= TOLERANCE * np.abs(expected).max(), name
    units = {v.name: v.unit for v in read_model_description(str(model.fmus["aeroelastic"])).modelVariables}
    assert [units[name] for name in outputs] == ["m", "rad", "m"]


def test_flap_case_with_its_command_input(flap_case):
    """The ase law closes the loop: in libcosim through controller.fmu (u -> delta_cmd), and replayed as
    an input by fmpy; both equal run_coupled's structure + arma + controller, at every density of the
    case with the law on from t = 0 (ase's closed-loop sweep) and in the Fig. 7 run (switched on at
    [control] switch_on_time, at response_density_factor x the open-loop flutter density).

    The replay is open loop: above the open-loop flutter density any round-off (fmpy's step sizes
    differ from dt in their last bits, which the first-order hold's slope sees) grows at the flutter
    mode's rate (at rho = 0.9 from 1e-13 of max |q| at 0.66 s to 3.5e-8 at 2 s), so fmpy replays the
    densities below it only."""
    model, config = flap_case.model, flap_case.model.case["control"]
    fmu, controller = model.fmus["aeroelastic"], model.fmus["controller"]
    assert validate_fmu(str(fmu)) == []
    forcing = np.zeros((1, model.n))
    forcing[0, : model.free] = np.asarray(disturbance(model, config)) / model.dt
    fig7 = config["response_density_factor"] * flap_case.open_loop["arma"].density
    runs = [(rho, 0.0) for rho in model.case["sweep"]["densities"]] + [(fig7, config["switch_on_time"])]
    worst = 0.0
    for rho, t_on in runs:
        reference = two_units(model, rho, forcing, controller=controller, switch_on_time=t_on)
        command = reference.u
        assert np.abs(command).max() > 0 and np.all(command[: int(round(t_on / model.dt))] == 0)
        forces = {name: column for name, column in input_rows(model, forcing).items() if name.startswith("f_ext")}
        closed = by_libcosim(fmu, model.n, model.dt, rho, forces, controller, t_on, model.actuators.count)
        results = [("libcosim", closed)]  # delta_cmd from the law
        if rho < flap_case.open_loop["arma"].density:
            results.append(("fmpy", by_fmpy(fmu, model.n, model.dt, rho, input_rows(model, forcing, command))))
        for master, result in results:
            errors = relative_errors(result, reference)
            assert max(errors.values()) < TOLERANCE, f"{master}, rho = {rho}: {errors}"
            worst = max(worst, *errors.values())
        # without the command the response differs: the input is used
        uncommanded = two_units(model, rho, forcing)
        assert np.abs(uncommanded.q - reference.q).max() / np.abs(reference.q).max() > 1e-2
    print(f"flap case: largest relative difference {worst:.3g}")


def test_argument_checks_and_non_finite_values(default_case):
    model = default_case["foh"]
    fmu = model.fmus["aeroelastic"]
    with CoSimUnit(fmu) as unit:
        unit.initialize(rho=0.7)
        with pytest.raises(FmuError, match=r"communicationStepSize = 0.002.*identified with dt = 0.001"):
            unit.check(unit.dll.fmi2DoStep(unit.component, 0.0, 2e-3, 1), "fmi2DoStep")
    with CoSimUnit(fmu) as unit:
        with pytest.raises(FmuError, match=r"'rho' = -1 is outside its range \[0, inf\]"):
            unit.initialize(rho=-1.0)
    with CoSimUnit(fmu) as unit:
        unit.initialize()
        with pytest.raises(FmuError, match=r"the value of 'f_ext\[2\]' is not finite \(nan\) at t = 0 s"):
            unit.set(**{"f_ext[2]": np.nan})
    # finite inputs and parameters that overflow the arithmetic: refused, naming the variable, its
    # value and the time (the first-order hold's slope of a force from +1e308 to -1e308 overflows)
    with CoSimUnit(fmu) as unit:
        unit.initialize()
        unit.set(f_ext=[1e308, 1e308])
        unit.check(unit.dll.fmi2DoStep(unit.component, 0.0, model.dt, 1), "fmi2DoStep")
        unit.set(f_ext=[-1e308, -1e308])
        with pytest.raises(FmuError, match=r"fmi2DoStep: (state q|state qdot|previous f)\[\d\] = -?(inf|nan) after "
                                           r"the step from t = 0.001 s by 0.001 s: the unit's state is not finite"):
            unit.check(unit.dll.fmi2DoStep(unit.component, model.dt, model.dt, 1), "fmi2DoStep")
    with CoSimUnit(fmu) as unit:
        with pytest.raises(FmuError, match=r"fmi2ExitInitializationMode: fa\[\d\] = -?inf at t = 0 s: the output is "
                                           r"not finite"):
            unit.initialize(rho=1e308, q0=[1e10, 1e10])


def _steps(unit, first: int, count: int, dt: float, f_ext=None) -> np.ndarray:
    """q at steps first .. first + count - 1 of a lone aeroelastic.fmu (f_ext at the first, then 0)."""
    vr = unit.array_vrs("q", unit.count("q"))
    q, rows = (ctypes.c_double * len(vr))(), []
    for k in range(first, first + count):
        unit.set(f_ext=f_ext if (k == first and f_ext is not None) else np.zeros(len(vr)))
        unit.check(unit.dll.fmi2GetReal(unit.component, vr, len(vr), q), "fmi2GetReal")
        rows.append(list(q))
        unit.check(unit.dll.fmi2DoStep(unit.component, k * dt, dt, 1), "fmi2DoStep")
    return np.array(rows)


def test_fmu_state_rollback_and_serialization_are_bitwise(default_case):
    model = default_case["foh"]
    with CoSimUnit(model.fmus["aeroelastic"]) as unit:
        unit.initialize(rho=0.7)
        _steps(unit, 0, 150, model.dt, impulse_forcing(model)[0])
        state = unit.slave.getFMUstate()
        first = _steps(unit, 150, 100, model.dt)
        unit.slave.setFMUstate(state)
        again = _steps(unit, 150, 100, model.dt)
        blob = bytes(unit.slave.serializeFMUstate(state))
        unit.slave.freeFMUstate(state)
    assert np.abs(first).max() > 0 and np.array_equal(first, again)
    with CoSimUnit(model.fmus["aeroelastic"], "fresh") as unit:
        unit.initialize(rho=0.1, q0=[0.01, 0.0])  # other values: the restored state must win
        restored = unit.slave.deSerializeFMUstate(blob)
        unit.slave.setFMUstate(restored)
        unit.slave.freeFMUstate(restored)
        assert unit.get("rho") == 0.7
        assert np.array_equal(_steps(unit, 150, 100, model.dt), first)
