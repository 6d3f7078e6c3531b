"""aeroarma's "jacobi" master against libcosim, the Open Simulation Platform's engine.

The same structure.fmu + arma.fmu (N = 3, na = nb = 3, random stable coefficients, rho = 0.7 for a
surrogate trained at rho_hat = 0.9), released from a nonzero initial state given by the parameters
q0[i], qdot0[i], are run by libcosim's fixed-step algorithm (fa -> f, q -> q, qdot -> qdot) and by
``run_coupled(order="jacobi")``. For both holds, q and fa agree to 1e-9 relative over 1,200 steps of
1 ms, sample for sample with no shift: aeroarma's Jacobi order is that of a generic master.

libcosim's timing (0.11.2, read in its source and traced at the FMI calls): initial values are set
before fmi2EnterInitializationMode; one round per unit of (set, get, transfer outputs to inputs)
in initialization mode; set, fmi2ExitInitializationMode, get, transfer; the observers sample (step 0);
then per step: set inputs, doStep every unit, get outputs, transfer, and the observers sample (step
k + 1). So libcosim's sample of step number k is taken at t_k = k dt, after step k - 1: our row k.
"""

import numpy as np
import pytest
from conftest import random_arx, random_structure

from aeroarma.fmi.cosim import CoSimUnit, Response, run_coupled

try:
    from libcosimpy.CosimEnums import CosimVariableType
    from libcosimpy.CosimExecution import CosimExecution
    from libcosimpy.CosimLogging import CosimLogLevel, log_output_level
    from libcosimpy.CosimObserver import CosimObserver
    from libcosimpy.CosimSlave import CosimLocalSlave
except ImportError as error:  # a declared test dependency (pyproject [test]): fail, never skip
    LIBCOSIM_MISSING = f"{type(error).__name__}: {error}"
else:
    LIBCOSIM_MISSING = None

N, DT, STEPS = 3, 1e-3, 1200
RHO, RHO_HAT = 0.7, 0.9


def run_master(structure_fmu, arma_fmu, q0, qdot0, rho) -> Response:
    with CoSimUnit(structure_fmu) as structure, CoSimUnit(arma_fmu) as aero:
        structure.initialize(q0=q0, qdot0=qdot0)
        aero.initialize(rho=rho)
        return run_coupled(structure, aero, STEPS, DT, order="jacobi")


def run_libcosim(structure_fmu, arma_fmu, q0, qdot0, rho) -> tuple[Response, dict]:
    """The coupled run in libcosim: the samples of steps 0 .. STEPS - 1 and the parameters it used."""
    log_output_level(CosimLogLevel.WARNING)  # its default is a debug trace of every FMU load
    execution = CosimExecution.from_step_size(round(DT * 1e9))  # libcosim counts time in ns
    s = execution.add_local_slave(CosimLocalSlave(str(structure_fmu), "structure"))
    a = execution.add_local_slave(CosimLocalSlave(str(arma_fmu), "arma"))
    assert s >= 0 and a >= 0, "libcosim could not load the FMUs"
    vr = {(index, v.name.decode()): v.reference for index in (s, a) for v in execution.slave_variables(index)}
    for i in range(1, N + 1):
        for source, output, target, input_ in ((a, "fa", s, "f"), (s, "q", a, "q"), (s, "qdot", a, "qdot")):
            assert execution.connect_real_variables(source, vr[source, f"{output}[{i}]"],
                                                    target, vr[target, f"{input_}[{i}]"]) == 0
        assert execution.real_initial_value(s, vr[s, f"q0[{i}]"], q0[i - 1])
        assert execution.real_initial_value(s, vr[s, f"qdot0[{i}]"], qdot0[i - 1])
    assert execution.real_initial_value(a, vr[a, "rho"], rho)
    series, last = CosimObserver.create_time_series(), CosimObserver.create_last_value()
    execution.add_observer(series)
    execution.add_observer(last)
    observed = [(s, "q"), (s, "qdot"), (a, "fa")]
    for index, name in observed:
        for i in range(1, N + 1):
            assert series.start_time_series(index, vr[index, f"{name}[{i}]"], CosimVariableType.REAL)
    assert execution.step(STEPS), "libcosim failed to step"

    columns = {}
    for index, name in observed:
        for i in range(1, N + 1):
            # libcosimpy trims as many samples off the end as there are step numbers equal to 0, so
            # with the step-0 sample, STEPS + 1 requested give steps 0 .. STEPS - 1
            times, steps, values = series.time_series_real_samples(index, vr[index, f"{name}[{i}]"], 0, STEPS + 1)
            assert list(steps[:STEPS]) == list(range(STEPS)), f"{name}[{i}]: observer steps {steps[:3]}..."
            assert list(times[:STEPS]) == [k * round(DT * 1e9) for k in range(STEPS)]
            columns.setdefault(name, []).append(values[:STEPS])
    parameters = dict(q0=last.last_real_values(s, [vr[s, f"q0[{i}]"] for i in range(1, N + 1)]),
                      qdot0=last.last_real_values(s, [vr[s, f"qdot0[{i}]"] for i in range(1, N + 1)]),
                      rho=last.last_real_values(a, [vr[a, "rho"]])[0])
    q, qdot, fa = (np.array(columns[name]).T for name in ("q", "qdot", "fa"))
    return Response(DT * np.arange(STEPS), q, qdot, fa), parameters


@pytest.mark.parametrize("hold", ["zoh", "foh"])
def test_libcosim_agrees_with_jacobi_master(build, hold):
    if LIBCOSIM_MISSING:
        pytest.fail("libcosimpy (libcosim's Python binding, a declared test dependency: pip install "
                    f"'.[test]') cannot be imported: {LIBCOSIM_MISSING}")
    M, C, K = random_structure(N, seed=3)
    structure_fmu = build.structure(M, C, K, DT, hold)
    arma_fmu = build.arma(random_arx(N, 3, 3, seed=4), rho_hat=RHO_HAT, dt=DT)
    rng = np.random.default_rng(5)
    q0, qdot0 = 1e-2 * rng.normal(size=N), rng.normal(size=N)

    ours = run_master(structure_fmu, arma_fmu, q0, qdot0, RHO)
    theirs, parameters = run_libcosim(structure_fmu, arma_fmu, q0, qdot0, RHO)

    # the parameters reached the units before initialization: libcosim reads them back, and the
    # structure, which copies q0, qdot0 into its state at fmi2ExitInitializationMode, starts there
    assert parameters == dict(q0=list(q0), qdot0=list(qdot0), rho=RHO)
    np.testing.assert_array_equal(theirs.q[0], q0)
    np.testing.assert_array_equal(theirs.qdot[0], qdot0)
    scale_q, scale_fa = np.abs(ours.q).max(), np.abs(ours.fa).max()
    assert scale_q > 0.5 * np.abs(q0).max() and scale_fa > 0
    # rho took effect: the trained density would give a clearly different run
    at_rho_hat = run_master(structure_fmu, arma_fmu, q0, qdot0, RHO_HAT)
    assert np.abs(theirs.q - at_rho_hat.q).max() / scale_q > 1e-3

    error_q = np.abs(theirs.q - ours.q).max() / scale_q
    error_fa = np.abs(theirs.fa - ours.fa).max() / scale_fa
    # a one-step shift of the samples would be far off: the alignment is sample for sample
    assert np.abs(theirs.q[1:] - ours.q[:-1]).max() / scale_q > 1e-3
    print(f"{hold}: max |q_libcosim - q_aeroarma| / max |q| = {error_q:.3g}, fa: {error_fa:.3g}")
    assert error_q < 1e-9, f"q differs by {error_q:.3g} relative"
    assert error_fa < 1e-9, f"fa differs by {error_fa:.3g} relative"
