"""FMU state (rollback, serialization into a fresh instance), many instances, validation by fmpy."""

import ctypes

import numpy as np
import pytest
from fmpy import extract
from fmpy.validation import validate_fmu

from aeroarma.fmi.cosim import CoSimUnit, run_coupled
from aeroarma.structure.typical_section import TypicalSection
from conftest import random_arx, random_structure

N, DT = 3, 1e-3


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


@pytest.mark.parametrize("kind", ["structure", "arma", "piston"])
def test_every_fmu_passes_fmpy_validate(build, kind):
    if kind == "structure":
        fmu = build.structure(*random_structure(3))
    elif kind == "arma":
        fmu = build.arma(random_arx(3, 2, 3))
    else:
        fmu = build.piston(TypicalSection(0.5, -0.2, 0.4, 0.25, 10.0, 20.0, 80.0))
    assert validate_fmu(str(fmu)) == []
