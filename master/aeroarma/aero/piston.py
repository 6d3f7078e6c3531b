"""piston.fmu: first-order piston theory on the structure's wetted surface (fmus/piston).

Cheap, linear, and exact by construction against the structure's closed-form reference
(ModalStructure.exact_aero): the reference aerodynamics of the tests and quick looks, and the
comparison every run computes.
"""

from __future__ import annotations

from pathlib import Path

from ..errors import CaseError
from ..fmi.build import FmuSpec, build_fmu, coordinate_labels
from .base import AeroUnit, register_aero_unit

__all__ = ["piston_fmu", "PISTON"]


def piston_fmu(surface: dict, n: int, mach: float, speed_of_sound: float, rho: float, dt: float,
               coordinates, out_dir: Path, model_name: str) -> Path:
    """piston.fmu for a wetted surface (area, normal, phi, dnormal per point, DESIGN.md's normal
    velocity) at a free stream (Mach, a_inf [m/s]) and density rho [kg/m^3], with step dt [s], in out_dir."""
    units, text = coordinate_labels(coordinates, ("q", "qdot", "fa"))
    units.update(rho="kg/m3", a_inf="m/s", mach="1")
    text.update(rho="free-stream density", mach="free-stream Mach number", a_inf="free-stream speed of sound")
    records = dict(N=n, points=len(surface["area"]), area=surface["area"], normal=surface["normal"],
                   phi=surface["phi"], dnormal=surface["dnormal"], flow_direction=[1.0, 0.0, 0.0], mach=mach,
                   a_inf=speed_of_sound, rho=rho)
    spec = FmuSpec("piston", records, dt, f"{model_name} piston theory",
                   "First-order piston theory on the wetted surface", units, text)
    return build_fmu(spec, out_dir)


def case_piston_fmu(model, out_dir: Path) -> Path:
    """piston.fmu of a case's model, at its training density, in out_dir/fmus."""
    flow = model.case["flow"]
    return piston_fmu(model.structure.piston_surface(), model.n, flow["mach"], flow["speed_of_sound"],
                      flow["training_density"], model.dt, model.coordinates, Path(out_dir) / "fmus", model.case.name)


def check_case(sections: dict, source: str, structure_kind) -> None:
    """Piston theory is a supersonic theory: the pressure follows the local normal velocity only
    where disturbances cannot travel upstream, M > 1 (piston.fmu declares Mach >= 1 and refuses
    less). Every Mach number of the case is checked, those of a [boundary] too."""
    machs = [("[flow] mach", sections["flow"]["mach"])]
    if sections.get("boundary") is not None:
        machs += [("[boundary] mach", m) for m in sections["boundary"]["mach"]]
    for key, mach in machs:
        if not mach > 1.0:
            raise CaseError(f"{source}: {key} = {mach:g} with [aerodynamics] unit = \"piston\": piston theory needs a "
                            "supersonic flow, M > 1 (about 1.2 or more to be accurate); below, use unit = \"cfd\"")


PISTON = register_aero_unit(AeroUnit("piston", case_piston_fmu, check=check_case, closed_form=True,
                                     description="first-order piston theory on the wetted surface"))
