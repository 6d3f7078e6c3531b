"""FMU state (rollback, serialization into a fresh instance), many instances, validation by fmpy."""

import ctypes
import re
import uuid

import numpy as np
import pytest
from fmpy import extract
from fmpy.validation import validate_fmu

from aeroarma.fmi.cosim import CoSimUnit, run_coupled
from aeroarma.structure.typical_section import TypicalSection
from conftest import random_arx, random_structure

N, DT = 3, 1e-3
# physical outputs of an aeroelastic.fmu of N = 3 coordinates: names, Y, units, descriptions
OUTPUTS = (["tip.deflection", "tip.twist"], np.array([[1.0, 0.5, 0.0], [0.0, 0.2, 1.0]]),
           {"tip.deflection": "m", "tip.twist": "rad"}, {"tip.deflection": "up", "tip.twist": "nose up"})


@pytest.fixture
def pair(build):
    M, C, K = random_structure(N, seed=7)
    return build.structure(M, C, K, DT, "foh"), build.arma(random_arx(N, 3, 3, seed=8), np.full(N, 0.3), 0.9, DT)


def get_state(unit):
    state = ctypes.c_void_p()
    unit.check(unit.dll.fmi2GetFMUstate(unit.component, ctypes.byref(state)), "fmi2GetFMUstate")
    return state


def serialize(unit, state) -> bytes:
    size = ctypes.c_size_t()
    unit.check(unit.dll.fmi2SerializedFMUstateSize(unit.component, state, ctypes.byref(size)), "size")
    buffer = (ctypes.c_char * size.value)()
    unit.check(unit.dll.fmi2SerializeFMUstate(unit.component, state, buffer, size), "serialize")
    return bytes(buffer)


def deserialize(unit, data: bytes):
    state = ctypes.c_void_p()
    buffer = (ctypes.c_char * len(data)).from_buffer_copy(data)
    unit.check(unit.dll.fmi2DeSerializeFMUstate(unit.component, buffer, len(data), ctypes.byref(state)), "deser")
    return state


def test_rollback_and_serialization_are_bitwise(pair):
    structure_fmu, arma_fmu = pair
    with CoSimUnit(structure_fmu) as s, CoSimUnit(arma_fmu) as a:
        s.initialize(q0=[0.01, 0.0, -0.01])
        a.initialize(rho=0.6)
        run_coupled(s, a, 150, DT, forcing=np.ones((5, N)))
        saved = get_state(s), get_state(a)
        first = run_coupled(s, a, 100, DT, start_time=150 * DT)
        for unit, state in zip((s, a), saved):
            unit.check(unit.dll.fmi2SetFMUstate(unit.component, state), "fmi2SetFMUstate")
        again = run_coupled(s, a, 100, DT, start_time=150 * DT)
        blobs = serialize(s, saved[0]), serialize(a, saved[1])
    assert np.array_equal(first.q, again.q) and np.array_equal(first.fa, again.fa)
    with CoSimUnit(structure_fmu, "fresh-s") as s, CoSimUnit(arma_fmu, "fresh-a") as a:
        s.initialize()  # a fresh instance with other initial values: the restored state must win
        a.initialize(rho=0.1)
        for unit, blob in zip((s, a), blobs):
            unit.check(unit.dll.fmi2SetFMUstate(unit.component, deserialize(unit, blob)), "fmi2SetFMUstate")
        restored = run_coupled(s, a, 100, DT, start_time=150 * DT)
        wrong = serialize(a, get_state(a))
        status = s.dll.fmi2DeSerializeFMUstate(s.component, wrong, len(wrong), ctypes.byref(ctypes.c_void_p()))
        assert status == 3 and "not a serialized state of unit 'structure'" in s.messages[-1][2]
    assert np.array_equal(first.q, restored.q) and np.array_equal(first.fa, restored.fa)


def test_many_instances_and_cycles_match_single_runs(pair):
    structure_fmu, arma_fmu = pair
    densities = np.linspace(0.2, 0.9, 8)

    def single(rho):
        with CoSimUnit(structure_fmu) as s, CoSimUnit(arma_fmu) as a:
            s.initialize(q0=[0.01, 0.02, 0.0])
            a.initialize(rho=rho)
            return run_coupled(s, a, 300, DT).q

    reference = [single(rho) for rho in densities]
    # eight pairs alive at once, stepped in interleaved chunks
    units = [(CoSimUnit(structure_fmu, f"s{i}"), CoSimUnit(arma_fmu, f"a{i}")) for i in range(8)]
    for (s, a), rho in zip(units, densities):
        s.initialize(q0=[0.01, 0.02, 0.0])
        a.initialize(rho=rho)
    chunks = [[run_coupled(s, a, 100, DT, start_time=c * 100 * DT).q for s, a in units] for c in range(3)]
    for i, (s, a) in enumerate(units):
        assert np.array_equal(np.vstack([chunk[i] for chunk in chunks]), reference[i])
        s.free()
        a.free()
    # 1000 instantiate / step / free cycles give the same answer every time
    directory = extract(str(arma_fmu), unzipdir=str(arma_fmu.parent / "extracted"))
    for cycle in range(1000):
        with CoSimUnit(directory, f"cycle{cycle}") as a:
            a.initialize(rho=0.5)
            a.set(q=[1.0, 2.0, 3.0])
            a.check(a.dll.fmi2DoStep(a.component, 0.0, DT, 1), "fmi2DoStep")
            value = a.get("fa[2]")
        if cycle == 0:
            first = value
        assert value == first


@pytest.mark.parametrize("kind", ["structure", "arma", "piston", "aeroelastic"])
def test_every_fmu_passes_fmpy_validate(build, kind):
    if kind == "structure":
        fmu = build.structure(*random_structure(3))
    elif kind == "arma":
        fmu = build.arma(random_arx(3, 2, 3))
    elif kind == "aeroelastic":
        fmu = build.aeroelastic(*random_structure(3), random_arx(3, 2, 3), outputs=OUTPUTS)
    else:
        fmu = build.piston(TypicalSection(0.5, -0.2, 0.4, 0.25, 10.0, 20.0, 80.0))
    assert validate_fmu(str(fmu)) == []


# ---- serialized states carry the unit's GUID and a checksum (issue 14) -----------------------------------

def _units(build, tmp_path):
    """structure (foh), arma, piston, controller and aeroelastic FMUs, by name."""
    from aeroarma.ase.controller import controller_fmu
    M, C, K = random_structure(N, seed=7)
    return {"structure": build.structure(M, C, K, DT, "foh"),
            "arma": build.arma(random_arx(N, 2, 3, seed=8), np.full(N, 0.3), 0.9, DT),
            "aeroelastic": build.aeroelastic(M, C, K, random_arx(N, 2, 3, seed=8), np.full(N, 0.3), 0.9, DT,
                                             outputs=OUTPUTS),
            "piston": build.piston(TypicalSection(0.5, -0.2, 0.4, 0.25, 10.0, 20.0, 80.0)),
            "controller": controller_fmu(0.5 * np.eye(2), np.ones((2, 3)), np.ones((1, 2)), np.ones((1, 3)), DT,
                                         tmp_path / "controller", "test")}


def _stepped_blob(unit) -> bytes:
    """The serialized state of `unit` after a few steps with non-zero inputs."""
    unit.initialize()
    inputs = [name for name, v in unit.variables.items() if v.causality == "input" and v.type == "Real"]
    for k in range(5):
        unit.set(**{name: 0.01 * (k + 1 + i) for i, name in enumerate(inputs)})
        unit.check(unit.dll.fmi2DoStep(unit.component, k * DT, DT, 1), "fmi2DoStep")
    state = get_state(unit)
    try:
        return serialize(unit, state)
    finally:
        unit.dll.fmi2FreeFMUstate(unit.component, ctypes.byref(state))


def _deserialize_status(unit, blob: bytes) -> tuple[int, str]:
    state = ctypes.c_void_p()
    buffer = (ctypes.c_char * len(blob)).from_buffer_copy(blob)
    status = unit.dll.fmi2DeSerializeFMUstate(unit.component, buffer, len(blob), ctypes.byref(state))
    if status == 0:
        unit.dll.fmi2FreeFMUstate(unit.component, ctypes.byref(state))
    return status, unit.messages[-1][2] if unit.messages else ""


@pytest.mark.parametrize("kind", ["structure", "arma", "piston", "controller", "aeroelastic"])
def test_every_single_byte_change_of_a_serialized_state_is_refused(build, tmp_path, kind):
    fmu = _units(build, tmp_path)[kind]
    with CoSimUnit(fmu) as u:
        good = _stepped_blob(u)
        assert _deserialize_status(u, good)[0] == 0
        accepted = []
        for position in range(len(good)):
            for mask in (0x01, 0x80, 0xFF):
                blob = bytearray(good)
                blob[position] ^= mask
                status, message = _deserialize_status(u, bytes(blob))
                if status != 3 or "checksum mismatch: the state was altered" not in message:
                    accepted.append((position, mask, status, message))
        # cut short or extended by a byte: refused too
        for blob in (good[:-1], good + b"\0", good[:100]):
            status, message = _deserialize_status(u, blob)
            assert status == 3 and ("checksum mismatch" in message or "too short" in message), message
        # the instance is not put in its error state by a refused blob: the good one still restores
        assert u.dll.fmi2SetFMUstate(u.component, deserialize(u, good)) == 0
    assert not accepted, f"{len(accepted)} of {3 * len(good)} byte changes not refused, e.g. {accepted[:3]}"


def test_checksum_mismatch_names_what_is_visibly_wrong(build, tmp_path):
    with CoSimUnit(_units(build, tmp_path)["arma"]) as u:
        good = _stepped_blob(u)
        q1 = 80 + 8 * u.vr("q[1]")
        blob = good[:q1] + np.array([np.inf]).tobytes() + good[q1 + 8:]
        status, message = _deserialize_status(u, blob)
        assert status == 3 and message == ("fmi2DeSerializeFMUstate: checksum mismatch: the state was altered or "
                                           "truncated (corrupt state: 'q[1]' = inf)")


def test_states_of_another_unit_or_build_are_refused(build, tmp_path):
    units = _units(build, tmp_path)
    with CoSimUnit(units["structure"]) as s, CoSimUnit(units["arma"]) as a:
        structure_blob, arma_blob = _stepped_blob(s), _stepped_blob(a)
        # serialized: another unit
        status, message = _deserialize_status(s, arma_blob)
        assert status == 3 and message == (
            f"fmi2DeSerializeFMUstate: not a serialized state of unit 'structure' {s.model.guid}: "
            f"the serialized state is from unit 'arma' {a.model.guid}")
        # in memory: a state of an instance of another unit is refused (set, serialize, free)
        foreign = get_state(a)
        for function, call in (("fmi2SetFMUstate", lambda: s.dll.fmi2SetFMUstate(s.component, foreign)),
                               ("fmi2SerializedFMUstateSize", lambda: s.dll.fmi2SerializedFMUstateSize(
                                   s.component, foreign, ctypes.byref(ctypes.c_size_t()))),
                               ("fmi2FreeFMUstate", lambda: s.dll.fmi2FreeFMUstate(s.component, ctypes.byref(foreign)))):
            assert call() == 3
            assert s.messages[-1][2] == (f"{function}: the FMU state is from unit 'arma' {a.model.guid}, not from "
                                         f"this unit 'structure' {s.model.guid}")
        assert foreign.value  # not freed by the other unit
        a.check(a.dll.fmi2FreeFMUstate(a.component, ctypes.byref(foreign)), "fmi2FreeFMUstate")
        # a state from another instance of the same unit is fine
        with CoSimUnit(units["structure"], "other") as other:
            other.initialize()
            state = get_state(other)
            s.check(s.dll.fmi2SetFMUstate(s.component, state), "fmi2SetFMUstate")
            other.check(other.dll.fmi2FreeFMUstate(other.component, ctypes.byref(state)), "free")
    # another build of the same unit for another case (here: another model name, so another GUID)
    M, C, K = random_structure(N, seed=7)
    from aeroarma.structure.base import modal_coordinates
    from aeroarma.structure.fmu import structure_fmu
    renamed = structure_fmu(M, C, K, DT, "foh", modal_coordinates(N), tmp_path / "renamed", "another name")
    with CoSimUnit(units["structure"]) as s, CoSimUnit(renamed) as r:
        assert r.model.guid != s.model.guid
        status, message = _deserialize_status(r, structure_blob)
        assert status == 3 and message == (
            f"fmi2DeSerializeFMUstate: the serialized state is from unit 'structure' {s.model.guid}, not from this "
            f"build of it {r.model.guid} (another case, or another build of the unit)")


def test_guid_hashes_the_model_description(build, tmp_path):
    """The same case builds the same GUID; a renamed copy (another modelName) or another description,
    unit or step gets another."""
    from fmpy import read_model_description
    from aeroarma.structure.base import modal_coordinates
    from aeroarma.structure.fmu import structure_fmu
    M, C, K = random_structure(2)

    def guid(name, out, dt=DT, coordinates=modal_coordinates(2)):
        return read_model_description(str(structure_fmu(M, C, K, dt, "zoh", coordinates, tmp_path / out,
                                                        name))).guid

    first = guid("case", "a")
    from aeroarma import __version__
    assert read_model_description(str(tmp_path / "a" / "structure.fmu")).version == __version__  # the model's version
    parsed = uuid.UUID(first)  # RFC 4122's form: a name-based (SHA-1) UUID of the content hash
    assert parsed.variant == uuid.RFC_4122 and parsed.version == 5 and first == "{" + str(parsed) + "}"
    assert guid("case", "b") == first                       # same inputs: same GUID (the date is not hashed)
    assert guid("copy of case", "c") != first               # renamed copy
    other = tuple((label + "'", *rest) for label, *rest in modal_coordinates(2))
    assert guid("case", "d", coordinates=other) != first    # other descriptions
    assert guid("case", "e", dt=2e-3) != first              # another DefaultExperiment step, same data


def test_every_real_variable_has_a_unit(build, tmp_path):
    from fmpy import read_model_description
    from aeroarma.fmi.null import null_fmu
    from aeroarma.structure.actuators import Actuators
    from aeroarma.structure.base import modal_coordinates
    from aeroarma.structure.fmu import structure_fmu
    from aeroarma.ase.controller import controller_fmu
    actuators = Actuators(2, 50.0, 0.7, 0.26, 3.5)
    fmus = dict(_units(build, tmp_path))
    fmus["structure_flap"] = structure_fmu(*actuators.augment(*random_structure(2)), DT, "foh", modal_coordinates(3),
                                           tmp_path / "flap", "test", actuators)
    fmus["null_structure"] = null_fmu(2, "structure", tmp_path / "ns")
    fmus["null_aero"] = null_fmu(2, "aero", tmp_path / "na")
    labelled = controller_fmu(0.5 * np.eye(2), np.ones((2, 2)), np.ones((1, 2)), np.ones((1, 2)), DT,
                              tmp_path / "labelled", "test", measured=[("h", "m"), ("alpha", "rad")],
                              commanded=[("commanded beta", "rad")])
    for name, fmu in {**fmus, "controller_labelled": labelled}.items():
        model = read_model_description(str(fmu))
        missing = [v.name for v in model.modelVariables if v.type == "Real" and not v.unit]
        assert not missing, f"{name}: {missing} have no unit"
        assert validate_fmu(str(fmu)) == [], name
    variables = {v.name: v for v in read_model_description(str(labelled)).modelVariables}
    assert (variables["y[2]"].unit, variables["y[2]"].description) == ("rad", "measurement 2: alpha")
    assert (variables["u[1]"].unit, variables["u[1]"].description) == ("rad", "command 1: commanded beta")
    plain = {v.name: v for v in read_model_description(str(fmus["controller"])).modelVariables}
    assert plain["y[1]"].unit == "1" and "the unit the law was designed for" in plain["y[1]"].description


def test_a_state_holding_a_failure_is_not_serialized(build, tmp_path):
    """A state taken in the error state may hold the non-finite values that failed: it can be set back in
    memory (a faithful copy: its values are still refused by fmi2GetReal) but not serialized, since a
    serialized state must restore."""
    with CoSimUnit(_units(build, tmp_path)["arma"]) as u:
        u.initialize()
        u.set(q=[1e308] * N)
        vr, value = (ctypes.c_uint32 * 1)(u.vr("fa[1]")), (ctypes.c_double * 1)()
        assert u.dll.fmi2GetReal(u.component, vr, 1, value) == 3
        state = get_state(u)
        size = ctypes.c_size_t()
        u.check(u.dll.fmi2SerializedFMUstateSize(u.component, state, ctypes.byref(size)), "size")
        buffer = (ctypes.c_char * size.value)()
        assert u.dll.fmi2SerializeFMUstate(u.component, state, buffer, size) == 3
        assert re.search(r"^fmi2SerializeFMUstate: not serialized, it could not be restored: corrupt state: "
                         r"'fa\[\d\]' = -?(nan|inf) \(the state was taken in state 'error'\)$", u.messages[-1][2])
        u.check(u.dll.fmi2SetFMUstate(u.component, state), "fmi2SetFMUstate")
        assert u.dll.fmi2GetReal(u.component, vr, 1, value) == 3
        u.check(u.dll.fmi2FreeFMUstate(u.component, ctypes.byref(state)), "free")
