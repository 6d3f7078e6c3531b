"""The steady Euler solver against exact and published answers, and its refusals."""

import json
import math
import os
import subprocess
import sys

import numpy as np
import pytest

from aeroarma.cfd import mesh as cfd_mesh
from aeroarma.case import CaseError
from aeroarma.cfd.solver import CfdError, CflRamp, Mesh, SolverConfig, EulerSolver, pressure_coefficient, run
from aeroarma.cfd.steady import build_mesh, wall_forces
from aeroarma.case import load_steady_case
from aeroarma.cfd.steady import steady_summary, surface_table
from aeroarma.commands.cli import main

GAMMA = 1.4


def square(n: int, perturb: float, seed: int = 0, wall_on_bottom: bool = True) -> Mesh:
    """The unit square in 2 n^2 triangles, interior nodes moved randomly by perturb / n."""
    x, y = np.meshgrid(np.linspace(0, 1, n + 1), np.linspace(0, 1, n + 1), indexing="ij")
    points = np.c_[x.ravel(), y.ravel()]
    inner = (points[:, 0] > 0) & (points[:, 0] < 1) & (points[:, 1] > 0) & (points[:, 1] < 1)
    points[inner] += perturb / n * np.random.default_rng(seed).uniform(-1, 1, (inner.sum(), 2))
    idx = lambda i, j: i * (n + 1) + j  # noqa: E731
    elements = [[idx(i, j), idx(i + 1, j), idx(i + 1, j + 1)] for i in range(n) for j in range(n)]
    elements += [[idx(i, j), idx(i + 1, j + 1), idx(i, j + 1)] for i in range(n) for j in range(n)]
    faces, tags = [], []
    for i in range(n):
        faces += [[idx(i, 0), idx(i + 1, 0)], [idx(i, n), idx(i + 1, n)], [idx(0, i), idx(0, i + 1)],
                  [idx(n, i), idx(n, i + 1)]]
        tags += [0 if wall_on_bottom else 1, 1, 1, 1]
    return Mesh(points, np.array(elements), np.array(faces), np.array(tags), {"wall": 0, "farfield": 1},
                {"wall": "wall", "farfield": "farfield"})


@pytest.mark.parametrize("order", [1, 2])
@pytest.mark.parametrize("flux", ["roe", "hllc"])
@pytest.mark.parametrize("gradient", ["least_squares", "green_gauss"])
def test_free_stream_is_preserved_on_a_perturbed_mesh(order, flux, gradient):
    """2D, a wall along the stream on the bottom, interior nodes moved by up to 35% of a cell."""
    solver = EulerSolver(square(16, 0.35), SolverConfig(mach=0.7, order=order, flux=flux, gradient=gradient))
    assert np.abs(solver.residual()).max() < 1e-13


def test_free_stream_is_preserved_in_3d():
    """Only far field: a uniform stream in any direction is an exact solution of the scheme."""
    with cfd_mesh.gmsh_session("cube") as gmsh:
        box = gmsh.model.occ.addBox(0, 0, 0, 1, 1, 1)
        gmsh.model.occ.synchronize()
        gmsh.model.addPhysicalGroup(2, [s for _, s in gmsh.model.getBoundary([(3, box)], oriented=False)],
                                    name="farfield")
        gmsh.option.setNumber("Mesh.MeshSizeMax", 0.25)
        gmsh.model.mesh.generate(3)
        mesh = cfd_mesh._extract(gmsh, 3, ("farfield",))
    inner = np.all((mesh.points > 1e-9) & (mesh.points < 1 - 1e-9), axis=1)
    mesh.points[inner] += 0.02 * np.random.default_rng(2).uniform(-1, 1, (inner.sum(), 3))
    for flux in ("roe", "hllc"):
        solver = EulerSolver(mesh, SolverConfig(mach=1.5, alpha_deg=7.0, flux=flux))
        assert np.abs(solver.residual()).max() < 1e-13


def oblique_shock(mach: float, theta: float, gamma: float = GAMMA) -> tuple[float, float]:
    """Weak-shock angle and pressure ratio of the exact oblique shock (theta-beta-M relation)."""
    from scipy.optimize import brentq

    def deflection(beta):
        return math.atan(2 / math.tan(beta) * (mach**2 * math.sin(beta) ** 2 - 1) /
                         (mach**2 * (gamma + math.cos(2 * beta)) + 2)) - theta

    beta = brentq(deflection, math.asin(1 / mach) + 1e-9, math.radians(64.0))
    mn = mach * math.sin(beta)
    return beta, 1 + 2 * gamma / (gamma + 1) * (mn**2 - 1)


def test_oblique_shock_of_a_wedge_at_mach_2():
    case = load_steady_case("models/wedge_m2")
    mesh = build_mesh(case["geometry"])
    solver = EulerSolver(mesh, SolverConfig(mach=2.0))
    history = run(solver, 400, CflRamp(5, 1000, 1.3), orders=8)
    assert history.stopped == "converged" and history.drop >= 8
    beta, ratio = oblique_shock(2.0, math.radians(10.0))
    assert math.degrees(beta) == pytest.approx(39.3139, abs=1e-3)  # the exact solution itself
    p = solver.primitive()[:, -1] * GAMMA
    x, y = mesh.points.T
    ramp_height = x * math.tan(math.radians(10.0))
    # behind the shock, away from it: between the ramp and 0.1 below the shock
    behind = (x > 0.4) & (x < 0.95) & (y > ramp_height + 0.01) & (y < x * math.tan(beta) - 0.1)
    assert behind.sum() > 50
    assert p[behind].mean() == pytest.approx(ratio, rel=0.01)
    assert np.abs(p[behind] - ratio).max() < 0.01 * ratio
    # ahead of the apex the stream is undisturbed, but for the discretization only nearly: across
    # faces inclined to the stream the normal Mach number is subsonic and the upwind flux lets a
    # trace of the corner travel upstream (1.5e-5 here)
    ahead = x < -0.05
    assert np.abs(p[ahead] - 1.0).max() < 1e-4
    # the shock: where p crosses the mean of both sides along rows y = 0.2 .. 0.8, a line through the apex
    crossing = []
    for row in np.linspace(0.2, 0.8, 13):
        band = (np.abs(y - row) < 0.015) & (x > 0)
        xs, ps = x[band], p[band]
        order = np.argsort(xs)
        xs, ps = xs[order], ps[order]
        i = np.nonzero(ps > 0.5 * (1 + ratio))[0][0]
        crossing.append((np.interp(0.5 * (1 + ratio), ps[i - 1:i + 1], xs[i - 1:i + 1]), row))
    xs, ys = np.array(crossing).T
    angle = math.atan2(np.sum(xs * ys), np.sum(xs * xs))  # least-squares slope of y = x tan(angle)
    assert math.degrees(angle) == pytest.approx(math.degrees(beta), rel=0.01)


def test_thin_biconvex_lift_slope_against_ackeret(tmp_path):
    assert main(["steady", "models/biconvex_m2", "--out", str(tmp_path / "out")]) == 0  # the command writes its files
    result = json.loads((tmp_path / "out" / "steady.json").read_text())
    assert result["residual_drop"] >= 8
    ackeret = 4 / math.sqrt(2.0**2 - 1) * math.radians(1.0)
    assert result["CL"] == pytest.approx(ackeret, rel=0.03)
    # linear theory's drag: 4 (alpha^2 + mean slope^2 of each face) / beta; slope 2t(1 - 2x)
    t, beta = 0.05, math.sqrt(3.0)
    drag = (4 * math.radians(1.0) ** 2 + 2 * 2 * (4 / 3) * t**2) / beta
    assert result["CD"] == pytest.approx(drag, rel=0.03)
    for name in ("steady.json", "surface_cp.csv", "convergence.csv", "volume.vtu", "surface.vtu", "cp.png",
                 "convergence.png"):
        assert (tmp_path / "out" / name).stat().st_size > 0


def test_naca0012_transonic_inside_the_published_euler_range(tmp_path):
    """AGARD AR-211's case; published Euler values (docs/cfd_verification.md): CL 0.33-0.36 and CD
    0.021-0.0235 across codes, meshes and trailing-edge closures."""
    assert main(["steady", "models/naca0012_transonic", "--out", str(tmp_path / "out")]) == 0
    result = json.loads((tmp_path / "out" / "steady.json").read_text())
    assert result["stopped"] == "converged" and result["residual_drop"] >= 8
    assert 0.33 <= result["CL"] <= 0.36
    assert 0.021 <= result["CD"] <= 0.0235
    assert -0.045 <= result["CM"] <= -0.03
    assert 0.58 <= result["upper_shock_x"] <= 0.68 and 0.3 <= result["lower_shock_x"] <= 0.4
    stored = result
    assert stored["iterations"] == result["iterations"] < 1500
    # "auto" on a 2D mesh: the sweeps until the limiter froze, Newton-Krylov after it
    assert stored["numerics"]["inner_solver"] == "auto" and stored["inner_solver"] == "newton_krylov"
    assert stored["linear_iterations"] > 0 and stored["residual_evaluations"] > stored["iterations"]
    assert stored["iterations"] - stored["limiter_frozen_at"] < 50


def test_3d_wing_converges_and_is_symmetric_at_zero_incidence(tmp_path):
    case = load_steady_case("models/cantilever_wing_steady")
    solution, zero = steady_summary(case)
    _, one = steady_summary(case, alpha_deg=1.0)
    assert zero["residual_drop"] >= 6 and one["residual_drop"] >= 6
    assert abs(zero["CL"]) < 0.03 * one["CL"]  # symmetric Cp: the lift at 0 is mesh asymmetry only
    # upper and lower Cp at mirrored points (nearest surface node to (x, y, -z))
    table = surface_table(solution.solver)  # x, y, z, Cp, upper per wall node (surface_cp.csv's columns)
    upper, lower = table[table[:, 4] == 1], table[table[:, 4] == 0]
    from scipy.spatial import cKDTree
    _, nearest = cKDTree(lower[:, :3] * [1, 1, -1]).query(upper[:, :3])
    mid = (upper[:, 0] > 0.1) & (upper[:, 0] < 0.9) & (upper[:, 1] < 1.8)
    difference = np.abs(upper[mid, 3] - lower[nearest[mid], 3])
    assert np.median(difference) < 0.01
    # lift slope against linear theory for a rectangular wing, (4 / beta)(1 - 1 / (2 beta A)), A = 4:
    # the 12%-thick section and the coarse mesh take it lower (docs/cfd_verification.md)
    beta, aspect = math.sqrt(3.0), 2 * 2.0178 / 1.0089
    linear = 4 / beta * (1 - 1 / (2 * beta * aspect)) * math.radians(1.0)
    assert 0.8 * linear < one["CL"] - zero["CL"] < linear


def test_results_do_not_depend_on_the_thread_count(tmp_path):
    script = ("import sys, numpy as np\n"
              "from aeroarma.case import load_steady_case\nfrom aeroarma.cfd.steady import build_mesh\n"
              "from aeroarma.cfd.solver import EulerSolver, SolverConfig, CflRamp, run\n"
              "mesh = build_mesh(load_steady_case('models/wedge_m2')['geometry'])\n"
              "s = EulerSolver(mesh, SolverConfig(mach=2.0))\n"
              "run(s, 60, CflRamp(5, 1000, 1.3))\n"
              # then Newton-Krylov (auto on this 2D mesh, once the limiter is frozen): steady
              # iterations and a physical step, FGMRES's inner products included
              "s.freeze_limiter(True)\n"
              "run(s, 8, CflRamp(1000, 1000, 1.0), freeze_orders=None)\n"
              "assert s.config.inner_solver == 'newton_krylov' and s.linear_iterations > 0\n"
              "from aeroarma.cfd.unsteady import InnerControls, TimeMarching\n"
              "TimeMarching(s).step(0.5, InnerControls(tolerance=1e-3))\n"
              "np.save(sys.argv[1], s.state)\n")
    states = []
    for threads in (1, 2):
        path = tmp_path / f"state{threads}.npy"
        env = dict(os.environ, OMP_NUM_THREADS=str(threads))
        subprocess.run([sys.executable, "-c", script, str(path)], check=True, env=env)
        states.append(np.load(path))
    assert np.array_equal(states[0], states[1])


def test_bad_meshes_are_named():
    mesh = square(4, 0.0)
    inverted = mesh.elements.copy()
    inverted[5] = inverted[5][[1, 0, 2]]
    with pytest.raises(CfdError, match="element 5 is inverted"):
        EulerSolver(Mesh(mesh.points, inverted, mesh.faces, mesh.face_tags, mesh.tags, mesh.kinds), SolverConfig())
    degenerate = mesh.points.copy()
    a, b, c = mesh.elements[3]
    degenerate[c] = 0.5 * (degenerate[a] + degenerate[b])  # a triangle with no area
    with pytest.raises(CfdError, match="element 3 is degenerate|is inverted"):
        EulerSolver(Mesh(degenerate, mesh.elements, mesh.faces, mesh.face_tags, mesh.tags, mesh.kinds), SolverConfig())
    with pytest.raises(CfdError, match="does not close"):  # a boundary face missing
        EulerSolver(Mesh(mesh.points, mesh.elements, mesh.faces[1:], mesh.face_tags[1:], mesh.tags, mesh.kinds),
                    SolverConfig())


def test_missing_and_unknown_physical_groups_are_named():
    with cfd_mesh.gmsh_session("square") as gmsh:
        surface = gmsh.model.occ.addRectangle(0, 0, 0, 1, 1)
        gmsh.model.occ.synchronize()
        curves = [c for _, c in gmsh.model.getBoundary([(2, surface)], oriented=False)]
        gmsh.model.addPhysicalGroup(1, curves[:2], name="farfield")
        gmsh.model.addPhysicalGroup(1, curves[2:], name="inlet")
        gmsh.model.mesh.generate(2)
        with pytest.raises(ValueError, match=r"no physical group \['wall'\]"):
            cfd_mesh._extract(gmsh, 2, ("wall", "farfield"))
        with pytest.raises(ValueError, match=r"unknown boundary name\(s\) \['inlet'\]"):
            cfd_mesh._extract(gmsh, 2, ("farfield",))


@pytest.mark.parametrize("key, value, message", [
    ("mach", 0.0, r"\[flow\] mach = 0.0 must be finite and > 0"),
    ("mach", -2.0, r"\[flow\] mach = -2.0 must be finite and > 0"),
    ("pressure", -1.0, r"\[flow\] pressure = -1.0 must be finite and > 0"),
])
def test_a_non_physical_free_stream_is_refused(tmp_path, key, value, message):
    text = open("models/wedge_m2/case.toml").read().replace("[flow]\nmach = 2.0", f"[flow]\nmach = 2.0\n{key} = {value}"
                                                             if key != "mach" else f"[flow]\nmach = {value}")
    path = tmp_path / "case.toml"
    path.write_text(text)
    with pytest.raises(CaseError, match=message):
        load_steady_case(path)
    with pytest.raises(ValueError, match="mach = 0 must be > 0"):
        SolverConfig(mach=0)


def test_cfl_ramp_grows_geometrically_and_holds_its_end_for_long_runs():
    ramp = CflRamp(2.0, 200.0, 1.15)
    assert ramp(0) == 2.0 and ramp(10) == pytest.approx(2.0 * 1.15**10, rel=1e-14)
    assert ramp(33) == 200.0 and ramp(10_000) == 200.0  # 1.15**10000 overflows a float
    assert CflRamp(5.0, 5.0, 1.0)(10**6) == 5.0


def test_cfl_ramp_refuses_what_cannot_ramp():
    for start, end, growth in ((0.0, 200.0, 1.1), (2.0, -1.0, 1.1), (2.0, 200.0, 0.9)):
        with pytest.raises(ValueError, match="start and end must be > 0 and growth >= 1"):
            CflRamp(start, end, growth)


class ScriptedSolver:
    """A stand-in for EulerSolver whose residuals follow a script: for run()'s freezing rules."""

    config = SolverConfig(inner_solver="gauss_seidel")

    def __init__(self, residual):
        self.residual, self.k, self.frozen_at = residual, 0, None

    def iterate(self, cfl):
        value = self.residual(self.k)
        self.k += 1
        return value, 0, -1

    def freeze_limiter(self, frozen=True):
        self.frozen_at = self.k


@pytest.mark.parametrize("residual, frozen_at, frozen_by", [
    (lambda k: 10.0 ** (-k / 100), 301, "orders"),                      # 3 orders down at 300
    (lambda k: 1e-2 * (1.5 + math.sin(k)), 1005, "stall"),              # a limit cycle 2 orders down
    (lambda k: 1e-3 if k == 0 else 10.0 ** (-k / 1000), 3002, "orders"),  # a slow fall after a low start
])
def test_the_limiter_freezes_at_three_orders_or_at_a_stall(residual, frozen_at, frozen_by):
    solver = ScriptedSolver(residual)
    history = run(solver, 3500, CflRamp(), orders=20, floor=0.0)
    assert (history.frozen_at, history.frozen_by) == (frozen_at, frozen_by)
    never = ScriptedSolver(lambda k: 1e-2 * (1.5 + math.sin(k)))
    assert run(never, 1500, CflRamp(), orders=20, floor=0.0, freeze_orders=None).frozen_at is None
    assert never.frozen_at is None


def test_divergence_stops_with_the_iteration_and_the_node():
    mesh = square(8, 0.2)
    solver = EulerSolver(mesh, SolverConfig(mach=0.5))
    q = solver.state
    q[17, -1] = 0.0  # energy below the kinetic energy: negative pressure at node 17
    solver.state = q
    history = run(solver, 10, CflRamp(5, 5, 1.0))
    assert history.stopped.startswith("non-physical state at node") and "iteration 0" in history.stopped
    assert history.bad_node is not None and np.array_equal(solver.state, q)  # the last state is kept


def test_a_refused_iteration_without_a_node_says_what_failed():
    """cfd_core names no node (-1) when FGMRES found no direction: the report says that, not node -1."""
    from aeroarma.cfd.solver import failed_update
    assert failed_update(17) == "non-physical state at node 17"
    assert failed_update(-1) == "no Newton-Krylov step (FGMRES found no direction)"


def test_wall_forces_of_a_uniform_pressure_vanish():
    """A closed wall under a uniform pressure other than the free stream's feels no force and no
    moment: the wall's dual boundary normals close, and their moments cancel."""
    mesh = build_mesh(load_steady_case("models/biconvex_m2")["geometry"])
    solver = EulerSolver(mesh, SolverConfig(mach=2.0, alpha_deg=1.0))
    q = solver.state
    q[:, -1] *= 1.7  # a uniform state of higher pressure (and energy)
    solver.state = q
    assert pressure_coefficient(solver.primitive()[:, -1], solver.config).min() > 0.5  # far from p_inf
    forces = wall_forces(solver)
    assert abs(forces.CL) < 1e-12 and abs(forces.CD) < 1e-12 and abs(forces.CM) < 1e-12


@pytest.mark.parametrize("case_dir, mach, geometry, moment_too", [
    ("models/naca0012_m2", 2.0, {}, False),
    ("models/naca0012_transonic", 0.5, {}, False),
    ("models/biconvex_m2", 2.0, {"thickness": 0.12}, True),
])
def test_a_pitch_by_transpiration_matches_a_mesh_at_incidence(case_dir, mach, geometry, moment_too):
    """Issue 5's transpiration wall on a steady pitch: 0.5 deg nose up about the quarter chord by turned
    normals on the unmoved mesh, against the free stream at 0.5 deg on the same mesh. Measured
    (bench/cfd_transpiration_check.py): NACA 0012 lift changes +0.7% at M 2 and +2.5% at M 0.5, the
    centre of pressure of the change 0.9% and 0.4% of the chord aft; a 12% biconvex at M 2 +0.7% in
    lift and +1.5% in quarter-chord moment. NACA 0012's quarter-chord moment change is not asserted:
    +5.4% at M 2 (the blunt nose's entropy layer, docs/decisions.md); at M 0.5 the quarter chord is
    near the aerodynamic centre, so that change is too small to compare relatively."""
    from aeroarma.cfd.steady import pitch_by_transpiration
    mesh = build_mesh(dict(load_steady_case(case_dir)["geometry"], **geometry))

    def forces(alpha, pitch=None):
        solver = EulerSolver(mesh, SolverConfig(mach=mach, alpha_deg=alpha))
        if pitch is not None:
            pitch_by_transpiration(solver, pitch)
        assert run(solver, 3000, CflRamp(2, 200, 1.15), orders=10, floor=1e-13).stopped == "converged"
        return wall_forces(solver)

    base, geometric, transpired = forces(0.0), forces(0.5), forces(0.0, 0.5)
    assert abs(base.CL) < 1e-3  # symmetric section at zero incidence
    lift = (geometric.CL - base.CL, transpired.CL - base.CL)
    moment = (geometric.CM - base.CM, transpired.CM - base.CM)
    assert lift[1] == pytest.approx(lift[0], rel=0.03)
    centre_of_pressure = [0.25 - m / l for m, l in zip(moment, lift)]
    assert centre_of_pressure[1] == pytest.approx(centre_of_pressure[0], abs=0.015)
    if moment_too:
        assert moment[1] == pytest.approx(moment[0], rel=0.03)
