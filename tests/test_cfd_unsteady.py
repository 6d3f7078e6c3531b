"""Dual time stepping, the modal (transpiration) wall and the generalized forces, against a steady
state that must stay put, the time step's order, and linear supersonic theory."""

import math

import numpy as np
import pytest

from aeroarma.cfd.solver import CfdError, CflRamp, EulerSolver, SolverConfig, run
from aeroarma.cfd.unsteady import InnerControls, ModalWall, TimeMarching, section_shapes
from aeroarma.cfd.linear_theory import section_forces_first_order
from aeroarma.cfd.steady import build_mesh, load_steady_case

MACH, PIVOT = 2.0, 0.25  # pitch about the quarter chord


@pytest.fixture(scope="module")
def thin_section():
    """A 1% biconvex section at M 2 (3.4k nodes), converged to round-off, with its pitch-plunge wall."""
    case = load_steady_case("models/biconvex_m2")
    geometry = dict(case["geometry"], thickness=0.01)
    solver = EulerSolver(build_mesh(geometry), SolverConfig(mach=MACH, alpha_deg=0.0))
    history = run(solver, 1500, CflRamp(2, 200, 1.15), orders=20, floor=1e-13)
    assert history.stopped == "converged", history.stopped
    wall = ModalWall(solver, *section_shapes(solver, (PIVOT, 0.0)))
    return solver, wall, solver.state


def march(solver, wall, steady, dt, steps, motion, controls):
    """Steps from the steady state with the wall at motion(t) = (q, qdot); fa after each step."""
    flow = TimeMarching(solver)
    flow.levels = (0, steady, None)
    forces, inner = [], []
    for n in range(1, steps + 1):
        wall.apply(*motion(n * dt))
        report = flow.step(dt, controls)
        inner.append(report.iterations)
        forces.append(wall.generalized_forces())
    return np.array(forces), inner


def test_clamped_flow_stays_steady(thin_section):
    solver, wall, steady = thin_section
    solver.state = steady
    f0 = wall.generalized_forces()
    # the symmetric section's f0 is only the mesh's asymmetry (3e-5 of q c): relative to it this is
    # strict, so the inner floor is lowered to round-off (the default 1e-10 drifts 1.1e-8 of f0)
    forces, _ = march(solver, wall, steady, 0.2, 200, lambda t: ([0, 0], [0, 0]), InnerControls(floor=1e-12))
    drift = np.max(np.abs(forces - f0)) / np.max(np.abs(f0))
    assert drift < 1e-8, f"fa drifted by {drift:.2e} of its size over 200 clamped steps"


def test_generalized_forces_converge_at_second_order_in_the_time_step(thin_section):
    solver, wall, steady = thin_section
    omega, amplitude = 0.4, math.radians(0.2)  # k = omega c / (2 U) = 0.1
    duration = math.pi / omega  # half a period, from rest: alpha = A (1 - cos wt) / 2
    motion = lambda t: ([0, amplitude * (1 - math.cos(omega * t)) / 2],  # noqa: E731
                        [0, amplitude * omega * math.sin(omega * t) / 2])
    final = {}
    for steps in (8, 16, 32, 64):
        forces, _ = march(solver, wall, steady, duration / steps, steps, motion,
                          InnerControls(tolerance=1e-6, max_iterations=200))
        final[steps] = forces[-1]
    differences = [np.abs(final[a] - final[2 * a]) for a in (8, 16, 32)]
    order = np.log2(differences[-2] / differences[-1])
    assert np.all((order > 1.8) & (order < 2.5)), f"observed order {order} (differences {differences})"


def test_harmonic_pitch_against_linear_supersonic_theory(thin_section):
    solver, wall, steady = thin_section
    k, steps_per_period = 0.1, 64
    omega = 2 * k * MACH  # chord 1
    dt = 2 * math.pi / omega / steps_per_period
    amplitude = math.radians(0.2)
    motion = lambda t: ([0, amplitude * math.sin(omega * t)], [0, amplitude * omega * math.cos(omega * t)])  # noqa: E731
    solver.state = steady
    f0 = wall.generalized_forces()
    forces, inner = march(solver, wall, steady, dt, 2 * steps_per_period, motion, InnerControls(tolerance=1e-3))
    last = forces[steps_per_period:] - f0  # the second period: the start's transient has left
    t = dt * np.arange(steps_per_period + 1, 2 * steps_per_period + 1)
    first_harmonic = 2 * np.mean((last - last.mean(axis=0)) * np.exp(-1j * omega * t)[:, None], axis=0)
    theory = section_forces_first_order(MACH, 1.0, PIVOT, omega, 0.0, -1j * amplitude)  # sin = Re(-i e^{iwt})
    error = np.abs(first_harmonic - theory) / np.abs(theory)
    assert error[0] < 0.02, f"lift: CFD {first_harmonic[0]:.4e}, theory {theory[0]:.4e}"
    assert error[1] < 0.10, f"moment: CFD {first_harmonic[1]:.4e}, theory {theory[1]:.4e}"
    assert max(inner) < 30, f"inner iterations reached {max(inner)}"


def test_bad_motion_and_controls_are_refused(thin_section):
    solver, wall, steady = thin_section
    with pytest.raises(ValueError, match="q must be 2 finite values"):
        wall.apply([0.0, math.nan], [0.0, 0.0])
    with pytest.raises(ValueError, match="qdot must be 2 finite values"):
        wall.apply([0.0, 0.0], [0.0])
    with pytest.raises(ValueError, match="inner tolerance"):
        InnerControls(tolerance=0.0)
    with pytest.raises(ValueError, match="phi and dnormal must have shape"):
        ModalWall(solver, np.zeros((3, 2, 2)), np.zeros((3, 2, 2)))
    phi, dnormal = section_shapes(solver, (PIVOT, 0.0))
    phi[5, 1, 0] = math.inf
    with pytest.raises(CfdError, match="phi of boundary entry 5, mode 1 is not finite"):
        ModalWall(solver, phi, dnormal)
    flow = TimeMarching(solver)
    with pytest.raises(CfdError, match="dt = -0.1"):
        flow.step(-0.1)
