"""cfd_core's results recorded once and compared bit for bit: a check that a change of the solver's
code (a refactoring) leaves every number it computes as it was.

    python bench/cfd_bitwise_check.py record FILE.npz [--binaries DIR]
    python bench/cfd_bitwise_check.py compare FILE.npz [--binaries DIR]

`record` meshes the cases (gmsh), builds two cfd.fmu and runs everything with the native libraries
in DIR (default: the package's aeroarma/binaries/linux64); it saves the meshes, the FMUs and every
result in FILE. `compare` runs the same on the saved meshes and FMUs (no gmsh, no case files: only
the solver's binding and the libraries in DIR; each FMU gets DIR's cfd.so in place of its own) and
prints, per array, the largest |difference| and whether the bits are equal; it exits 1 unless every
array is bitwise equal. The solver's results do not depend on the thread count (its design), so a
record and a compare may use different OMP_NUM_THREADS.

What runs:
  steady2d_*   NACA 0012 at M 0.8, alpha 1.25 deg (models/naca0012_transonic's mesh, 6.5k nodes),
               300 iterations from the free stream, the limiter frozen at 150 and Newton's CFL
               switched by the residual from there: both fluxes x both gradients x both inner
               solvers; the Rusanov preconditioner; first order with other sweep settings; explicit steps
  steady3d_*   a coarse half wing (tests/test_cfd_wing.py's mesh, 2.6k nodes) at M 0.85: roe with
               least squares and the sweeps, hllc with Green-Gauss and Newton-Krylov
  unsteady*    dual-time steps with a modal wall (plunge and pitch), both inner solvers, from the
               steady flows above (2D: BDF2 from rest, BDF1, renormalized normals; 3D)
  fmu_*        cfd.fmu of a coarse models/typical_section_cfd (1.7k nodes), driven 12 steps in pitch
               and plunge, with each inner solver
"""

from __future__ import annotations

import argparse
import io
import math
import sys
import tempfile
import time
import zipfile
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent


def use_binaries(directory: Path | None) -> Path:
    """Point the package at the native libraries in `directory` before any is loaded."""
    from aeroarma.fmi import native
    if directory is not None:
        native.BINARIES = Path(directory).resolve()
    return native.BINARIES


# ---- the meshes: made in `record`, saved and reloaded in `compare` ----

WING_CASE = """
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

[flow]
mach = 0.85
"""


def make_meshes():
    from aeroarma.cfd.steady import build_mesh
    from aeroarma.case import load_steady_case
    meshes = {"mesh2d": build_mesh(load_steady_case(ROOT / "models/naca0012_transonic")["geometry"])}
    with tempfile.TemporaryDirectory() as folder:
        path = Path(folder) / "wing" / "case.toml"
        path.parent.mkdir()
        path.write_text(WING_CASE)
        meshes["mesh3d"] = build_mesh(load_steady_case(path)["geometry"])
    return meshes


def save_mesh(out: dict, name: str, mesh) -> None:
    out[f"{name}/points"], out[f"{name}/elements"] = mesh.points, mesh.elements
    out[f"{name}/faces"], out[f"{name}/face_tags"] = mesh.faces, mesh.face_tags
    names = sorted(mesh.tags, key=mesh.tags.get)
    out[f"{name}/tag_names"] = np.array(names)
    out[f"{name}/tag_kinds"] = np.array([mesh.kinds[n] for n in names])


def load_mesh(saved, name: str):
    from aeroarma.cfd.solver import Mesh
    names = [str(n) for n in saved[f"{name}/tag_names"]]
    kinds = [str(k) for k in saved[f"{name}/tag_kinds"]]
    return Mesh(saved[f"{name}/points"], saved[f"{name}/elements"], saved[f"{name}/faces"],
                saved[f"{name}/face_tags"], {n: t for t, n in enumerate(names)}, dict(zip(names, kinds)))


# ---- the runs ----

def steady(out: dict, name: str, mesh, iterations: int, freeze_at: int | None, explicit: bool = False,
           cfl=(2.0, 100.0, 1.1), **config):
    """Iterations from the free stream: a CFL ramp, the limiter frozen at `freeze_at`, from there
    Newton-Krylov's CFL grown as the residual falls (switched evolution relaxation)."""
    from aeroarma.cfd.solver import EulerSolver, SolverConfig
    solver = EulerSolver(mesh, SolverConfig(**config))
    newton = solver.config.inner_solver == "newton_krylov"
    residuals, statuses, linear = [], [], []
    switched = None
    for k in range(iterations):
        if k == freeze_at:
            solver.freeze_limiter(True)
        step_cfl = min(cfl[1], cfl[0] * cfl[2] ** k)
        if newton and not explicit and (solver.config.order == 1 or (freeze_at is not None and k >= freeze_at)) and residuals:
            switched = switched or (step_cfl, residuals[-1])
            step_cfl = min(1e6, switched[0] * max(1.0, switched[1] / residuals[-1]))
        before = solver.linear_iterations
        residual, status, bad = (solver.explicit_step if explicit else solver.iterate)(step_cfl)
        residuals.append(residual), statuses.append((status, bad)), linear.append(solver.linear_iterations - before)
        if status:
            break
    out[f"{name}/residuals"] = np.array(residuals)
    out[f"{name}/status"] = np.array(statuses)
    out[f"{name}/linear_iterations"] = np.array(linear)
    out[f"{name}/state"] = solver.state
    out[f"{name}/limiter"] = solver.limiter
    out[f"{name}/residual_norms"] = solver.residual_norms()
    out[f"{name}/residual_evaluations"] = np.array(solver.residual_evaluations)
    out[f"{name}/residual"] = solver.residual()  # an evaluation more: after the count
    out[f"info/{name}/memory_bytes"] = np.array(solver.memory_bytes)
    return solver


def modal_shapes(solver, pivot):
    """Plunge (down along the lift axis) and pitch (nose up about `pivot`) per boundary entry: phi
    and dnormal, (entries, 2, dim). 2D: the x-y plane; 3D: the x-z plane, pitch about y."""
    b, dim = solver.boundary, solver.mesh.dim
    up = dim - 1
    arm = solver.mesh.points[b.node] - np.asarray(pivot, float)
    unit = b.normal / np.linalg.norm(b.normal, axis=1, keepdims=True)
    phi = np.zeros((len(b.node), 2, dim))
    dnormal = np.zeros_like(phi)
    phi[:, 0, up] = -1.0
    phi[:, 1, 0], phi[:, 1, up] = arm[:, up], -arm[:, 0]
    dnormal[:, 1, 0], dnormal[:, 1, up] = unit[:, up], -unit[:, 0]
    return phi, dnormal


def unsteady(out: dict, name: str, steady_solver, steps: int, dt: float, amplitude: float, omega: float,
             at_rest: bool = True, renormalize: bool = False, velocity_scale: float = 1.0, tolerance: float = 1e-3,
             max_iterations: int = 20, **config):
    """Physical steps from a steady flow (its limiter frozen) with the wall in pitch and plunge."""
    import dataclasses
    from aeroarma.cfd.solver import EulerSolver
    from aeroarma.cfd.unsteady import InnerControls, ModalWall, TimeMarching
    solver = EulerSolver(steady_solver.mesh, dataclasses.replace(steady_solver.config, **config))
    solver.state, solver.limiter = steady_solver.state, steady_solver.limiter
    wall = ModalWall(solver, *modal_shapes(solver, (0.25,) + (0.0,) * (solver.mesh.dim - 1)))
    flow = TimeMarching(solver, at_rest=at_rest)
    controls = InnerControls(tolerance=tolerance, max_iterations=max_iterations)
    forces, reports = [wall.generalized_forces()], []
    for n in range(1, steps + 1):
        t = n * dt
        q = amplitude * np.array([0.5 * math.sin(omega * t), math.sin(omega * t) ** 2])
        qdot = amplitude * omega * np.array([0.5 * math.cos(omega * t), math.sin(2 * omega * t)])
        wall.apply(q, qdot, velocity_scale=velocity_scale, renormalize=renormalize)
        r = flow.step(dt, controls)
        reports.append((r.iterations, r.first_residual, r.last_residual, r.converged, r.linear_iterations,
                        r.residual_evaluations))
        forces.append(wall.generalized_forces())
    out[f"{name}/forces"] = np.array(forces)
    out[f"{name}/reports"] = np.array(reports, float)
    out[f"{name}/state"] = solver.state
    out[f"{name}/linearization"] = flow.linearization
    out[f"{name}/wall_normals"] = np.array(solver.wall_normals)


FMU_COARSE = dict(surface_points=121, wall_size=0.02, leading_edge_size=0.004, trailing_edge_size=0.008,
                  farfield_size=0.4, growth=1.2)  # tests/test_cfd_fmu.py's coarse mesh, 1.7k nodes


def build_fmus(out: dict) -> None:
    from aeroarma.aeroelastic.model import build_model
    from aeroarma.case import load_case
    for inner in ("gauss_seidel", "newton_krylov"):
        case = load_case(ROOT / "models/typical_section_cfd")
        case["geometry"].update(FMU_COARSE)
        case["numerics"]["inner_solver"] = inner
        case["numerics"]["krylov_lag"] = 3
        with tempfile.TemporaryDirectory() as folder:
            model = build_model(case, Path(folder))
            out[f"fmu_{inner}/file"] = np.frombuffer(Path(model.fmus["cfd"]).read_bytes(), np.uint8)
            out[f"fmu_{inner}/dt"] = np.array(model.dt)


def run_fmus(out: dict, saved: dict, binaries: Path) -> None:
    """Each saved cfd.fmu with `binaries`' cfd.so in it, driven 12 steps."""
    from aeroarma.fmi.cosim import CoSimUnit, run_driven
    library = (binaries / "cfd.so").read_bytes()
    for inner in ("gauss_seidel", "newton_krylov"):
        name = f"fmu_{inner}"
        dt = float(saved[f"{name}/dt"])
        with tempfile.TemporaryDirectory() as folder:
            fmu = Path(folder) / "cfd.fmu"
            with zipfile.ZipFile(io.BytesIO(saved[f"{name}/file"].tobytes())) as source, \
                    zipfile.ZipFile(fmu, "w", zipfile.ZIP_DEFLATED) as target:
                for item in source.infolist():
                    data = library if item.filename == "binaries/linux64/cfd.so" else source.read(item)
                    target.writestr(item, data)
            t = dt * np.arange(12)
            q = 0.004 * np.c_[np.sin(np.pi * 20.0 * t) ** 2, np.sin(2 * np.pi * 20.0 * t) * t / t[-1]]
            qdot = np.gradient(q, dt, axis=0)
            with CoSimUnit(fmu) as unit:
                unit.initialize(rho=0.915)
                out[f"{name}/fa"] = run_driven(unit, q, qdot, dt)
                out[f"{name}/work"] = np.array([unit.work[k] for k in sorted(unit.work)], float)


def run_all(meshes: dict, saved: dict, binaries: Path) -> dict:
    out: dict = {}
    mesh2d, mesh3d = meshes["mesh2d"], meshes["mesh3d"]
    flow2d = dict(mach=0.8, alpha_deg=1.25)
    base = None
    for flux in ("roe", "hllc"):
        for gradient in ("least_squares", "green_gauss"):
            for inner in ("gauss_seidel", "newton_krylov"):
                solver = steady(out, f"steady2d_{flux}_{gradient}_{inner}", mesh2d, 300, 150, flux=flux,
                                gradient=gradient, inner_solver=inner, **flow2d)
                if (flux, gradient, inner) == ("roe", "least_squares", "gauss_seidel"):
                    base = solver
    steady(out, "steady2d_rusanov", mesh2d, 200, 100, inner_solver="newton_krylov", krylov_preconditioner="rusanov",
           krylov_dimension=12, krylov_forcing=0.05, **flow2d)
    steady(out, "steady2d_order1", mesh2d, 100, None, order=1, inner_solver="newton_krylov", sweeps=2,
           sweep_blocks=3, entropy_fix=0.2, **flow2d)
    steady(out, "steady2d_order1_sweeps", mesh2d, 100, 50, order=1, inner_solver="gauss_seidel", sweeps=6,
           sweep_blocks=1, gamma=1.3, venkatakrishnan_k=5.0, **flow2d)
    steady(out, "steady2d_explicit", mesh2d, 100, 60, explicit=True, cfl=(0.5, 0.5, 1.0), **flow2d)
    print(f"  steady 2D done ({time.strftime('%X')})", flush=True)
    base3d = steady(out, "steady3d_roe_least_squares_gauss_seidel", mesh3d, 150, 80, cfl=(2.0, 50.0, 1.1),
                    mach=0.85, alpha_deg=1.0, entropy_fix=0.25, inner_solver="gauss_seidel")
    steady(out, "steady3d_hllc_green_gauss_newton_krylov", mesh3d, 150, 80, cfl=(2.0, 50.0, 1.1), mach=0.85,
           alpha_deg=1.0, flux="hllc", gradient="green_gauss", inner_solver="newton_krylov")
    print(f"  steady 3D done ({time.strftime('%X')})", flush=True)
    for inner in ("gauss_seidel", "newton_krylov"):
        unsteady(out, f"unsteady2d_{inner}", base, 6, 0.2, 0.01, 0.5, inner_solver=inner, krylov_lag=2)
        unsteady(out, f"unsteady3d_{inner}", base3d, 3, 0.3, 0.01, 0.5, inner_solver=inner, krylov_lag=2)
    unsteady(out, "unsteady2d_bdf1_renormalized", base, 4, 0.2, 0.02, 0.7, at_rest=False, renormalize=True,
             velocity_scale=0.5, inner_solver="newton_krylov", krylov_preconditioner="rusanov", krylov_lag=1)
    unsteady(out, "unsteady2d_hllc_green_gauss", base, 3, 0.2, 0.01, 0.5, flux="hllc", gradient="green_gauss",
             inner_solver="newton_krylov", krylov_lag=5)
    print(f"  unsteady done ({time.strftime('%X')})", flush=True)
    run_fmus(out, saved, binaries)
    print(f"  cfd.fmu done ({time.strftime('%X')})", flush=True)
    return out


def bits_equal(a: np.ndarray, b: np.ndarray) -> bool:
    return a.dtype == b.dtype and a.shape == b.shape and a.tobytes() == b.tobytes()


def compare(reference, result: dict) -> bool:
    keys = [k for k in reference.files if k.split("/")[0] not in ("mesh2d", "mesh3d") and not k.endswith(("/file", "/dt"))]
    same = True
    print(f"{'array':58s} {'max |difference|':>18s}  bits")
    for key in keys:
        if key not in result:
            print(f"{key:58s} {'missing':>18s}")
            same = same and key.startswith("info/")
            continue
        a, b = np.asarray(reference[key]), np.asarray(result[key])
        if a.shape != b.shape:
            print(f"{key:58s} {'shape ' + str(b.shape) + ' vs ' + str(a.shape):>18s}  DIFFERENT")
            same = same and key.startswith("info/")
            continue
        difference = float(np.max(np.abs(a.astype(float) - b.astype(float)))) if a.size else 0.0
        equal = bits_equal(a, b)
        informational = key.startswith("info/")  # memory use: reported, not part of the results
        print(f"{key:58s} {difference:18.3e}  {'equal' if equal else 'DIFFERENT'}{' (information)' if informational else ''}")
        same = same and (equal or informational)
    extra = sorted(set(result) - set(reference.files))
    if extra:
        print("not in the reference:", ", ".join(extra))
    return same


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("mode", choices=("record", "compare"))
    parser.add_argument("file", type=Path)
    parser.add_argument("--binaries", type=Path, default=None, help="the native libraries' folder")
    args = parser.parse_args()
    binaries = use_binaries(args.binaries)
    print(f"{args.mode}: libraries from {binaries}", flush=True)
    start = time.time()
    if args.mode == "record":
        meshes = make_meshes()
        saved: dict = {}
        for name, mesh in meshes.items():
            save_mesh(saved, name, mesh)
        build_fmus(saved)
        meshes = {name: load_mesh(saved, name) for name in meshes}  # as `compare` will have them
        result = run_all(meshes, saved, binaries)
        args.file.parent.mkdir(parents=True, exist_ok=True)
        np.savez_compressed(args.file, **saved, **result)
        print(f"recorded {len(result)} arrays in {args.file} ({time.time() - start:.0f} s)")
        return 0
    reference = np.load(args.file)
    meshes = {name: load_mesh(reference, name) for name in ("mesh2d", "mesh3d")}
    saved = {k: reference[k] for k in reference.files if k.endswith(("/file", "/dt"))}
    result = run_all(meshes, saved, binaries)
    same = compare(reference, result)
    print(f"{'every array bitwise equal' if same else 'DIFFERENCES'} ({time.time() - start:.0f} s)")
    return 0 if same else 1


if __name__ == "__main__":
    sys.exit(main())
