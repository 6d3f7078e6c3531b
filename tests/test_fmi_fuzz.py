"""The FMI call fuzzer's fast part (tests/fmi_fuzzing.py; the long campaign is bench/fmi_fuzz.py): random
call sequences over every unit, with NaN, inf, 1e308 and denormal values, odd step sizes and
communication points, FMU states with flipped bytes and states of another unit. No crash, no fmi2OK
with a non-finite value, every refusal logged. Derandomized, so every run draws the same sequences."""

from __future__ import annotations

import zipfile
from pathlib import Path

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings

from aeroarma.aero.arma import arma_fmu
from aeroarma.aero.piston import piston_fmu
from aeroarma.aeroelastic.export import aeroelastic_fmu
from aeroarma.ase.controller import controller_fmu
from aeroarma.fmi.cosim import CoSimUnit
from aeroarma.structure.actuators import Actuators
from aeroarma.structure.base import modal_coordinates
from aeroarma.structure.fmu import structure_fmu
from aeroarma.structure.typical_section import COORDINATES, TypicalSection
from conftest import random_arx, random_structure
from fmi_fuzzing import Target, sequences

UNITS = ("structure", "structure_flap", "arma", "piston", "controller", "aeroelastic", "aeroelastic_flap")
EXAMPLES = 150  # per unit: the suite's share (about 5 s); bench/fmi_fuzz.py runs many more


def build_units(out: Path) -> dict[str, Path]:
    """The fuzzed units, extracted: each FMU the package builds, small (N = 2 or 3)."""
    actuators = Actuators(2, 50.0, 0.7, 0.26, 3.5)
    M, C, K = random_structure(2)
    Mf, Cf, Kf = actuators.augment(M, C, K)
    section = TypicalSection(0.5, -0.2, 0.4, 0.25, 10.0, 20.0, 80.0)
    fmus = {
        "structure": structure_fmu(M, C, K, 1e-3, "foh", modal_coordinates(2), out / "structure", "fuzz"),
        "structure_flap": structure_fmu(Mf, Cf, Kf, 1e-3, "zoh", modal_coordinates(3), out / "structure_flap",
                                        "fuzz", actuators),
        "arma": arma_fmu(random_arx(2, 2, 3), np.array([0.1, -0.2]), 0.9, 1e-3, modal_coordinates(2), out / "arma",
                         "fuzz"),
        "piston": piston_fmu(section.surface_points(4), 2, 2.0, 340.29, 0.9, 1e-3, COORDINATES, out / "piston",
                             "fuzz"),
        "controller": controller_fmu(0.5 * np.eye(2), np.ones((2, 3)), np.ones((1, 2)), np.ones((1, 3)), 1e-3,
                                     out / "controller", "fuzz", E=np.ones((2, 1))),
        "aeroelastic": aeroelastic_fmu(M, C, K, 1e-3, "foh", modal_coordinates(2), random_arx(2, 2, 3),
                                       np.array([0.1, -0.2]), 0.9, out / "aeroelastic", "fuzz",
                                       outputs=(["p.y"], np.array([[1.0, -0.5]]), {"p.y": "m"}, {})),
        "aeroelastic_flap": aeroelastic_fmu(Mf, Cf, Kf, 1e-3, "zoh", modal_coordinates(3), random_arx(3, 1, 2),
                                            np.zeros(3), 0.9, out / "aeroelastic_flap", "fuzz", actuators),
    }
    folders = {}
    for name, fmu in fmus.items():
        folders[name] = out / f"{name}.extracted"
        zipfile.ZipFile(fmu).extractall(folders[name])
    return folders


@pytest.fixture(scope="module")
def targets(tmp_path_factory):
    folders = build_units(tmp_path_factory.mktemp("fuzz"))
    # each unit's foreign state comes from another unit: arma's from structure, the others' from arma
    foreign = {name: CoSimUnit(folders[name], f"foreign-{name}").initialize() for name in ("arma", "structure")}
    made = {name: Target(folder, foreign["structure" if name == "arma" else "arma"]) for name, folder in folders.items()}
    yield made
    for target in made.values():
        target.close()
    for unit in foreign.values():
        unit.free()


@pytest.mark.parametrize("name", UNITS)
def test_random_call_sequences(targets, name):
    target = targets[name]

    @settings(max_examples=EXAMPLES, derandomize=True, database=None, deadline=None,
              suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large])
    @given(sequences())
    def run(ops):
        target.run(ops)

    run()


def test_the_fuzzer_finds_what_it_checks(targets):
    """The harness is not vacuous: it sees the refusals of the reported cases."""
    target = targets["piston"]
    stats = target.run([("setup", 0.0, False), ("enter",), ("exit",), ("roundtrip", 0, 5, 1), ("roundtrip", 1, 0, 0),
                        ("foreign",), ("steps", 3), ("set", 0, 1e308), ("set", 2, 1e308), ("get",)])
    # the flipped state, the foreign states (in memory, serialized), fa[1] and fa[2] of q = qdot = 1e308
    assert stats.refused >= 5 and stats.flipped_states == 1 and stats.steps == 3 and stats.failures == 0
