"""The surrogate scaled in velocity (issue 18, part 2), exactly on piston theory: at a fixed Mach
number, the ARX model identified at (U, dt) scaled to U' = s U (forces x s^2, step dt / s) is the
model identified at (U', dt / s) itself, and its flutter points are that model's."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from aeroarma.aeroelastic import coupled
from aeroarma.aeroelastic.model import build_model
from aeroarma.aeroelastic.training import identify
from aeroarma.aeroelastic.velocity import VelocityScaledSurrogate, flutter_velocity, scaled_arx
from aeroarma.case import load_case

CASE = Path(__file__).parents[1] / "models" / "typical_section"
RATIO = 0.85  # U' / U, the issue's check


def _identified(tmp_path: Path, speed_of_sound: float, dt: float):
    """The default case at another speed of sound (Mach 2 kept: U = 2 a) and step: model and ARX."""
    text = (CASE / "case.toml").read_text()
    text = text.replace("speed_of_sound = 340.29", f"speed_of_sound = {speed_of_sound!r}")
    text = text.replace("dt = 1.0e-3", f"dt = {dt!r}")
    folder = tmp_path / f"a{speed_of_sound:.6g}"
    folder.mkdir()
    (folder / "case.toml").write_text(text)
    case = load_case(folder)
    assert case["flow"]["speed_of_sound"] == speed_of_sound and case["time"]["dt"] == dt
    model = build_model(case, folder / "out")
    return model, identify(model, folder / "out")["model"]


@pytest.fixture(scope="module")
def pair(tmp_path_factory):
    tmp = tmp_path_factory.mktemp("velocity")
    here = _identified(tmp, 340.29, 1.0e-3)
    there = _identified(tmp, RATIO * 340.29, 1.0e-3 / RATIO)
    return here, there


def _surrogate(model, arx, velocity):
    return VelocityScaledSurrogate(model.M, model.C, model.K, arx, velocity, model.dt, model.hold, model.force_input)


def test_scaled_coefficients_are_those_identified_at_the_new_velocity(pair):
    (model, arx), (_, arx_there) = pair
    assert (arx.na, arx.nb) == (arx_there.na, arx_there.nb)
    scaled = scaled_arx(arx, RATIO)
    # measured: 6.6e-15 (A), 1.9e-15 of max |B|: the least-squares fits' round-off
    np.testing.assert_allclose(scaled.A, arx_there.A, rtol=0, atol=1e-12)
    np.testing.assert_allclose(scaled.B, arx_there.B, rtol=0, atol=1e-12 * np.abs(arx_there.B).max())


def test_scaled_surrogate_gives_the_new_velocity_s_flutter_density_and_frequency(pair):
    """G_sa of the scaled surrogate at U' against G_sa of the model identified at U' (its own
    structure at dt / s): the same flutter density and frequency to 1e-11 (measured 4e-14, 5e-14)."""
    (model, arx), (model_there, arx_there) = pair
    U = 2 * 340.29
    surrogate = _surrogate(model, arx, U)
    assert surrogate.step(RATIO * U) == pytest.approx(model_there.dt, rel=1e-15)
    grid = np.linspace(0.1, 1.5, 141)
    scaled = coupled.discrete_flutter(lambda r: surrogate.matrix(r, RATIO * U), grid, model_there.dt, "scaled")
    structure = coupled.discretize_structure(model_there.M, model_there.C, model_there.K, model_there.dt,
                                             model_there.hold, model_there.force_input)
    aero = coupled.AeroStateSpace.from_arx(*arx_there.state_space())
    direct = coupled.discrete_flutter(lambda r: coupled.coupled_matrix(structure, aero, r), grid, model_there.dt,
                                      "identified at U'")
    assert scaled.density == pytest.approx(direct.density, rel=1e-11)
    assert scaled.frequency_hz == pytest.approx(direct.frequency_hz, rel=1e-11)
    # and the piston theory's own flutter density at U' (its quasi-steady matrices, the same discrete
    # structure): the surrogate's identification error only (measured 6.3e-5; 3.3e-5 at U)
    E, D = model_there.exact_aero
    piston = coupled.discrete_flutter(lambda r: coupled.coupled_matrix(structure, coupled.AeroStateSpace.quasi_steady(E, D), r),
                                      grid, model_there.dt, "piston tm_matrix at U'")
    assert scaled.density == pytest.approx(piston.density, rel=1e-4)
    # the dynamic pressure at flutter is what the velocity does not change: rho U^2 moves by the
    # discretization only (dt changes with U; measured 3.4e-4)
    at_U = coupled.discrete_flutter(lambda r: surrogate.matrix(r, U), grid, model.dt, "scaled at U")
    assert at_U.density * U ** 2 == pytest.approx(scaled.density * (RATIO * U) ** 2, rel=1e-3)


def test_the_flutter_velocity_at_a_density_is_the_velocity_whose_flutter_density_it_is(pair):
    (model, arx), _ = pair
    U = 2 * 340.29
    surrogate = _surrogate(model, arx, U)
    grid = np.linspace(0.1, 1.5, 141)
    rho_f = coupled.discrete_flutter(lambda r: surrogate.matrix(r, RATIO * U), grid, surrogate.step(RATIO * U),
                                     "scaled").density
    point = flutter_velocity(surrogate, rho_f, np.linspace(0.5 * U, 1.5 * U, 41))
    assert point.velocity == pytest.approx(RATIO * U, rel=1e-7)
    assert point.density == rho_f and "velocity" in point.method


def test_velocity_search_errors_name_the_velocity_range(pair):
    (model, arx), _ = pair
    surrogate = _surrogate(model, arx, 2 * 340.29)
    # flutter at rho = 0.3 is near U sqrt(0.82 / 0.3) = 1100 m/s, at rho = 0.9 near 650 m/s
    with pytest.raises(ValueError, match=r"no flutter up to 700 m/s .* raise the end of the velocity range"):
        flutter_velocity(surrogate, 0.3, np.linspace(600.0, 700.0, 6))
    with pytest.raises(ValueError, match=r"already unstable at the lowest velocity 700 m/s .* lower the start"):
        flutter_velocity(surrogate, 0.9, np.linspace(700.0, 800.0, 6))
    with pytest.raises(ValueError, match="velocity ratio U'/U must be a finite number > 0, got -1"):
        scaled_arx(arx, -1.0)


def test_the_flutter_branch_keeps_its_ranks_when_a_branch_loses_its_root():
    """Three modes at 10, 20 and 30 rad/s; at the second velocity the first becomes real (no oscillatory
    root), and at the end the third is unstable: its rank is 3, not that of its place among the
    roots left (2)."""
    from aeroarma.aeroelastic.velocity import flutter_branch
    start = [-1 + 10j, -1 + 20j, -1 + 30j]
    middle = [-3.0 + 0j, -0.8 + 20.5j, -0.5 + 29j]
    end = [-4.0 + 0j, -0.6 + 21j, 0.2 + 28j]
    conjugates = lambda roots: roots + [np.conj(r) for r in roots if r.imag]  # noqa: E731
    assert flutter_branch([conjugates(start), conjugates(middle), conjugates(end)], 3) == 3
    assert flutter_branch([conjugates(start), conjugates(start)], 3) == 1  # equal damping: the first
