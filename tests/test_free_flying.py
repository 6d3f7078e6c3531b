"""Free-flying vehicles (aeroelastic.rigid_body): a half aircraft free in plunge and pitch
(models/free_flying_plate) with piston theory, its rigid-body modes in the identification and the
flutter search. References: the exact continuous flutter density, and the same wing held at its
fuselage; the flutter found is body-freedom flutter."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

pytest.importorskip("pyNastran")

from aeroarma.aeroelastic import coupled, rigid_body  # noqa: E402
from aeroarma.aeroelastic.model import make_model  # noqa: E402
from aeroarma.aeroelastic.resweep import surrogate_of  # noqa: E402
from aeroarma.aeroelastic.velocity import VelocityScaledSurrogate, flutter_velocity  # noqa: E402
from aeroarma.case import load_case  # noqa: E402
from aeroarma.commands.cli import main  # noqa: E402

CASE = Path(__file__).resolve().parents[1] / "models" / "free_flying_plate"


@pytest.fixture(scope="module")
def model():
    return make_model(load_case(CASE))


def exact_matrix(model, coordinates=slice(None)):
    E, D = model.exact_aero
    c = coordinates
    n = len(model.M[c, c])
    return lambda rho: coupled.continuous_matrix(model.M[c, c], model.C[c, c], model.K[c, c], E[c, c], D[c, c], rho,
                                                 np.eye(n))


def test_rigid_modes_and_the_neutral_line(model):
    """Modes 1-2 are SUPORT's plunge and pitch (no stiffness); plunge moves the wing as a uniform
    translation; the neutral line is 1e-3 of the first elastic circular frequency."""
    rigid = rigid_body.rigid_coordinates(model.M, model.K)
    assert rigid.tolist() == [True, True, False, False, False]
    assert model.translations == 1
    omega = np.sqrt(model.K[2, 2] / model.M[2, 2])
    assert model.neutral_rate == pytest.approx(1e-3 * omega, rel=1e-9)


def test_the_neutral_roots_are_left_out(model):
    """Without gravity the heave and the steady climb are a double root at s = 0 at every density;
    round-off splits it into +-sqrt(eps) (a 'growth' of ~1e-5 /s). Counted, the search calls the
    vehicle unstable at the lowest density; left out, it finds the crossing."""
    A = exact_matrix(model)
    s = np.linalg.eigvals(A(0.005))
    slow = s[np.abs(s) < model.neutral_rate]
    assert len(slow) == 2 and np.abs(slow).max() < 1e-3 * model.neutral_rate * 10
    grid = np.linspace(0.005, 0.8, 400)
    with pytest.raises(ValueError, match="already unstable at the lowest density"):
        coupled.continuous_flutter(A, grid)
    point = coupled.continuous_flutter(A, grid, neutral_rate=model.neutral_rate)
    assert 0.0139 < point.density < 0.0140


def test_body_freedom_flutter(model):
    """The free vehicle flutters at 0.6 Hz, below the first bending mode (1.0 Hz), in a motion
    whose kinetic energy is mostly the rigid plunge and pitch's: body-freedom flutter, at a density
    more than 10 times below the same wing's held at its fuselage (2.9 Hz)."""
    grid = np.linspace(0.005, 0.8, 400)
    free = coupled.continuous_flutter(exact_matrix(model), grid, neutral_rate=model.neutral_rate)
    held = coupled.continuous_flutter(exact_matrix(model, slice(2, None)), grid)
    s, V = np.linalg.eig(exact_matrix(model)(free.density))
    counted = np.flatnonzero(np.abs(s) >= model.neutral_rate)
    critical = counted[np.argmax(s[counted].real)]
    velocity = V[model.n:, critical]
    energy = np.real(np.conj(velocity) * np.diag(model.M) * velocity)
    assert energy[:2].sum() / energy.sum() > 0.5
    assert free.frequency_hz < np.sqrt(model.K[2, 2] / model.M[2, 2]) / (2 * np.pi) < held.frequency_hz
    assert free.density < 0.1 * held.density


def test_tm_and_arma_find_the_exact_point(tmp_path):
    """`aeroarma flutter` on the free vehicle: TM through piston.fmu and the ARMA surrogate's G_sa
    (rigid modes trained like the others) within 0.05% of the exact flutter density; its interval;
    the same surrogate scaled in velocity finds the identification's velocity there."""
    assert main(["flutter", str(CASE), "--out", str(tmp_path / "run")]) == 0
    result = json.loads((tmp_path / "run" / "flutter.json").read_text())
    density = result["flutter_density"]
    exact = density["exact"]
    assert 0.0139 < exact < 0.0140
    for method in ("tm", "arma"):
        assert density[method] == pytest.approx(exact, rel=5e-4), method
    interval = result["flutter_density_interval"]  # the critical root is the flutter's, not a neutral one
    assert 0 < interval["delta"][1] - interval["delta"][0] < 1e-3 * density["arma"]
    # the surrogate scaled in velocity (`boundary`'s search): at the ARMA flutter density it
    # flutters at the identification's velocity, M a = 600 m/s, once the neutral roots are left out
    model = make_model(load_case(CASE))
    arx, _, _, dt = surrogate_of(tmp_path / "run" / "fmus" / "arma.fmu")
    args = (model.M, model.C, model.K, arx, 600.0, dt, model.hold, model.force_input)
    velocities = np.linspace(300.0, 1200.0, 91)
    with pytest.raises(ValueError, match="already unstable at the lowest velocity"):
        flutter_velocity(VelocityScaledSurrogate(*args), density["arma"], velocities)
    point = flutter_velocity(VelocityScaledSurrogate(*args, model.neutral_rate), density["arma"], velocities)
    assert point.velocity == pytest.approx(600.0, rel=1e-6)
