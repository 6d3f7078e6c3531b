"""Masters nobody here wrote, driving one FMU for the tests of aeroelastic.fmu and aeroelastic.ssp
(tests/test_aeroelastic_fmu.py, tests/test_ssp.py): fmpy.simulate_fmu, and libcosim's default
fixed-step algorithm through libcosimpy, sampled at every step t_k = k dt for k < STEPS."""

from __future__ import annotations

from pathlib import Path

import numpy as np
from fmpy import simulate_fmu

from libcosimpy.CosimEnums import CosimVariableType
from libcosimpy.CosimExecution import CosimExecution
from libcosimpy.CosimLogging import CosimLogLevel, log_output_level
from libcosimpy.CosimManipulator import CosimManipulator
from libcosimpy.CosimObserver import CosimObserver
from libcosimpy.CosimSlave import CosimLocalSlave

STEPS = 2000  # the default case's [sweep] duration of 2 s at dt = 1 ms
OUTPUTS = ("q", "qdot", "fa")


def by_fmpy(fmu: Path, n: int, dt: float, rho: float, inputs: dict) -> dict[str, np.ndarray]:
    """fmpy's own master: simulate_fmu with the inputs (name -> STEPS values) as a signal table;
    q, qdot, fa (STEPS x n) at every step."""
    signals = np.zeros(STEPS, dtype=[("time", float)] + [(name, float) for name in inputs])
    signals["time"] = dt * np.arange(STEPS)
    for name, column in inputs.items():
        signals[name] = column
    names = [f"{field}[{i + 1}]" for field in OUTPUTS for i in range(n)]
    result = simulate_fmu(str(fmu), start_time=0.0, stop_time=(STEPS - 1) * dt, output_interval=dt, input=signals,
                          start_values={"rho": rho}, output=names)
    assert len(result) == STEPS and np.allclose(result["time"], signals["time"], rtol=0, atol=1e-12)
    return {field: np.column_stack([result[f"{field}[{i + 1}]"] for i in range(n)]) for field in OUTPUTS}


def variables(execution: CosimExecution, index: int) -> dict[str, int]:
    """name -> value reference of a slave's variables."""
    return {v.name.decode(): v.reference for v in execution.slave_variables(index)}


def record(execution: CosimExecution, index: int, vr: dict, names) -> CosimObserver:
    """A time-series observer of the slave's variables `names`."""
    observer = CosimObserver.create_time_series()
    execution.add_observer(observer)
    for name in names:
        assert observer.start_time_series(index, vr[name], CosimVariableType.REAL)
    return observer


def samples(observer: CosimObserver, index: int, vr: dict, names) -> np.ndarray:
    """The observed steps 0 .. STEPS - 1, one column per name."""
    columns = []
    for name in names:
        # libcosimpy trims a sample per step number equal to 0: STEPS + 1 asked give steps 0 .. STEPS - 1
        _, steps, values = observer.time_series_real_samples(index, vr[name], 0, STEPS + 1)
        assert list(steps[:STEPS]) == list(range(STEPS)), f"{name}: observer steps {list(steps[:3])}..."
        columns.append(values[:STEPS])
    return np.array(columns).T


def by_libcosim(fmu: Path, n: int, dt: float, rho: float, inputs: dict, controller: Path | None = None,
                switch_on_time: float = 0.0, commands: int = 0) -> dict[str, np.ndarray]:
    """libcosim's default master (fixed step, every unit on the others' outputs of the step before):
    the inputs' first row as initial values, each later change through an override manipulator before
    its step; with a controller, its u[j] -> delta_cmd[j] (`commands` of them) and q, qdot -> its y.
    q, qdot, fa (STEPS x n) at every step."""
    log_output_level(CosimLogLevel.ERROR)
    execution = CosimExecution.from_step_size(round(dt * 1e9))  # libcosim counts time in ns
    unit = execution.add_local_slave(CosimLocalSlave(str(fmu), "unit"))
    vr = variables(execution, unit)
    assert execution.real_initial_value(unit, vr["rho"], rho)
    if controller is not None:
        law = execution.add_local_slave(CosimLocalSlave(str(controller), "controller"))
        law_vr = variables(execution, law)
        assert execution.real_initial_value(law, law_vr["switch_on_time"], switch_on_time)
        measured = [f"{name}[{i + 1}]" for name in ("q", "qdot") for i in range(n)]
        for k, name in enumerate(measured):
            assert execution.connect_real_variables(unit, vr[name], law, law_vr[f"y[{k + 1}]"]) == 0
        for j in range(commands):
            assert execution.connect_real_variables(law, law_vr[f"u[{j + 1}]"], unit, vr[f"delta_cmd[{j + 1}]"]) == 0
    for name, column in inputs.items():
        assert execution.real_initial_value(unit, vr[name], column[0])
    names = [f"{field}[{i + 1}]" for field in OUTPUTS for i in range(n)]
    observer = record(execution, unit, vr, names)
    override = CosimManipulator.create_override()
    execution.add_manipulator(override)
    assert execution.step(1)
    done = 1
    for k in [k for k in range(1, STEPS) if any(column[k] != column[k - 1] for column in inputs.values())]:
        if k > done:  # step up to the change of an input, then set it
            assert execution.step(k - done)
        assert override.slave_real_values(unit, [vr[name] for name in inputs], [c[k] for c in inputs.values()])
        done = k
    assert execution.step(STEPS - done)
    values = samples(observer, unit, vr, names)
    return {field: values[:, k * n:(k + 1) * n] for k, field in enumerate(OUTPUTS)}
