"""The moving mesh against the transpiration wall and linear theory, through cfd.fmu.

    python bench/moving_wall_check.py [--quick] [--json FILE]

What runs (each section a table, in docs/cfd_verification.md):

  free stream   the NACA 0012 section's mesh (models/naca0012_m2's) with its wall given the far-field
                condition but moving with each mode (plunge, pitch) at half the mode's amplitude
                limit, sin in time, 200 steps: a uniform stream must stay uniform, so fa (the wall's
                gauge pressure integrated) must stay at round-off; printed as max |fa| over the sum of
                |A n . phi| (a pressure, in units of rho a^2)
  pitch         harmonic pitch about the quarter chord, 0.2 deg at k = 0.1 (64 steps a period, the
                second of two periods), of biconvex sections of 1%, 3% and 12% at Mach 2 with each wall,
                against first-order linear supersonic theory (cfd.linear_theory; thickness is outside
                it, so its error is the thickness effect plus the wall's share)
  walls         plunge (0.002 chords) and pitch (0.2 deg) at k = 0.1 on NACA 0012 at Mach 2 and 0.5:
                the first harmonic of each generalized force with the moving mesh over the
                transpiration wall's (amplitude ratio, phase difference)
  steady        a pitch of 0.5 deg held by each wall until the flow is steady (120 steps of half a
                chord's travel) against the free stream at 0.5 deg on the same mesh (the geometry,
                exactly): the ratios of the lift and quarter-chord moment changes, NACA 0012 and the
                12% biconvex at Mach 2 (the moving mesh is the deformed mesh's discretization of the
                same geometry; transpiration's row is bench/cfd_transpiration_check.py's)
  cost          seconds per step of each wall on the same mesh and inner solver (the same run's
                steps 6-40 of the pitch rows), as a ratio

Everything non-dimensional: chord 1, rho = 1, a = 1 (so the forces are in rho a^2 c units). --quick
runs the 1% and 12% biconvex and Mach 2 only.
"""

from __future__ import annotations

import argparse
import json
import math
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "master"))

from aeroarma.aero.cfd import TAG_MOTION, cfd_fmu  # noqa: E402
from aeroarma.case import load_steady_case  # noqa: E402
from aeroarma.cfd.harmonic import first_harmonic  # noqa: E402
from aeroarma.cfd.linear_theory import section_forces_first_order  # noqa: E402
from aeroarma.cfd.solver import CflRamp, EulerSolver, SolverConfig, run  # noqa: E402
from aeroarma.cfd.steady import build_mesh  # noqa: E402
from aeroarma.cfd.unsteady import InnerControls, section_shapes  # noqa: E402
from aeroarma.fmi.cosim import CoSimUnit, FmuError, run_driven  # noqa: E402

PIVOT, K, STEPS_PER_PERIOD = 0.25, 0.1, 64
COORDINATES = (("h", "1", "1", "1", "plunge (down), chords"), ("alpha", "rad", "rad/s", "1", "pitch (nose up)"))


def converged(case_dir: str, mach: float, **geometry) -> EulerSolver:
    """The steady flow at zero incidence, converged to round-off, its limiter frozen."""
    mesh = build_mesh(dict(load_steady_case(case_dir)["geometry"], **geometry))
    solver = EulerSolver(mesh, SolverConfig(mach=mach, alpha_deg=0.0))
    history = run(solver, 4000, CflRamp(2, 200, 1.15), orders=14, floor=1e-13)
    if history.stopped != "converged":
        raise RuntimeError(f"{case_dir} {geometry} at M {mach}: {history.stopped}")
    solver.freeze_limiter(True)
    return solver


def unit_of(solver, wall: str, dt: float, folder: Path, wall_as_farfield: bool = False, shapes=None,
            coordinates=COORDINATES, length_scale: float = 1.0) -> Path:
    """cfd.fmu of the solver (rho 1, a 1) with the section's plunge and pitch (chord 1), or the
    shapes (phi, dnormal) given."""
    phi, dnormal = shapes if shapes is not None else section_shapes(solver, (PIVOT, 0.0))
    names = sorted(solver.mesh.tags, key=solver.mesh.tags.get)
    tag_motion = [TAG_MOTION[solver.mesh.kinds[n]] for n in names]
    kinds = dict(solver.mesh.kinds)
    if wall_as_farfield:  # the free-stream check: the wall keeps moving but is a far field to the flow
        solver.mesh.kinds = {n: ("farfield" if k == "wall" else k) for n, k in kinds.items()}
    try:
        return cfd_fmu(solver, phi, dnormal, rho=1.0, speed_of_sound=1.0, length_scale=length_scale, dt=dt,
                       inner=InnerControls(tolerance=1e-3), coordinates=coordinates, out_dir=folder,
                       model_name=f"{wall} check", wall=wall, tag_motion=tag_motion if wall == "moving" else None)
    finally:
        solver.mesh.kinds = kinds


def drive(fmu: Path, q: np.ndarray, qdot: np.ndarray, dt: float) -> tuple[np.ndarray, float]:
    """fa(t_k) of the unit driven by q, qdot; the seconds per step of steps 6-40."""
    with CoSimUnit(fmu) as unit:
        unit.initialize(rho=1.0)
        first = run_driven(unit, q[:5], qdot[:5], dt)
        start = time.perf_counter()
        middle = run_driven(unit, q[5:40], qdot[5:40], dt, start_time=5 * dt)
        seconds = (time.perf_counter() - start) / 35
        rest = run_driven(unit, q[40:], qdot[40:], dt, start_time=40 * dt)
    return np.vstack([first, middle, rest]), seconds


def harmonic(solver, wall: str, mode: int, amplitude: float, mach: float, folder: Path):
    """The first harmonic of fa over the second period of the mode's harmonic motion, and s/step."""
    omega = 2 * K * mach  # chord 1, speed mach
    dt = 2 * math.pi / omega / STEPS_PER_PERIOD
    t = dt * np.arange(2 * STEPS_PER_PERIOD + 1)
    q = np.zeros((len(t), 2))
    qdot = np.zeros_like(q)
    q[:, mode], qdot[:, mode] = amplitude * np.sin(omega * t), amplitude * omega * np.cos(omega * t)
    fa, seconds = drive(unit_of(solver, wall, dt, folder / f"{wall}_{mode}"), q, qdot, dt)
    last = slice(STEPS_PER_PERIOD + 1, 2 * STEPS_PER_PERIOD + 1)
    return first_harmonic(fa[last] - fa[0], omega * t[last]), seconds, omega


def uniform(solver) -> None:
    """The solver's state the free stream (the unit starts from it)."""
    gamma, mach, n = solver.config.gamma, solver.config.mach, len(solver.mesh.points)
    energy = 1.0 / (gamma * (gamma - 1.0)) + 0.5 * mach**2
    solver.state = np.tile([1.0, mach] + [0.0] * (solver.mesh.dim - 1) + [energy], (n, 1))


def free_stream_rows(solver, name: str, shapes, coordinates, length_scale: float, folder: Path) -> list[dict]:
    """Each mode at half its amplitude limit, 200 steps from the free stream: the largest gauge
    pressure the moving surface's forces show, over the sum of |A n . phi|."""
    uniform(solver)
    phi = shapes[0]
    names = sorted(solver.mesh.tags, key=solver.mesh.tags.get)
    limits = solver.amplitude_limits([TAG_MOTION[solver.mesh.kinds[n]] for n in names], phi / length_scale)
    walls = [solver.mesh.tags[n] for n, k in solver.mesh.kinds.items() if k == "wall"]
    on_wall = np.isin(solver.boundary.tag, walls)
    dt, rows = 0.05, []
    fmu = unit_of(solver, "moving", dt, folder / name.replace(" ", "_"), wall_as_farfield=True, shapes=shapes,
                  coordinates=coordinates, length_scale=length_scale)
    for mode in range(phi.shape[1]):
        t = dt * np.arange(200)
        q = np.zeros((200, phi.shape[1]))
        q[:, mode] = 0.5 * limits[mode] * np.sin(2 * math.pi * t / (40 * dt))
        with CoSimUnit(fmu) as unit:
            unit.initialize(rho=1.0)
            fa = run_driven(unit, q, np.gradient(q, dt, axis=0), dt)
        scale = np.abs(np.einsum("ed,ed->e", solver.boundary.normal[on_wall], phi[on_wall, mode])).sum() / length_scale
        rows.append(dict(section=name, mode=coordinates[mode][0], nodes=len(solver.mesh.points),
                         limit=float(limits[mode]), pressure=float(np.abs(fa[:, mode]).max() / scale)))
        print(f"| {name} | {coordinates[mode][0]} | {rows[-1]['nodes']} | {limits[mode]:.4g} | "
              f"{rows[-1]['pressure']:.2e} |", flush=True)
    return rows


def free_stream(folder: Path) -> list[dict]:
    solver = converged("models/naca0012_m2", 2.0)
    rows = free_stream_rows(solver, "NACA 0012", section_shapes(solver, (PIVOT, 0.0)), COORDINATES, 1.0, folder)
    # the 3D half wing of models/cantilever_wing_cfd with its plate modes (the symmetry plane's nodes slide)
    from aeroarma.aero.cfd_wall import cfd_wall
    from aeroarma.case import load_case
    from aeroarma.structure.base import structural_model
    case = load_case("models/cantilever_wing_cfd")
    structure = structural_model(case["structure"]["model"]).build(case)
    wing = EulerSolver(build_mesh(case["geometry"]), SolverConfig(mach=case["flow"]["mach"]))
    phi, dnormal, length_scale = cfd_wall(structure, wing)
    return rows + free_stream_rows(wing, "cantilever half wing", (phi, dnormal), structure.coordinates, length_scale,
                                   folder)


def steady_rows(folder: Path) -> list[dict]:
    from aeroarma.cfd.steady import wall_forces
    rows, angle = [], math.radians(0.5)
    for name, case_dir, geometry in (("NACA 0012", "models/naca0012_m2", {}),
                                     ("biconvex 12%", "models/biconvex_m2", {"thickness": 0.12})):
        solver = converged(case_dir, 2.0, **geometry)
        base = wall_forces(solver)
        pitched = EulerSolver(solver.mesh, SolverConfig(mach=2.0, alpha_deg=0.5))
        if run(pitched, 4000, CflRamp(2, 200, 1.15), orders=12, floor=1e-13).stopped != "converged":
            raise RuntimeError(f"{name} at 0.5 deg did not converge")
        geometric = wall_forces(pitched)
        dynamic = 0.5 * 2.0**2  # rho U^2 / 2, chord 1
        for wall in ("transpiration", "moving"):
            dt, steps = 0.25, 120
            q = np.tile([0.0, angle], (steps, 1))
            with CoSimUnit(unit_of(solver, wall, dt, folder / f"steady_{wall}_{name[:4]}")) as unit:
                unit.initialize(rho=1.0)
                fa = run_driven(unit, q, np.zeros_like(q), dt)
            with CoSimUnit(unit_of(solver, wall, dt, folder / f"rest_{wall}_{name[:4]}")) as unit:
                unit.initialize(rho=1.0)
                rest = run_driven(unit, np.zeros((2, 2)), np.zeros((2, 2)), dt)[-1]
            drift = float(np.abs(fa[-1] - fa[-11]).max() / np.abs(fa[-1] - rest).max())
            d_lift, d_moment = -(fa[-1, 0] - rest[0]) / dynamic, (fa[-1, 1] - rest[1]) / dynamic
            ratio_lift = d_lift / (geometric.CL - base.CL)
            ratio_moment = d_moment / (geometric.CM - base.CM)
            rows.append(dict(section=name, wall=wall, dCL=d_lift, dCM=d_moment, dCL_geometry=geometric.CL - base.CL,
                             dCM_geometry=geometric.CM - base.CM, lift_ratio=ratio_lift, moment_ratio=ratio_moment,
                             last_change=drift))
            print(f"| {name} | {wall} | {geometric.CL - base.CL:.5f} | {d_lift:.5f} | {ratio_lift:.4f} | "
                  f"{geometric.CM - base.CM:.6f} | {d_moment:.6f} | {ratio_moment:.4f} | {drift:.1e} |", flush=True)
    return rows


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--quick", action="store_true", help="1%% and 12%% biconvex, Mach 2 only")
    parser.add_argument("--json", type=Path, help="write the rows to this file")
    args = parser.parse_args()
    results: dict[str, list] = {}
    with tempfile.TemporaryDirectory() as scratch:
        folder = Path(scratch)
        print("| section | mode | nodes | amplitude limit | max gauge pressure over 200 steps [rho a^2] |")
        print("|---|---|---|---|---|")
        results["free_stream"] = free_stream(folder)

        print("\n| section | wall | dCL geometry | dCL wall | ratio | dCM geometry | dCM wall | ratio | last 10 steps' change |")
        print("|---|---|---|---|---|---|---|---|---|")
        results["steady"] = steady_rows(folder)

        print("\n| section | Mach | wall | lift error | moment error | seconds per step |")
        print("|---|---|---|---|---|---|")
        results["pitch"] = []
        amplitude = math.radians(0.2)
        for thickness in ((0.01, 0.12) if args.quick else (0.01, 0.03, 0.12)):
            solver = converged("models/biconvex_m2", 2.0, thickness=thickness)
            theory = section_forces_first_order(2.0, 1.0, PIVOT, 2 * K * 2.0, 0.0, -1j * amplitude)
            for wall in ("transpiration", "moving"):
                found, seconds, _ = harmonic(solver, wall, 1, amplitude, 2.0, folder / f"b{thickness}")
                error = np.abs(found - theory) / np.abs(theory)
                results["pitch"].append(dict(thickness=thickness, wall=wall, lift_error=float(error[0]),
                                             moment_error=float(error[1]), seconds_per_step=seconds,
                                             harmonic=[[z.real, z.imag] for z in found]))
                print(f"| biconvex {thickness:.0%} | 2 | {wall} | {error[0]:.2%} | {error[1]:.2%} | {seconds:.3f} |",
                      flush=True)

        print("\n| section | Mach | driven | force | amplitude moving / transpiration | phase moving - transpiration [deg] |")
        print("|---|---|---|---|---|---|")
        results["walls"] = []
        for case_dir, mach in ([("models/naca0012_m2", 2.0)] if args.quick else
                               [("models/naca0012_m2", 2.0), ("models/naca0012_transonic", 0.5)]):
            solver = converged(case_dir, mach)
            for mode, amplitude in ((0, 0.002), (1, math.radians(0.2))):
                pair = {wall: harmonic(solver, wall, mode, amplitude, mach, folder / f"n{mach}")[0]
                        for wall in ("transpiration", "moving")}
                for force in range(2):
                    ratio = abs(pair["moving"][force]) / abs(pair["transpiration"][force])
                    phase = math.degrees(np.angle(pair["moving"][force] / pair["transpiration"][force]))
                    results["walls"].append(dict(mach=mach, driven=COORDINATES[mode][0], force=COORDINATES[force][0],
                                                 ratio=ratio, phase_deg=phase))
                    print(f"| NACA 0012 | {mach:g} | {COORDINATES[mode][0]} | fa_{COORDINATES[force][0]} | {ratio:.4f} | "
                          f"{phase:+.2f} |", flush=True)
    cost = {row["wall"]: row["seconds_per_step"] for row in results["pitch"] if row["thickness"] == 0.01}
    print(f"\ncost: a moving-mesh step {cost['moving'] / cost['transpiration']:.2f} x a transpiration step "
          f"(1% biconvex, same mesh and inner solver)")
    if args.json:
        args.json.write_text(json.dumps(results, indent=1))
    return 0


if __name__ == "__main__":
    try:
        sys.exit(main())
    except FmuError as e:
        print(f"moving_wall_check: {e}", file=sys.stderr)
        sys.exit(1)
