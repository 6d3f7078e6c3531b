"""Every case shipped in models/ passes its checks (`aeroarma check`): a case a user copies must
be valid as it is."""

from __future__ import annotations

from pathlib import Path

import pytest

from aeroarma.case import load_case, read_toml
from aeroarma.case import load_steady_case

MODELS = Path(__file__).parents[1] / "models"
CASES = sorted(p.parent.name for p in MODELS.glob("*/case.toml"))


def test_the_shipped_cases_are_found():
    assert {"typical_section", "typical_section_cfd", "agard445", "agard445_steady", "nastran_plate_2mode"} <= set(CASES)


@pytest.mark.parametrize("name", CASES)
def test_a_shipped_case_is_valid(name):
    path = MODELS / name / "case.toml"
    raw = read_toml(path)[1]  # with the sections of a case it extends
    steady = "geometry" in raw and "structure" not in raw
    case = load_steady_case(path) if steady else load_case(path)
    assert case.name == name
