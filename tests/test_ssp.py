"""aeroelastic.ssp (issue 17): an SSP 1.0 package valid against the standard's schemas
(tests/ssp_schema/), loaded and run by libcosim (CosimExecution.from_ssp_file), where its default
fixed-step algorithm steps the two units in the Jacobi order: the run equals
run_coupled(order="jacobi") sample for sample, and shows the one-step lag that makes the loop grow
far below the flutter density where the project's order decays."""

from __future__ import annotations

import zipfile
from pathlib import Path

import numpy as np
import pytest
from lxml import etree

from aeroarma.aeroelastic.export import SSP_NAME
from aeroarma.fmi.cosim import CoSimUnit, run_coupled
from aeroarma.fmi.ssp import SSD_NAME
from masters import STEPS, record, samples, variables

from libcosimpy.CosimExecution import CosimExecution
from libcosimpy.CosimLogging import CosimLogLevel, log_output_level
from libcosimpy.CosimObserver import CosimObserver

SCHEMAS = Path(__file__).parent / "ssp_schema"
NS = {"ssd": "http://ssp-standard.org/SSP1/SystemStructureDescription",
      "ssv": "http://ssp-standard.org/SSP1/SystemStructureParameterValues"}


@pytest.fixture(scope="module")
def schemas():
    """The normative SSP 1.0 XML schemas of the .ssd and of an .ssv."""
    return {kind: etree.XMLSchema(etree.parse(str(SCHEMAS / f"SystemStructure{name}.xsd")))
            for kind, name in (("ssd", "Description"), ("ssv", "ParameterValues"))}


def ssp_of(model) -> Path:
    """A run's aeroelastic.ssp: beside the fmus/ folder."""
    return model.fmus["structure"].parent.parent / SSP_NAME


def contents(ssp: Path) -> dict[str, bytes]:
    with zipfile.ZipFile(ssp) as archive:
        return {name: archive.read(name) for name in archive.namelist()}


def assert_valid(schema, document: bytes, name: str) -> etree._Element:
    root = etree.fromstring(document)
    assert schema.validate(root), f"{name}: {schema.error_log}"
    return root


@pytest.mark.parametrize("which", ["flutter", "ase"])
def test_the_ssp_is_valid_ssp_1_0_and_wires_the_units(schemas, default_case, flap_case, which):
    model = default_case["foh"] if which == "flutter" else flap_case.model
    files = contents(ssp_of(model))
    units = ["structure", "arma"] + (["controller"] if which == "ase" else [])
    assert sorted(files) == sorted([SSD_NAME] + [f"resources/{u}.fmu" for u in units] +
                                   [f"resources/{u}.ssv" for u in units])
    for unit in units:  # the run's own FMUs
        assert files[f"resources/{unit}.fmu"] == model.fmus[unit].read_bytes()
    ssd = assert_valid(schemas["ssd"], files[SSD_NAME], SSD_NAME)
    parameters = {}
    for unit in units:
        ssv = assert_valid(schemas["ssv"], files[f"resources/{unit}.ssv"], unit)
        parameters.update({(unit, p.get("name")): float(p[0].get("value"))
                           for p in ssv.iterfind("ssv:Parameters/ssv:Parameter", NS)})
    n = model.n
    assert parameters[("arma", "rho")] == model.case["flow"]["training_density"]
    assert all(parameters[("structure", f"{name}[{i + 1}]")] == 0.0 for name in ("q0", "qdot0") for i in range(n))
    wires = {(c.get("startElement"), c.get("startConnector"), c.get("endElement"), c.get("endConnector"))
             for c in ssd.iterfind("ssd:System/ssd:Connections/ssd:Connection", NS)}
    expected = {("structure", f"{name}[{i + 1}]", "arma", f"{name}[{i + 1}]")
                for name in ("q", "qdot") for i in range(n)}
    expected |= {("arma", f"fa[{i + 1}]", "structure", f"f[{i + 1}]") for i in range(n)}
    if which == "ase":
        assert parameters[("controller", "switch_on_time")] == model.case["control"]["switch_on_time"]
        measured = [f"{name}[{i + 1}]" for name in ("q", "qdot") for i in range(n)]  # [control] measurements q_qdot
        expected |= {("structure", name, "controller", f"y[{k + 1}]") for k, name in enumerate(measured)}
        expected |= {("controller", "u[1]", "structure", "delta_cmd[1]")}
    assert wires == expected
    # the schema check is live: an .ssd without its required version is refused
    del ssd.attrib["version"]
    assert not schemas["ssd"].validate(ssd)


def ssp_run(ssp: Path, rho: float | None, qdot0, units=("structure", "arma")) -> tuple[dict, float]:
    """The SSP in libcosim for STEPS steps from the structure's initial rate qdot0 (rho: arma's, or the
    .ssv's if None): each unit's observed q (or fa) samples, and the density arma ran at."""
    log_output_level(CosimLogLevel.ERROR)
    execution = CosimExecution.from_ssp_file(str(ssp))
    index = {s.name.decode(): s.index for s in execution.slave_infos()}
    assert sorted(index) == sorted(units)
    s, a = index["structure"], index["arma"]
    vr = {unit: variables(execution, index[unit]) for unit in units}
    if rho is not None:
        assert execution.real_initial_value(a, vr["arma"]["rho"], rho)
    for i, value in enumerate(qdot0):
        assert execution.real_initial_value(s, vr["structure"][f"qdot0[{i + 1}]"], value)
    n = len(qdot0)
    q_names, fa_names = [f"q[{i + 1}]" for i in range(n)], [f"fa[{i + 1}]" for i in range(n)]
    observers = (record(execution, s, vr["structure"], q_names), record(execution, a, vr["arma"], fa_names))
    last = CosimObserver.create_last_value()
    execution.add_observer(last)
    assert execution.step(STEPS)
    return ({"q": samples(observers[0], s, vr["structure"], q_names),
             "fa": samples(observers[1], a, vr["arma"], fa_names)}, last.last_real_values(a, [vr["arma"]["rho"]])[0])


def project_run(model, rho: float, qdot0, order: str, controller=None):
    with CoSimUnit(model.fmus["structure"]) as s, CoSimUnit(model.fmus["arma"]) as a:
        s.initialize(qdot0=qdot0)
        a.initialize(rho=rho)
        if controller is None:
            return run_coupled(s, a, STEPS, model.dt, order=order)
        with CoSimUnit(controller) as c:
            c.initialize(switch_on_time=model.case["control"]["switch_on_time"])
            return run_coupled(s, a, STEPS, model.dt, order=order, controller=c,
                               measurements=model.case["control"]["measurements"])


def test_the_two_unit_ssp_in_libcosim_is_the_jacobi_master_and_shows_the_lag(default_case):
    model = default_case["foh"]
    qdot0 = [0.01, 0.05]  # the default case's impulse [1, 1] would need an input: an initial rate instead
    rho = 0.7             # stable: the flutter density is 0.82
    theirs, used = ssp_run(ssp_of(model), rho, qdot0)
    assert used == rho
    jacobi = project_run(model, rho, qdot0, "jacobi")
    exact = project_run(model, rho, qdot0, "gauss-seidel")
    error = max(np.abs(theirs[k] - getattr(jacobi, k)).max() / np.abs(getattr(jacobi, k)).max() for k in ("q", "fa"))
    assert error < 1e-9
    tail = slice(STEPS - 200, STEPS)  # the last 0.2 s of 2 s
    grown, decayed = np.abs(theirs["q"][tail]).max(), np.abs(exact.q[tail]).max()
    start = np.abs(exact.q[:200]).max()
    print(f"SSP in libcosim vs run_coupled(order='jacobi'): {error:.3g}; max |q| over the last 0.2 s at rho = "
          f"{rho}: libcosim {grown:.3g}, the project's order {decayed:.3g} (first 0.2 s: {start:.3g})")
    assert decayed < start and grown > 1e3 * start  # the exact loop decays, the lagged one grows
    # without an override the .ssv's density is the one used
    assert ssp_run(ssp_of(model), None, qdot0)[1] == model.case["flow"]["training_density"]


def test_the_ssp_with_the_controller_in_libcosim_is_the_jacobi_master(flap_case):
    model = flap_case.model
    qdot0 = [0.0, 0.01, 0.0]
    rho = 1.1 * flap_case.open_loop["arma"].density  # unstable without the law, which switches on at 1 s
    theirs, _ = ssp_run(ssp_of(model), rho, qdot0, ("structure", "arma", "controller"))
    jacobi = project_run(model, rho, qdot0, "jacobi", model.fmus["controller"])
    error = np.abs(theirs["q"] - jacobi.q).max() / np.abs(jacobi.q).max()
    print(f"SSP with controller.fmu in libcosim vs run_coupled(order='jacobi', controller=...): {error:.3g}")
    assert np.abs(jacobi.u).max() > 0 and error < 1e-9, error
