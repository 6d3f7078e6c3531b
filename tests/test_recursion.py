"""Co-simulation through the FMUs reproduces the coupled matrix recursion of docs/design.md exactly."""

import numpy as np
import pytest

from aeroarma.aeroelastic import coupled
from aeroarma.fmi.cosim import CoSimUnit, run_coupled
from aeroarma.structure.typical_section import TypicalSection, piston_matrices
from conftest import random_arx, random_structure


def recursion(G_sa, x0, n_steps, n):
    x, q = x0.copy(), np.empty((n_steps, n))
    for k in range(n_steps):
        q[k] = x[:n]
        x = G_sa @ x
    return q


@pytest.mark.parametrize("hold", ["zoh", "foh"])
def test_structure_plus_arma_equals_the_G_sa_recursion(build, hold):
    n, na, nb, dt, rho, rho_hat = 3, 3, 3, 1e-3, 0.7, 0.9
    M, C, K = random_structure(n, seed=3)
    model = random_arx(n, na, nb, seed=5)
    f0 = np.zeros(n)  # an offset only shifts the equilibrium; the recursion here is the homogeneous one
    x0 = np.array([0.01, -0.005, 0.002, 0.1, 0.05, -0.2])
    with CoSimUnit(build.structure(M, C, K, dt, hold)) as s, CoSimUnit(build.arma(model, f0, rho_hat, dt)) as a:
        s.initialize(q0=x0[:n], qdot0=x0[n:])
        a.initialize(rho=rho)
        response = run_coupled(s, a, 2000, dt)
    structure = coupled.discretize_structure(M, C, K, dt, hold)
    G_sa = coupled.coupled_matrix(structure, coupled.AeroStateSpace.from_arx(*model.state_space()), rho)
    # initial state: x_s = x0, f(-1) = f(0) (the first-order hold has no history), x_a = 0
    size = G_sa.shape[0]
    state = np.zeros(size)
    state[:2 * n] = x0
    if hold == "foh":
        # with no history the unit holds f(0) constant over the first step: f(-1) := f(0)
        state[2 * n:3 * n] = rho * model.B[0] @ x0[:n]
    expected = recursion(G_sa, state, 2000, n)
    assert np.max(np.abs(response.q - expected)) / np.max(np.abs(expected)) < 1e-10


def test_structure_plus_piston_equals_the_discrete_tm_matrix(build):
    section = TypicalSection(0.5, -0.2, 0.4, 0.25, 10.0, 20.0, 80.0)
    M, C, K = section.matrices()
    dt, rho = 1e-3, 0.6
    with CoSimUnit(build.structure(M, C, K, dt, "foh")) as s, CoSimUnit(build.piston(section, rho=rho)) as p:
        s.initialize(q0=[0.001, 0.01])
        p.initialize(rho=rho)
        response = run_coupled(s, p, 1500, dt)
    E, D = piston_matrices(section, 2.0, 340.29)
    G = coupled.coupled_matrix(coupled.discretize_structure(M, C, K, dt, "foh"),
                               coupled.AeroStateSpace.quasi_steady(E, D), rho)
    state = np.zeros(G.shape[0])
    state[:4] = [0.001, 0.01, 0, 0]
    state[4:6] = rho * (E @ state[:2])
    expected = recursion(G, state, 1500, 2)
    assert np.max(np.abs(response.q - expected)) / np.max(np.abs(expected)) < 1e-10
    # and the piston unit's forces are the closed-form piston theory
    reference = rho * (response.q @ E.T + response.qdot @ D.T)
    assert np.max(np.abs(response.fa - reference)) / np.max(np.abs(reference)) < 1e-12
