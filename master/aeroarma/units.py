"""The FMUs of a case: what each unit's data file holds and how its variables are labelled."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from .actuators import Actuators
from .arx import ArxModel
from .fmu_build import FmuSpec, build_fmu

HOLD_CODES = {"zoh": 1, "foh": 2}


def _labels(coordinates, fields):
    """units and descriptions of name[i] for each (name, column of a coordinate tuple) in fields."""
    units, text = {}, {}
    for i, (label, q_unit, qdot_unit, f_unit, description) in enumerate(coordinates, start=1):
        per_field = {"q": (q_unit, f"{label}: {description}"), "qdot": (qdot_unit, f"rate of {label}"),
                     "q0": (q_unit, f"initial {label}"), "qdot0": (qdot_unit, f"initial rate of {label}"),
                     "f": (f_unit, f"total generalized force on {label} (aerodynamic + external)"),
                     "fa": (f_unit, f"generalized aerodynamic force on {label}")}
        for name in fields:
            units[f"{name}[{i}]"], text[f"{name}[{i}]"] = per_field[name]
    return units, text


def structure_fmu(M, C, K, dt: float, hold: str, coordinates, out_dir: Path, model_name: str,
                  actuators: "Actuators | None" = None) -> Path:
    """structure.fmu of M q'' + C q' + K q = P f + Bc delta_cmd (P = I and no command without actuators)."""
    n = len(M)
    units, text = _labels(coordinates, ("f", "q", "qdot", "q0", "qdot0"))
    text["hold"] = "how the force varies over a step: zoh (constant) or foh (extrapolated line)"
    records = dict(N=n, M=M, C=C, K=K, hold=HOLD_CODES[hold])
    if actuators is None:
        records.update(nc=0, force_input=np.eye(n))
    else:
        records.update(nc=actuators.count, force_input=actuators.force_input, command_input=actuators.command_input,
                       commanded=actuators.commanded + 1, stroke=actuators.stroke, rate_limit=actuators.rate_limit)
        for j in range(actuators.count):
            name = coordinates[actuators.commanded[j]][0]
            units[f"delta_cmd[{j + 1}]"] = coordinates[actuators.commanded[j]][1]
            text[f"delta_cmd[{j + 1}]"] = f"commanded {name} (clipped to the stroke {actuators.stroke[j]:g})"
        text["stroke_limit_steps"] = "steps on which a command or a position was clipped to an actuator's stroke"
        text["rate_limit_steps"] = "steps on which an actuator's rate was clipped to its limit"
    spec = FmuSpec("structure", records, dt, f"{model_name} structure",
                   "Modal structure M q'' + C q' + K q = P f + Bc delta_cmd, exact discrete state space",
                   units, text)
    return build_fmu(spec, out_dir)


def piston_fmu(surface: dict, n: int, mach: float, speed_of_sound: float, rho: float, dt: float,
               coordinates, out_dir: Path, model_name: str) -> Path:
    units, text = _labels(coordinates, ("q", "qdot", "fa"))
    units.update(rho="kg/m3", a_inf="m/s")
    text.update(rho="free-stream density", mach="free-stream Mach number", a_inf="free-stream speed of sound")
    records = dict(N=n, points=len(surface["area"]), area=surface["area"], normal=surface["normal"],
                   phi=surface["phi"], dnormal=surface["dnormal"], flow_direction=[1.0, 0.0, 0.0], mach=mach,
                   a_inf=speed_of_sound, rho=rho)
    spec = FmuSpec("piston", records, dt, f"{model_name} piston theory",
                   "First-order piston theory on the wetted surface", units, text)
    return build_fmu(spec, out_dir)


def arma_fmu(model: ArxModel, f0, rho_hat: float, dt: float, coordinates, out_dir: Path, model_name: str) -> Path:
    units, text = _labels(coordinates, ("q", "qdot", "fa"))
    units["rho"] = "kg/m3"
    text["rho"] = "free-stream density (the forces scale with it)"
    records = dict(N=model.n_out, na=model.na, nb=model.nb, A=np.asarray(model.A).ravel(),
                   B=np.asarray(model.B).ravel(), f0=np.asarray(f0, float), rho_hat=rho_hat, dt=dt)
    spec = FmuSpec("arma", records, dt, f"{model_name} ARMA surrogate",
                   f"ARX surrogate (na={model.na}, nb={model.nb}) identified at rho = {rho_hat:g} kg/m^3",
                   units, text, variable_step=False)
    return build_fmu(spec, out_dir)


def modal_coordinates(n: int):
    """Labels of n mass-normalized modal coordinates (q in kg^0.5 m)."""
    return tuple((f"mode {i}", "kg0.5.m", "kg0.5.m/s", "kg0.5.m/s2", f"generalized coordinate of mode {i}")
                 for i in range(1, n + 1))


def null_fmu(n: int, role: str, out_dir: Path) -> Path:
    """A unit that does no work with the structure's ("structure") or an aero unit's ("aero") variables."""
    spec = FmuSpec("null", dict(N=n, role={"structure": 0, "aero": 1}[role]), 1e-3, f"null {role}",
                   "does no work: the floor of the master-overhead benchmark")
    return build_fmu(spec, out_dir)


def controller_fmu(A, B, C, D, dt: float, out_dir: Path, model_name: str, E=None) -> Path:
    """A discrete linear controller x+ = A x + B y + E u, u = C x + D y (generic: any law the master
    designs; u in the update is the command issued, zero while off; E = 0 by default)."""
    A, B, C, D = (np.atleast_2d(np.asarray(m, float)) for m in (A, B, C, D))
    nx, ny, nu = A.shape[0], D.shape[1], D.shape[0]
    E = np.zeros((nx, nu)) if E is None else np.asarray(E, float)
    records = dict(nx=nx, ny=ny, nu=nu, dt=dt, A=A.ravel(), B=B.reshape(nx, ny).ravel(), C=C.reshape(nu, nx).ravel(),
                   D=D.ravel(), E=E.reshape(nx, nu).ravel())
    spec = FmuSpec("controller", records, dt, f"{model_name} controller",
                   f"Discrete linear controller ({nx} states, {ny} measurements, {nu} commands)",
                   {"switch_on_time": "s"}, {"enable": "1: the law acts, 0: the command is 0",
                                             "switch_on_time": "the command is 0 before this time"},
                   variable_step=False)
    return build_fmu(spec, out_dir)  # switch_on_time is a parameter: set it at initialization


FLUX_CODES, GRADIENT_CODES = {"roe": 0, "hllc": 1}, {"least_squares": 0, "green_gauss": 1}


def cfd_fmu(solver, phi, dnormal, *, rho: float, speed_of_sound: float, length_scale: float, dt: float,
            inner, coordinates, out_dir: Path, model_name: str, renormalize: bool = False) -> Path:
    """cfd.fmu of a converged solver (its mesh, numerics, state and frozen limiter are the unit's
    data), with the wall's modal shapes per boundary entry: phi in metres per unit q and dnormal per
    unit q, shape (entries, N, dim); length_scale is the metres of one mesh length."""
    from .cfd import KINDS
    mesh, config = solver.mesh, solver.config
    n = phi.shape[1]
    names = sorted(mesh.tags, key=mesh.tags.get)
    units, text = _labels(coordinates, ("q", "qdot", "fa"))
    units.update(rho="kg/m3", a_inf="m/s", length_scale="m", step_size="s")
    text.update(rho="free-stream density (the forces scale with it)", a_inf="free-stream speed of sound",
                length_scale="metres of one mesh length", step_size="the physical time step (the only one accepted)",
                inner_cfl="pseudo-time CFL of the inner iterations",
                inner_tolerance="an inner iteration stops when the unsteady residual has fallen by this factor",
                inner_max_iterations="the cap on inner iterations per step",
                renormalize_normals="1: the turned wall normals keep their length (large deflections)",
                inner_iterations="inner iterations of the last step",
                inner_residual_drop="last over first unsteady residual of the last step")
    records = dict(
        dim=mesh.dim, nodes=len(mesh.points), elements=len(mesh.elements), faces=len(mesh.faces), tags=len(names),
        flux=FLUX_CODES[config.flux], gradient=GRADIENT_CODES[config.gradient], order=config.order,
        sweeps=config.sweeps, sweep_blocks=config.sweep_blocks, points=mesh.points, element_nodes=mesh.elements,
        face_nodes=mesh.faces, face_tags=mesh.face_tags, kinds=[KINDS[mesh.kinds[name]] for name in names],
        steady_state=solver.state, limiter=solver.limiter,
        flow=[config.mach, config.alpha_deg, config.gamma, config.entropy_fix, config.venkatakrishnan_k],
        N=n, boundary_entries=len(solver.boundary.node), phi=phi, dnormal=dnormal,
        rho=rho, a_inf=speed_of_sound, length_scale=length_scale, step_size=dt, inner_cfl=inner.cfl,
        inner_tolerance=inner.tolerance, inner_max_iterations=inner.max_iterations, renormalize=int(renormalize))
    spec = FmuSpec("cfd", records, dt, f"{model_name} Euler CFD",
                   f"Unsteady Euler (dual time stepping, transpiration wall) on {len(mesh.points)} nodes, "
                   f"Mach {config.mach:g}", units, text, variable_step=False)
    return build_fmu(spec, out_dir)
