"""The rooms a new engineer adds a part in (docs/architecture.md, "How to add ..."), each shown from
this file alone: a trivial structural model and a trivial aerodynamic unit, each one class or
function here and one registration, nothing in the package edited; the library then runs with them
(the case check, step 0's modal analysis, the FMUs, a coupled run).

The third room, a flux term of the CFD residual, is shown the same way on the C++ side:
cfd_core/tests/test_residual.cpp adds a term of its own to the residual sum.
"""

from pathlib import Path

import numpy as np
import pytest

from aeroarma.aero.base import AeroUnit, register_aero_unit, unregister_aero_unit
from aeroarma.aeroelastic.model import build_model, make_model
from aeroarma.case import CaseError, load_case
from aeroarma.fmi.cosim import CoSimUnit, run_coupled, run_driven
from aeroarma.fmi.null import null_fmu
from aeroarma.geometry.bodies import RigidSection
from aeroarma.schema import REQUIRED, Number, positive_at_most, validate_section
from aeroarma.structure.base import register_structural_model, unregister_structural_model

FREQUENCY_HZ, MASS, SEMICHORD = 10.0, 80.0, 0.5


# -- a trivial structural model: a plate on a spring, plunge only ------------------------------------

class PlungingPlate:
    """A built plate on a spring: M h'' + K h = f, h the plunge (positive down) of a rigid chord."""

    coordinates = (("h", "m", "m/s", "N/m", "plunge, positive down"),)

    def __init__(self, spring: dict):
        self.spring = spring
        self.geometry = RigidSection(2.0 * spring["semichord"], 0.5)  # the aerodynamic side's view of it

    def matrices(self):
        m, w = self.spring["mass_per_span"], 2 * np.pi * self.spring["frequency_hz"]
        return np.array([[m]]), np.zeros((1, 1)), np.array([[m * w**2]])

    def surface_modes(self, points, normals):
        phi = np.zeros((len(points), 1, 3))
        phi[:, 0, 2] = -1.0  # every point moves down by h; no normal turns
        return phi, np.zeros_like(phi)


class PlungingPlateKind:
    """Its registry entry: the [spring] section, one coordinate, the builder."""

    name = "plunging_plate"
    sections = ("spring",)
    SPRING = {"semichord": (Number, REQUIRED, positive_at_most(1e3, "m")),
              "frequency_hz": (Number, REQUIRED, positive_at_most(1e5, "Hz")),
              "mass_per_span": (Number, REQUIRED, positive_at_most(1e9, "kg/m"))}

    def validate_sections(self, raw, source):
        return {"spring": validate_section("spring", self.SPRING, raw.get("spring", {}), source)}

    def coordinate_count(self, sections):
        return 1

    def commanded_count(self, sections):
        return 0

    def check(self, sections, source):
        pass

    def natural_frequencies_hz(self, sections):
        return np.array([sections["spring"]["frequency_hz"]])

    def geometry(self, sections):
        return RigidSection(2.0 * sections["spring"]["semichord"], 0.5)

    def build(self, case):
        return PlungingPlate(case["spring"])


# -- a trivial aerodynamic unit: still air, no force ---------------------------------------------------

def still_air_fmu(model, out_dir: Path) -> Path:
    """The unit's FMU for a case's model: null.fmu with the aerodynamic interface (fa = 0)."""
    return null_fmu(model.n, "aero", Path(out_dir) / "fmus" / "still_air")


CASE = f"""
[structure]
model = "plunging_plate"

[spring]
semichord = {SEMICHORD}
frequency_hz = {FREQUENCY_HZ}
mass_per_span = {MASS}

[flow]
mach = 2.0
speed_of_sound = 340.29
training_density = 0.915

[aerodynamics]
unit = "UNIT"
panels = 4

[time]
dt = 1.0e-3
hold = "foh"

[training]
pattern = "3211"
base_duration = 0.01
amplitude = [0.005]
arrangement = "staggered"
tail_duration = 0.1

[identification]
na = [1, 2]
nb = [2, 3]
max_nrmse = 0.01

[sweep]
densities = [0.5, 1.0]
duration = 2.0
impulse = [1.0]
"""


@pytest.fixture
def rooms():
    """The two registrations, undone after the test."""
    register_structural_model(PlungingPlateKind())
    register_aero_unit(AeroUnit("still_air", still_air_fmu, description="no aerodynamic force"))
    yield
    unregister_aero_unit("still_air")
    unregister_structural_model("plunging_plate")


def case_folder(tmp_path: Path, unit: str) -> Path:
    folder = tmp_path / f"case_{unit}"
    folder.mkdir()
    (folder / "case.toml").write_text(CASE.replace("UNIT", unit))
    return folder


def test_a_structural_model_registered_here_is_checked_analysed_and_given_piston_theory(rooms, tmp_path):
    case = load_case(case_folder(tmp_path, "piston"))
    assert case["spring"]["frequency_hz"] == FREQUENCY_HZ  # its section, validated by its own schema
    # step 0: the modal analysis of its matrices
    model = make_model(case)
    frequencies = np.sqrt(np.linalg.eigvals(np.linalg.solve(model.M, model.K)).real) / (2 * np.pi)
    np.testing.assert_allclose(frequencies, [FREQUENCY_HZ], rtol=1e-14)
    assert model.exact_aero is None  # aero.piston has no closed form registered for this type
    # the FMUs: structure.fmu and piston.fmu, its wetted surface made by aero.piston from the
    # model's geometry (a rigid chord) and surface_modes
    model = build_model(case, tmp_path / "out")
    assert list(model.fmus) == ["structure", "piston"]
    rho, a_inf, dt = 0.915, case["flow"]["speed_of_sound"], model.dt
    q = np.zeros((5, 1))
    qdot = np.ones((5, 1))  # a unit plunge velocity, down
    with CoSimUnit(model.fmus["piston"]) as piston:
        piston.initialize(rho=rho)
        fa = run_driven(piston, q, qdot, dt)
    # first-order piston theory on both faces of the chord: Q_h = -4 rho a b hdot
    np.testing.assert_allclose(fa[:, 0], -4 * rho * a_inf * SEMICHORD, rtol=1e-12)


def test_an_aerodynamic_unit_registered_here_is_checked_built_and_coupled(rooms, tmp_path):
    case = load_case(case_folder(tmp_path, "still_air"))
    assert case["aerodynamics"]["unit"] == "still_air"
    model = build_model(case, tmp_path / "out")
    assert list(model.fmus) == ["structure", "piston", "still_air"]  # piston theory: the comparison of every run
    assert model.fmus["still_air"].parent.name == "still_air"
    # structure.fmu + the unit: no force, so the impulse response is the spring's own oscillation
    n_steps = int(round(case["sweep"]["duration"] / model.dt))
    forcing = np.array([case["sweep"]["impulse"]]) / model.dt  # the impulse over the first step
    with CoSimUnit(model.fmus["structure"]) as structure, CoSimUnit(model.fmus["still_air"]) as aero:
        structure.initialize()
        aero.initialize(rho=1.0)
        response = run_coupled(structure, aero, n_steps, model.dt, forcing)
    assert not response.fa.any()
    h = response.q[1:, 0]
    crossings = np.count_nonzero(np.sign(h[1:]) != np.sign(h[:-1]))
    assert crossings / (2 * case["sweep"]["duration"]) == pytest.approx(FREQUENCY_HZ, rel=0.03)


def test_without_the_registration_the_case_is_refused(tmp_path):
    with pytest.raises(CaseError, match=r"unknown section \[spring\]"):
        load_case(case_folder(tmp_path, "piston"))
