"""controller.fmu: the discrete linear law through FMI, its switch, and its bad inputs."""

import numpy as np
import pytest
from fmpy.validation import validate_fmu

from aeroarma.ase.controller import controller_fmu
from aeroarma.fmi.cosim import CoSimUnit, FmuError

DT = 1e-3


def law(seed=0, nx=3, ny=2, nu=1):
    rng = np.random.default_rng(seed)
    A = rng.normal(size=(nx, nx))
    A *= 0.8 / max(abs(np.linalg.eigvals(A)))
    return A, rng.normal(size=(nx, ny)), rng.normal(size=(nu, nx)), rng.normal(size=(nu, ny))


def drive(unit, y, enable=None):
    nu = unit.count("u")
    out = np.empty((len(y), nu))
    for k in range(len(y)):
        unit.set(y=y[k])
        if enable is not None:
            unit.set(enable=int(enable[k]))
        out[k] = [unit.get(f"u[{j + 1}]") for j in range(nu)]
        unit.check(unit.dll.fmi2DoStep(unit.component, k * DT, DT, 1), "fmi2DoStep")
    return out


def recursion(A, B, C, D, y):
    x, u = np.zeros(A.shape[0]), []
    for yk in y:
        u.append(C @ x + D @ yk)
        x = A @ x + B @ yk
    return np.array(u)


def test_controller_equals_the_recursion_and_switches_on(tmp_path):
    A, B, C, D = law()
    y = np.random.default_rng(1).normal(size=(500, 2))
    fmu = controller_fmu(A, B, C, D, DT, tmp_path, "test")
    assert validate_fmu(str(fmu)) == []
    with CoSimUnit(fmu) as unit:
        unit.initialize()
        u = drive(unit, y)
        unit.reset()
        unit.initialize(switch_on_time=0.2)
        switched = drive(unit, y)
    expected = recursion(A, B, C, D, y)
    assert np.abs(u - expected).max() < 1e-12 * np.abs(expected).max()
    # off before 0.2 s, then the law with the state it kept tracking
    assert np.all(switched[:200] == 0.0)
    assert np.abs(switched[200:] - expected[200:]).max() < 1e-12 * np.abs(expected).max()


def test_enable_input_gates_the_command(tmp_path):
    A, B, C, D = law(2)
    y = np.ones((100, 2))
    enable = (np.arange(100) % 20) < 10
    with CoSimUnit(controller_fmu(A, B, C, D, DT, tmp_path, "test")) as unit:
        unit.initialize()
        u = drive(unit, y, enable)
    expected = recursion(A, B, C, D, y)
    assert np.all(u[~enable] == 0.0) and np.allclose(u[enable], expected[enable], rtol=1e-12, atol=0)


def test_a_static_gain_has_no_state(tmp_path):
    K = np.array([[0.5, -2.0]])
    with CoSimUnit(controller_fmu(np.zeros((0, 0)), np.zeros((0, 2)), np.zeros((1, 0)), K, DT, tmp_path,
                                        "test")) as unit:
        unit.initialize()
        u = drive(unit, np.array([[1.0, 2.0], [3.0, -1.0]]))
    assert np.allclose(u[:, 0], [0.5 - 4.0, 1.5 + 2.0], rtol=0, atol=1e-15)


def test_bad_controllers_are_refused(tmp_path):
    A, B, C, D = law(3)
    fmu = controller_fmu(A, B, C, D, DT, tmp_path / "good", "test")
    with CoSimUnit(fmu) as unit:
        unit.initialize()
        with pytest.raises(FmuError, match="designed for dt = 0.001"):
            unit.check(unit.dll.fmi2DoStep(unit.component, 0.0, 2 * DT, 1), "fmi2DoStep")
    # matrix sizes that do not match the unit's inputs and outputs
    from aeroarma.fmi.build import FmuSpec, build_fmu
    records = dict(nx=3, ny=2, nu=1, dt=DT, A=A.ravel(), B=B.ravel()[:4], C=C.ravel(), D=D.ravel())
    with pytest.raises(ValueError, match="record 'B' has 4 values, expected 6"):
        build_fmu(FmuSpec("controller", records, DT, "bad"), tmp_path / "bad")
    with pytest.raises(ValueError, match="non-finite"):
        controller_fmu(A, B, C * np.inf, D, DT, tmp_path / "inf", "test")
