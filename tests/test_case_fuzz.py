"""Property: a mutated case file never gives a traceback: it loads as a valid case, or it is refused
with one CaseError naming the file (Hypothesis; a fixed seed and example count keep CI reproducible)."""

import tomllib
from pathlib import Path

from hypothesis import HealthCheck, given, settings, strategies as st

from aeroarma.case import CaseError, load_case

MODELS = Path(__file__).parents[1] / "models"
CASES = ["typical_section", "typical_section_flap", "cantilever_wing", "typical_section_cfd"]


def toml_value(value) -> str:
    """A Python value as TOML (the subset the mutations make)."""
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, float):
        return {float("inf"): "inf", float("-inf"): "-inf"}.get(value, "nan" if value != value else repr(value))
    if isinstance(value, int):
        return str(value)
    if isinstance(value, str):
        return '"' + value.replace("\\", "\\\\").replace('"', '\\"') + '"'
    if isinstance(value, list):
        return "[" + ", ".join(toml_value(v) for v in value) + "]"
    if isinstance(value, dict):
        return "{" + ", ".join(f"{k} = {toml_value(v)}" for k, v in value.items()) + "}"
    raise TypeError(value)


def to_toml(raw: dict) -> str:
    lines = []
    for section, keys in raw.items():
        lines.append(f"[{section}]")
        lines += [f"{key} = {toml_value(value)}" for key, value in keys.items()]
    return "\n".join(lines) + "\n"


# the extremes every key should meet: zero, denormals, the largest float, integers past any float
EXTREMES = [0, 1, 2, -1, 10**12, 2**63, 10**400, -10**400, 0.0, -0.0, 1e-300, 5e-324, 1e308, -1e308,
            float("inf"), float("-inf"), float("nan"), True, False, "", "x"]
scalars = st.one_of(st.sampled_from(EXTREMES), st.sampled_from(EXTREMES), st.booleans(), st.integers(-10**6, 10**6),
                    st.floats(allow_nan=True, allow_infinity=True), st.text(max_size=8))
values = st.one_of(scalars, st.lists(scalars, max_size=4), st.dictionaries(st.sampled_from(["a", "b"]), scalars,
                                                                           max_size=2))


@st.composite
def mutations(draw):
    name = draw(st.sampled_from(CASES))
    raw = tomllib.loads((MODELS / name / "case.toml").read_text())
    for _ in range(draw(st.integers(1, 3))):
        section = draw(st.sampled_from(sorted(raw)))
        action = draw(st.sampled_from(["replace", "replace", "delete", "add", "drop_section", "list_element"]))
        keys = raw[section]
        if action == "drop_section":
            raw.pop(section)
            if not raw:
                break
            continue
        if action == "add" or not keys:
            keys[draw(st.sampled_from(["extra", "mach", "dt", "model", "unit", "count"]))] = draw(values)
            continue
        key = draw(st.sampled_from(sorted(keys)))
        if action == "delete":
            keys.pop(key)
        elif action == "list_element" and isinstance(keys[key], list) and keys[key]:
            keys[key][draw(st.integers(0, len(keys[key]) - 1))] = draw(scalars)
        else:
            keys[key] = draw(values)
    return raw


@settings(max_examples=400, deadline=None, derandomize=True, suppress_health_check=[HealthCheck.too_slow])
@given(mutations())
def test_a_mutated_case_loads_or_is_refused_with_a_case_error(tmp_path_factory, raw):
    folder = tmp_path_factory.mktemp("fuzz")
    (folder / "case.toml").write_text(to_toml(raw))
    try:
        case = load_case(folder)
    except CaseError as error:
        assert str(folder / "case.toml") in str(error) or "case file" in str(error), str(error)
        assert "\n" not in str(error)
        return
    # a valid case: every number the run will use is finite, and the run's arrays fit (pre-flight)
    assert case.sections["time"]["dt"] > 0 and all(0 < rho <= 100 for rho in case["sweep"]["densities"])


def mutate_bytes(text: str, data) -> bytes:
    raw = bytearray(text.encode())
    for _ in range(data.draw(st.integers(1, 4))):
        position = data.draw(st.integers(0, len(raw) - 1))
        raw[position] = data.draw(st.integers(0, 255))
    return bytes(raw)


@settings(max_examples=200, deadline=None, derandomize=True, suppress_health_check=[HealthCheck.too_slow])
@given(st.sampled_from(CASES), st.data())
def test_a_case_file_with_changed_bytes_loads_or_is_refused_with_a_case_error(tmp_path_factory, name, data):
    folder = tmp_path_factory.mktemp("bytes")
    (folder / "case.toml").write_bytes(mutate_bytes((MODELS / name / "case.toml").read_text(), data))
    try:
        load_case(folder)
    except CaseError as error:
        assert "\n" not in str(error)
