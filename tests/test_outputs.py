"""The [outputs] section (the physical outputs of aeroelastic.fmu, structure/outputs.py): a point off
the structure, a quantity that does not exist or a malformed point is refused when the case is
checked, naming the file, the point's table, the key and the value; the outputs of a wing are its FE
mode shapes at the points."""

from __future__ import annotations

import re
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from aeroarma.aeroelastic.model import make_model
from aeroarma.case import load_case
from aeroarma.errors import CaseError
from aeroarma.structure.outputs import OutputPoint, check_output_points, output_matrix
from aeroarma.structure.plate_wing.plate import DOFS_PER_NODE

MODELS = Path(__file__).parents[1] / "models"


def with_outputs(tmp_path: Path, case: str, outputs: str) -> Path:
    """A copy of models/<case>/case.toml whose [outputs] tables are replaced by `outputs`."""
    text = (MODELS / case / "case.toml").read_text()
    kept = re.split(r"\n(?=# the physical outputs|\[outputs)", text)[0]
    path = tmp_path / case / "case.toml"
    path.parent.mkdir(parents=True)
    path.write_text(kept.rstrip("\n") + "\n\n" + outputs + "\n")
    return path


REFUSED = [
    ("typical_section", "[outputs.trailing_edge]\nx = 0.7",
     "[outputs.trailing_edge] x = 0.7, y = 0 m is off the structure: the chord spans x = -0.5 .. 0.5 m from mid-chord"),
    ("typical_section", "[outputs.tip]\nx = 0.1\ny = 1.0",
     "[outputs.tip] x = 0.1, y = 1 m is off the structure: a typical section is two-dimensional: y must be 0"),
    ("typical_section", '[outputs.elastic_axis]\nx = -0.1\nquantities = ["bending"]',
     "[outputs.elastic_axis] quantities = ['bending'] every element must be one of 'deflection', 'twist' "
     "(found 'bending')"),
    ("typical_section", '[outputs.elastic_axis]\nx = -0.1\nquantities = ["twist", "twist"]',
     "[outputs.elastic_axis] quantities = ['twist', 'twist'] must not repeat a quantity"),
    ("typical_section", "[outputs.elastic_axis]\nx = -0.1\nz = 0.0", "[outputs.elastic_axis] unknown key 'z'"),
    ("typical_section", "[outputs.elastic_axis]\ny = 0.0", "[outputs.elastic_axis] required key 'x' is missing"),
    ("typical_section", "[outputs.elastic_axis]\nx = true", "[outputs.elastic_axis] x = True must be a number"),
    ("typical_section", "[outputs.elastic_axis]\nx = 1e300",
     "[outputs.elastic_axis] x = 1e+300 must be a finite position in metres"),
    ("typical_section", "[outputs.tip-edge]\nx = 0.5", "[outputs] point name 'tip-edge' must be an identifier"),
    ("typical_section", "[outputs]\ntip = 0.5", "[outputs] tip = 0.5 must be a table [outputs.tip]"),
    ("cantilever_wing", "[outputs.tip]\nx = 0.5\ny = 2.5",
     "[outputs.tip] x = 0.5, y = 2.5 m is off the structure: the wing spans y = 0 .. 2.0178 m"),
    ("cantilever_wing", "[outputs.tip]\nx = 1.2\ny = 2.0",
     "[outputs.tip] x = 1.2, y = 2 m is off the structure: at y = 2 m the chord spans x = 0 .. 1.0089 m"),
]


@pytest.mark.parametrize("case, outputs, message", REFUSED)
def test_a_bad_output_point_is_refused_naming_the_file_key_and_value(tmp_path, case, outputs, message):
    path = with_outputs(tmp_path, case, outputs)
    with pytest.raises(CaseError) as refused:
        load_case(path)
    assert str(refused.value).startswith(f"{path}: {message}"), str(refused.value)


def test_the_command_line_check_exits_2_with_one_line(tmp_path):
    path = with_outputs(tmp_path, "cantilever_wing", "[outputs.tip]\nx = 1.2\ny = 2.0")
    run = subprocess.run([sys.executable, "-m", "aeroarma", "check", str(path)], capture_output=True, text=True)
    assert run.returncode == 2 and run.stdout == ""
    assert run.stderr.strip().splitlines() == [
        f"aeroarma: error: {path}: [outputs.tip] x = 1.2, y = 2 m is off the structure: at y = 2 m the chord spans "
        "x = 0 .. 1.0089 m"], run.stderr


def test_points_are_the_case_s_or_the_model_s(tmp_path):
    section = load_case(MODELS / "typical_section")
    assert [p.variables() for p in section["outputs"]] == [["elastic_axis.deflection", "elastic_axis.twist"],
                                                           ["trailing_edge.deflection"]]
    # no [outputs]: the model's own points (the section: its elastic axis; a wing: the tip's edges)
    bare = load_case(with_outputs(tmp_path, "typical_section", ""))
    assert bare["outputs"] == (OutputPoint("elastic_axis", -0.1, 0.0, ("deflection", "twist")),)
    wing = load_case(with_outputs(tmp_path, "cantilever_wing", ""))
    assert [(p.name, p.x, p.y) for p in wing["outputs"]] == [("tip_leading_edge", 0.0, 2.0178),
                                                             ("tip_trailing_edge", 1.0089, 2.0178)]

    class Plugin:  # a structural model that cannot say where its structure is
        name = "plugin"
    with pytest.raises(CaseError, match=r"\[outputs\]: \[structure\] model = 'plugin' cannot place output points"):
        check_output_points({"outputs": bare["outputs"]}, "case.toml", Plugin())


def test_wing_outputs_are_its_mode_shapes_at_the_points():
    """At the tip's corner nodes: the deflection is the FE mode's w there (the spline interpolates the
    nodes), the twist its rotation of the normal about y (MITC4's beta_x, -w_x for a thin plate)."""
    model = make_model(load_case(MODELS / "cantilever_wing"))
    wing = model.structure
    names, Y, si_units, _ = output_matrix(wing, model.case["outputs"])
    assert names == ["tip_leading_edge.deflection", "tip_leading_edge.twist", "tip_trailing_edge.deflection",
                     "tip_trailing_edge.twist"]
    assert [si_units[n] for n in names] == ["m", "rad", "m", "rad"]
    shapes = wing.modes.shapes[:, wing.selection]
    nodes = wing.mesh.nodes
    largest_rotation = np.abs(shapes[1::DOFS_PER_NODE]).max(axis=0)  # of each mode, over the plate
    for k, point in enumerate(model.case["outputs"]):
        node = int(np.argmin(np.hypot(nodes[:, 0] - point.x, nodes[:, 1] - point.y)))
        assert np.hypot(*(nodes[node] - (point.x, point.y))) < 1e-12  # the corners are nodes
        w, beta_x = shapes[DOFS_PER_NODE * node], shapes[DOFS_PER_NODE * node + 1]
        np.testing.assert_allclose(Y[2 * k], w, rtol=1e-9, atol=1e-12)
        # modes 1 and 2 (the bending and torsion that flutter): within 1% of the mode's largest rotation
        # (measured 0.12% and 0.49% for mode 1, 0.12% and 0.22% for mode 2; mode 7: 0.23% and 6.3%)
        error = np.abs(Y[2 * k + 1] - beta_x) / largest_rotation
        print(f"{point.name}: twist - beta_x over the mode's largest beta_x: {np.round(error, 5).tolist()}")
        assert np.all(error[:2] < 1e-2), error
