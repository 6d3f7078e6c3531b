"""examples/gust_response.py: its gust force is piston theory's in closed form on the section, and the
script runs a run's aeroelastic.fmu through the gust (the section deflects up under an upward gust)."""

from __future__ import annotations

import importlib.util
import json
import shutil
from pathlib import Path

import numpy as np
import pytest

from aeroarma.aeroelastic.model import make_model
from aeroarma.case import load_case

EXAMPLE = Path(__file__).parents[1] / "examples" / "gust_response.py"
MODELS = Path(__file__).parents[1] / "models"


def load_example():
    spec = importlib.util.spec_from_file_location("gust_response", EXAMPLE)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_the_gust_force_is_piston_theory_s():
    """An upward gust w_g is, in piston theory, the plate moving down at w_g (h' = w_g in
    typical_section.piston_matrices): Q_h = -4 rho a b w_g, Q_alpha = 4 rho a a_e b^2 w_g."""
    example = load_example()
    case = load_case(MODELS / "typical_section")
    section, a_inf, rho = case["typical_section"], case["flow"]["speed_of_sound"], 0.7
    b, a_e = section["semichord"], section["elastic_axis"]
    expected = [-4 * rho * a_inf * b, 4 * rho * a_inf * a_e * b**2]
    np.testing.assert_allclose(example.gust_forces(make_model(case), rho), expected, rtol=1e-13)
    w = example.gust_velocity(np.array([0.0, 0.5, 1.0, 1.5]), 2.0, 1.0)
    np.testing.assert_allclose(w, [0.0, 2.0, 0.0, 0.0], atol=1e-15)


def test_the_example_runs_a_run_s_aeroelastic_fmu(default_case, tmp_path, capsys):
    run = tmp_path / "run"
    (run / "fmus").mkdir(parents=True)
    shutil.copy(default_case["foh"].fmus["aeroelastic"], run / "fmus")
    (run / "run.json").write_text(json.dumps({"case": str(MODELS / "typical_section" / "case.toml")}))
    result = load_example().main([str(run), "--density", "0.5", "--duration", "0.1", "--plot",
                                  str(tmp_path / "gust.png")])
    printed = capsys.readouterr().out
    assert (tmp_path / "gust.png").stat().st_size > 10_000
    deflection = result["elastic_axis.deflection"]
    peak = float(printed.split("max |elastic_axis.deflection| = ")[1].split()[0])
    assert peak == pytest.approx(np.abs(deflection).max(), rel=1e-3) and 1e-7 < peak < 1e-2  # under a mm for 1 m/s
    first = deflection[np.argmax(np.abs(deflection) > 0.5 * peak)]
    assert first > 0, "an upward gust lifts the section first"
