"""cfd.fmu on a plate wing: the kept plate modes carried to the wall of a half-wing Euler mesh.
A rigid pitch carried by the same transfer against the free stream at that incidence, the unit
against the solver driven directly, fmpy's validation, and the case checks."""

import math

import numpy as np
import pytest
from fmpy.validation import validate_fmu

from aeroarma.case import CaseError, load_case
from aeroarma.cfd.solver import CflRamp, EulerSolver, run
from aeroarma.aero.cfd import inner_controls, steady_flow
from aeroarma.aero.cfd_wall import cfd_wall, wall_surface
from aeroarma.structure.transfer import transfer_modes
from aeroarma.cfd.unsteady import ModalWall, TimeMarching
from aeroarma.fmi.cosim import CoSimUnit, run_driven
from aeroarma.aeroelastic.model import build_model
from aeroarma.cfd.steady import iterate_to_convergence, solver_config

# the paper's cantilever wing with a coarse half-wing mesh (2.6k nodes) and a coarse plate
CFD_SECTIONS = """
[geometry]
kind = "half_wing"
airfoil = "NACA 0012"
root_chord = 1.0089
tip_chord = 1.0089
semispan = 2.0178
surface_points = 25
wall_size = 0.12
leading_edge_size = 0.05
farfield_chords = 1.6
farfield_size = 0.8
growth = 1.35

[numerics]
entropy_fix = 0.25

[iterations]
max_iterations = 800
orders = 8.0
cfl_end = 100.0

[cfd]
inner_tolerance = 1e-3
"""


def cfd_wing_case(tmp_path, **replace):
    text = open("models/cantilever_wing/case.toml").read()
    text = text.replace('unit = "piston"', 'unit = "cfd"').replace("chordwise_elements = 16", "chordwise_elements = 8")
    text = text.replace("spanwise_elements = 32", "spanwise_elements = 12")
    sections = CFD_SECTIONS
    for key, value in replace.items():
        sections = sections.replace(f"{key} = ", f"{key} = {value!r}  # ", 1)
    (tmp_path / "case.toml").write_text(text + sections)
    return load_case(tmp_path / "case.toml")


@pytest.fixture(scope="module")
def model(tmp_path_factory):
    folder = tmp_path_factory.mktemp("cfd_wing")
    return build_model(cfd_wing_case(folder), folder)


def test_a_rigid_pitch_carried_to_the_wall_matches_the_free_stream_at_incidence(model):
    """An affine plate deflection (a rigid pitch nose up about the root leading edge) goes through the
    same transfer as the modes; held at 0.1 deg by transpiration, its steady normal-force and pitching
    generalized forces change as with the free stream at 0.1 deg (both in body axes: fa uses n0).
    Measured on this 2.6k-node mesh: normal force +1.9%, moment about the leading edge +3.4% (NACA 0012
    in 2D at M 2, 3.4k nodes: lift +0.7%, leading-edge moment +2.7%). At 0.5 deg the transpired iteration cycles 2 orders down: the
    limiter frozen at the steady flow no longer fits the moved bow shock (the unit's small motions do)."""
    case = model.case
    solver, _ = steady_flow(case)
    chord, span = case["wing"]["root_chord"], case["wing"]["semispan"]
    x, y = np.meshgrid(np.linspace(0, chord, 6), np.linspace(0, span, 6))
    nodes = np.c_[x.ravel(), y.ravel()]
    w = np.c_[-nodes[:, 0], np.ones(len(nodes))]  # pitch nose up per radian; plunge up per metre
    points, normals, on_wall = wall_surface(solver)
    on = transfer_modes(nodes, w, dict(points=points, normal=normals, area=np.ones(len(points))))
    phi, dnormal = np.zeros((len(on_wall), 2, 3)), np.zeros((len(on_wall), 2, 3))
    phi[on_wall], dnormal[on_wall] = on.phi, on.dnormal
    wall = ModalWall(solver, phi, dnormal)
    base = wall.generalized_forces()
    wall.apply([math.radians(0.1), 0.0], [0.0, 0.0])
    assert run(solver, 1500, CflRamp(2, 100, 1.15), orders=12, floor=1e-12).stopped == "converged"
    transpired = wall.generalized_forces() - base
    tilted = EulerSolver(solver.mesh, solver_config(case["numerics"], case["flow"]["mach"], 0.1))
    assert iterate_to_convergence(tilted, case["iterations"], floor=1e-13).stopped == "converged"
    geometric = ModalWall(tilted, phi, dnormal).generalized_forces() - base
    assert transpired[1] == pytest.approx(geometric[1], rel=0.03)   # the normal force
    assert transpired[0] == pytest.approx(geometric[0], rel=0.05)   # the moment about the leading edge


def test_cfd_fmu_of_a_plate_wing_passes_fmpy_validation(model):
    assert validate_fmu(str(model.fmus["cfd"])) == []


def test_the_wing_unit_equals_the_solver_driven_directly(model, tmp_path):
    """cfd.fmu with the kept plate modes against the same modes on the solver driven in Python:
    fa(k) is the flow stepped to q(k), scaled by rho a_inf^2 (the mesh is in metres)."""
    from aeroarma.structure.plate_wing import build_wing_modes
    case = model.case
    solver, _ = steady_flow(case)
    wall = ModalWall(solver, *cfd_wall(build_wing_modes(case), solver)[:2])
    flow = TimeMarching(solver)
    inner = inner_controls(case)
    a_inf, rho, dt, steps = case["flow"]["speed_of_sound"], 0.9, model.dt, 6
    t = dt * np.arange(steps)
    q = 1e-3 * np.outer(np.sin(np.pi * t / t[-1]) ** 2, [1.0, -0.5, 0.2])
    qdot = np.gradient(q, dt, axis=0)
    expected = []
    for k in range(steps):
        wall.apply(q[k], qdot[k], velocity_scale=1 / a_inf)
        flow.step(dt * a_inf, inner)
        expected.append(rho * a_inf**2 * wall.generalized_forces())
    with CoSimUnit(model.fmus["cfd"]) as unit:
        unit.initialize(rho=rho)
        fa = run_driven(unit, q, qdot, dt)
    np.testing.assert_allclose(fa, np.array(expected), rtol=1e-12, atol=1e-9 * np.abs(expected).max())
    assert np.abs(np.diff(fa, axis=0)).max() > 1e-6 * np.abs(fa).max()  # the wall did move the flow


@pytest.mark.parametrize("key, value, message", [
    ("semispan", 2.0, "[geometry] semispan = 2.0 but [wing] semispan = 2.0178"),
    ("airfoil", "NACA 0006", "[geometry] airfoil = 'NACA 0006' but [wing] airfoil = 'NACA 0012'"),
    ("kind", "airfoil", "a plate wing's CFD mesh is 'half_wing'"),
])
def test_a_plate_wing_case_refuses_a_cfd_mesh_of_another_wing(tmp_path, key, value, message):
    with pytest.raises(CaseError) as error:
        cfd_wing_case(tmp_path, **{key: value})
    assert message in str(error.value)


def test_the_pressure_command_cuts_a_half_wing_s_harmonic_on_span_sections(tmp_path):
    """`aeroarma pressure` on the coarse half wing (mode 1, bending): three stations, each side
    from the leading to the trailing edge; a lifting mode of a symmetric section gives an
    antisymmetric pressure (upper = -lower, to the coarse unstructured mesh's resolution)."""
    import csv
    from aeroarma.commands.cli import main
    out = tmp_path / "out"
    assert main(["pressure", str(cfd_wing_case(tmp_path).path), "--out", str(out), "--frequency", "5.0", "--mode", "1",
                 "--steps-per-cycle", "16", "--cycles", "2"]) == 0
    with open(out / "surface_cp_harmonic_sections.csv") as f:
        rows = list(csv.DictReader(f))
    assert {r["span_fraction"] for r in rows} == {"0.1", "0.5", "0.9"} and {r["mode"] for r in rows} == {"1"}
    for fraction in ("0.5", "0.9"):
        sides = {}
        for side in ("upper", "lower"):
            picked = [r for r in rows if r["span_fraction"] == fraction and r["side"] == side]
            xi = np.array([float(r["x_over_c"]) for r in picked])
            cp = np.array([complex(float(r["cp_re"]), float(r["cp_im"])) for r in picked])
            assert xi.min() < 0.01 and xi.max() > 0.99 and np.all(np.diff(xi) >= 0)
            sides[side] = (xi, cp)
        xi = np.linspace(0.2, 0.9, 15)
        upper, lower = (np.interp(xi, s[0], s[1].real) + 1j * np.interp(xi, s[0], s[1].imag) for s in sides.values())
        assert np.abs(upper + lower).max() < 0.35 * np.abs(upper).max()
    assert (out / "cp_harmonic.png").stat().st_size > 10_000
