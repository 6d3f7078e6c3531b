"""structure.fmu against analytic solutions of M q'' + C q' + K q = f."""

import numpy as np
import pytest
from scipy.linalg import expm

from aeroarma.fmi.cosim import CoSimUnit
from conftest import random_structure


def step_structure(unit: CoSimUnit, n_steps: int, dt: float, force) -> np.ndarray:
    """q and qdot at t_k = k dt for k = 0..n_steps, under force(t_k) set before each step."""
    n = unit.count("q")
    out = np.empty((n_steps + 1, 2 * n))
    for k in range(n_steps + 1):
        out[k] = [unit.get(f"q[{i + 1}]") for i in range(n)] + [unit.get(f"qdot[{i + 1}]") for i in range(n)]
        if k == n_steps:
            break
        unit.set(f=force(k * dt))
        unit.check(unit.dll.fmi2DoStep(unit.component, k * dt, dt, 1), "fmi2DoStep")
    return out


@pytest.mark.parametrize("hold", ["zoh", "foh"])
def test_free_response_equals_the_continuous_solution(build, hold):
    # non-diagonal, damped M, C, K: the exact solution is x(t) = expm(A t) x0
    M, C, K = random_structure(3, seed=4)
    x0 = np.array([0.01, -0.02, 0.005, 0.3, 0.0, -0.1])
    dt, n_steps = 1e-3, 2000
    with CoSimUnit(build.structure(M, C, K, dt, hold)) as unit:
        unit.initialize(q0=x0[:3], qdot0=x0[3:])
        x = step_structure(unit, n_steps, dt, lambda t: np.zeros(3))
    Minv = np.linalg.inv(M)
    A = np.block([[np.zeros((3, 3)), np.eye(3)], [-Minv @ K, -Minv @ C]])
    exact = np.array([expm(A * k * dt) @ x0 for k in range(0, n_steps + 1, 100)])
    assert np.abs(x[::100] - exact).max() / np.abs(exact).max() < 1e-10


@pytest.mark.parametrize("hold", ["zoh", "foh"])
def test_constant_force_on_undamped_modes(build, hold):
    # q = f / (m w^2) (1 - cos w t) for an elastic mode, q = f t^2 / (2 m) for a rigid-body mode
    m = np.array([2.0, 5.0])
    w = np.array([0.0, 2 * np.pi * 12.0])
    f = np.array([3.0, -7.0])
    dt, n_steps = 1e-3, 3000
    with CoSimUnit(build.structure(np.diag(m), np.zeros((2, 2)), np.diag(m * w**2), dt, hold)) as unit:
        unit.initialize()
        x = step_structure(unit, n_steps, dt, lambda t: f)
    t = dt * np.arange(n_steps + 1)
    rigid = f[0] * t**2 / (2 * m[0])
    elastic = f[1] / (m[1] * w[1] ** 2) * (1 - np.cos(w[1] * t))
    assert np.abs(x[:, 0] - rigid).max() / np.abs(rigid).max() < 1e-10
    assert np.abs(x[:, 2] - f[0] * t / m[0]).max() / (f[0] * t[-1] / m[0]) < 1e-10
    assert np.abs(x[:, 1] - elastic).max() / np.abs(elastic).max() < 1e-10


def test_force_ramp_is_exact_with_first_order_hold(build):
    # f = c t. With no history the first step holds f(0) = 0; from then on the line through f(k-1)
    # and f(k) is the ramp itself, so the applied force is c t for t >= dt, and the response to it
    # must be exact: rigid q = c/m [t (t^2 - dt^2)/2 - (t^3 - dt^3)/3];
    # elastic q = c/(m w) [t (1 - cos wT)/w - sin(wT)/w^2 + T cos(wT)/w], T = t - dt.
    m, w, c = np.array([2.0, 3.0]), np.array([0.0, 2 * np.pi * 8.0]), np.array([5.0, 40.0])
    dt, n_steps = 2e-3, 1000
    with CoSimUnit(build.structure(np.diag(m), np.zeros((2, 2)), np.diag(m * w**2), dt, "foh")) as unit:
        unit.initialize()
        x = step_structure(unit, n_steps, dt, lambda t: c * t)
    t = dt * np.arange(1, n_steps + 1)
    T = t - dt
    rigid = c[0] / m[0] * (t * (t**2 - dt**2) / 2 - (t**3 - dt**3) / 3)
    wt = w[1] * T
    elastic = c[1] / (m[1] * w[1]) * (t * (1 - np.cos(wt)) / w[1] - np.sin(wt) / w[1] ** 2 + T * np.cos(wt) / w[1])
    assert np.abs(x[1:, 0] - rigid).max() / np.abs(rigid).max() < 1e-10
    assert np.abs(x[1:, 1] - elastic).max() / np.abs(elastic).max() < 1e-10


def test_zero_order_hold_is_first_order_on_a_ramp(build):
    # the paper's hold holds f(k) over the step: a ramp lags by half a step, so the error is O(dt)
    m, c = 2.0, 5.0
    errors = []
    for dt in (4e-3, 2e-3):
        n_steps = int(round(2.0 / dt))
        with CoSimUnit(build.structure(np.diag([m]), np.zeros((1, 1)), np.zeros((1, 1)), dt, "zoh")) as unit:
            unit.initialize()
            x = step_structure(unit, n_steps, dt, lambda t: np.array([c * t]))
        errors.append(abs(x[-1, 0] - c * 2.0**3 / (6 * m)))
    assert 1.9 < errors[0] / errors[1] < 2.1


def test_step_size_change_rediscretizes(build):
    M, C, K = random_structure(2, seed=2)
    x0 = np.array([0.01, 0.02, 0.0, 0.0])
    with CoSimUnit(build.structure(M, C, K, 1e-3, "zoh")) as unit:
        unit.initialize(q0=x0[:2], qdot0=x0[2:])
        for k in range(10):
            unit.check(unit.dll.fmi2DoStep(unit.component, k * 1e-3, 1e-3, 1), "fmi2DoStep")
        unit.check(unit.dll.fmi2DoStep(unit.component, 0.01, 5e-3, 1), "fmi2DoStep")  # a longer step
        q = np.array([unit.get("q[1]"), unit.get("q[2]")])
    Minv = np.linalg.inv(M)
    A = np.block([[np.zeros((2, 2)), np.eye(2)], [-Minv @ K, -Minv @ C]])
    assert np.allclose(q, (expm(A * 0.015) @ x0)[:2], rtol=1e-10, atol=0)


def test_first_order_hold_ramp_is_exact_with_changing_steps(build):
    # the extrapolation uses the previous step's real length: a ramp stays exact when a master
    # alternates, shortens or lengthens its steps (canHandleVariableCommunicationStepSize="true")
    m, w, c = np.array([2.0, 3.0]), np.array([0.0, 2 * np.pi * 8.0]), np.array([5.0, 40.0])
    steps = np.tile([1e-3, 2e-3, 0.5e-3, 3e-3], 200)
    with CoSimUnit(build.structure(np.diag(m), np.zeros((2, 2)), np.diag(m * w**2), 1e-3, "foh")) as unit:
        unit.initialize()
        t, q = 0.0, []
        for h in steps:
            unit.set(f=c * t)
            unit.check(unit.dll.fmi2DoStep(unit.component, t, h, 1), "fmi2DoStep")
            t += h
            q.append([unit.get("q[1]"), unit.get("q[2]")])
    q, times = np.array(q), np.cumsum(steps)
    # the first step holds f(0) = 0 (no history); from then on the applied force is c t exactly
    dt, T = steps[0], times - steps[0]
    rigid = c[0] / m[0] * (times * (times**2 - dt**2) / 2 - (times**3 - dt**3) / 3)
    wt = w[1] * T
    elastic = c[1] / (m[1] * w[1]) * (times * (1 - np.cos(wt)) / w[1] - np.sin(wt) / w[1] ** 2
                                      + T * np.cos(wt) / w[1])
    assert np.abs(q[:, 0] - rigid).max() / np.abs(rigid).max() < 1e-10
    assert np.abs(q[:, 1] - elastic).max() / np.abs(elastic).max() < 1e-10
