"""Shared fixtures: FMUs built on the fly for any N from the package's unit libraries."""

from __future__ import annotations

import numpy as np
import pytest

from aeroarma.aero.arma import arma_fmu
from aeroarma.structure.base import modal_coordinates
from aeroarma.aero.piston import piston_fmu
from aeroarma.structure.fmu import structure_fmu
from aeroarma.identification.arx import ArxModel


def random_structure(n: int, seed: int = 0, damping: float = 0.02):
    """Non-diagonal symmetric positive definite M, K and a proportional-plus C (all coupled)."""
    rng = np.random.default_rng(seed)
    Q = np.linalg.qr(rng.normal(size=(n, n)))[0]
    M = Q @ np.diag(rng.uniform(1.0, 3.0, n)) @ Q.T
    K = Q @ np.diag((2 * np.pi * rng.uniform(5.0, 30.0, n)) ** 2) @ Q.T
    C = damping * (M + K / (2 * np.pi * 15.0) ** 2) * 2 * np.pi * 15.0
    return M, C, K


def random_arx(n: int, na: int, nb: int, seed: int = 1, radius: float = 0.6) -> ArxModel:
    """A stable random ARX: spectral radius of its companion matrix scaled to `radius`."""
    rng = np.random.default_rng(seed)
    A = rng.normal(size=(na, n, n))
    B = rng.normal(size=(nb, n, n)) * 50.0
    model = ArxModel(A, B)
    if na:
        scale = radius / max(model.spectral_radius, 1e-12)
        A = np.array([A[i] * scale ** (i + 1) for i in range(na)])  # z -> z / scale
        model = ArxModel(A, B)
    return model


@pytest.fixture
def build(tmp_path):
    """build.structure(M, C, K, dt, hold) and build.arma(model, f0, rho_hat, dt) -> .fmu paths."""
    class Builder:
        counter = 0

        def _dir(self):
            Builder.counter += 1
            return tmp_path / f"fmus{Builder.counter}"

        def structure(self, M, C, K, dt=1e-3, hold="zoh"):
            return structure_fmu(M, C, K, dt, hold, modal_coordinates(len(M)), self._dir(), "test")

        def arma(self, model, f0=None, rho_hat=0.9, dt=1e-3):
            f0 = np.zeros(model.n_out) if f0 is None else f0
            return arma_fmu(model, f0, rho_hat, dt, modal_coordinates(model.n_out), self._dir(), "test")

        def piston(self, section, mach=2.0, a_inf=340.29, rho=0.9, dt=1e-3, panels=4):
            from aeroarma.structure.typical_section import COORDINATES
            return piston_fmu(section.surface_points(panels), 2, mach, a_inf, rho, dt, COORDINATES,
                                    self._dir(), "test")

    return Builder()
